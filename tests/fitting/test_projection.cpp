#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/Projection.hpp"

using namespace pm;

namespace
{
struct Fitted
{
    PolyMesh mesh;
    ProjectionResult proj;
    MeshStats stats;
};

Fitted fitTo(const TriSurface& surf, int n)
{
    Fitted out{test::hexBlock(n, -1.0, 1.0), {}, {}};
    MeshAddressing addr(out.mesh);
    BruteForceNearest nearest(surf);
    ProjectionOptions opt;
    out.proj = projectBoundary(out.mesh, addr, nearest, {}, opt);
    out.stats = meshStats(out.mesh, addr);
    return out;
}
} // namespace

TEST(Projection, CubeBlockOntoSphere)
{
    const TriSurface sphere = test::icosphere(3, 1.25);
    const Fitted f = fitTo(sphere, 10);
    EXPECT_LT(f.proj.maxRelativeDistance, 0.05);
    EXPECT_EQ(f.stats.nInvertedTets, 0);
    std::cout << "sphere: maxRel " << f.proj.maxRelativeDistance << " nonOrtho "
              << f.stats.maxNonOrtho << " / " << f.stats.avgNonOrtho << " skew "
              << f.stats.maxSkewness << " minTetQ " << f.stats.minTetQuality << "\n";
}

TEST(Projection, CubeBlockOntoRoundedBox)
{
    const TriSurface box = test::boxSurface(12, 1.15, true);
    const Fitted f = fitTo(box, 10);
    EXPECT_LT(f.proj.maxRelativeDistance, 0.05);
    EXPECT_EQ(f.stats.nInvertedTets, 0);
    std::cout << "rounded box: maxRel " << f.proj.maxRelativeDistance << " nonOrtho "
              << f.stats.maxNonOrtho << " / " << f.stats.avgNonOrtho << " skew "
              << f.stats.maxSkewness << "\n";
}

TEST(Projection, SameResultWithOneAndTwoThreads)
{
    const TriSurface sphere = test::icosphere(2, 1.2);
    PolyMesh a, b;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        a = fitTo(sphere, 6).mesh;
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        b = fitTo(sphere, 6).mesh;
    }
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}
