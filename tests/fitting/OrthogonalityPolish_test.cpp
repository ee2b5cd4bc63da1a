// The orthogonality polish on shaken boxes: checkMesh's average falls, the maxima do not
// rise, every check passes, points held to a plane stay in it, points not listed and the
// boundary stay, and 1 vs 2 threads give the same points.
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "fitting/OrthogonalityPolish.hpp"
#include "mesh/MeshBuilders.hpp"
#include "quality/MeshQuality.hpp"

using namespace pm;

namespace
{
// A fixed pseudo-random number in [-1, 1) for point i, coordinate c (splitmix64).
double wobble(std::uint64_t i, int c)
{
    std::uint64_t x =
        i * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(c) * 0xBF58476D1CE4E5B9ull;
    x ^= x >> 31;
    x *= 0x94D049BB133111EBull;
    x ^= x >> 29;
    return static_cast<double>(x >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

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
        for (int c = 0; c < 3; ++c) p[c] += amount / n * wobble(i, c);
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
