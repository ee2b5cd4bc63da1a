#include <gtest/gtest.h>

#include <algorithm>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/Smoother.hpp"
#include "fitting/Untangler.hpp"

using namespace pm;

namespace
{
PolyMesh tangledBlock(int n, double amplitude, unsigned seed)
{
    PolyMesh m = test::hexBlock(n, 0.0, 1.0);
    MeshAddressing addr(m);
    test::perturbInterior(m, addr.isBoundaryPoint, amplitude / n, seed);
    return m;
}
} // namespace

TEST(Untangler, RandomInteriorPerturbation)
{
    PolyMesh m = tangledBlock(8, 0.9, 7);
    MeshAddressing addr(m);
    const MeshStats before = meshStats(m, addr);
    ASSERT_GT(before.nInvertedTets, 50); // the perturbation really tangles it
    const std::vector<Point> boundaryBefore = m.points;
    const UntanglerResult r = untangle(m, addr, {});
    const MeshStats after = meshStats(m, addr);
    EXPECT_EQ(after.nInvertedTets, 0);
    EXPECT_EQ(r.nInvertedAfter, 0);
    EXPECT_EQ(r.nReleasedBoundaryPoints, 0);
    for (label p : addr.boundaryPoints) EXPECT_EQ(m.points[p], boundaryBefore[p]);
    std::cout << "inverted tets " << before.nInvertedTets << " -> " << after.nInvertedTets
              << ", bad cells " << r.nBadBefore << " -> " << r.nBadAfter << ", moved "
              << r.nMovedPoints << "\n";
}

TEST(Untangler, ReleasesBoundaryWhenNoInteriorPointHelps)
{
    // One hex, all points on the boundary: a corner pushed inside inverts it.
    PolyMesh m = test::hexBlock(1, 0.0, 1.0);
    MeshAddressing addr(m);
    m.points[0] = Point(0.95, 0.95, 0.95);
    ASSERT_GT(meshStats(m, addr).nInvertedTets, 0);
    const UntanglerResult r = untangle(m, addr, {});
    EXPECT_EQ(meshStats(m, addr).nInvertedTets, 0);
    EXPECT_GT(r.nReleasedBoundaryPoints, 0);
    ASSERT_FALSE(r.releaseLog.empty());
    EXPECT_NE(r.releaseLog[0].find("released from the surface"), std::string::npos);
}

TEST(Untangler, SameResultWithOneAndTwoThreads)
{
    PolyMesh a = tangledBlock(6, 0.9, 11), b = a;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        MeshAddressing addr(a);
        untangle(a, addr, {});
        smoothMesh(a, addr, {}, SmootherOptions{});
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        MeshAddressing addr(b);
        untangle(b, addr, {});
        smoothMesh(b, addr, {}, SmootherOptions{});
    }
    for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}

TEST(Smoother, LowersNonOrthogonalityOfPerturbedBlock)
{
    PolyMesh m = tangledBlock(8, 0.3, 5);
    MeshAddressing addr(m);
    const MeshStats before = meshStats(m, addr);
    ASSERT_EQ(before.nInvertedTets, 0);
    SmootherOptions so;
    so.nIterations = 10;
    smoothMesh(m, addr, {}, so);
    const MeshStats after = meshStats(m, addr);
    EXPECT_EQ(after.nInvertedTets, 0);
    EXPECT_LT(after.maxNonOrtho, 0.5 * before.maxNonOrtho);
    EXPECT_LT(after.avgNonOrtho, 0.5 * before.avgNonOrtho);
    std::cout << "non-ortho max " << before.maxNonOrtho << " -> " << after.maxNonOrtho << ", avg "
              << before.avgNonOrtho << " -> " << after.avgNonOrtho << "\n";
}

// The band of a seed: one layer is the points of the seed's cells, ascending (found by
// sorting what the growth reached); enough layers reach every point (read off the marks).
TEST(Smoother, BandPointsOfOneSeed)
{
    const int n = 10;
    const PolyMesh m = test::hexBlock(n, 0.0, 1.0);
    const MeshAddressing addr(m);
    // The interior point nearest the middle: its 8 cells hold 27 points.
    label seed = 0;
    for (label p = 1; p < m.nPoints(); ++p)
    {
        if ((m.points[p] - Point(0.5, 0.5, 0.5)).norm() <
            (m.points[seed] - Point(0.5, 0.5, 0.5)).norm())
            seed = p;
    }
    const std::vector<label> one = bandPoints(m, addr, {seed, seed}, 1);
    ASSERT_EQ(one.size(), 27u);
    EXPECT_TRUE(std::is_sorted(one.begin(), one.end()));
    EXPECT_TRUE(std::binary_search(one.begin(), one.end(), seed));
    for (label p : one)
        EXPECT_LE((m.points[p] - m.points[seed]).lpNorm<Eigen::Infinity>(), 1.5 / n);
    const std::vector<label> all = bandPoints(m, addr, {seed}, n);
    ASSERT_EQ(all.size(), std::size_t(m.nPoints()));
    for (label p = 0; p < m.nPoints(); ++p) EXPECT_EQ(all[p], p);
}
