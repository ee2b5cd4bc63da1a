// FeatureCapture: after projection, bring the mesh boundary onto the feature edges and
// corners of the surface (in the spirit of Juretić's method). The surface is split
// into regions by its feature edges; each boundary face takes the region of the
// triangle nearest its centre; a boundary point whose faces see two regions lies on
// their border and goes to the nearest feature edge, one that sees three or more goes
// to the nearest corner (one mesh point per corner). The border between regions on the
// mesh is then a chain of mesh edges on the feature edge. Captured points are marked
// fixed for the later smoothing. Moves go through SafeMove (refusals are counted).
// Not done: sheets of prism cells (pillowing) for concave edges.
#pragma once

#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/SafeMove.hpp"

namespace pm
{
struct FeatureCaptureOptions
{
    double featureAngle = 45.0;   // degrees between triangle normals
    double maxSnapDistance = 1.0; // times the local boundary edge length
    int nSteps = 3;               // partial moves onto the features, each followed by smoothing
    int nBandLayers = 8;          // layers of cells around the captured points that are smoothed
    SafeMoveOptions safe;
};

struct FeatureCaptureResult
{
    label nFeatureEdges = 0;
    label nCorners = 0;
    label nRegions = 0;
    label nCornerPoints = 0;
    label nEdgePoints = 0;
    label nRejected = 0; // captures refused by the validity check
};

FeatureCaptureResult captureFeatures(PolyMesh& mesh, const MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options = {});
// The same with a geometry up to date with mesh.points, kept up to date.
FeatureCaptureResult captureFeatures(PolyMesh& mesh, const MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options, FittingGeometry& geom);

// Surface regions separated by the feature edges (one label per triangle) and the
// feature edges themselves as point pairs.
struct SurfaceFeatures
{
    std::vector<std::array<label, 2>> edges;
    std::vector<label> corners;
    std::vector<label> triangleRegion;
    label nRegions = 0;
};
SurfaceFeatures surfaceFeatures(const TriSurface& surface, double featureAngle);
} // namespace pm
