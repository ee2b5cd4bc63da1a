#include <gtest/gtest.h>

#include "TestMeshes.hpp"
#include "fitting/BoundaryFitter.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/FeatureCapture.hpp"

using namespace pm;

namespace
{
// Every sample along a box edge lies on a boundary mesh edge whose ends are on that box
// edge: the feature is followed by a chain of mesh edges.
int uncoveredSamples(const PolyMesh& m, const MeshAddressing& addr, const Point& a, const Point& b,
                     double tol)
{
    std::vector<std::pair<double, double>> spans; // parameter ranges of mesh edges on the line
    const Vector ab = b - a;
    const double L = ab.norm();
    auto onLine = [&](const Point& p, double& t)
    {
        t = (p - a).dot(ab) / (L * L);
        return (a + t * ab - p).norm() < tol;
    };
    for (label p : addr.boundaryPoints)
    {
        double tp;
        if (!onLine(m.points[p], tp)) continue;
        for (label q : addr.boundaryPointPoints[p])
        {
            double tq;
            if (q > p && onLine(m.points[q], tq))
                spans.emplace_back(std::min(tp, tq), std::max(tp, tq));
        }
    }
    int uncovered = 0;
    for (int i = 1; i < 40; ++i)
    {
        const double t = i / 40.0;
        bool covered = false;
        for (auto [lo, hi] : spans) covered = covered || (t >= lo - 1e-9 && t <= hi + 1e-9);
        uncovered += !covered;
    }
    return uncovered;
}
} // namespace

namespace
{
BoundaryFitterResult fitRotatedBlock(PolyMesh& m)
{
    m = test::hexBlock(10, -1.05, 1.05);
    const Eigen::Matrix3d rot =
        (Eigen::AngleAxisd(0.15, Vector::UnitZ()) * Eigen::AngleAxisd(0.1, Vector::UnitX()))
            .toRotationMatrix();
    for (Point& p : m.points) p = rot * p;
    static const TriSurface box = test::boxSurface(4, 1.0, false);
    BruteForceNearest nearest(box);
    return fitBoundary(m, nearest, BoundaryFitterOptions{});
}
} // namespace

// What the feature capture achieves today on a block not aligned with the box: the
// features are found, the fit stays valid and on the surface.
TEST(FeatureCapture, RotatedBlockOntoSharpBoxStaysValid)
{
    PolyMesh m;
    const BoundaryFitterResult r = fitRotatedBlock(m);
    EXPECT_EQ(r.features.nFeatureEdges, 12 * 4);
    EXPECT_EQ(r.features.nCorners, 8);
    EXPECT_EQ(r.features.nRegions, 6);
    EXPECT_GT(r.features.nEdgePoints, 40);
    EXPECT_EQ(r.stats.nInvertedTets, 0);
    EXPECT_LT(r.distance.maxRelativeDistance, 0.05);
}

// The acceptance bar: every feature edge followed by mesh edges, every corner by a
// point, after the whole fitting (the later smoothing keeps the captured points).
TEST(FeatureCapture, RotatedBlockOntoSharpBoxFollowsEveryEdge)
{
    PolyMesh m;
    const BoundaryFitterResult r = fitRotatedBlock(m);
    EXPECT_EQ(r.features.nFeatureEdges, 12 * 4);
    EXPECT_EQ(r.features.nCorners, 8);
    EXPECT_EQ(r.features.nCornerPoints, 8);
    EXPECT_EQ(r.stats.nInvertedTets, 0);
    EXPECT_LT(r.distance.maxRelativeDistance, 0.05);
    MeshAddressing addr(m);
    int totalUncovered = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (int s1 : {-1, 1})
            for (int s2 : {-1, 1})
            {
                Point a, b;
                a[axis] = -1;
                b[axis] = 1;
                a[(axis + 1) % 3] = b[(axis + 1) % 3] = s1;
                a[(axis + 2) % 3] = b[(axis + 2) % 3] = s2;
                const int u = uncoveredSamples(m, addr, a, b, 1e-6);
                EXPECT_EQ(u, 0) << "edge along axis " << axis << " at " << s1 << ' ' << s2;
                totalUncovered += u;
            }
    std::cout << "features: non-ortho max " << r.stats.maxNonOrtho << " avg " << r.stats.avgNonOrtho
              << ", skew " << r.stats.maxSkewness << ", edge points " << r.features.nEdgePoints
              << ", refused " << r.features.nRejected << ", uncovered samples " << totalUncovered
              << "\n";
}

// The surface's regions (split by the feature edges) and its connected parts come from one
// table of edges: two boxes apart are two parts of six regions each, every region inside
// one part, the parts numbered by their lowest triangle.
TEST(FeatureCapture, SurfaceFeaturesTellPartsAndRegions)
{
    TriSurface s = test::boxSurface(2, 1.0, false);
    const TriSurface other = test::boxSurface(2, 1.0, false);
    const label nT0 = s.nTriangles(), nP0 = s.nPoints();
    for (const Point& p : other.points) s.points.push_back(p + Point(3.0, 0.0, 0.0));
    for (const auto& t : other.triangles)
        s.triangles.push_back({t[0] + nP0, t[1] + nP0, t[2] + nP0});
    s.trianglePatch.insert(s.trianglePatch.end(), other.trianglePatch.begin(),
                           other.trianglePatch.end());
    const SurfaceFeatures sf = surfaceFeatures(s, 45.0);
    EXPECT_EQ(sf.edges.size(), std::size_t(2 * 12 * 2));
    EXPECT_EQ(sf.nRegions, 12);
    EXPECT_EQ(sf.nParts, 2);
    ASSERT_EQ(sf.trianglePart.size(), std::size_t(s.nTriangles()));
    std::vector<label> partOfRegion(sf.nRegions, noLabel);
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        EXPECT_EQ(sf.trianglePart[t], t < nT0 ? 0 : 1) << "triangle " << t;
        label& p = partOfRegion[sf.triangleRegion[t]];
        if (p == noLabel) p = sf.trianglePart[t];
        EXPECT_EQ(p, sf.trianglePart[t]) << "region " << sf.triangleRegion[t];
    }
}
