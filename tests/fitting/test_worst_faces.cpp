// WorstFaces: lowers the maximum non-orthogonality of a jittered block without raising the
// average or the skewness beyond its bound, leaves an orthogonal mesh and fixed points alone,
// slides boundary points only along the surface, and gives the same points with 1 and 2
// threads, and the same points as the one-at-a-time sweep.
#include <gtest/gtest.h>

#include <random>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/WorstFaces.hpp"

using namespace pm;

namespace
{
WorstFacesOptions lowThreshold()
{
    WorstFacesOptions o;
    o.threshold = 20.0;
    return o;
}

WorstFacesResult run(PolyMesh& m, const std::vector<char>& fixed, const WorstFacesOptions& o,
                     const NearestSurface* surface = nullptr, int nThreads = 2)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, nThreads);
    MeshAddressing addr(m);
    FittingGeometry geom(m, addr);
    const WorstFacesResult r = lowerWorstFaces(m, addr, fixed, o, surface, geom);
    // The geometry was kept up to date with every move.
    const FittingGeometry fresh(m, addr);
    EXPECT_EQ(fresh.faceAreas, geom.faceAreas);
    for (label c = 0; c < m.nCells(); ++c) EXPECT_EQ(fresh.cells[c].centre, geom.cells[c].centre);
    return r;
}
} // namespace

TEST(WorstFaces, LowersMaximumWithoutRaisingAverage)
{
    PolyMesh m = test::jitteredBlock(8, 0.35, 5);
    const MeshStats before = meshStats(m, MeshAddressing(m));
    ASSERT_EQ(before.nInvertedTets, 0);
    ASSERT_GT(before.maxNonOrtho, 30.0); // the jitter really spoils it
    const WorstFacesResult r = run(m, {}, lowThreshold());
    const MeshStats after = meshStats(m, MeshAddressing(m));
    EXPECT_GT(r.nBadFacesBefore, 0);
    EXPECT_GT(r.nMoved, 0);
    EXPECT_NEAR(r.worstBefore, before.maxNonOrtho, 1e-9);
    EXPECT_NEAR(r.worstAfter, after.maxNonOrtho, 1e-9);
    EXPECT_LT(r.nBadFacesAfter, r.nBadFacesBefore);
    EXPECT_EQ(after.nInvertedTets, 0);
    EXPECT_LT(after.maxNonOrtho, before.maxNonOrtho - 5.0);
    EXPECT_LE(after.avgNonOrtho, before.avgNonOrtho);
    EXPECT_LE(after.maxSkewness, std::max(before.maxSkewness, 2.5) + 1e-9);
    std::cout << "non-orthogonality max " << before.maxNonOrtho << " -> " << after.maxNonOrtho
              << ", avg " << before.avgNonOrtho << " -> " << after.avgNonOrtho << "\n";
}

TEST(WorstFaces, OrthogonalMeshStays)
{
    PolyMesh m = test::hexBlock(5, 0.0, 1.0);
    const std::vector<Point> start = m.points;
    const WorstFacesResult r = run(m, {}, lowThreshold());
    EXPECT_EQ(r.nBadFacesBefore, 0);
    EXPECT_EQ(r.nMoved, 0);
    EXPECT_EQ(m.points, start);
}

TEST(WorstFaces, FixedAndBoundaryPointsStay)
{
    PolyMesh m = test::jitteredBlock(6, 0.35, 3);
    const MeshAddressing addr(m);
    std::vector<char> fixed(m.nPoints(), 0);
    for (label p = 0; p < m.nPoints(); p += 3) fixed[p] = 1;
    const std::vector<Point> start = m.points;
    const WorstFacesResult r = run(m, fixed, lowThreshold());
    label nMovedFree = 0;
    for (label p = 0; p < m.nPoints(); ++p)
    {
        if (fixed[p] || addr.isBoundaryPoint[p])
            EXPECT_EQ(m.points[p], start[p]) << p;
        else
            nMovedFree += m.points[p] != start[p];
    }
    EXPECT_GT(nMovedFree, 0);
    EXPECT_GT(r.nMoved, 0);
}

