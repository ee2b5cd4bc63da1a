// FeatureCapture: after projection, bring the mesh boundary onto the feature edges and
// corners of the surface. The feature chains of the surface become curves between
// nodes (corners, and three points cut into each closed loop); FeatureChains picks one
// boundary point per node (corners first) and for every curve a simple path of boundary
// mesh edges close to it, so each region border on the mesh is a chain of mesh edges by
// construction. The chain points go onto their curve in their order along it (no two
// to one place), the node points onto their nodes, together, in steps: each step goes
// through SafeMove with the neighbourhood following (the displacement carried, fading,
// into a few interior layers and two boundary rings kept on their own surface region),
// then the boundary around the chains spreads out on its regions (boundary Laplacian),
// a band of cells is smoothed, the chain points that are on their curves slide along
// them to where the faces of their cells are most orthogonal (FeatureCaptureSlide: near
// corners their projections make the small faces hanging off the chain 65 to 70 degrees
// non-orthogonal, and the bound below then undid the corners), and faces pushed beyond
// the fitting's quality bound are blended back. Points held back retry with a wider neighbourhood,
// then one at a time with every other point still (often a neighbour's
// move in the same step held them); those that still cannot reach their place give up, counted and
// logged (the worst one's place). The boundary points around the chains then go back onto their
// regions. Captured points are marked fixed for the later smoothing. Concave edges are reachable
// because the template's cells in the solid's corner are peeled before the dual is made
// (workflow/ConcaveCornerPeel); otherwise the boundary stays a cell beyond the edge and pulling it
// back folds those cells. Where a concave edge meets convex ones, the one boundary face of the
// reflex region at the node would wrap round the node (snapping it inverts its cell): the node
// point is first merged with a chain neighbour so it has two faces there (ReflexNodes), and the
// point at the end of its new edge goes onto the sector's bisector. Two chain points of a concave
// curve whose places on it come in the wrong order (the chain zigzags from wall to wall) are
// merged into one, or the cell round their edge turns inside out once both are on the curve.
// Weak: a node where the reflex merge is refused (an internal triangle on the edge), and a few
// points next to box corners.
#pragma once

#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/QualityGuard.hpp"
#include "fitting/ReflexNodes.hpp"
#include "fitting/SafeMove.hpp"
#include "surface/SurfaceEdges.hpp"

