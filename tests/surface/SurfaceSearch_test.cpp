// SurfaceSearch against brute force (every triangle) on random queries, and the
// per-triangle primitives against independent oracles (sampling, polygon clipping).
#include <gtest/gtest.h>

#include <random>
#include <tbb/parallel_for.h>

#include "SurfaceTestUtils.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfaceSearch.hpp"
#include "surface/TriangleGeometry.hpp"

using namespace pm;

namespace
{
// Oracle for triangle/box overlap: clip the triangle by the six box planes
// (Sutherland-Hodgman); they overlap iff something is left.
bool clipOverlap(const Point& a, const Point& b, const Point& c, const BoundBox& box)
{
    std::vector<Point> poly = {a, b, c};
    for (int d = 0; d < 3 && !poly.empty(); ++d)
        for (int side = 0; side < 2 && !poly.empty(); ++side)
        {
            auto inside = [&](const Point& p)
            { return side == 0 ? p[d] >= box.min[d] : p[d] <= box.max[d]; };
            const double plane = side == 0 ? box.min[d] : box.max[d];
            std::vector<Point> out;
            for (size_t i = 0; i < poly.size(); ++i)
            {
                const Point& p = poly[i];
                const Point& q = poly[(i + 1) % poly.size()];
                const bool ip = inside(p), iq = inside(q);
                if (ip) out.push_back(p);
                if (ip != iq)
                {
                    const double t = (plane - p[d]) / (q[d] - p[d]);
                    Point x = p + t * (q - p);
                    x[d] = plane;
                    out.push_back(x);
                }
            }
            poly = std::move(out);
        }
    return !poly.empty();
}

// Oracle for the nearest point: fine barycentric sampling (an upper bound on the
// distance that converges to it).
double sampledDistanceSqr(const Point& p, const Point& a, const Point& b, const Point& c, int n)
{
    double best = GREAT;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j)
        {
            const double u = double(i) / n, v = double(j) / n;
            const Point q = a + u * (b - a) + v * (c - a);
            best = std::min(best, (q - p).squaredNorm());
        }
    return best;
}

TriSurface sharedOrSphere(const std::string& rel)
{
    const auto path = test::sharedCase(rel);
    if (std::filesystem::exists(path)) return readSurface(path);
    return test::makeIcoSphere(Point(0, 0, 0), 1.0, 3);
}

void compareNearest(const TriSurface& s, int nQueries, unsigned seed)
{
    SurfaceSearch search(s);
    const BoundBox bb = s.bounds();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.2, 1.2);
    for (int q = 0; q < nQueries; ++q)
    {
        Point p;
        for (int d = 0; d < 3; ++d) p[d] = bb.min[d] + u(rng) * bb.span()[d];
        // Half the queries close to the surface, where the octree and fitting ask.
        if (q % 2 == 0)
        {
            const label t = static_cast<label>(rng() % s.nTriangles());
            p = s.centre(t) + 0.01 * bb.mag() * Vector(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        }
        const NearestHit fast = search.nearest(p);
        const NearestHit slow = search.nearestBruteForce(p);
        ASSERT_TRUE(fast.hit());
        ASSERT_EQ(fast.distanceSqr, slow.distanceSqr) << "query " << q;
        ASSERT_EQ(fast.triangle, slow.triangle) << "query " << q;
        ASSERT_EQ(fast.point, slow.point) << "query " << q;
        ASSERT_EQ(fast.patch, s.trianglePatch[fast.triangle]);
        // With a search radius below the distance: no hit.
        const NearestHit none = search.nearest(p, 0.25 * slow.distanceSqr);
        if (slow.distanceSqr > 0)
        {
            ASSERT_FALSE(none.hit());
        }
    }
}
} // namespace

TEST(TriangleGeometry, nearestMatchesSampling)
{
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < 300; ++k)
    {
        const Point a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
        const Point p = 2.0 * Point(u(rng), u(rng), u(rng));
        const Point q = tri::nearestOnTriangle(p, a, b, c);
        const double d2 = (q - p).squaredNorm();
        const double sampled = sampledDistanceSqr(p, a, b, c, 200);
        EXPECT_LE(d2, sampled + 1e-12);
        EXPECT_GE(d2, sampledDistanceSqr(p, a, b, c, 200) - 0.02); // sampling error bound
        // q lies on the triangle: barycentric coordinates in [0,1], in the plane.
        const Vector n = (b - a).cross(c - a);
        EXPECT_NEAR(n.normalized().dot(q - a), 0.0, 1e-12);
    }
}

