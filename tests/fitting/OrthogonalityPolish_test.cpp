// The orthogonality polish on shaken boxes: checkMesh's average falls, the maxima do not
// rise, every check passes, points held to a plane stay in it, points not listed and the
// boundary stay, and 1 vs 2 threads give the same points.
#include <atomic>
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "TestNoise.hpp"
#include "fitting/OrthogonalityPolish.hpp"
#include "mesh/MeshBuilders.hpp"
#include "quality/MeshQuality.hpp"

using namespace pm;

namespace
{
bool onWall(const Point& p)
{
    for (int c = 0; c < 3; ++c)
    {
        if (std::abs(p[c]) < 1e-12 || std::abs(p[c] - 1.0) < 1e-12) return true;
    }
    return false;
}

// A box of n^3 cubes whose interior points are shaken by amount of a cell.
PolyMesh shakenBox(label n, double amount)
{
    PolyMesh box = makeBoxMesh(n, n, n);
    for (std::size_t i = 0; i < box.points.size(); ++i)
    {
        Point& p = box.points[i];
        if (onWall(p)) continue;
        for (int c = 0; c < 3; ++c) p[c] += amount / n * test::noise(i, c);
    }
    return box;
}

std::vector<label> interiorPoints(const PolyMesh& m)
{
    std::vector<label> points;
    for (label v = 0; v < m.nPoints(); ++v)
    {
        if (!onWall(m.points[v])) points.push_back(v);
    }
    return points;
}
} // namespace

TEST(OrthogonalityPolish, ShakenBoxGetsMoreOrthogonalWithinTheMaxima)
{
    const PolyMesh box = shakenBox(8, 0.3);
    const CheckMeshResults before = checkMeshQuality(box);
    ASSERT_TRUE(before.meshOK());
    ASSERT_GT(before.avgNonOrth, 5.0); // the shaking did skew it
    PolyMesh m = box;
    const std::vector<label> points = interiorPoints(m);
    const OrthogonalityPolishStats s =
        polishOrthogonality(m, points, std::vector<Vector>(points.size(), Vector::Zero()));
    const CheckMeshResults after = checkMeshQuality(m);
    std::cout << "    average non-orthogonality " << before.avgNonOrth << " -> " << after.avgNonOrth
              << ", max " << before.maxNonOrth << " -> " << after.maxNonOrth << ", skewness "
              << before.maxSkewness << " -> " << after.maxSkewness << std::endl;
    EXPECT_EQ(s.nPoints, static_cast<label>(points.size()));
    EXPECT_GT(s.nMoves, 0);
    EXPECT_LT(s.sumAfter, 0.7 * s.sumBefore);
    EXPECT_LT(after.avgNonOrth, before.avgNonOrth - 1.0);
    EXPECT_LE(after.maxNonOrth, before.maxNonOrth + 1e-9);
    EXPECT_LE(after.maxSkewness, before.maxSkewness + 1e-9);
    EXPECT_TRUE(after.meshOK());
    for (label v = 0; v < m.nPoints(); ++v)
    {
        if (onWall(box.points[v]))
        {
            EXPECT_EQ(m.points[v], box.points[v]);
        }
    }
}

TEST(OrthogonalityPolish, HeldPointsStayInTheirPlaneAndOthersStay)
{
    const PolyMesh box = shakenBox(6, 0.3);
    PolyMesh m = box;
    // Every other interior point, held to move in x and y only.
    std::vector<label> points;
    for (label v : interiorPoints(m))
    {
        if (v % 2 == 0) points.push_back(v);
    }
    const OrthogonalityPolishStats s =
        polishOrthogonality(m, points, std::vector<Vector>(points.size(), Vector(0, 0, 1)));
    EXPECT_GT(s.nMoves, 0);
    EXPECT_LT(s.sumAfter, s.sumBefore);
    label moved = 0;
    for (label v = 0; v < m.nPoints(); ++v)
    {
        const bool listed = std::binary_search(points.begin(), points.end(), v);
        if (!listed)
        {
            EXPECT_EQ(m.points[v], box.points[v]);
            continue;
        }
        EXPECT_NEAR(m.points[v].z(), box.points[v].z(), 1e-12);
        moved += m.points[v] != box.points[v];
    }
    EXPECT_GT(moved, 0);
}

TEST(OrthogonalityPolish, SameResultWithOneAndTwoThreads)
{
    const PolyMesh box = shakenBox(9, 0.3);
    const std::vector<label> points = interiorPoints(box);
    const std::vector<Vector> free(points.size(), Vector::Zero());
    PolyMesh a = box, b = box;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        polishOrthogonality(a, points, free);
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        polishOrthogonality(b, points, free);
    }
    EXPECT_NE(a.points, box.points);
    EXPECT_EQ(a.points, b.points);
}