namespace pm
{
struct FeatureCaptureOptions
{
    double featureAngle = 45.0;   // degrees between triangle normals
    double maxSnapDistance = 3.0; // corner to mesh point, times the local cell size
    int nSteps = 3;               // partial moves onto the features, each followed by smoothing
    int nBandLayers = 8;          // layers of cells around the captured points that are smoothed
    // The band is smoothed to make room for the points that moved: interior points whose
    // smoothing step is shorter than this fraction of their cell size stay, so the part of
    // the band the step did not disturb is not relaxed again at every step (60 % of the
    // stage's work on a pipe elbow, with the same quality).
    double bandMinMove = 0.01;
    int nRelaxRings = 3;      // boundary rings around the chains spread out after each step
    int nRelaxIterations = 2; // of that boundary Laplacian per step
    int nRetries = 3;         // for held-back points, each with a wider neighbourhood moving
    // Then passes over the points still held back, each moving alone: two take the cut cube's
    // samples off mesh edges from 54 to 29 of 819 (a third adds none); they also raise asmo's
    // final maximum non-orthogonality 40.9 -> 43.1 degrees and its points off the surface 17 -> 22.
    int nSinglePasses = 2;
    SafeMoveOptions safe;
    // After each step, faces worse than this (and than before the step) move back.
    // Non-orthogonality 5 degrees inside the fitting's last guard (65), so later stages
    // have room (at 65 the cut cube misses 17 of its 702 convex samples instead of 34,
    // but the final maximum on the other shared cases rises by up to 7 degrees, over 60
    // on the elbow); skewness at its bound (3: tighter leaves box corners uncaptured).
    QualityGuardOptions stepGuard{60.0, 3.0, 200};
    // Also follow the curves where the surface crosses itself (overlapping parts, a body
    // through the far-field box): the mesh boundary has a crease there that no surface
    // edge marks (surface/SurfaceIntersections). Only where the two parts meet at
    // featureAngle or more, as for the surface's own edges.
    bool followCrossings = true;
    // Give the node points where a region is reflex (a concave edge meeting convex ones) a
    // second face in that region, by merging them with a chain neighbour (ReflexNodes).
    bool openReflexNodes = true;
    // Cut short the chains' detours round boundary faces that wrap round a convex curve,
    // splitting those faces along their chords (shortcutWrappedFaces).
    bool splitWrappedFaces = true;
    // By mesh patch: 1 where no face is split (the patches to get prism layers: a split face's
    // cell turns the edge, so its centre sits off the stacks on both halves and their top
    // faces come out non-orthogonal; measured on sBend, layer coverage 93.4 -> 90.6 % and the
    // average non-orthogonality 3.68 -> 4.02 with its walls split). Empty: split anywhere.
    std::vector<char> keepWholePatch;
    ReflexNodeOptions reflex;
    // Merge two chain points next to each other on a concave curve whose places on it come in
    // the wrong order (the chain zigzags across the curve there; snapped, a cell round their
    // edge turns inside out).
    bool mergeCrowdedConcavePoints = true;
};

struct FeatureCaptureResult
{
    label nFeatureEdges = 0;
    label nCorners = 0;
    label nRegions = 0;
    label nCornerPoints = 0;
    label nEdgePoints = 0;
    label nRejected = 0;               // points that gave up (held back by the validity check)
    label nCurves = 0;                 // feature curves between nodes
    label nConcaveCurves = 0;          // of them concave seen from the mesh
    label nChains = 0;                 // curves followed by a chain of mesh edges
    label nCrossingCurves = 0;         // curves where the surface crosses itself
    label nCrossingChains = 0;         // their pieces followed by a chain of mesh edges
    label nShallowCrossings = 0;       // of the curves, those not followed (a shallow crease)
    label nBuriedCurves = 0;           // feature curves of a part inside another, not followed
    label nSlid = 0;                   // chain point moves along their curves (quality)
    label nReprojected = 0;            // boundary points around the chains put back on their region
    Point worstGaveUp = Point::Zero(); // the point farthest from its place among those
    double worstGaveUpDistance = 0.0;
    double worstGaveUpRelative = 0.0; // over the local cell size
    label nReflexNodes = 0;           // node points whose reflex region had one face there
    label nOpenedNodes = 0;           // of them given a second face (by an edge merge)
    std::vector<EdgeMerge> merges;    // those merges, in the mesh's numbering then
    label nSplitFaces = 0;            // boundary faces split where a chain went round them
    label nConcaveWrapped = 0;        // such detours along concave curves, left as they are
    label nMergedConcavePoints = 0;   // chain point pairs out of order on a concave curve, merged
};

// Where reflex nodes are opened or wrapped faces split, the mesh's faces change (points
// merged away stay, unused; the split faces' second halves follow them, so the fitted
// boundary addr.boundaryEnd grows) and addr is built again.
FeatureCaptureResult captureFeatures(PolyMesh& mesh, MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options = {});
// The same with a geometry up to date with mesh.points, kept up to date.
FeatureCaptureResult captureFeatures(PolyMesh& mesh, MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options, FittingGeometry& geom);

// Surface regions separated by the feature edges (one label per triangle), the feature
// edges themselves as point pairs, and the connected parts of the surface (triangles
// joined by edges, one label per triangle), all from one sort of the triangles' edges.
struct SurfaceFeatures
{
    std::vector<std::array<label, 2>> edges;
    std::vector<label> corners;
    std::vector<std::vector<label>> chains; // surface points along each chain (FeatureEdges)
    std::vector<label> triangleRegion;
    label nRegions = 0;
    std::vector<label> trianglePart; // numbered by their lowest triangle, ascending
    label nParts = 0;
};
SurfaceFeatures surfaceFeatures(const TriSurface& surface, double featureAngle);
// The same from the surface's edge table, built once by the caller for other uses too.
SurfaceFeatures surfaceFeatures(const TriSurface& surface, const SurfaceEdges& edges,
                                double featureAngle);
} // namespace pm
