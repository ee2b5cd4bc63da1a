#include <gtest/gtest.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/QualityGuard.hpp"
#include "fitting/SafeMove.hpp"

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

// The journal (sparse) reference gives the same mesh, bit for bit, as a full copy of the
// points at the start: moves recorded through moveSafely, a bad point among them.
TEST(QualityGuard, JournalReferenceMatchesFullCopy)
{
    PolyMesh m = test::hexBlock(5, 0.0, 1.0);
    const MeshAddressing addr(m);
    test::perturbInterior(m, addr.isBoundaryPoint, 0.03, 3);
    const std::vector<Point> start = m.points;
    std::vector<label> movers;
    std::vector<Point> trial;
    for (label q = 0; q < m.nPoints(); ++q)
    {
        if ((m.points[q] - Point(0.4, 0.4, 0.4)).norm() < 0.25 && !addr.isBoundaryPoint[q])
        {
            movers.push_back(q);
            trial.push_back(m.points[q] + Point(0.16, 0.15, 0.0));
        }
    }
    ASSERT_GT(movers.size(), 1u);
    QualityGuardOptions opt;
    opt.maxSkewness = 0.3;
    opt.maxNonOrtho = 20.0;
    SafeMoveOptions safe;
    safe.minTetQuality = 0.0;

    PolyMesh dense = m;
    FittingGeometry geomDense(dense, addr);
    std::vector<Point> trialDense = trial;
    moveSafely(dense, addr, movers, trialDense, safe, geomDense);
    const QualityGuardResult rd = guardQuality(dense, addr, start, opt, geomDense);

    FittingGeometry geom(m, addr);
    PointJournal journal(m.nPoints());
    QualityGuardResult rs;
    {
        const JournalScope recording(geom, journal);
        moveSafely(m, addr, movers, trial, safe, geom);
        EXPECT_EQ(journal.points.size(), movers.size());
        rs = guardQuality(m, addr, journal, opt, geom);
    }
    EXPECT_GT(rd.nBadFacesBefore, 0);
    EXPECT_GT(rd.nBlendedPoints, 0);
    EXPECT_EQ(rs.nBadFacesBefore, rd.nBadFacesBefore);
    EXPECT_EQ(rs.nBadFacesAfter, rd.nBadFacesAfter);
    EXPECT_EQ(rs.nBlendedPoints, rd.nBlendedPoints);
    EXPECT_EQ(m.points, dense.points);
}

// A guard over a few points of a larger mesh keeps its sets as sorted lists (no array of
// the mesh's size): the journal and the full-copy references still give the same mesh,
// and the faces the moves pushed past the bound are brought back within it.
TEST(QualityGuard, SmallRegionOfALargeMeshMatchesFullCopy)
{
    const int n = 24;
    PolyMesh m = test::hexBlock(n, 0.0, 1.0);
    const MeshAddressing addr(m);
    test::perturbInterior(m, addr.isBoundaryPoint, 0.03 * 5.0 / n, 3);
    const std::vector<Point> start = m.points;
    const double h = 1.0 / n;
    std::vector<label> movers;
    std::vector<Point> trial;
    for (label q = 0; q < m.nPoints(); ++q)
    {
        if ((m.points[q] - Point(0.4, 0.4, 0.4)).norm() < 1.25 * h && !addr.isBoundaryPoint[q])
        {
            movers.push_back(q);
            trial.push_back(m.points[q] + h * Point(0.8, 0.75, 0.0));
        }
    }
    ASSERT_GT(movers.size(), 1u);
    // Few enough for the sparse sets: the cells of the moved points are a small part.
    ASSERT_LT(16 * 8 * movers.size(), std::size_t(m.nCells()));
    QualityGuardOptions opt;
    opt.maxSkewness = 0.3;
    opt.maxNonOrtho = 20.0;
    SafeMoveOptions safe;
    safe.minTetQuality = 0.0;

    PolyMesh dense = m;
    FittingGeometry geomDense(dense, addr);
    std::vector<Point> trialDense = trial;
    moveSafely(dense, addr, movers, trialDense, safe, geomDense);
    const QualityGuardResult rd = guardQuality(dense, addr, start, opt, geomDense);

    FittingGeometry geom(m, addr);
    PointJournal journal(m.nPoints());
    QualityGuardResult rs;
    {
        const JournalScope recording(geom, journal);
        moveSafely(m, addr, movers, trial, safe, geom);
        rs = guardQuality(m, addr, journal, opt, geom);
    }
    EXPECT_GT(rd.nBadFacesBefore, 0);
    EXPECT_GT(rd.nBlendedPoints, 0);
    EXPECT_EQ(rd.nBadFacesAfter, 0);
    EXPECT_EQ(rs.nBadFacesBefore, rd.nBadFacesBefore);
    EXPECT_EQ(rs.nBadFacesAfter, rd.nBadFacesAfter);
    EXPECT_EQ(rs.nBlendedPoints, rd.nBlendedPoints);
    EXPECT_EQ(m.points, dense.points);
    // The geometry kept up to date is the one a fresh build gives.
    const FittingGeometry fresh(m, addr);
    EXPECT_EQ(geom.faceCentres, fresh.faceCentres);
    EXPECT_EQ(geom.faceAreas, fresh.faceAreas);
    // A second guard finds nothing left to do.
    const QualityGuardResult again = guardQuality(m, addr, start, opt, geom);
    EXPECT_EQ(again.nBadFacesBefore, 0);
}

