// FeatureEdges: the edges the mesh must keep sharp, their corners and their chains.
//
// The angle rule: an edge shared by two triangles is a feature edge when the angle
// between the two triangles' normals is larger than the feature angle (default 45
// degrees; -angle, or featureAngle in meshDict). This is OpenFOAM's surfaceFeatureExtract
// rule with includedAngle = 180 - featureAngle (so featureAngle 30 is includedAngle
// 150, and the default 45 is includedAngle 135): the "included angle" is the angle
// between the two faces themselves, and edges whose included angle is below it are
// features. Where the two triangles disagree in orientation the second normal is turned
// round first, so a flipped triangle does not make a flat edge look sharp.
//
// Also features, whatever the angle: borders between patches, open edges (one
// triangle; but not an open edge along another open edge, a seam of unwelded vertices or a
// T-junction, which is judged by the angle across it), non-manifold edges (more than two
// triangles with an area: zero-area triangles are left out of the edges' topology, and the
// edges round a sliver are then seams), and the feature edges an FMS file carries. Corners are
// points where three or more feature edges meet or where a chain of feature edges ends. Chains are
// the feature edges between corners as ordered polylines (closed loops without a corner are chains
// too).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "surface/TriSurface.hpp"

namespace pm
{
struct FeatureEdgeOptions
{
    double featureAngle = 45.0; // degrees between the face normals; includedAngle = 180 - this
    bool patchBorders = true;
    bool openEdges = true;
    bool nonManifoldEdges = true;
    bool givenEdges = true; // FMS feature edges

    static FeatureEdgeOptions fromIncludedAngle(double includedAngle)
    {
        FeatureEdgeOptions o;
        o.featureAngle = 180.0 - includedAngle;
        return o;
    }
};

class FeatureEdges
{
public:
    // Why an edge is a feature (bits; an edge may have several reasons).
    enum Reason : std::uint8_t
    {
        sharp = 1,
        patchBorder = 2,
        open = 4,
        nonManifold = 8,
        given = 16
    };

    std::vector<std::array<label, 2>> edges; // surface point pairs (lower, higher), sorted
    std::vector<std::uint8_t> reasons;       // one per edge
    std::vector<label> corners;              // surface points, ascending
    // Each chain is the ordered surface points along it; a closed loop repeats its first
    // point at the end.
    std::vector<std::vector<label>> chains;
    label givenNotOnSurface = 0; // FMS feature edges that are not edges of any triangle
    // Triangle pairs (lower, higher) joined across a smooth seam: open edges lying along each
    // other (unwelded vertices, T-junctions), which are no features; sorted.
    std::vector<std::array<label, 2>> seams;

    label nEdges() const { return static_cast<label>(edges.size()); }
    label count(Reason r) const;
};

class SurfaceEdges;

FeatureEdges findFeatureEdges(const TriSurface& s, const FeatureEdgeOptions& options = {});
// The same on the surface's edges built by the caller (edges of s), who needs them too.
FeatureEdges findFeatureEdges(const TriSurface& s, const SurfaceEdges& edges,
                              const FeatureEdgeOptions& options = {});

// OpenFOAM edgeMesh/featureEdgeMesh file (FoamFile class featureEdgeMesh; points used by
// the feature edges, then the edges), which surfaceFeatureConvert and snappyHexMesh read.
std::string formatEdgeMesh(const TriSurface& s, const FeatureEdges& f,
                           const std::string& objectName);
// Legacy VTK lines: the feature edges (cell data: chain index) and the corners as vertices.
std::string formatFeaturesVtk(const TriSurface& s, const FeatureEdges& f);
} // namespace pm
