// FeatureChains: which mesh edges follow which surface feature curve. The feature
// chains of the surface become curves between nodes (the corners, and three points on
// every closed loop); each node takes one boundary point of the mesh (globally nearest
// pairs first, one point per node; at a corner of three or more curves a cell corner
// or a point seeing three surface regions comes first), then each curve takes the
// cheapest path of boundary mesh edges between its two node points (Dijkstra over
// directed edges, so a turn can be priced): through a corridor around the curve,
// widened when it holds no path; an edge costs its length times 1 + w (d / h)^2 for its
// distance d from the curve; along a convex curve a turn round a boundary face of at
// most four corners (which would leave it flat once snapped) costs ten cells more (along
// a concave one the detour misses more of the curve than it saves); an edge between two
// boundary faces of one cell is cheap along a convex curve (that cell is the corner
// cell) and dear along a concave one (it would be pinched). Chains never share points
// except at nodes (so they cannot cross), and curves left without a path go first in a
// second round. Curves shorter than the local cell size are left out, and nodes that
// keep no curve take no point. The chain points are then snapped onto the curve in their order
// along it (snapTargets).
#pragma once

#include <vector>

#include "fitting/MeshAddressing.hpp"
#include "mesh/MeshEdit.hpp"
#include "surface/SurfaceIntersections.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
// A surface feature curve: a polyline between two nodes.
struct FeatureCurve
{
    std::vector<Point> points;
    std::vector<double> arcLength; // cumulative, arcLength[0] = 0
    label startNode = noLabel, endNode = noLabel;
    bool concave = false; // seen from the meshed side (most of its edges)
    double length() const { return arcLength.empty() ? 0.0 : arcLength.back(); }
    // Nearest point and its arc length.
    double nearestParameter(const Point& p, double& distance) const;
    Point at(double s) const;
};

struct FeatureCurves
{
    std::vector<Point> nodes;
    // The surface point each node sits on; the nodes past its end (those of the crossing
    // curves) sit on none.
    std::vector<label> nodeSurfacePoint;
    std::vector<FeatureCurve> curves;
    label nConcave = 0;
};

// From the feature chains of s (the surface points along each chain) and its triangles.
// Concavity is seen from behind the triangles' normals; outwardSign (one per triangle, or
// empty: +1 everywhere) says per triangle whether its normal points out of the mesh (+1),
// into it (-1, a flipped or inside-out export) or is unknown (0: the other triangle decides).
FeatureCurves featureCurves(const TriSurface& s, const std::vector<std::vector<label>>& chains,
                            const std::vector<signed char>& outwardSign = {});

// Appends the curves where the surface crosses itself (surfaceIntersections) to fc, cut
// where they turn by more than 45 degrees (a part's edge pierces the other part there:
// a corner of the crease); ends at the same place share a node; a closed loop is cut in
// at least three pieces (the longest halved until it has three). concave (one per crossing curve,
// or empty: all convex) comes from the caller: only the mesh knows which side of a crossing is
// meshed. Returns the index of the first appended curve; the pieces follow in the crossings' order.
std::size_t appendCrossingCurves(FeatureCurves& fc, const std::vector<IntersectionCurve>& crossings,
                                 const std::vector<char>& concave = {});

// Cuts each of the curves [0, nCurves) at the nodes from firstNode on that lie on it (within
// tol of it, farther than tol from its ends), in place: a feature edge of one part that
// pierces another part has a crossing curve's corner on it, and only its piece on the meshed
// side can be followed (its far end lies outside the mesh). Returns the new count of those
// curves (the curves after them keep their order).
std::size_t cutCurvesAtNodes(FeatureCurves& fc, std::size_t nCurves, std::size_t firstNode,
                             double tol);

// Takes out the curves flagged in drop (one flag per curve) and the nodes only they ended at,
// renumbering the rest in order (the nodes on the surface stay first). Returns how many curves
// went.
std::size_t dropCurves(FeatureCurves& fc, const std::vector<char>& drop);

struct FeatureChainOptions
{
    double maxSnapDistance = 3.0; // node to mesh point, times the local size
    double corridor = 1.0;        // curve to chain points, times the local size
    double distanceWeight = 20.0; // edge cost: length * (1 + w * (distance / size)^2)
    // Curves shorter than this many cell sizes (the larger at its two ends) are not
    // followed: features below the mesh's resolution are tolerated, not resolved.
    double minCurveLength = 1.0;
};

struct MeshFeatureChains
{
    std::vector<label> nodePoint;           // mesh point per node (noLabel: not found)
    std::vector<std::vector<label>> chains; // per curve: mesh points start..end (empty: none)
    label nCapturedNodes = 0;
    label nCapturedCurves = 0;
    label nShortCurves = 0; // not followed: shorter than minCurveLength
};

// size: local (cell) size per mesh point; pointRegions: per mesh point, how many
// surface regions its boundary faces lie on (may be empty: not used).
MeshFeatureChains findMeshChains(const PolyMesh& mesh, const MeshAddressing& addr,
                                 const FeatureCurves& curves, const std::vector<double>& size,
                                 const std::vector<unsigned char>& pointRegions,
                                 const FeatureChainOptions& options = {});

// Where a chain goes round a boundary face along its edges (the face wraps round the
// curve: two of its corners lie near the curve with no edge of it between them, as where
// the surface's edges lie off the octree's planes), snapping the points in between onto
// the curve would fold the face and invert its cell. Along the convex curves such a
// detour is cut short by the face's chord between the two (the chain loses the points
// in between, which stay on their surface region); the splits to make are returned, in
// no particular order, and mc's chains are shortened. A chord is taken only where the
// points cut out lie off the curve (one a quarter of the chord's length from it: along a
// bend the face's edges may follow the curve itself), along a straight stretch of the curve
// only (it turns by 3 degrees at most within a chord's length of the chord: a chord across a
// rim or a fillet would cut the points that hold the curve), the other half of the face stays a
// true polygon (a corner a fifth of the chord's length from it) and no mesh edge joins the
// chord's ends already. Along a concave curve
// the split would leave the cell reflex; those detours stay (nConcaveLeft counts them).
struct WrappedFaceSplits
{
    std::vector<FaceSplit> splits;
    label nConcaveLeft = 0;
};
// keepWhole: faces not to split (ascending; the faces an undoable edit changed). Only the
// chains of curves [0, nCurves) are cut short (the crossing curves that follow them keep their
// detours: on a box through the far field's side, 7 -> 10 of 156 samples of the crossing went
// off mesh edges with them cut short).
WrappedFaceSplits shortcutWrappedFaces(const PolyMesh& mesh, const MeshAddressing& addr,
                                       const FeatureCurves& curves, MeshFeatureChains& mc,
                                       const std::vector<label>& keepWhole, std::size_t nCurves);

// Positions on the curve for the points of a chain, in its order and strictly
// increasing along it (ends on the curve's ends).
std::vector<Point> snapTargets(const PolyMesh& mesh, const FeatureCurve& curve,
                               const std::vector<label>& chain);
} // namespace pm
