// Smoother: centroidal Laplacian smoothing of the points, Jacobi style (every point
// computes its new position from the old state, in parallel, so the result does not
// depend on the thread count), applied through SafeMove so no cell's decomposition
// tets invert. Interior points move towards the mean of their cells' centres, which
// for polyhedral duals lowers non-orthogonality; boundary points (optional) move
// towards the mean of their boundary neighbours and are projected back to the surface.
#pragma once

#include <vector>

#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/SafeMove.hpp"

namespace pm
{
struct SmootherOptions
{
    int nIterations = 5;
    double relax = 0.5;
    bool smoothBoundary = false; // needs a surface
    // A move is kept only if the worst non-orthogonality of the faces around the point
    // does not grow beyond max(that before, qualityGuardAngle) degrees.
    double qualityGuardAngle = 30.0;
    SafeMoveOptions safe;
};

struct SmootherResult
{
    label nMoved = 0;    // point moves accepted over all iterations (full or partial)
    label nRejected = 0; // reverted by the validity or quality guard
};

// fixed: per point, non-zero for points that must not move (may be empty).
SmootherResult smoothMesh(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<char>& fixed, const SmootherOptions& options,
                          const NearestSurface* surface = nullptr);
} // namespace pm
