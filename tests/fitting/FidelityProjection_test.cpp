// Fidelity of the projection where the nearest-point moves squeeze the boundary faces: a
// block whose top must sink about a cell and a half into a shallow valley of the surface
// (a re-entrant crease of 20 degrees, well below any feature angle). Every top point's
// nearest surface point lies on one of the two flanks, those next to the crease on it, so
// their faces shrink and shear; the step guard then holds them back unless the boundary
// points around them spread out on the surface in the extra steps.
#include <gtest/gtest.h>

#include <cmath>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/Projection.hpp"

using namespace pm;

namespace
{
// The closed box [-1.1, 1.1]^3 whose top side is the valley z = 1 - depth + rise |x| / 1.1
// (its crease along the y axis).
TriSurface valleyBox(double depth, double rise)
{
    TriSurface s = test::boxSurface(16, 1.1, false);
    for (Point& q : s.points)
        if (q.z() > 1.1 - 1e-9) q.z() = 1.0 - depth + rise * std::abs(q.x()) / 1.1;
    return s;
}

struct Projected
{
    PolyMesh mesh;
    ProjectionResult result;
    MeshStats stats;
};

Projected project(const TriSurface& s, bool smoothBoundaryInExtraSteps)
{
    Projected out{test::hexBlock(8, -1.0, 1.0), {}, {}};
    const MeshAddressing addr(out.mesh);
    const BruteForceNearest nearest(s);
    ProjectionOptions opt;
    opt.smoothBoundaryInExtraSteps = smoothBoundaryInExtraSteps;
    projectBoundary(out.mesh, addr, nearest, {}, opt);
    // Measured afresh, not taken from the projection's own figure.
    out.result = measureBoundaryDistance(out.mesh, addr, nearest);
    out.stats = meshStats(out.mesh, addr);
    return out;
}
} // namespace

TEST(FidelityProjection, ShallowValleyIsReached)
{
    // depth 0.35: 1.4 cells; depth 0.25: one cell.
    for (double depth : {0.35, 0.25})
    {
        SCOPED_TRACE(depth);
        const TriSurface s = valleyBox(depth, 0.2);
        const Projected held = project(s, false);
        const Projected spread = project(s, true);
        // Without the boundary spreading out the guard holds points back: the case is one
        // of those the option is for.
        EXPECT_GT(held.result.nAboveTolerance, 0);
        EXPECT_EQ(spread.result.nAboveTolerance, 0);
        EXPECT_LT(spread.result.maxRelativeDistance, fidelityTolerance);
        // And no worse a mesh for it: valid, within the step guard's bounds, and no
        // worse than with the points held back.
        EXPECT_EQ(spread.stats.nInvertedTets, 0);
        const QualityGuardOptions bound = ProjectionOptions().stepGuard;
        EXPECT_LE(spread.stats.maxNonOrtho, bound.maxNonOrtho);
        EXPECT_LE(spread.stats.maxSkewness, bound.maxSkewness);
        EXPECT_LE(spread.stats.maxNonOrtho, held.stats.maxNonOrtho + 1e-9);
        EXPECT_LE(spread.stats.maxSkewness, held.stats.maxSkewness + 1e-9);
    }
}

TEST(FidelityProjection, SameResultWithOneAndTwoThreads)
{
    const TriSurface s = valleyBox(0.35, 0.2);
    PolyMesh a, b;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        a = project(s, true).mesh;
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        b = project(s, true).mesh;
    }
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}