TEST(OrthogonalityPolish, WallPointsSlideThroughPlaceAndLowerTheSumFurther)
{
    // The wall points inside a wall's face (one coordinate on the wall), shaken within it
    // too, slide in it: their moves go through place, which puts them back on the wall's
    // plane. Only they can mend the faces at the walls.
    auto wallAxis = [](const Point& p)
    {
        int axis = -1, n = 0;
        for (int c = 0; c < 3; ++c)
        {
            if (std::abs(p[c]) < 1e-12 || std::abs(p[c] - 1.0) < 1e-12) axis = c, ++n;
        }
        return n == 1 ? axis : -1;
    };
    const label n = 8;
    PolyMesh box = shakenBox(n, 0.3);
    for (std::size_t i = 0; i < box.points.size(); ++i)
    {
        Point& p = box.points[i];
        const int axis = wallAxis(p);
        if (axis < 0) continue;
        for (int c = 0; c < 3; ++c)
            if (c != axis) p[c] += 0.3 / n * test::noise(i + 7919, c);
    }
    std::vector<label> points;
    std::vector<Vector> normals;
    for (label v = 0; v < box.nPoints(); ++v)
    {
        const int axis = wallAxis(box.points[v]);
        if (onWall(box.points[v]) && axis < 0) continue; // an edge or corner of the box
        points.push_back(v);
        normals.push_back(axis < 0 ? Vector::Zero() : Vector(Vector::Unit(axis)));
    }
    std::atomic<label> nPlaced{0};
    const PlacePoint place = [&](label p, Point& x)
    {
        const int axis = wallAxis(box.points[p]);
        if (axis < 0) return true;
        x[axis] = box.points[p][axis];
        ++nPlaced;
        return true;
    };
    PolyMesh inner = box, walls = box;
    const std::vector<label> interior = interiorPoints(box);
    const OrthogonalityPolishStats si =
        polishOrthogonality(inner, interior, std::vector<Vector>(interior.size(), Vector::Zero()));
    const OrthogonalityPolishStats sw = polishOrthogonality(walls, points, normals, {}, place);
    const CheckMeshResults ci = checkMeshQuality(inner), cw = checkMeshQuality(walls);
    std::cout << "    sums " << si.sumBefore << " -> " << si.sumAfter << " (" << si.nMoves
              << " moves), " << sw.sumBefore << " -> " << sw.sumAfter << " (" << sw.nMoves << ")\n";
    std::cout << "    average non-orthogonality, interior points " << ci.avgNonOrth
              << ", with the walls' " << cw.avgNonOrth << std::endl;
    EXPECT_GT(nPlaced, 0);
    EXPECT_LT(cw.avgNonOrth, ci.avgNonOrth);
    EXPECT_LE(cw.maxNonOrth, checkMeshQuality(box).maxNonOrth + 1e-9);
    EXPECT_TRUE(cw.meshOK());
    label nSlid = 0;
    for (label v = 0; v < box.nPoints(); ++v)
    {
        const int axis = wallAxis(box.points[v]);
        if (axis >= 0)
        {
            EXPECT_EQ(walls.points[v][axis], box.points[v][axis]);
            nSlid += walls.points[v] != box.points[v];
        }
        else if (onWall(box.points[v]))
        {
            EXPECT_EQ(walls.points[v], box.points[v]);
        }
    }
    EXPECT_GT(nSlid, 0);
    EXPECT_LT(sw.sumAfter, sw.sumBefore);
    EXPECT_GT(si.nMoves, 0);
}

TEST(OrthogonalityPolish, PointsWithAllFacesBelowMinAngleAreNotTried)
{
    const PolyMesh box = shakenBox(8, 0.3);
    const std::vector<label> points = interiorPoints(box);
    const std::vector<Vector> free(points.size(), Vector::Zero());
    const double worst = checkMeshQuality(box).maxNonOrth;
    OrthogonalityPolishSettings s;
    s.minAngle = worst + 1.0; // above every face: none is tried
    PolyMesh a = box;
    const OrthogonalityPolishStats none = polishOrthogonality(a, points, free, s);
    EXPECT_EQ(none.nTried, 0);
    EXPECT_EQ(none.nMoves, 0);
    EXPECT_EQ(a.points, box.points);
    s.minAngle = 0.5 * worst; // some are
    const OrthogonalityPolishStats some = polishOrthogonality(a, points, free, s);
    EXPECT_GT(some.nTried, 0);
    EXPECT_LT(some.nTried, some.nPoints);
    EXPECT_GT(some.nMoves, 0);
    EXPECT_LT(some.sumAfter, some.sumBefore);
}