TEST(WorstFaces, SameResultWithOneAndTwoThreads)
{
    PolyMesh a = test::jitteredBlock(8, 0.35, 9);
    PolyMesh b = a;
    const WorstFacesResult ra = run(a, {}, lowThreshold(), nullptr, 1);
    const WorstFacesResult rb = run(b, {}, lowThreshold(), nullptr, 2);
    EXPECT_GT(ra.nMoved, 0);
    EXPECT_EQ(ra.nMoved, rb.nMoved);
    EXPECT_EQ(a.points, b.points);
}

namespace
{
// The block fills the cube surface [-1, 1]^3; the points inside each side are shaken within
// the side (the edges and corners stay), which tilts the faces of the cells along it.
PolyMesh shakenSides(int n)
{
    PolyMesh start = test::hexBlock(n, -1.0, 1.0);
    const double h = 2.0 / n;
    std::mt19937 gen(4);
    std::uniform_real_distribution<double> u(-0.3 * h, 0.3 * h);
    for (Point& x : start.points)
    {
        int nOnSide = 0, axis = -1;
        for (int d = 0; d < 3; ++d)
        {
            if (std::abs(std::abs(x[d]) - 1.0) < 1e-9)
            {
                ++nOnSide;
                axis = d;
            }
        }
        if (nOnSide != 1) continue;
        for (int d = 0; d < 3; ++d)
        {
            if (d != axis) x[d] += u(gen);
        }
    }
    return start;
}

// Worst angle (degrees) over the boundary edges between the line joining the centres of the
// two boundary faces along it and the edge's normal in the surface: the non-orthogonality
// of the side faces of prism layers standing on them.
double worstBoundaryEdge(const PolyMesh& m)
{
    const MeshAddressing addr(m);
    const FittingGeometry geom(m, addr);
    double worst = 0.0;
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f)
    {
        for (label g = f + 1; g < m.nFaces(); ++g)
        {
            std::vector<label> common;
            for (label a : m.face(f))
                for (label b : m.face(g))
                    if (a == b) common.push_back(a);
            if (common.size() != 2) continue;
            const Vector n = (geom.faceAreas[f] + geom.faceAreas[g]).normalized();
            Vector d = geom.faceCentre(g) - geom.faceCentre(f);
            d -= d.dot(n) * n;
            const Vector side = (m.points[common[1]] - m.points[common[0]]).cross(n);
            const double c = std::abs(d.normalized().dot(side.normalized()));
            worst = std::max(worst, std::acos(std::min(c, 1.0)) * 180.0 / pi);
        }
    }
    return worst;
}
} // namespace

TEST(WorstFaces, BoundaryPointsSlideOnTheSurface)
{
    const int n = 6;
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    const PolyMesh start = shakenSides(n);
    auto runWith = [&](bool slide, std::vector<Point>& points)
    {
        PolyMesh m = start;
        WorstFacesOptions o;
        o.threshold = 10.0;
        o.slideBoundary = slide;
        run(m, {}, o, &nearest);
        points = m.points;
        return meshStats(m, MeshAddressing(m)).maxNonOrtho;
    };
    std::vector<Point> fixedSides, slid;
    const double before = meshStats(start, MeshAddressing(start)).maxNonOrtho;
    const double withoutSliding = runWith(false, fixedSides);
    const double withSliding = runWith(true, slid);
    EXPECT_LT(withoutSliding, before);
    EXPECT_LT(withSliding, withoutSliding - 1.0);
    const MeshAddressing addr(start);
    label nSlid = 0;
    for (label p = 0; p < start.nPoints(); ++p)
    {
        if (!addr.isBoundaryPoint[p]) continue;
        EXPECT_EQ(fixedSides[p], start.points[p]) << p;
        // On its own side of the cube still.
        for (int d = 0; d < 3; ++d)
        {
            if (std::abs(std::abs(start.points[p][d]) - 1.0) < 1e-9)
            {
                EXPECT_NEAR(slid[p][d], start.points[p][d], 1e-12) << p;
            }
        }
        nSlid += slid[p] != start.points[p];
    }
    EXPECT_GT(nSlid, 0);
    std::cout << "non-orthogonality max " << before << ", " << withoutSliding
              << " with the boundary points held, " << withSliding << " sliding\n";
}

