// Untangler: for cells whose decomposition tets (face centre, edge, cell centre) are
// inverted or nearly flat, move the free points of those cells (and a ring around
// them) to maximise the smallest tet volume of the cells around each point. Points are
// optimised one colour at a time (no two points of a colour share a cell), so each
// colour runs in parallel and the result does not depend on the thread count. If
// interior moves are not enough, boundary points of the remaining bad cells are
// released from the surface, and each release is logged with where and why.
#pragma once

#include <string>
#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"

namespace pm
{
struct UntanglerOptions
{
    double targetTetQuality = 1e-3; // cells below this (inverted or nearly flat) are worked on
    int nRings = 2;                 // rings of points around the bad cells that may move too
    int nSweeps = 20;
    bool releaseBoundary = true;
};

struct UntanglerResult
{
    label nBadBefore = 0;
    label nBadAfter = 0;      // cells still below the target
    label nInvertedAfter = 0; // cells with a tet of volume <= 0
    label nMovedPoints = 0;
    label nReleasedBoundaryPoints = 0;
    std::vector<std::string> releaseLog; // one line per released point
};

// fixed: per point, non-zero for points that never move (may be empty).
UntanglerResult untangle(PolyMesh& mesh, const MeshAddressing& addr, const std::vector<char>& fixed,
                         const UntanglerOptions& options = {});
// The same with a geometry up to date with mesh.points, kept up to date.
UntanglerResult untangle(PolyMesh& mesh, const MeshAddressing& addr, const std::vector<char>& fixed,
                         const UntanglerOptions& options, FittingGeometry& geom);
} // namespace pm
