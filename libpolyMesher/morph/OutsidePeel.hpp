// OutsidePeel: takes out of the dual the cells of template vertices that lie beyond the
// surface. The template keeps every octree leaf the surface cuts, so next to the surface
// its boundary stands up to a leaf outside it; a dual cell centred there would be
// squashed by the projection, and at a concave feature edge those cells fill the solid's
// corner and hold the boundary a cell away from the edge. "Beyond" is judged against the
// template's own outward direction (towards its boundary), not the triangles'
// orientation, so flipped or inconsistently oriented triangles do not matter.
// Only vertices next to the template's boundary (or next to vertices already taken
// out) are judged, ring by ring: the peel can never reach the inside.
#pragma once

#include <functional>
#include <vector>

#include "dual/PolyDual.hpp"

namespace pm
{
struct OutsidePeelOptions
{
    int maxRings = 3; // rings of vertices judged inwards from the template boundary
};

struct OutsidePeelStats
{
    label nJudged = 0; // vertices next to the boundary that were tested
    label nPeeled = 0;
    int rings = 0;
};

// beyondSurface(p, outward, size): true if the template vertex at p, whose template
// boundary lies in direction outward (unit) and whose edges are about size long, lies
// beyond the surface and should have no cell. Must be thread-safe.
using BeyondSurface = std::function<bool(const Point& p, const Vector& outward, double size)>;

// Clears cellVertex (one flag per tet point; empty means all 1) for the vertices found
// beyond the surface. Deterministic: each ring is judged from the previous ring's flags.
OutsidePeelStats peelOutsideVertices(const TetMesh& tm, std::vector<char>& cellVertex,
                                     const BeyondSurface& beyondSurface,
                                     const OutsidePeelOptions& options = {});
} // namespace pm
