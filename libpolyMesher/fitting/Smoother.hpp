// Smoother: centroidal Laplacian smoothing of the points, Jacobi style (every point
// computes its new position from the old state, in parallel, so the result does not
// depend on the thread count), applied through SafeMove so no cell's decomposition
// tets invert. Interior points move towards the mean of their cells' centres, which
// for polyhedral duals lowers non-orthogonality; boundary points (optional) move
// towards the mean of their boundary neighbours and are projected back to the surface.
// Cost: one pass over the faces and cells a move touches per iteration (FittingGeometry);
// converged points (step below minMove) and points whose move the quality guard undid
// (freezeUndone) stop moving, and the work can be limited to a band of cells.
#pragma once

#include <cstdint>
#include <vector>

#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/SafeMove.hpp"

namespace pm
{
// The points a band smoothing may move (ascending) and the cells around them: they depend on the
// connectivity, the seeds and the layer count only, so a caller that smooths the same band again
// keeps them here (SmootherOptions::bandCache) instead of growing the band each call.
struct SmootherBand
{
    bool built = false;
    bool boundarySeeds = false; // grown from addr.boundaryPoints (seeds left empty)
    int nLayers = 0;
    std::vector<label> seeds;
    // The points that may move, a bit per point (4 bytes per point as a list were part of the
    // projection's memory peak on the saw), and how many they are.
    std::vector<std::uint64_t> activeBits;
    std::size_t nActive = 0;
    std::vector<label> activeCells;
    std::vector<char> cellIn; // per cell, in activeCells (empty: all are)
};

struct SmootherOptions
{
    int nIterations = 5;
    double relax = 0.5;
    bool smoothBoundary = false; // needs a surface
    // A move is kept only if the worst non-orthogonality of the faces around the point
    // does not grow beyond max(that before, qualityGuardAngle) degrees.
    double qualityGuardAngle = 30.0;
    SafeMoveOptions safe;
    // Interior points whose step is shorter than this fraction of their local cell size
    // (cube root of the mean volume of their cells) stay: where the mesh has converged
    // the iterations then cost nothing.
    double minMove = 1e-3;
    // > 0: only the points of the first nBandLayers layers of cells along the boundary
    // move (the fitting disturbs the template there only); 0: every point.
    int nBandLayers = 0;
    std::vector<label> bandSeeds; // the band grows from these points (empty: the boundary)
    // A point whose move the quality guard undid stays for the remaining iterations.
    bool freezeUndone = true;
    // Where the band is kept between calls (may be null): rebuilt when the seeds or the
    // layer count differ from those it was grown from.
    SmootherBand* bandCache = nullptr;
};

// Points of the cells within nLayers layers of the seed points (layer 1: the cells
// touching a seed), with the seeds, ascending.
std::vector<label> bandPoints(const PolyMesh& mesh, const MeshAddressing& addr,
                              const std::vector<label>& seeds, int nLayers);

struct SmootherResult
{
    label nMoved = 0;    // point moves accepted over all iterations (full or partial)
    label nRejected = 0; // reverted by the validity or quality guard
};

// fixed: per point, non-zero for points that must not move (may be empty).
SmootherResult smoothMesh(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<char>& fixed, const SmootherOptions& options,
                          const NearestSurface* surface = nullptr);
// The same with a geometry up to date with mesh.points, kept up to date.
SmootherResult smoothMesh(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<char>& fixed, const SmootherOptions& options,
                          const NearestSurface* surface, FittingGeometry& geom);
} // namespace pm
