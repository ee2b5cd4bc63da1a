// Reprojection: the boundary points the projection had to leave off the surface are put on
// it again after the mesh optimisation. The projection's step guard refuses a move whose
// cells come out beyond its non-orthogonality bound; after the orthogonaliser and the
// worst-face step the cells around such a point are more orthogonal, and most of those moves
// now fit. Each round moves the points onto their nearest surface points (SafeMove keeps
// the decomposition tets valid, so a point may go only part of the way), then the
// worst-face step relaxes the cells with those points held. The final quality guard still
// has the last word on the faces above the bound.
#pragma once

#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/QualityGuard.hpp"
#include "fitting/SafeMove.hpp"
#include "fitting/WorstFaces.hpp"

namespace pm
{
struct ReprojectionOptions
{
    // Rounds while points stay above the fidelity tolerance (a point SafeMove let only part
    // of the way goes on from there in the next round): asmo's 17 points, 42 off the
    // surface, took 37 full moves in the first round and 3 partial ones in the next two.
    int nRounds = 3;
    SafeMoveOptions safe;
    WorstFacesOptions worstFaces; // boundary points slide on the surface in it
    // After each round, the faces it took beyond these bounds move back towards where the
    // round started (without it, propellerTip's faces above 60 degrees had the final guard
    // pull points on the surface back off it: 3836 points off the surface became 4152).
    QualityGuardOptions guard{60.0, 3.0, 200};
};

struct ReprojectionResult
{
    label nRounds = 0;               // rounds with points to move
    label nOffSurfaceBefore = 0;     // points farther than 1e-3 of their size, before
    label nAboveToleranceBefore = 0; // points farther than fidelityTolerance of their size
    label nAboveToleranceAfter = 0;
    label nFull = 0;         // moves all the way onto the surface, over the rounds
    label nPartial = 0;      // moves part of the way
    label nBlended = 0;      // points the rounds' quality guard moved back
    double worstAfter = 0.0; // the worst face's non-orthogonality after the last round
};

// fixed: per point, non-zero for points that must not move (may be empty). geom: up to date
// with mesh.points on entry, kept up to date. Deterministic.
ReprojectionResult reprojectOffSurfacePoints(PolyMesh& mesh, const MeshAddressing& addr,
                                             const std::vector<char>& fixed,
                                             const NearestSurface& surface,
                                             const ReprojectionOptions& options,
                                             FittingGeometry& geom);
} // namespace pm
