// Seam welding: a box whose sides were tessellated apart (each side its own corners, moved
// by a rounding) is closed again, the points inside a side never move, a crack wider than
// the gap stays open, and a closed surface is left as it is.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "SurfaceTestUtils.hpp"
#include "surface/SeamWelding.hpp"
#include "surface/SurfaceEdges.hpp"

using namespace pm;

namespace
{
label openEdges(const TriSurface& s)
{
    const SurfaceEdges e(s);
    label n = 0;
    for (label i = 0; i < e.nEdges(); ++i) n += e.nFaces(i) == 1;
    return n;
}

// Every triangle with its own three corners, each moved by up to jitter per coordinate
// (what an export that writes every face on its own, in floats, gives).
TriSurface unwelded(const TriSurface& s, double jitter, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter, jitter);
    TriSurface out;
    out.patches = s.patches;
    out.trianglePatch = s.trianglePatch;
    for (const auto& t : s.triangles)
    {
        std::array<label, 3> nt;
        for (int k = 0; k < 3; ++k)
        {
            nt[k] = out.nPoints();
            out.points.push_back(s.points[t[k]] + Point(u(rng), u(rng), u(rng)));
        }
        out.triangles.push_back(nt);
    }
    return out;
}
} // namespace

TEST(SeamWelding, ClosedSurfaceIsLeftAsItIs)
{
    TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 4);
    const TriSurface before = s;
    SeamWeldOptions o;
    o.maxGap = 0.01;
    const SeamWeldResult r = weldOpenSeams(s, o);
    EXPECT_EQ(r.nWelded, 0);
    EXPECT_EQ(r.nOpenEdgesBefore, 0);
    EXPECT_EQ(s.points, before.points);
    EXPECT_EQ(s.triangles, before.triangles);
}

TEST(SeamWelding, UnweldedCornersAreJoinedAndTheBoxIsClosed)
{
    const TriSurface box = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 4);
    TriSurface s = unwelded(box, 1e-5, 7);
    ASSERT_GT(openEdges(s), 0);
    SeamWeldOptions o;
    o.maxGap = 1e-3;
    const SeamWeldResult r = weldOpenSeams(s, o);
    EXPECT_EQ(s.nPoints(), box.nPoints());
    EXPECT_EQ(r.nWelded, 3 * box.nTriangles() - box.nPoints());
    EXPECT_EQ(r.nOpenEdgesAfter, 0);
    EXPECT_EQ(openEdges(s), 0);
    EXPECT_LE(r.widestGap, 2.0 * std::sqrt(3.0) * 1e-5);
    for (const auto& t : s.triangles)
        EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) << "a triangle collapsed";
    // Each kept point is one of the jittered corners near a corner of the box.
    for (const Point& p : s.points)
    {
        double nearest = 1.0;
        for (const Point& q : box.points) nearest = std::min(nearest, (p - q).norm());
        EXPECT_LT(nearest, 1e-4);
    }
}

TEST(SeamWelding, CracksWiderThanTheGapStayOpen)
{
    // The top side's own points 0.002 above the rest: a crack the maximal gap 0.001 does
    // not close (with 0.003 it does).
    const TriSurface box = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 2, true);
    TriSurface s;
    s.patches = box.patches;
    std::map<label, label> topCopy;
    for (label t = 0; t < box.nTriangles(); ++t)
    {
        const bool top = box.patches[box.trianglePatch[t]].name == "zMax";
        std::array<label, 3> nt = box.triangles[t];
        if (top)
            for (label& v : nt)
            {
                topCopy.emplace(v, noLabel);
                v = -1 - v; // renumbered below
            }
        s.triangles.push_back(nt);
        s.trianglePatch.push_back(box.trianglePatch[t]);
    }
    s.points = box.points;
    for (auto& [v, copy] : topCopy)
    {
        copy = s.nPoints();
        s.points.push_back(box.points[v] + Point(0, 0, 0.002));
    }
    for (auto& t : s.triangles)
        for (label& v : t)
            if (v < 0) v = topCopy.at(-1 - v);
    const label open = openEdges(s);
    ASSERT_GT(open, 0);
    TriSurface narrow = s;
    SeamWeldOptions o;
    o.maxGap = 0.001;
    EXPECT_EQ(weldOpenSeams(narrow, o).nWelded, 0);
    EXPECT_EQ(openEdges(narrow), open);
    o.maxGap = 0.003;
    const SeamWeldResult r = weldOpenSeams(s, o);
    EXPECT_EQ(r.nOpenEdgesAfter, 0);
    EXPECT_NEAR(r.widestGap, 0.002, 1e-12);
}
