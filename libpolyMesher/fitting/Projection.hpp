// Projection: attract the stair-stepped boundary of the template to the surface.
// First the stairs are smoothed (Jacobi Laplacian on the graph of boundary edges), then
// every boundary point goes to its nearest point on the surface in a few steps, each
// followed by interior smoothing so the cells next to the boundary make room; moves
// that would invert a decomposition tet are backed off locally (SafeMove), faces that
// leave the quality bound are blended back (QualityGuard), and both retry in the next step.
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
    int extraSteps = 6; // further full attempts for points that were held back
    int interiorIterationsPerStep = 3;
    double interiorRelax = 0.5;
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
    double maxRelativeDistance = 0.0; // distance / local boundary edge length
};

// Laplacian of the boundary points on the boundary edge graph (fixed points stay).
label smoothBoundaryStairs(PolyMesh& mesh, const MeshAddressing& addr,
                           const std::vector<char>& fixed, int nIterations, double relax,
                           const SafeMoveOptions& safe);

ProjectionResult projectBoundary(PolyMesh& mesh, const MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options);

// Mean length of the boundary edges at each boundary point (0 elsewhere).
std::vector<double> boundaryPointSize(const PolyMesh& mesh, const MeshAddressing& addr);

// Distances of the boundary points to the surface, absolute and relative to their
// local size.
ProjectionResult measureBoundaryDistance(const PolyMesh& mesh, const MeshAddressing& addr,
                                         const NearestSurface& surface);
} // namespace pm