TEST(TriangleGeometry, nearestOnDegenerateTriangles)
{
    const Point a(0, 0, 0), b(1, 0, 0), c(2, 0, 0); // collinear
    const Point p(0.5, 1, 0);
    Point q = tri::nearestOnTriangle(p, a, b, c);
    EXPECT_NEAR((q - Point(0.5, 0, 0)).norm(), 0.0, 1e-14);
    q = tri::nearestOnTriangle(Point(3, 1, 0), a, b, c);
    EXPECT_NEAR((q - c).norm(), 0.0, 1e-14);
    // Two coincident corners and all three coincident.
    q = tri::nearestOnTriangle(Point(1, 1, 1), a, a, b);
    EXPECT_NEAR((q - b).norm(), 0.0, 1e-14);
    q = tri::nearestOnTriangle(Point(1, 1, 1), b, b, b);
    EXPECT_NEAR((q - b).norm(), 0.0, 1e-14);
    // A needle: nearly collinear, the answer must be finite and near the segment.
    q = tri::nearestOnTriangle(Point(0.5, 1, 0), a, Point(1, 1e-12, 0), c);
    EXPECT_TRUE(q.allFinite());
    EXPECT_NEAR(q[1], 0.0, 1e-9);
}

TEST(TriangleGeometry, boxOverlapMatchesClipping)
{
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-1, 1);
    int overlaps = 0;
    for (int k = 0; k < 20000; ++k)
    {
        const Point a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
        Point c(u(rng), u(rng), u(rng));
        if (k % 10 == 0) c = 0.5 * (a + b); // degenerate triangles too
        const Point lo(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
        const BoundBox box(lo,
                           lo + Vector(0.1 + 0.3 * std::abs(u(rng)), 0.1 + 0.3 * std::abs(u(rng)),
                                       0.1 + 0.3 * std::abs(u(rng))));
        const bool sat = tri::triangleOverlapsBox(a, b, c, box.centre(), 0.5 * box.span());
        const bool clip = clipOverlap(a, b, c, box);
        // Near-touching cases may differ by round-off; the inflated/shrunk boxes must agree.
        if (sat != clip)
        {
            const bool satBig = tri::triangleOverlapsBox(a, b, c, box.centre(),
                                                         0.5 * box.span() + Vector::Constant(1e-9));
            const bool satSmall = tri::triangleOverlapsBox(
                a, b, c, box.centre(), 0.5 * box.span() - Vector::Constant(1e-9));
            EXPECT_TRUE(clip ? satBig : !satSmall) << "case " << k;
        }
        overlaps += clip;
    }
    EXPECT_GT(overlaps, 1000); // the test exercises both outcomes
    EXPECT_LT(overlaps, 19000);
}

TEST(SurfaceSearch, nearestMatchesBruteForceOnSphere)
{
    compareNearest(test::makeIcoSphere(Point(0.1, -0.2, 0.3), 2.0, 3), 3000, 3);
}

TEST(SurfaceSearch, nearestMatchesBruteForceOnSharedSurface)
{
    if (!std::filesystem::exists(test::sharedCase("sawOctree/sav1.stl")))
        GTEST_SKIP() << "shared cases absent";
    compareNearest(readSurface(test::sharedCase("sawOctree/sav1.stl")), 1500, 4);
}

TEST(SurfaceSearch, nearestOnPatch)
{
    const TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 3, true);
    SurfaceSearch search(s);
    const label zMax = s.findPatch("zMax");
    const NearestHit h = search.nearestOnPatch(Point(0.5, 0.5, 0.1), zMax);
    ASSERT_TRUE(h.hit());
    EXPECT_EQ(h.patch, zMax);
    EXPECT_NEAR(std::sqrt(h.distanceSqr), 0.9, 1e-12);
    EXPECT_NEAR(search.nearest(Point(0.5, 0.5, 0.1)).distanceSqr, 0.01, 1e-12);
}

