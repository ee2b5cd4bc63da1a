// WorstFaces: lowers the maximum non-orthogonality of a jittered block without raising the
// average or the skewness beyond its bound, leaves an orthogonal mesh and fixed points alone,
// slides boundary points only along the surface, and gives the same points with 1 and 2
// threads.
#include <gtest/gtest.h>

#include <random>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/WorstFaces.hpp"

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

WorstFacesOptions lowThreshold()
{
    WorstFacesOptions o;
    o.threshold = 20.0;
    return o;
}

WorstFacesResult run(PolyMesh& m, const std::vector<char>& fixed, const WorstFacesOptions& o,
                     const NearestSurface* surface = nullptr, int nThreads = 2)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, nThreads);
    MeshAddressing addr(m);
    FittingGeometry geom(m, addr);
    const WorstFacesResult r = lowerWorstFaces(m, addr, fixed, o, surface, geom);
    // The geometry was kept up to date with every move.
    const FittingGeometry fresh(m, addr);
    EXPECT_EQ(fresh.faceAreas, geom.faceAreas);
    for (label c = 0; c < m.nCells(); ++c) EXPECT_EQ(fresh.cells[c].centre, geom.cells[c].centre);
    return r;
}
} // namespace

TEST(WorstFaces, LowersMaximumWithoutRaisingAverage)
{
    PolyMesh m = jitteredBlock(8, 0.35, 5);
    const MeshStats before = meshStats(m, MeshAddressing(m));
    ASSERT_EQ(before.nInvertedTets, 0);
    ASSERT_GT(before.maxNonOrtho, 30.0); // the jitter really spoils it
    const WorstFacesResult r = run(m, {}, lowThreshold());
    const MeshStats after = meshStats(m, MeshAddressing(m));
    EXPECT_GT(r.nBadFacesBefore, 0);
    EXPECT_GT(r.nMoved, 0);
    EXPECT_NEAR(r.worstBefore, before.maxNonOrtho, 1e-9);
    EXPECT_NEAR(r.worstAfter, after.maxNonOrtho, 1e-9);
    EXPECT_LT(r.nBadFacesAfter, r.nBadFacesBefore);
    EXPECT_EQ(after.nInvertedTets, 0);
    EXPECT_LT(after.maxNonOrtho, before.maxNonOrtho - 5.0);
    EXPECT_LE(after.avgNonOrtho, before.avgNonOrtho);
    EXPECT_LE(after.maxSkewness, std::max(before.maxSkewness, 2.5) + 1e-9);
    std::cout << "non-orthogonality max " << before.maxNonOrtho << " -> " << after.maxNonOrtho
              << ", avg " << before.avgNonOrtho << " -> " << after.avgNonOrtho << "\n";
}

TEST(WorstFaces, OrthogonalMeshStays)
{
    PolyMesh m = test::hexBlock(5, 0.0, 1.0);
    const std::vector<Point> start = m.points;
    const WorstFacesResult r = run(m, {}, lowThreshold());
    EXPECT_EQ(r.nBadFacesBefore, 0);
    EXPECT_EQ(r.nMoved, 0);
    EXPECT_EQ(m.points, start);
}

TEST(WorstFaces, FixedAndBoundaryPointsStay)
{
    PolyMesh m = jitteredBlock(6, 0.35, 3);
    const MeshAddressing addr(m);
    std::vector<char> fixed(m.nPoints(), 0);
    for (label p = 0; p < m.nPoints(); p += 3) fixed[p] = 1;
    const std::vector<Point> start = m.points;
    const WorstFacesResult r = run(m, fixed, lowThreshold());
    label nMovedFree = 0;
    for (label p = 0; p < m.nPoints(); ++p)
    {
        if (fixed[p] || addr.isBoundaryPoint[p])
            EXPECT_EQ(m.points[p], start[p]) << p;
        else
            nMovedFree += m.points[p] != start[p];
    }
    EXPECT_GT(nMovedFree, 0);
    EXPECT_GT(r.nMoved, 0);
}

TEST(WorstFaces, SameResultWithOneAndTwoThreads)
{
    PolyMesh a = jitteredBlock(8, 0.35, 9);
    PolyMesh b = a;
    const WorstFacesResult ra = run(a, {}, lowThreshold(), nullptr, 1);
    const WorstFacesResult rb = run(b, {}, lowThreshold(), nullptr, 2);
    EXPECT_GT(ra.nMoved, 0);
    EXPECT_EQ(ra.nMoved, rb.nMoved);
    EXPECT_EQ(a.points, b.points);
}

TEST(WorstFaces, BoundaryPointsSlideOnTheSurface)
{
    // The block fills the cube surface; the points inside each side are shaken within the
    // side (the edges and corners stay), which tilts the faces of the cells along it.
    const int n = 6;
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    PolyMesh start = test::hexBlock(n, -1.0, 1.0);
    const double h = 2.0 / n;
    std::mt19937 gen(4);
    std::uniform_real_distribution<double> u(-0.3 * h, 0.3 * h);
    for (Point& x : start.points)
    {
        int nOnSide = 0, axis = -1;
        for (int d = 0; d < 3; ++d)
        {
            if (std::abs(std::abs(x[d]) - 1.0) < 1e-9)
            {
                ++nOnSide;
                axis = d;
            }
        }
        if (nOnSide != 1) continue;
        for (int d = 0; d < 3; ++d)
        {
            if (d != axis) x[d] += u(gen);
        }
    }
    auto runWith = [&](bool slide, std::vector<Point>& points)
    {
        PolyMesh m = start;
        WorstFacesOptions o;
        o.threshold = 10.0;
        o.slideBoundary = slide;
        run(m, {}, o, &nearest);
        points = m.points;
        return meshStats(m, MeshAddressing(m)).maxNonOrtho;
    };
    std::vector<Point> fixedSides, slid;
    const double before = meshStats(start, MeshAddressing(start)).maxNonOrtho;
    const double withoutSliding = runWith(false, fixedSides);
    const double withSliding = runWith(true, slid);
    EXPECT_LT(withoutSliding, before);
    EXPECT_LT(withSliding, withoutSliding - 1.0);
    const MeshAddressing addr(start);
    label nSlid = 0;
    for (label p = 0; p < start.nPoints(); ++p)
    {
        if (!addr.isBoundaryPoint[p]) continue;
        EXPECT_EQ(fixedSides[p], start.points[p]) << p;
        // On its own side of the cube still.
        for (int d = 0; d < 3; ++d)
        {
            if (std::abs(std::abs(start.points[p][d]) - 1.0) < 1e-9)
            {
                EXPECT_NEAR(slid[p][d], start.points[p][d], 1e-12) << p;
            }
        }
        nSlid += slid[p] != start.points[p];
    }
    EXPECT_GT(nSlid, 0);
    std::cout << "non-orthogonality max " << before << ", " << withoutSliding
              << " with the boundary points held, " << withSliding << " sliding\n";
}
