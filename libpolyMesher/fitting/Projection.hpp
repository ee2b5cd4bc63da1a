// Projection: attract the stair-stepped boundary of the template to the surface.
// First the stairs are smoothed (Jacobi Laplacian on the graph of boundary edges), then
// every boundary point goes to its nearest point on the surface in a few steps, each
// followed by interior smoothing so the cells next to the boundary make room; moves
// that would invert a decomposition tet are backed off locally (SafeMove), faces that
// leave the quality bound are blended back (QualityGuard), and both retry in the next step.
// Each step's boundary displacement is carried, fading, into the first interior layers.
// The retries (extra steps) move only the points still off the surface and smooth only
// the cells around them, boundary points of those cells included (they slide on the
// surface); a last whole-mesh relaxation follows them.
#pragma once

#include <vector>

#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/QualityGuard.hpp"
#include "fitting/SafeMove.hpp"
#include "fitting/Smoother.hpp"

namespace pm
{
struct ProjectionOptions
{
    int stairIterations = 5;
    double stairRelax = 0.5;
    int nSteps = 4;
    int extraSteps = 6;          // further attempts for points that were held back
    int extraStepBandLayers = 4; // cells around held-back points smoothed in the extra steps
    // In the extra steps the boundary points of that band are smoothed too (Laplacian on
    // the boundary edges, back onto the surface): a point held back is mostly one whose
    // boundary faces the nearest-point moves squeezed (tiny or sheared faces, points
    // bunched into a crease), and the faces must spread out on the surface before it can
    // stay there within the quality bound.
    bool smoothBoundaryInExtraSteps = true;
    // Whole-mesh interior smoothing at the end, as many iterations as in this many steps,
    // so the interior relaxes after the boundary came to rest.
    int finalRelaxSteps = 2;
    int interiorIterationsPerStep = 3;
    double interiorRelax = 0.5;
    // Only this many layers of cells along the boundary are smoothed (0: the whole mesh).
    // Twice the displacement layers: deeper points moved less than the smoother's minimum
    // move anyway (same quality on the shared cases), but the whole-mesh cell checks took
    // a third of the projection's time on a sphere in a large box.
    int nBandLayers = 6;
    // The boundary displacement of each step is carried into this many layers of interior
    // points (by edges), fading linearly, so the cells next to the boundary move with it
    // instead of being squashed (0: boundary points only).
    int nDisplacementLayers = 3;
    SafeMoveOptions safe;
    // After each step, faces that became worse than this bound move back towards their
    // positions before the step (the next step tries again from there).
    bool guardEachStep = true;
    QualityGuardOptions stepGuard{60.0, 2.5, 200};
};

struct ProjectionResult
{
    label nBoundaryPoints = 0;
    label nOffSurface = 0; // points farther than 1e-3 of their local size from the surface
    double maxDistance = 0.0;
    double maxRelativeDistance = 0.0;    // distance / local boundary edge length
    double p99RelativeDistance = 0.0;    // 99th percentile of distance / local size
    label nAboveTolerance = 0;           // points farther than fidelityTolerance of their size
    label farthestPoint = -1;            // the point of maxRelativeDistance (-1: none)
    std::vector<label> offSurfacePoints; // the nOffSurface points, ascending
    // Where projectBoundary spent its time (seconds).
    double secondsMoves = 0.0, secondsSmoothing = 0.0, secondsGuard = 0.0, secondsMeasure = 0.0;
};

// The fidelity target: every boundary point within this fraction of its local size.
inline constexpr double fidelityTolerance = 0.05;

// Laplacian of the boundary points on the boundary edge graph (fixed points stay).
// geom: up to date with mesh.points on entry, kept up to date.
label smoothBoundaryStairs(PolyMesh& mesh, const MeshAddressing& addr,
                           const std::vector<char>& fixed, int nIterations, double relax,
                           const SafeMoveOptions& safe, FittingGeometry& geom);

ProjectionResult projectBoundary(PolyMesh& mesh, const MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options);
ProjectionResult projectBoundary(PolyMesh& mesh, const MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options, FittingGeometry& geom);
// The same, with the stored rows of addr.pointPoints set aside once the displacement layers
// are found (MeshAddressing::setNearRowsAside): the steps do not read them. The caller
// restores them if it needs them.
ProjectionResult projectBoundary(PolyMesh& mesh, MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options, FittingGeometry& geom,
                                 bool setRowsAside);

// Mean length of the boundary edges at each boundary point (0 elsewhere).
std::vector<double> boundaryPointSize(const PolyMesh& mesh, const MeshAddressing& addr);

// Distances of the boundary points to the surface, absolute and relative to their
// local size.
ProjectionResult measureBoundaryDistance(const PolyMesh& mesh, const MeshAddressing& addr,
                                         const NearestSurface& surface);
// The same from the mesh's boundary faces alone (no addressing: each boundary edge is in two
// boundary faces, so the mean edge length per point is the same), for the final mesh after
// the fitting's last moves.
ProjectionResult measureBoundaryDistance(const PolyMesh& mesh, const NearestSurface& surface);
} // namespace pm
