// Feature chains and capture on surfaces made in memory: the box (convex edges), the
// box with cylindrical through-holes (convex edges, hole rims as closed loops), checked
// by sampling every feature curve for mesh edges lying on it.
#include <gtest/gtest.h>

#include "CurveCoverage.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "TestMeshes.hpp"
#include "fitting/BoundaryFitter.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/FeatureCaptureSlide.hpp"
#include "fitting/FeatureChains.hpp"
#include "surface/FeatureEdges.hpp"

using namespace pm;
using pm::test::uncoveredOnCurve;

TEST(FeatureCurves, BoxHasTwelveConvexCurvesBetweenEightNodes)
{
    const TriSurface box = test::boxSurface(4, 1.0, false);
    const FeatureEdges fe = findFeatureEdges(box);
    const FeatureCurves fc = featureCurves(box, fe.chains);
    EXPECT_EQ(fc.nodes.size(), 8u);
    ASSERT_EQ(fc.curves.size(), 12u);
    EXPECT_EQ(fc.nConcave, 0);
    for (const FeatureCurve& c : fc.curves) EXPECT_NEAR(c.length(), 2.0, 1e-12);
}

TEST(FeatureCurves, NearestParameterAndPointAlongAPolyline)
{
    FeatureCurve c;
    c.points = {Point(0, 0, 0), Point(1, 0, 0), Point(1, 2, 0)};
    c.arcLength = {0.0, 1.0, 3.0};
    double d;
    EXPECT_NEAR(c.nearestParameter(Point(0.5, 0.3, 0), d), 0.5, 1e-12);
    EXPECT_NEAR(d, 0.3, 1e-12);
    EXPECT_NEAR(c.nearestParameter(Point(1.5, 1.0, 0), d), 2.0, 1e-12);
    EXPECT_NEAR(d, 0.5, 1e-12);
    EXPECT_TRUE(c.at(2.0).isApprox(Point(1, 1, 0)));
    EXPECT_TRUE(c.at(-1.0).isApprox(Point(0, 0, 0)));
    EXPECT_TRUE(c.at(5.0).isApprox(Point(1, 2, 0)));
}

// On a structured block whose boundary is the box itself, the chains are the block's
// edges: straight lines of mesh edges, each point used by at most one chain.
TEST(FeatureChains, OnAnAlignedBlockTheChainsAreTheBlockEdges)
{
    const PolyMesh m = test::hexBlock(6, -1.0, 1.0);
    const MeshAddressing addr(m);
    const TriSurface box = test::boxSurface(3, 1.0, false);
    const FeatureCurves fc = featureCurves(box, findFeatureEdges(box).chains);
    std::vector<double> size(m.nPoints(), 1.0 / 3.0);
    const MeshFeatureChains mc = findMeshChains(m, addr, fc, size, {});
    EXPECT_EQ(mc.nCapturedNodes, 8);
    EXPECT_EQ(mc.nCapturedCurves, 12);
    std::vector<int> uses(m.nPoints(), 0);
    for (std::size_t c = 0; c < fc.curves.size(); ++c)
    {
        ASSERT_EQ(mc.chains[c].size(), 7u) << "curve " << c;
        for (std::size_t i = 0; i < mc.chains[c].size(); ++i)
        {
            double d;
            fc.curves[c].nearestParameter(m.points[mc.chains[c][i]], d);
            EXPECT_LT(d, 1e-12);
            if (i > 0 && i + 1 < mc.chains[c].size()) ++uses[mc.chains[c][i]];
        }
        const std::vector<Point> t = snapTargets(m, fc.curves[c], mc.chains[c]);
        for (std::size_t i = 0; i < t.size(); ++i)
            EXPECT_LT((t[i] - m.points[mc.chains[c][i]]).norm(), 1e-12);
    }
    for (label p = 0; p < m.nPoints(); ++p) EXPECT_LE(uses[p], 1);
}

// Curves shorter than minCurveLength cell sizes are not followed and their nodes take
// no point; the box's edges are 2 long, its mesh's cells 1/3.
TEST(FeatureChains, CurvesShorterThanTheCellSizeAreNotFollowed)
{
    const PolyMesh m = test::hexBlock(6, -1.0, 1.0);
    const MeshAddressing addr(m);
    const TriSurface box = test::boxSurface(3, 1.0, false);
    const FeatureCurves fc = featureCurves(box, findFeatureEdges(box).chains);
    const std::vector<double> size(m.nPoints(), 1.0 / 3.0);
    FeatureChainOptions o;
    o.minCurveLength = 5.0; // 5/3 < 2: all followed
    const MeshFeatureChains kept = findMeshChains(m, addr, fc, size, {}, o);
    EXPECT_EQ(kept.nShortCurves, 0);
    EXPECT_EQ(kept.nCapturedCurves, 12);
    EXPECT_EQ(kept.nCapturedNodes, 8);
    o.minCurveLength = 7.0; // 7/3 > 2: none
    const MeshFeatureChains dropped = findMeshChains(m, addr, fc, size, {}, o);
    EXPECT_EQ(dropped.nShortCurves, 12);
    EXPECT_EQ(dropped.nCapturedCurves, 0);
    EXPECT_EQ(dropped.nCapturedNodes, 0);
    for (const auto& chain : dropped.chains) EXPECT_TRUE(chain.empty());
    for (label p : dropped.nodePoint) EXPECT_EQ(p, noLabel);
}

