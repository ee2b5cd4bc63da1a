// SafeMove: every point motion of the fitting goes through here. A set of trial
// positions is applied; a cell touching a moved point that would end up with a
// decomposition tet (face centre, edge, cell centre) worse than allowed has the
// moves of its points halved, then reverted, locally, until every touched cell is
// acceptable. Deterministic: the result does not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"

namespace pm
{
struct SafeMoveOptions
{
    // A touched cell is acceptable if its tet quality (CellFigures::tetQuality) stays at
    // least min(minTetQuality, its quality before the move).
    double minTetQuality = 0.02;
    int maxHalvings = 4;
};

struct SafeMoveResult
{
    label nRequested = 0; // points with a trial position different from their own
    label nFull = 0;      // moved all the way
    label nPartial = 0;   // moved part of the way
    label nReverted = 0;  // not moved at all
};

// trial holds a position for every point; on return mesh.points holds the accepted
// positions and trial is overwritten with them.
SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr, std::vector<Point>& trial,
                          const SafeMoveOptions& options = {});
// The same with a geometry up to date with mesh.points, kept up to date.
SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr, std::vector<Point>& trial,
                          const SafeMoveOptions& options, FittingGeometry& geom);
// The same for the listed points only (ascending, trial[i] the trial position of points[i]),
// so the caller needs no copy of every point: trial is overwritten with the accepted
// positions. movedPoints, oldPositions (may be null): the points that were asked to move
// (ascending) and their positions before the call.
SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<label>& points, std::vector<Point>& trial,
                          const SafeMoveOptions& options, FittingGeometry& geom,
                          std::vector<label>* movedPoints = nullptr,
                          std::vector<Point>* oldPositions = nullptr);
// The same for points (ascending) whose trial positions all differ from their own, with
// one array for both: positions holds the trial positions on entry and the positions
// before the call on return (mesh.points holds the accepted ones). For the smoother's
// whole-mesh moves, where a second array of the moved points' size is the memory peak.
// atTarget (may be null): bit i set when points[i] ended at its trial position (moved all the
// way, or halved to a place that rounds to it), for a caller that gave its targets up.
SafeMoveResult moveSafelyInPlace(PolyMesh& mesh, const MeshAddressing& addr,
                                 const std::vector<label>& points, std::vector<Point>& positions,
                                 const SafeMoveOptions& options, FittingGeometry& geom,
                                 std::vector<std::uint64_t>* atTarget = nullptr);
} // namespace pm
