// Reprojection: boundary points left off the surface go back onto it without inverting a
// cell, fixed points stay where they are, a mesh already on the surface is left alone, and
// 1 and 2 threads give the same points.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/Projection.hpp"
#include "fitting/Reprojection.hpp"

using namespace pm;

namespace
{
constexpr int n = 6; // cells along a side of the block [-1, 1]^3

// The block with the points in the middle of its sides (away from the box edges) pushed
// out of the cube by a third of a cell: as the projection leaves points its guard held.
PolyMesh blockWithPointsOffTheSurface(std::vector<label>& pushed)
{
    PolyMesh m = test::hexBlock(n, -1.0, 1.0);
    const double h = 2.0 / n;
    for (label p = 0; p < m.nPoints(); ++p)
    {
        Point& x = m.points[p];
        int nOnSide = 0, axis = 0;
        for (int d = 0; d < 3; ++d)
        {
            if (std::abs(std::abs(x[d]) - 1.0) < 1e-9)
            {
                ++nOnSide;
                axis = d;
            }
        }
        const bool middle = std::abs(x[(axis + 1) % 3]) < 0.5 && std::abs(x[(axis + 2) % 3]) < 0.5;
        if (nOnSide != 1 || !middle) continue;
        x[axis] += (x[axis] > 0 ? 1.0 : -1.0) * h / 3.0;
        pushed.push_back(p);
    }
    return m;
}

ReprojectionResult run(PolyMesh& m, const std::vector<char>& fixed, const NearestSurface& surface,
                       int nThreads = 2)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, nThreads);
    const MeshAddressing addr(m);
    FittingGeometry geom(m, addr);
    ReprojectionOptions o;
    o.worstFaces.slideBoundary = true;
    const ReprojectionResult r = reprojectOffSurfacePoints(m, addr, fixed, surface, o, geom);
    // The geometry was kept up to date with every move.
    const FittingGeometry fresh(m, addr);
    EXPECT_EQ(fresh.faceAreas, geom.faceAreas);
    return r;
}
} // namespace

TEST(Reprojection, PointsOffTheSurfaceGoBackOntoIt)
{
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    std::vector<label> pushed;
    PolyMesh m = blockWithPointsOffTheSurface(pushed);
    ASSERT_EQ(pushed.size(), 6u * 9u); // the 3 x 3 middle points of each side
    const ProjectionResult before = measureBoundaryDistance(m, MeshAddressing(m), nearest);
    ASSERT_EQ(before.nAboveTolerance, label(pushed.size()));
    const ReprojectionResult r = run(m, {}, nearest);
    EXPECT_EQ(r.nAboveToleranceBefore, label(pushed.size()));
    EXPECT_EQ(r.nAboveToleranceAfter, 0);
    EXPECT_GE(r.nRounds, 1);
    EXPECT_GT(r.nFull, 0);
    const MeshAddressing addr(m);
    const ProjectionResult after = measureBoundaryDistance(m, addr, nearest);
    EXPECT_EQ(after.nAboveTolerance, 0);
    EXPECT_LT(after.maxRelativeDistance, fidelityTolerance);
    const MeshStats stats = meshStats(m, addr);
    EXPECT_EQ(stats.nInvertedTets, 0);
    EXPECT_LT(stats.maxNonOrtho, 10.0); // the block is orthogonal again
}

TEST(Reprojection, FixedPointsStay)
{
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    std::vector<label> pushed;
    PolyMesh m = blockWithPointsOffTheSurface(pushed);
    std::vector<char> fixed(m.nPoints(), 0);
    for (std::size_t i = 0; i < pushed.size(); i += 2) fixed[pushed[i]] = 1;
    const std::vector<Point> start = m.points;
    const ReprojectionResult r = run(m, fixed, nearest);
    for (label p = 0; p < m.nPoints(); ++p)
    {
        if (fixed[p])
        {
            EXPECT_EQ(m.points[p], start[p]) << p;
        }
    }
    // The other half went onto the surface.
    EXPECT_EQ(r.nAboveToleranceAfter, label(pushed.size() / 2));
}

TEST(Reprojection, MeshOnTheSurfaceIsLeftAlone)
{
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    PolyMesh m = test::hexBlock(n, -1.0, 1.0); // shaken inside, its boundary on the cube
    test::perturbInterior(m, MeshAddressing(m).isBoundaryPoint, 0.35 * 2.0 / n, 4);
    const std::vector<Point> start = m.points;
    const ReprojectionResult r = run(m, {}, nearest);
    EXPECT_EQ(r.nRounds, 0);
    EXPECT_EQ(r.nAboveToleranceBefore, 0);
    EXPECT_EQ(m.points, start);
}

TEST(Reprojection, SamePointsWithOneAndTwoThreads)
{
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    std::vector<label> pushed;
    PolyMesh a = blockWithPointsOffTheSurface(pushed);
    PolyMesh b = a;
    run(a, {}, nearest, 1);
    run(b, {}, nearest, 2);
    EXPECT_EQ(a.points, b.points);
}
