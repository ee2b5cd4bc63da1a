// Orthogonaliser: lowers the average non-orthogonality of a jittered block without
// raising its maximum, leaves an orthogonal mesh and fixed points alone, and gives the
// same points with 1 and 2 threads.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/Orthogonaliser.hpp"

using namespace pm;

namespace
{
PolyMesh jitteredBlock(int n, double amplitude, unsigned seed)
{
    PolyMesh m = test::hexBlock(n, 0.0, 1.0);
    MeshAddressing addr(m);
    test::perturbInterior(m, addr.isBoundaryPoint, amplitude / n, seed);
    return m;
}

OrthogonaliserResult run(PolyMesh& m, const std::vector<char>& fixed, int nThreads = 2)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, nThreads);
    MeshAddressing addr(m);
    FittingGeometry geom(m, addr);
    return orthogonalise(m, addr, fixed, OrthogonaliserOptions{}, nullptr, geom);
}
} // namespace

TEST(Orthogonaliser, LowersAverageWithoutRaisingMaximum)
{
    PolyMesh m = jitteredBlock(8, 0.3, 11);
    const MeshStats before = meshStats(m, MeshAddressing(m));
    ASSERT_EQ(before.nInvertedTets, 0);
    ASSERT_GT(before.avgNonOrtho, 5.0); // the jitter really spoils it
    const OrthogonaliserResult r = run(m, {});
    const MeshStats after = meshStats(m, MeshAddressing(m));
    EXPECT_GT(r.nActivePoints, 0);
    EXPECT_GT(r.nMoved, 0);
    EXPECT_EQ(after.nInvertedTets, 0);
    EXPECT_LT(after.avgNonOrtho, 0.5 * before.avgNonOrtho);
    EXPECT_LE(after.maxNonOrtho, before.maxNonOrtho + 1e-9);
    EXPECT_LE(after.maxSkewness, std::max(before.maxSkewness, 2.0) + 1e-9);
    std::cout << "non-orthogonality max " << before.maxNonOrtho << " -> " << after.maxNonOrtho
              << ", avg " << before.avgNonOrtho << " -> " << after.avgNonOrtho << "\n";
}

TEST(Orthogonaliser, OrthogonalMeshStays)
{
    PolyMesh m = test::hexBlock(6, 0.0, 1.0);
    const std::vector<Point> start = m.points;
    const OrthogonaliserResult r = run(m, {});
    EXPECT_EQ(r.nActivePoints, 0);
    EXPECT_EQ(r.nMoved, 0);
    EXPECT_EQ(m.points, start);
}

TEST(Orthogonaliser, FixedAndBoundaryPointsStay)
{
    PolyMesh m = jitteredBlock(6, 0.3, 3);
    const MeshAddressing addr(m);
    std::vector<char> fixed(m.nPoints(), 0);
    for (label p = 0; p < m.nPoints(); p += 3) fixed[p] = 1;
    const std::vector<Point> start = m.points;
    run(m, fixed);
    label nMovedFree = 0;
    for (label p = 0; p < m.nPoints(); ++p)
    {
        if (fixed[p] || addr.isBoundaryPoint[p])
            EXPECT_EQ(m.points[p], start[p]) << p;
        else
            nMovedFree += m.points[p] != start[p];
    }
    EXPECT_GT(nMovedFree, 0);
}

TEST(Orthogonaliser, SameResultWithOneAndTwoThreads)
{
    PolyMesh a = jitteredBlock(8, 0.4, 5);
    PolyMesh b = a;
    run(a, {}, 1);
    run(b, {}, 2);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}