TEST(WorstFaces, BoundaryEdgesHeldWhenTheyCount)
{
    // Layers to come: a regular surface mesh over shaken cells. Sliding the boundary points
    // lowers the cells' worst faces but turns the boundary edges; with the edges counted, the
    // worst edge around a sliding point may get worse only up to the allowed 5 degrees, so
    // neither may the worst of the mesh.
    const int n = 6;
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    PolyMesh start = test::hexBlock(n, -1.0, 1.0);
    test::perturbInterior(start, MeshAddressing(start).isBoundaryPoint, 0.35 * 2.0 / n, 8);
    const double before = worstBoundaryEdge(start);
    ASSERT_LT(before, 1e-6);
    auto runWith = [&](double edgeWeight, label& nSlid)
    {
        PolyMesh m = start;
        WorstFacesOptions o;
        o.threshold = 10.0;
        o.slideBoundary = true;
        o.boundaryEdgeWeight = edgeWeight;
        o.allowedEdgeAngle = 5.0;
        run(m, {}, o, &nearest);
        const MeshAddressing addr(m);
        nSlid = 0;
        for (label p = 0; p < m.nPoints(); ++p)
            nSlid += addr.isBoundaryPoint[p] && m.points[p] != start.points[p];
        return worstBoundaryEdge(m);
    };
    label nSlidFree = 0, nSlidHeld = 0;
    const double free = runWith(0.0, nSlidFree);
    const double held = runWith(0.5, nSlidHeld);
    EXPECT_GT(nSlidFree, 0);
    EXPECT_GT(nSlidHeld, 0);
    EXPECT_LE(held, 5.0 + 1e-9);
    EXPECT_GT(free, 5.0);
    std::cout << "worst boundary edge " << free << " without the edges, " << held << " with them ("
              << nSlidFree << ", " << nSlidHeld << " points slid)\n";
}

TEST(WorstFaces, PointsRunAtOnceGiveTheSerialSweep)
{
    // The points whose figures cannot touch each other's run at once: the moves must be
    // those of the one-at-a-time sweep, bit for bit, inside (a jittered block) and with
    // sliding boundary points whose boundary edges count (their reads reach the boundary
    // faces beyond their cells).
    auto compare = [](const PolyMesh& start, WorstFacesOptions o, const NearestSurface* surface)
    {
        PolyMesh serial = start, levelled = start;
        o.oneAtATime = true;
        const WorstFacesResult rs = run(serial, {}, o, surface, 2);
        o.oneAtATime = false;
        const WorstFacesResult rl = run(levelled, {}, o, surface, 2);
        EXPECT_GT(rs.nMoved, 0);
        EXPECT_EQ(rs.nMoved, rl.nMoved);
        EXPECT_EQ(rs.nAverageMoved, rl.nAverageMoved);
        EXPECT_EQ(serial.points, levelled.points);
        return rs.nAverageMoved;
    };
    compare(test::jitteredBlock(8, 0.35, 9), lowThreshold(), nullptr);
    const int n = 6;
    const TriSurface box = test::boxSurface(n, 1.0, false);
    const BruteForceNearest nearest(box);
    PolyMesh start = shakenSides(n);
    test::perturbInterior(start, MeshAddressing(start).isBoundaryPoint, 0.3 * 2.0 / n, 3);
    WorstFacesOptions o;
    o.threshold = 10.0;
    o.slideBoundary = true;
    o.boundaryEdgeWeight = 0.5;
    EXPECT_GT(compare(start, o, &nearest), 0);
}