// The journal guard swaps the start positions into the mesh for a while: on return the
// journal holds them again, so a second guard over it gives the same answer.
TEST(QualityGuard, JournalIsUnchangedByTheGuard)
{
    PolyMesh m = test::hexBlock(5, 0.0, 1.0);
    const MeshAddressing addr(m);
    std::vector<label> movers;
    std::vector<Point> trial;
    for (label q = 0; q < m.nPoints(); ++q)
    {
        if ((m.points[q] - Point(0.4, 0.4, 0.4)).norm() < 0.25 && !addr.isBoundaryPoint[q])
        {
            movers.push_back(q);
            trial.push_back(m.points[q] + Point(0.16, 0.15, 0.0));
        }
    }
    ASSERT_GT(movers.size(), 1u);
    QualityGuardOptions opt;
    opt.maxSkewness = 0.3;
    opt.maxNonOrtho = 20.0;
    SafeMoveOptions safe;
    safe.minTetQuality = 0.0;
    FittingGeometry geom(m, addr);
    PointJournal journal(m.nPoints());
    {
        const JournalScope recording(geom, journal);
        moveSafely(m, addr, movers, trial, safe, geom);
    }
    const std::vector<label> points = journal.points;
    const std::vector<Point> start = journal.start;
    const QualityGuardResult r = guardQuality(m, addr, journal, opt, geom);
    EXPECT_GT(r.nBadFacesBefore, 0);
    EXPECT_EQ(journal.points, points);
    EXPECT_EQ(journal.start, start);
}

// moveSafelyInPlace takes the trial positions and gives back the old ones in the same
// array; the mesh it leaves is the one moveSafely leaves, bit for bit.
TEST(SafeMove, InPlaceMatchesTheListForm)
{
    PolyMesh m = test::hexBlock(5, 0.0, 1.0);
    const MeshAddressing addr(m);
    std::vector<label> movers;
    std::vector<Point> trial;
    for (label q = 0; q < m.nPoints(); ++q)
    {
        if (addr.isBoundaryPoint[q]) continue;
        movers.push_back(q);
        // Large enough that some cells fold and some moves are halved or reverted.
        trial.push_back(m.points[q] + Point(0.3 * ((q % 3) - 1), 0.2 * ((q % 5) - 2), 0.1));
    }
    const std::vector<Point> start = m.points;
    PolyMesh listMesh = m;
    FittingGeometry listGeom(listMesh, addr);
    std::vector<Point> listTrial = trial;
    std::vector<Point> listBefore;
    const SafeMoveResult rl =
        moveSafely(listMesh, addr, movers, listTrial, {}, listGeom, nullptr, &listBefore);
    FittingGeometry geom(m, addr);
    std::vector<Point> positions = trial;
    const SafeMoveResult ri = moveSafelyInPlace(m, addr, movers, positions, {}, geom);
    EXPECT_GT(rl.nPartial + rl.nReverted, 0);
    EXPECT_EQ(ri.nFull, rl.nFull);
    EXPECT_EQ(ri.nPartial, rl.nPartial);
    EXPECT_EQ(ri.nReverted, rl.nReverted);
    EXPECT_EQ(m.points, listMesh.points);
    EXPECT_EQ(positions, listBefore);
    for (std::size_t k = 0; k < movers.size(); ++k) EXPECT_EQ(positions[k], start[movers[k]]);
    EXPECT_EQ(geom.faceCentres, listGeom.faceCentres);
}
