// The fidelity figure fitBoundary logs: distance of the boundary points to the surface
// over their local size (max, 99th percentile, count above 5 %), checked against a
// brute-force oracle, and the target held on a small generated case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "TestMeshes.hpp"
#include "fitting/BoundaryFitter.hpp"
#include "fitting/Projection.hpp"
#include "surface/SurfacePrimitives.hpp"

using namespace pm;

namespace
{
// The figure by hand: every triangle scanned, sizes from the boundary edges.
struct Oracle
{
    double maxRel = 0.0;
    double p99 = 0.0;
    label nAbove = 0;
};

// Distance of boundary point p to the surface over its size (mean boundary edge length).
double relativeDistance(const PolyMesh& mesh, const MeshAddressing& addr, const TriSurface& surf,
                        label p)
{
    double d2 = GREAT;
    for (const auto& t : surf.triangles)
    {
        const Point q = closestPointOnTriangle(mesh.points[p], surf.points[t[0]], surf.points[t[1]],
                                               surf.points[t[2]]);
        d2 = std::min(d2, (q - mesh.points[p]).squaredNorm());
    }
    double size = 0.0;
    for (label q : addr.boundaryPointPoints[p]) size += (mesh.points[q] - mesh.points[p]).norm();
    size /= addr.boundaryPointPoints[p].size();
    return std::sqrt(d2) / size;
}

Oracle oracle(const PolyMesh& mesh, const MeshAddressing& addr, const TriSurface& surf)
{
    Oracle o;
    std::vector<double> rel;
    for (label p : addr.boundaryPoints) rel.push_back(relativeDistance(mesh, addr, surf, p));
    std::sort(rel.begin(), rel.end());
    o.maxRel = rel.back();
    o.p99 = rel[static_cast<std::size_t>(std::ceil(0.99 * rel.size())) - 1];
    o.nAbove = static_cast<label>(
        std::count_if(rel.begin(), rel.end(), [](double r) { return r > fidelityTolerance; }));
    return o;
}
} // namespace

TEST(Fidelity, FigureMatchesBruteForce)
{
    // An unfitted block (edge 0.2) inside a sphere of radius 1.1: the corner points are
    // far from the surface, the face centres close; the figure must match the oracle.
    PolyMesh m = test::hexBlock(10, -1.0, 1.0);
    const MeshAddressing addr(m);
    const TriSurface sphere = makeSphere(Point::Zero(), 1.1, 3, "sphere");
    const BruteForceNearest nearest(sphere);
    const ProjectionResult r = measureBoundaryDistance(m, addr, nearest);
    const Oracle o = oracle(m, addr, sphere);
    EXPECT_EQ(r.nBoundaryPoints, static_cast<label>(addr.boundaryPoints.size()));
    EXPECT_NEAR(r.maxRelativeDistance, o.maxRel, 1e-9);
    // The log names the farthest point: a boundary point with the largest figure.
    ASSERT_GE(r.farthestPoint, 0);
    ASSERT_TRUE(addr.isBoundaryPoint[r.farthestPoint]);
    EXPECT_NEAR(relativeDistance(m, addr, sphere, r.farthestPoint), o.maxRel, 1e-9);
    EXPECT_NEAR(r.p99RelativeDistance, o.p99, 1e-9);
    EXPECT_EQ(r.nAboveTolerance, o.nAbove);
    EXPECT_GT(r.nAboveTolerance, 0);
    EXPECT_LE(r.p99RelativeDistance, r.maxRelativeDistance);
}

TEST(Fidelity, SphereFitWithinFivePercent)
{
    PolyMesh m = test::hexBlock(10, -1.0, 1.0);
    const TriSurface sphere = makeSphere(Point::Zero(), 1.25, 3, "sphere");
    const BruteForceNearest nearest(sphere);
    BoundaryFitterOptions opt;
    const BoundaryFitterResult r = fitBoundary(m, nearest, opt);
    const MeshAddressing addr(m);
    const Oracle o = oracle(m, addr, sphere);
    EXPECT_LT(o.maxRel, fidelityTolerance);
    EXPECT_EQ(o.nAbove, 0);
    EXPECT_EQ(r.distance.nAboveTolerance, 0);
    EXPECT_LT(r.distance.p99RelativeDistance, fidelityTolerance);
    EXPECT_EQ(r.stats.nInvertedTets, 0);
}

// The template journal holds the position before fitting of every point that moved (and
// only those), so the template can be put back from it exactly.
TEST(Fidelity, TemplateJournalRestoresTheTemplate)
{
    PolyMesh m = test::hexBlock(10, -1.0, 1.0);
    const std::vector<Point> before = m.points;
    const TriSurface sphere = makeSphere(Point::Zero(), 1.25, 3, "sphere");
    const BruteForceNearest nearest(sphere);
    BoundaryFitterOptions opt;
    PointJournal journal(m.nPoints());
    opt.templateJournal = &journal;
    fitBoundary(m, nearest, opt);
    label nMoved = 0;
    for (label p = 0; p < m.nPoints(); ++p)
    {
        if (m.points[p] == before[p]) continue;
        ++nMoved;
        EXPECT_TRUE(journal.recorded[p]) << "point " << p;
    }
    EXPECT_GT(nMoved, 0);
    ASSERT_EQ(journal.points.size(), journal.start.size());
    for (std::size_t i = 0; i < journal.points.size(); ++i)
        EXPECT_EQ(journal.start[i], before[journal.points[i]]);
    journal.restore(m.points);
    EXPECT_EQ(m.points, before);
}
