#include <gtest/gtest.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/QualityGuard.hpp"

using namespace pm;

TEST(QualityGuard, LeavesAGoodMeshAlone)
{
    PolyMesh m = test::hexBlock(4, 0.0, 1.0);
    const MeshAddressing addr(m);
    const std::vector<Point> ref = m.points;
    m.points[0] += Point(0.01, 0.0, 0.0); // a small move stays within the bound
    const std::vector<Point> before = m.points;
    const QualityGuardResult r = guardQuality(m, addr, ref);
    EXPECT_EQ(r.nBadFacesBefore, 0);
    EXPECT_EQ(r.nBlendedPoints, 0);
    EXPECT_EQ(m.points, before);
}

TEST(QualityGuard, BlendsABadPointBackUntilTheBoundHolds)
{
    PolyMesh m = test::hexBlock(5, 0.0, 1.0);
    const MeshAddressing addr(m);
    const std::vector<Point> ref = m.points;
    // An interior point pushed 0.9 cell widths along a diagonal: faces skew beyond 3.
    label p = noLabel;
    for (label q = 0; q < m.nPoints() && p == noLabel; ++q)
    {
        if ((m.points[q] - Point(0.4, 0.4, 0.4)).norm() < 1e-9) p = q;
    }
    ASSERT_NE(p, noLabel);
    m.points[p] += Point(0.18, 0.17, 0.0);
    const MeshStats bad = meshStats(m, addr);
    ASSERT_GT(bad.maxSkewness, 0.2);
    ASSERT_GT(bad.maxNonOrtho, 10.0);
    // The reference (a uniform block) has skewness 0 and non-orthogonality 0.
    QualityGuardOptions opt;
    opt.maxSkewness = 0.5 * bad.maxSkewness;
    opt.maxNonOrtho = 0.5 * bad.maxNonOrtho;
    const QualityGuardResult r = guardQuality(m, addr, ref, opt);
    const MeshStats good = meshStats(m, addr);
    EXPECT_GT(r.nBadFacesBefore, 0);
    EXPECT_EQ(r.nBadFacesAfter, 0);
    EXPECT_LE(good.maxSkewness, opt.maxSkewness + 1e-9);
    EXPECT_LE(good.maxNonOrtho, opt.maxNonOrtho + 1e-9);
    // Only the points of the cells around the bad faces moved, and p is still displaced.
    EXPECT_GT(r.nBlendedPoints, 0);
    EXPECT_LT(r.nBlendedPoints, 64);
    EXPECT_NE(m.points[p], ref[p]);
}

TEST(QualityGuard, FaceSkewnessMatchesMeshStats)
{
    PolyMesh m = test::hexBlock(4, 0.0, 1.0);
    const MeshAddressing addr(m);
    test::perturbInterior(m, addr.isBoundaryPoint, 0.05, 7);
    std::vector<Point> centres;
    cellCentres(m, addr, m.points, centres);
    double maxSkew = 0.0;
    for (label f = 0; f < m.nFaces(); ++f)
        maxSkew = std::max(maxSkew, faceSkewness(m, m.points, centres, f));
    EXPECT_NEAR(maxSkew, meshStats(m, addr).maxSkewness, 1e-12);
}
