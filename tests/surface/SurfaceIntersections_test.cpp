// The crossing curves of overlapping parts: a box poking through another box's side gives
// one closed loop on that side, a sphere through a box's side a circle-like loop; separate
// or touching parts give none.
#include <gtest/gtest.h>

#include <cmath>

#include "SurfaceTestUtils.hpp"
#include "surface/SurfaceIntersections.hpp"
#include "surface/SurfacePrimitives.hpp"

using namespace pm;

namespace
{
TriSurface joined(const TriSurface& a, const TriSurface& b)
{
    TriSurface s = a;
    appendSurface(s, b);
    return s;
}

double length(const IntersectionCurve& c)
{
    double l = 0.0;
    for (std::size_t i = 1; i < c.points.size(); ++i) l += (c.points[i] - c.points[i - 1]).norm();
    return l;
}
} // namespace

TEST(SurfaceIntersections, BoxThroughABoxSideIsOneClosedRectangle)
{
    // Offsets chosen so no crossing passes through a triangle corner or a diagonal's end.
    const TriSurface a = test::makeCube(Point(0, 0, 0), Point(2, 2, 2), 3);
    const TriSurface b = test::makeCube(Point(1.3, 0.37, 0.61), Point(3.1, 1.52, 1.43), 2);
    const SurfaceIntersections x = surfaceIntersections(joined(a, b));
    ASSERT_EQ(x.curves.size(), 1u);
    const IntersectionCurve& c = x.curves[0];
    EXPECT_TRUE(c.closed);
    EXPECT_EQ(c.points.front(), c.points.back());
    EXPECT_EQ(c.segmentTriangles.size() + 1, c.points.size());
    // On the side x = 2, round the rectangle y in [0.37, 1.52], z in [0.61, 1.43].
    for (const Point& p : c.points)
    {
        EXPECT_NEAR(p.x(), 2.0, 1e-12);
        const bool onY = std::abs(p.y() - 0.37) < 1e-12 || std::abs(p.y() - 1.52) < 1e-12;
        const bool onZ = std::abs(p.z() - 0.61) < 1e-12 || std::abs(p.z() - 1.43) < 1e-12;
        EXPECT_TRUE(onY || onZ) << p.transpose();
    }
    EXPECT_NEAR(length(c), 2.0 * (1.52 - 0.37) + 2.0 * (1.43 - 0.61), 1e-10);
    EXPECT_EQ(x.nSegments, x.nCrossingPairs);
}

TEST(SurfaceIntersections, SphereThroughABoxSideIsALoopAtItsRadius)
{
    const TriSurface a = test::makeCube(Point(-1, -1, -1), Point(1, 1, 1), 4);
    const double r = 0.5, cx = 1.2;
    const TriSurface b = makeSphere(Point(cx, 0.03, -0.02), r, 3, "ball");
    const SurfaceIntersections x = surfaceIntersections(joined(a, b));
    ASSERT_EQ(x.curves.size(), 1u);
    const IntersectionCurve& c = x.curves[0];
    EXPECT_TRUE(c.closed);
    // On the plane x = 1, at about the radius of the sphere's cut there (the facets lie
    // inside the sphere by up to a few per cent at this resolution).
    const double rc = std::sqrt(r * r - (cx - 1.0) * (cx - 1.0));
    for (const Point& p : c.points)
    {
        EXPECT_NEAR(p.x(), 1.0, 1e-12);
        const double rho = std::hypot(p.y() - 0.03, p.z() + 0.02);
        EXPECT_LT(rho, rc * 1.001);
        EXPECT_GT(rho, rc * 0.9);
    }
    EXPECT_NEAR(length(c), 2.0 * M_PI * rc, 0.1 * 2.0 * M_PI * rc);
}

TEST(SurfaceIntersections, SeparateOrNestedPartsHaveNoCurves)
{
    const TriSurface a = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 2);
    EXPECT_TRUE(surfaceIntersections(a).curves.empty());
    const TriSurface apart = test::makeCube(Point(2, 0, 0), Point(3, 1, 1), 2);
    EXPECT_TRUE(surfaceIntersections(joined(a, apart)).curves.empty());
    const TriSurface inside = test::makeCube(Point(0.2, 0.3, 0.25), Point(0.7, 0.6, 0.8), 2);
    const SurfaceIntersections x = surfaceIntersections(joined(a, inside));
    EXPECT_TRUE(x.curves.empty());
    EXPECT_EQ(x.nCrossingPairs, 0);
}

// Two boxes crossing through each other make two loops, one on each side of the smaller
// box where it pierces the larger one's opposite sides.
TEST(SurfaceIntersections, BarThroughABoxIsTwoLoops)
{
    const TriSurface a = test::makeCube(Point(0, 0, 0), Point(2, 2, 2), 3);
    const TriSurface bar = test::makeCube(Point(-0.7, 0.43, 0.58), Point(2.9, 1.21, 1.37), 3);
    const SurfaceIntersections x = surfaceIntersections(joined(a, bar));
    ASSERT_EQ(x.curves.size(), 2u);
    for (const IntersectionCurve& c : x.curves)
    {
        EXPECT_TRUE(c.closed);
        const double xs = c.points.front().x();
        EXPECT_TRUE(std::abs(xs) < 1e-12 || std::abs(xs - 2.0) < 1e-12);
        EXPECT_NEAR(length(c), 2.0 * (1.21 - 0.43) + 2.0 * (1.37 - 0.58), 1e-10);
    }
}

// A box duplicated in place with another triangulation (a dirty export's copy) crosses the
// bar along the same two loops: they are kept once.
TEST(SurfaceIntersections, APartDuplicatedInPlaceGivesItsCrossingsOnce)
{
    TriSurface s = test::makeCube(Point(0, 0, 0), Point(2, 2, 2), 3);
    appendSurface(s, test::makeCube(Point(0, 0, 0), Point(2, 2, 2), 4));
    appendSurface(s, test::makeCube(Point(-0.7, 0.43, 0.58), Point(2.9, 1.21, 1.37), 3));
    const SurfaceIntersections x = surfaceIntersections(s);
    EXPECT_EQ(x.curves.size(), 2u);
}