TEST(SurfaceSearch, boxQueriesMatchBruteForce)
{
    for (const TriSurface& s :
         {sharedOrSphere("cutCubeOctree/geom1.stl"), test::makeIcoSphere(Point(0, 0, 0), 1.0, 4)})
    {
        SurfaceSearch search(s);
        const BoundBox bb = s.bounds();
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(0, 1);
        int nonEmpty = 0;
        for (int q = 0; q < 2000; ++q)
        {
            Point lo;
            for (int d = 0; d < 3; ++d) lo[d] = bb.min[d] + (1.2 * u(rng) - 0.1) * bb.span()[d];
            const BoundBox box(lo, lo + 0.15 * u(rng) * bb.span() + Vector::Constant(1e-6));
            std::vector<label> fast, slow;
            search.trianglesInBox(box, fast);
            search.trianglesInBoxBruteForce(box, slow);
            ASSERT_EQ(fast, slow) << "box " << q;
            ASSERT_EQ(search.intersectsBox(box), !slow.empty());
            nonEmpty += !slow.empty();
        }
        EXPECT_GT(nonEmpty, 200);
        EXPECT_LT(nonEmpty, 1900);
    }
}

TEST(SurfaceSearch, radiusAndSegmentsMatchBruteForce)
{
    const TriSurface s = test::makeIcoSphere(Point(0, 0, 0), 1.0, 3);
    SurfaceSearch search(s);
    std::mt19937 rng(6);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    for (int q = 0; q < 500; ++q)
    {
        const Point p(u(rng), u(rng), u(rng));
        const double r = 0.3 * std::abs(u(rng));
        std::vector<label> fast, slow;
        search.trianglesWithinRadius(p, r, fast);
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            const auto& f = s.triangles[t];
            if ((tri::nearestOnTriangle(p, s.points[f[0]], s.points[f[1]], s.points[f[2]]) - p)
                    .squaredNorm() <= r * r)
                slow.push_back(t);
        }
        ASSERT_EQ(fast, slow);

        const Point b(u(rng), u(rng), u(rng));
        std::vector<SegmentHit> hits;
        search.allIntersections(p, b, hits);
        std::vector<label> hitTris, bruteTris;
        for (const auto& h : hits) hitTris.push_back(h.triangle);
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            const auto& f = s.triangles[t];
            double tt;
            if (tri::segmentHitsTriangle(p, b, s.points[f[0]], s.points[f[1]], s.points[f[2]], tt))
                bruteTris.push_back(t);
        }
        std::sort(hitTris.begin(), hitTris.end());
        ASSERT_EQ(hitTris, bruteTris);
        for (size_t i = 1; i < hits.size(); ++i) ASSERT_LE(hits[i - 1].t, hits[i].t);
        const SegmentHit first = search.firstIntersection(p, b);
        if (hits.empty())
        {
            ASSERT_EQ(first.triangle, noLabel);
        }
        else
        {
            ASSERT_EQ(first.triangle, hits.front().triangle);
            ASSERT_EQ(first.t, hits.front().t);
        }
        // A segment from outside to the centre crosses the sphere once, near radius 1.
        const Point outside = 3.0 * p.normalized();
        if (p.norm() > 1e-3)
        {
            const SegmentHit h = search.firstIntersection(outside, Point::Zero());
            ASSERT_NE(h.triangle, noLabel);
            EXPECT_NEAR(h.point.norm(), 1.0, 0.02);
        }
    }
}

TEST(SurfaceSearch, concurrentQueriesGiveSerialAnswers)
{
    const TriSurface s = test::makeIcoSphere(Point(0, 0, 0), 1.0, 4);
    SurfaceSearch search(s);
    const int n = 20000;
    std::vector<Point> pts(n);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-2, 2);
    for (auto& p : pts) p = Point(u(rng), u(rng), u(rng));
    std::vector<label> serial(n), parallel(n);
    for (int i = 0; i < n; ++i) serial[i] = search.nearest(pts[i]).triangle;
    tbb::parallel_for(0, n, [&](int i) { parallel[i] = search.nearest(pts[i]).triangle; });
    EXPECT_EQ(serial, parallel);
}

TEST(SurfaceSearch, emptySurface)
{
    TriSurface s;
    SurfaceSearch search(s);
    EXPECT_FALSE(search.nearest(Point(0, 0, 0)).hit());
    EXPECT_FALSE(search.intersectsBox(BoundBox(Point(-1, -1, -1), Point(1, 1, 1))));
    EXPECT_EQ(search.firstIntersection(Point(0, 0, 0), Point(1, 1, 1)).triangle, noLabel);
}
