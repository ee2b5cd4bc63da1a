// ReflexNodes: where a concave feature edge meets two convex ones (the notch corner of a
// machined part, a box pierced by another part), one surface region spans more than 180
// degrees round the node. Every boundary point of the dual joins three boundary faces,
// so the node point has one face per region there, and the reflex region's face (and its
// cell) would have to wrap round the node: the capture cannot snap it without inverting
// the cell. Merging the node point with the next point of one of that region's two chains
// gives the node point a fourth boundary face, in the reflex region, and the sector is
// split between two faces (a topology edit of the boundary cells, no cell is split).
// Reflex: a region's angle round the node's surface point; at a node of the crossing curves
// (no surface point), a face between two chains that lies on the far side of the node from
// both curves' directions.
#pragma once

#include <optional>
#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/FeatureChains.hpp"
#include "fitting/MeshAddressing.hpp"
#include "mesh/MeshEdit.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
struct ReflexNodeOptions
{
    // A region's angle round the node (the sum of its triangles' angles there) above this
    // is reflex (a flat region meeting a concave edge is 270 degrees; a gently curved one
    // that merely passes a node stays near 180).
    double minReflexAngle = 200.0;
    // The cells round a merge must keep this tet quality (or their own, if lower).
    double minTetQuality = 0.02;
};

// One merged edge, in the mesh's point numbering then.
struct EdgeMerge
{
    label kept = noLabel, removed = noLabel;
    std::vector<FaceEdit> before, after; // the faces it changed
};

struct ReflexNodeResult
{
    label nReflexNodes = 0; // node points whose reflex region had a single face there
    label nOpened = 0;      // of them given a second face in that region
    std::vector<EdgeMerge> merges;
    // Per opened node, the point at the other end of the node point's new edge into the
    // region, and where it would split the region's sector in two equal halves (on the
    // bisector, as far from the node as it is now; not yet on the surface): left where it
    // is, the relaxation leaves one of the two faces reflex (up to 199 degrees on the
    // socket) and the layers on it fail.
    std::vector<std::pair<label, Point>> splitTargets;
};

// Opens the reflex nodes of fc on the mesh: mc's node points and chains (the merged
// points leave their chains), fixed points never merged. triangleRegion: the surface
// region of each triangle. The mesh's faces change, its points stay (the merged ones
// unused); addr and geom then need rebuilding. A merged point that moves is recorded in
// geom's journals first.
ReflexNodeResult openReflexNodes(PolyMesh& mesh, const MeshAddressing& addr, const TriSurface& s,
                                 const std::vector<label>& triangleRegion, const FeatureCurves& fc,
                                 MeshFeatureChains& mc, const std::vector<char>& fixed,
                                 const ReflexNodeOptions& options, FittingGeometry& geom);

// The cells round points p and q, ascending, each once (those an edge merge of them changes).
std::vector<label> cellsOfPoints(const MeshAddressing& addr, label p, label q);

// Merges point removed into point kept (the two ends of a mesh edge) where the cells round
// them stay valid: kept goes to its own place, half way, or to removed's, the first that keeps
// each of cells (the cells of both points, ascending) at tet quality min(minTetQuality, its own
// before) and above zero. The merge's faces before and after it, or nullopt with the mesh as it
// was (mergeEdgePoints refused, or no place kept the cells valid). A kept point that moves is
// recorded in geom's journals first; addr, read for the cells' faces only, then needs rebuilding.
std::optional<EdgeMerge> mergeEdgeKeepingCells(PolyMesh& mesh, const MeshAddressing& addr,
                                               label kept, label removed,
                                               const std::vector<label>& cells,
                                               double minTetQuality, FittingGeometry& geom);

// Undoes merges, last first, on a mesh in the same point numbering; the faces are found by
// their vertex lists (a fitting band renumbers them) among those holding a kept point. False
// (mesh untouched) if a face is not found.
bool undoEdgeMerges(PolyMesh& mesh, const std::vector<EdgeMerge>& merges);
} // namespace pm
