// Orthogonaliser: lowers the average non-orthogonality of a jittered block without
// raising its maximum, leaves an orthogonal mesh and fixed points alone, turns the
// boundary edges normal to the line between their faces' centres when asked to, and gives
// the same points with 1 and 2 threads.
#include <gtest/gtest.h>

#include <random>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/Orthogonaliser.hpp"

using namespace pm;

namespace
{
OrthogonaliserResult run(PolyMesh& m, const std::vector<char>& fixed, int nThreads = 2,
                         const OrthogonaliserOptions& options = {})
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, nThreads);
    MeshAddressing addr(m);
    FittingGeometry geom(m, addr);
    return orthogonalise(m, addr, fixed, options, nullptr, geom);
}
} // namespace

TEST(Orthogonaliser, LowersAverageWithoutRaisingMaximum)
{
    PolyMesh m = test::jitteredBlock(8, 0.3, 11);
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
    PolyMesh m = test::jitteredBlock(6, 0.3, 3);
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

namespace
{
// Sum of 1 - cos of the surface mesh's own non-orthogonality on the zMax side: the line
// between two boundary faces' centres against the normal of their common edge in the plane.
double topEdgeSum(const PolyMesh& m)
{
    const MeshAddressing addr(m);
    const FittingGeometry geom(m, addr);
    const Vector z(0, 0, 1);
    double sum = 0.0;
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f)
    {
        if (geom.faceAreas[f].normalized().dot(z) < 0.99) continue;
        for (label g = f + 1; g < m.nFaces(); ++g)
        {
            if (geom.faceAreas[g].normalized().dot(z) < 0.99) continue;
            std::vector<label> common;
            for (label a : m.face(f))
                for (label b : m.face(g))
                    if (a == b) common.push_back(a);
            if (common.size() != 2) continue;
            const Vector edge = m.points[common[1]] - m.points[common[0]];
            Vector d = geom.faceCentre(g) - geom.faceCentre(f);
            d.z() = 0.0;
            sum += 1.0 - std::abs(d.normalized().dot(edge.cross(z).normalized()));
        }
    }
    return sum;
}
} // namespace

TEST(Orthogonaliser, BoundaryEdgesTurnNormalToTheFaceCentreLine)
{
    // A block in the cube surface whose top side is a regular surface mesh over a shaken
    // layer of points below it (held): the cells at the top pull the top points after the
    // points below, the surface mesh's edges pull them back to a regular surface mesh.
    const int n = 6;
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    PolyMesh start = test::hexBlock(n, -1.0, 1.0);
    const double h = 2.0 / n;
    std::vector<char> fixed(start.nPoints(), 1);
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> u(-0.25 * h, 0.25 * h);
    for (label p = 0; p < start.nPoints(); ++p)
    {
        Point& x = start.points[p];
        if (std::abs(x.x()) > 1.0 - 1e-9 || std::abs(x.y()) > 1.0 - 1e-9) continue;
        if (x.z() > 1.0 - 1e-9) fixed[p] = 0; // the top side's inner points move
        if (std::abs(x.z() - (1.0 - h)) < 1e-9)
        {
            const double dx = u(gen), dy = u(gen);
            x.x() += dx;
            x.y() += dy;
        }
    }
    auto runWith = [&](double edgeWeight)
    {
        PolyMesh m = start;
        MeshAddressing addr(m);
        FittingGeometry geom(m, addr);
        OrthogonaliserOptions o;
        o.slideBoundary = true;
        o.boundaryEdgeWeight = edgeWeight;
        const OrthogonaliserResult r = orthogonalise(m, addr, fixed, o, &nearest, geom);
        EXPECT_GT(r.nMoved, 0);
        for (const Point& x : m.points) EXPECT_NEAR(std::max(x.z(), 1.0), 1.0, 1e-9);
        return m;
    };
    const PolyMesh without = runWith(0.0), with = runWith(1.0);
    const double sumWithout = topEdgeSum(without), sumWith = topEdgeSum(with);
    std::cout << "surface mesh non-orthogonality sum " << topEdgeSum(start) << " -> " << sumWithout
              << " (faces only), " << sumWith << " (edges too)\n";
    ASSERT_GT(sumWithout, 0.0); // the cells do spoil the surface mesh
    EXPECT_LT(sumWith, 0.8 * sumWithout);
    const MeshStats st = meshStats(with, MeshAddressing(with));
    EXPECT_EQ(st.nInvertedTets, 0);
}

TEST(Orthogonaliser, SameResultWithOneAndTwoThreads)
{
    PolyMesh a = test::jitteredBlock(8, 0.4, 5);
    PolyMesh b = a;
    run(a, {}, 1);
    run(b, {}, 2);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}

// The points not asked again (they stayed, and nothing around them moved) would have stayed:
// the same points and counts as when every active point is asked in every iteration. Two
// jittered corners of an orthogonal block, so most points converge early and are skipped.
TEST(Orthogonaliser, SkippingUnchangedPointsGivesTheSamePoints)
{
    PolyMesh a = test::hexBlock(12, 0.0, 1.0);
    {
        const MeshAddressing addr(a);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(-0.25 / 12, 0.25 / 12);
        for (label p = 0; p < a.nPoints(); ++p)
        {
            const Point& x = a.points[p];
            const bool corner = (x.x() < 0.3 && x.y() < 0.3 && x.z() < 0.3) ||
                                (x.x() > 0.7 && x.y() > 0.7 && x.z() > 0.4);
            if (addr.isBoundaryPoint[p] || !corner) continue;
            a.points[p] += Vector(u(rng), u(rng), u(rng));
        }
    }
    PolyMesh b = a;
    OrthogonaliserOptions all;
    all.skipUnchanged = false;
    OrthogonaliserOptions skip = all;
    skip.skipUnchanged = true;
    const OrthogonaliserResult ra = run(a, {}, 2, all);
    const OrthogonaliserResult rb = run(b, {}, 2, skip);
    EXPECT_GT(ra.nMoved, 0);
    EXPECT_GT(ra.nIterations, 2);
    EXPECT_EQ(ra.nMoved, rb.nMoved);
    EXPECT_EQ(ra.nUndone, rb.nUndone);
    EXPECT_EQ(ra.nIterations, rb.nIterations);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}
