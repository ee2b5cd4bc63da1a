// peelOutsideVertices: only vertices next to the template boundary (or next to ones
// already peeled) are judged, ring by ring up to maxRings; the test sees the outward
// direction towards the boundary; the result does not depend on the thread count.
#include <gtest/gtest.h>

#include <atomic>

#include <tbb/global_control.h>

#include "../dual/TetFixtures.hpp"
#include "dual/PolyDual.hpp"
#include "morph/OutsidePeel.hpp"

using namespace pm;
using namespace pm::test;

namespace
{
std::vector<char> boundaryPoints(const TetMesh& tm)
{
    std::vector<char> b(tm.nPoints(), 0);
    for (const auto& t : tm.boundaryTriangles)
        for (label v : t) b[v] = 1;
    return b;
}
} // namespace

TEST(OutsidePeel, NothingBeyondMeansNothingPeeled)
{
    const Tets t = bccBlock(4);
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    std::vector<char> cellVertex;
    const OutsidePeelStats s = peelOutsideVertices(
        tm, cellVertex, [](const Point&, const Vector&, double) { return false; });
    EXPECT_EQ(s.nPeeled, 0);
    EXPECT_GT(s.nJudged, 0);
    EXPECT_EQ(s.rings, 1);
    for (char c : cellVertex) EXPECT_EQ(c, 1);
}

TEST(OutsidePeel, EverythingBeyondPeelsOneRingPerRoundUpToMaxRings)
{
    const int n = 8;
    const Tets t = bccBlock(n);
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    const std::vector<char> onBoundary = boundaryPoints(tm);
    for (int rings = 1; rings <= 3; ++rings)
    {
        std::vector<char> cellVertex;
        OutsidePeelOptions o;
        o.maxRings = rings;
        const OutsidePeelStats s = peelOutsideVertices(
            tm, cellVertex, [](const Point&, const Vector&, double) { return true; }, o);
        EXPECT_EQ(s.rings, rings);
        EXPECT_EQ(s.nPeeled, s.nJudged);
        // Peeled vertices lie within `rings` edge hops of the boundary: in this unit block
        // no edge is longer than 1, so within `rings` of a side.
        label nPeeled = 0;
        for (label v = 0; v < tm.nPoints(); ++v)
        {
            if (onBoundary[v] || cellVertex[v]) continue;
            ++nPeeled;
            const Point& p = tm.points[v];
            const double toSide = std::min({p.x(), p.y(), p.z(), n - p.x(), n - p.y(), n - p.z()});
            EXPECT_LE(toSide, rings + 1e-9) << "vertex " << v << " at " << p.transpose();
        }
        EXPECT_EQ(nPeeled, s.nPeeled);
    }
}

TEST(OutsidePeel, OutwardPointsToTheBoundaryAndOnlyTheBeyondSidePeels)
{
    // Peel what lies above z = n - 1.2: the top ring only, and the outward direction of
    // a vertex under the top face's middle is +z.
    const int n = 6;
    const Tets t = bccBlock(n);
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    std::atomic<int> badOutward{0};
    std::vector<char> cellVertex;
    const OutsidePeelStats s =
        peelOutsideVertices(tm, cellVertex,
                            [&](const Point& p, const Vector& outward, double size)
                            {
                                EXPECT_NEAR(outward.norm(), 1.0, 1e-12);
                                EXPECT_GT(size, 0.0);
                                const bool underTopMiddle = p.z() > n - 1.0 && p.x() > 2 &&
                                                            p.x() < n - 2 && p.y() > 2 &&
                                                            p.y() < n - 2;
                                if (underTopMiddle && outward.z() < 0.9) ++badOutward;
                                return p.z() > n - 1.2;
                            });
    EXPECT_EQ(badOutward.load(), 0);
    EXPECT_GT(s.nPeeled, 0);
    for (label v = 0; v < tm.nPoints(); ++v)
    {
        if (!cellVertex[v])
        {
            EXPECT_GT(tm.points[v].z(), n - 1.2);
        }
    }
}

TEST(OutsidePeel, OneAndTwoThreadsAgree)
{
    const Tets t = bccBlock(8);
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    auto beyond = [](const Point& p, const Vector& outward, double)
    { return p.x() + 0.3 * outward.y() > 6.5 || p.z() < 1.4; };
    std::vector<char> one, two;
    {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
        peelOutsideVertices(tm, one, beyond);
    }
    {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
        peelOutsideVertices(tm, two, beyond);
    }
    EXPECT_EQ(one, two);
}
