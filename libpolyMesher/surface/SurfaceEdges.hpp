// SurfaceEdges: the edge topology of a TriSurface as flat tables, built by sorting the
// (min, max) vertex pairs of every triangle side. Unlike a half-edge structure it holds
// open, non-manifold and duplicated edges as they are, which the diagnostics and the
// feature edges need to see.
#pragma once

#include <array>
#include <vector>

#include "surface/TriSurface.hpp"

namespace pm
{
class SurfaceEdges
{
public:
    explicit SurfaceEdges(const TriSurface& s);

    // Edges as (lower, higher) point pairs, sorted.
    std::vector<std::array<label, 2>> edges;
    // Faces of edge e: edgeFaces[edgeFaceStart[e] .. edgeFaceStart[e+1]), ascending.
    std::vector<label> edgeFaceStart;
    std::vector<label> edgeFaces;
    // Edge of side k (points k, k+1) of each triangle; noLabel for a side whose two
    // points are the same (a collapsed triangle).
    std::vector<std::array<label, 3>> triangleEdges;

    label nEdges() const { return static_cast<label>(edges.size()); }
    label nFaces(label e) const { return edgeFaceStart[e + 1] - edgeFaceStart[e]; }
    const label* facesBegin(label e) const { return edgeFaces.data() + edgeFaceStart[e]; }
    const label* facesEnd(label e) const { return edgeFaces.data() + edgeFaceStart[e + 1]; }

    // Index of edge (a, b) in either order, or noLabel.
    label find(label a, label b) const;

    // +1 if triangle t runs along edge e from edges[e][0] to edges[e][1], -1 if the other
    // way, 0 if e is not an edge of t.
    static int direction(const TriSurface& s, label t, const std::array<label, 2>& e);
};
} // namespace pm