namespace
{
int uncoveredOnAllCurves(const PolyMesh& m, const TriSurface& s, double relTol)
{
    const MeshAddressing addr(m);
    const std::vector<double> size = boundaryPointSize(m, addr);
    double meanSize = 0.0;
    for (label p : addr.boundaryPoints) meanSize += size[p];
    meanSize /= std::max<std::size_t>(addr.boundaryPoints.size(), 1);
    const FeatureCurves fc = featureCurves(s, findFeatureEdges(s).chains);
    int total = 0;
    for (std::size_t c = 0; c < fc.curves.size(); ++c)
    {
        const int u = uncoveredOnCurve(m, addr, fc.curves[c], relTol * meanSize);
        EXPECT_EQ(u, 0) << "curve " << c << " from " << fc.curves[c].points.front().transpose()
                        << " to " << fc.curves[c].points.back().transpose();
        total += u;
    }
    return total;
}
} // namespace

TEST(FeatureCapture, RotatedBlockCaptureAloneFollowsEveryEdge)
{
    PolyMesh m = test::hexBlock(10, -1.05, 1.05);
    const Eigen::Matrix3d rot =
        (Eigen::AngleAxisd(0.15, Vector::UnitZ()) * Eigen::AngleAxisd(0.1, Vector::UnitX()))
            .toRotationMatrix();
    for (Point& p : m.points) p = rot * p;
    const TriSurface box = test::boxSurface(4, 1.0, false);
    BruteForceNearest nearest(box);
    MeshAddressing addr(m);
    FittingGeometry geom(m, addr);
    projectBoundary(m, addr, nearest, {}, ProjectionOptions{}, geom);
    std::vector<char> fixed(m.nPoints(), 0);
    const FeatureCaptureResult r = captureFeatures(m, addr, nearest, fixed, {}, geom);
    EXPECT_EQ(r.nCornerPoints, 8);
    EXPECT_EQ(r.nRejected, 0);
    EXPECT_EQ(meshStats(m, addr, geom).nInvertedTets, 0);
    EXPECT_EQ(uncoveredOnAllCurves(m, box, 1e-6), 0);
}

namespace
{
// Worst non-orthogonality (degrees) of the internal faces, from the fitting's geometry.
double worstNonOrtho(const PolyMesh& m, const FittingGeometry& geom)
{
    double worstCos = 1.0;
    for (label f = 0; f < m.nInternalFaces(); ++f)
    {
        const Vector d = geom.cells[m.neighbour[f]].centre - geom.cells[m.owner[f]].centre;
        worstCos =
            std::min(worstCos, d.dot(geom.faceAreas[f]) / (d.norm() * geom.faceAreas[f].norm()));
    }
    return std::acos(std::clamp(worstCos, -1.0, 1.0)) * 180.0 / pi;
}
} // namespace

// A chain point on a block edge put 0.4 cells off its place along the edge tilts the
// faces through it; sliding along the curve brings it back where they are orthogonal,
// on the curve and between its chain neighbours; the chain ends never move.
TEST(ChainSlide, APointShiftedAlongItsCurveSlidesBackWhereItsFacesAreOrthogonal)
{
    PolyMesh m = test::hexBlock(6, 0.0, 6.0); // unit cells; points 0..6 along the x edge
    const MeshAddressing addr(m);
    m.points[3].x() += 0.4;
    FittingGeometry geom(m, addr);
    const double before = worstNonOrtho(m, geom);
    ASSERT_GT(before, 5.0);
    FeatureCurves fc;
    fc.nodes = {Point(0, 0, 0), Point(6, 0, 0)};
    FeatureCurve c;
    c.points = fc.nodes;
    c.arcLength = {0.0, 6.0};
    c.startNode = 0;
    c.endNode = 1;
    fc.curves = {c};
    const std::vector<std::vector<label>> chains{{0, 1, 2, 3, 4, 5, 6}};
    const std::vector<std::vector<char>> slides{{1, 1, 1, 1, 1, 1, 1}}; // ends stay anyway
    const std::vector<double> size(m.nPoints(), 1.0);
    const ChainSlideResult r = slideChainPoints(m, addr, fc, chains, slides, size, {}, geom);
    EXPECT_EQ(r.nPoints, 5);
    EXPECT_GT(r.nSlid, 0);
    EXPECT_EQ(m.points[0], Point(0, 0, 0));
    EXPECT_EQ(m.points[6], Point(6, 0, 0));
    for (label p = 1; p < 6; ++p)
    {
        EXPECT_EQ(m.points[p].y(), 0.0) << p;
        EXPECT_EQ(m.points[p].z(), 0.0) << p;
        EXPECT_GT(m.points[p].x(), m.points[p - 1].x()) << p;
    }
    EXPECT_NEAR(m.points[3].x(), 3.0, 0.1);
    const double after = worstNonOrtho(m, geom);
    EXPECT_LT(after, 0.25 * before) << "before " << before << ", after " << after;
    const FittingGeometry fresh(m, addr);
    EXPECT_NEAR(worstNonOrtho(m, fresh), after, 1e-9); // the geometry was kept up to date
}
