// Orthogonaliser: lowers the non-orthogonality of a polyhedral mesh by moving its points,
// the figure OpenFOAM's solvers pay for (non-orthogonal correctors, accuracy). For every
// internal face the ideal plane is the one through its centre normal to the line joining
// its cell centres; each free point moves towards the mean of its projections onto the
// ideal planes of its faces. Where the dual of a BCC template is regular this is already
// satisfied and nothing moves: the work goes to the octree level transitions and the band
// the fitting disturbed. Boundary points (optional) only slide along the surface.
// Jacobi iterations through SafeMove; a move that makes the worst face around a point
// worse (beyond a small allowance) or raises its skewness above the bound is undone and
// retried with half the step, so the maximum does not grow while the average falls. Deterministic:
// the result does not depend on the thread count.
#pragma once

#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/SafeMove.hpp"

namespace pm
{
struct OrthogonaliserOptions
{
    int nIterations = 8;
    // Over-relaxed: the guard undoes the few overshoots, and it converges in half the
    // iterations of 0.7 (measured on the cut cube).
    double relax = 1.3;
    // Weight of a face in a point's step: 1 + badFaceWeight (1 - cos(non-orthogonality)),
    // so the worst faces pull harder and the average falls further.
    double badFaceWeight = 40.0;
    // Points all of whose cells' faces are more orthogonal than this (degrees) stay.
    double activeAngle = 1.0;
    // A move may make the worst face around the point worse only while that face stays
    // below this angle (degrees) ...
    double allowedWorstAngle = 25.0;
    // ... and may raise the worst skewness of the faces around it only below this.
    double maxSkewness = 2.0;
    // Steps shorter than this fraction of the local cell size are not taken.
    double minMove = 2e-3;
    bool slideBoundary = false; // boundary points move tangentially (needs a surface)
    // With sliding boundary points: weight of a boundary edge, as the side faces of the
    // prism layers that will stand on it, against a face's (0: edges do not count).
    // Each layer repeats the surface mesh's own non-orthogonality on its side faces (the line
    // between two faces' centres against their common edge), so with layers to come the
    // boundary points also turn their edges normal to it. Points off the surface keep theirs.
    double boundaryEdgeWeight = 0.0;
    // A point that stayed in an iteration, none of whose cells changed, is not asked again
    // (the same points either way; off only for the test that says so).
    bool skipUnchanged = true;
    SafeMoveOptions safe;
};

// The boundary edge weight the workflow gives the fitting's orthogonaliser when layers will
// be inserted: 0.5 and 1 gave about the same averages on elbow, socket and sBend, 5 made
// the cells at the wall worse than the side faces gained.
inline constexpr double layeredBoundaryEdgeWeight = 0.5;

struct OrthogonaliserResult
{
    label nActivePoints = 0; // in the first iteration
    label nMoved = 0;        // accepted point moves over all iterations
    label nUndone = 0;       // moves the quality guard undid
    int nIterations = 0;     // iterations run (stops when nothing moves)
};

// fixed: per point, non-zero for points that must not move (may be empty).
OrthogonaliserResult orthogonalise(PolyMesh& mesh, const MeshAddressing& addr,
                                   const std::vector<char>& fixed,
                                   const OrthogonaliserOptions& options,
                                   const NearestSurface* surface, FittingGeometry& geom);
} // namespace pm
