// TriSurface: a surface triangulation exactly as the user gave it, in flat arrays:
// points, triangles, a patch index per triangle, patch names and types. Duplicate,
// degenerate and non-manifold triangles are kept; only coincident points are merged.
// Feature edges given by the file (FMS) travel with it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"

namespace pm
{
struct SurfacePatch
{
    std::string name;
    std::string type = "patch";
};

// A named subset of triangles, edges or points (FMS subsets).
struct SurfaceSubset
{
    std::string name;
    std::vector<label> items;
};

class TriSurface
{
public:
    std::vector<Point> points;
    std::vector<std::array<label, 3>> triangles;
    std::vector<label> trianglePatch; // one per triangle
    std::vector<SurfacePatch> patches;
    std::vector<std::array<label, 2>> featureEdges; // point pairs, as given by the file
    std::vector<SurfaceSubset> faceSubsets, pointSubsets, edgeSubsets;

    label nPoints() const { return static_cast<label>(points.size()); }
    label nTriangles() const { return static_cast<label>(triangles.size()); }
    label nPatches() const { return static_cast<label>(patches.size()); }
    BoundBox bounds() const;

    // Index of the patch with this name, or noLabel.
    label findPatch(const std::string& name) const;
    // Index of the patch with this name, appended (type "patch") if absent.
    label findOrAddPatch(const std::string& name);
    // Triangles per patch.
    std::vector<label> patchSizes() const;

    // Area-weighted normal (half the cross product, zero for a degenerate triangle),
    // centroid and area of triangle t.
    Vector areaNormal(label t) const;
    Point centre(label t) const;
    double area(label t) const { return areaNormal(t).norm(); }
};

// Merges points closer than relTol times the bounding-box diagonal and renumbers the
// triangles and feature edges. Deterministic: each point maps to the lowest-numbered
// kept point within the tolerance. Returns the number of points removed.
label mergeCoincidentPoints(TriSurface& surface, double relTol = 1e-9);

// The surface's points replaced by points, every point reference (triangles, feature edges,
// point subsets) renumbered by newIndex (old point -> new point), as a merge leaves them.
void replacePoints(TriSurface& surface, std::vector<Point> points,
                   const std::vector<label>& newIndex);
} // namespace pm
