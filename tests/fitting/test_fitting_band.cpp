#include <gtest/gtest.h>

#include <iomanip>

#include <tbb/global_control.h>

#include "TestMeshes.hpp"
#include "fitting/BoundaryFitter.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/FittingBand.hpp"

using namespace pm;

namespace
{
// Breadth-first edge distance from the boundary points, serial, from a point-point table.
std::vector<int> referenceDistance(const PolyMesh& m)
{
    std::vector<std::vector<label>> nbr(m.nPoints());
    for (label f = 0; f < m.nFaces(); ++f)
    {
        const auto fv = m.face(f);
        for (std::size_t i = 0; i < fv.size(); ++i)
        {
            const label a = fv[i], b = fv[(i + 1) % fv.size()];
            nbr[a].push_back(b);
            nbr[b].push_back(a);
        }
    }
    std::vector<int> d(m.nPoints(), -1);
    std::vector<label> front;
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f)
        for (label v : m.face(f))
            if (d[v] < 0) d[v] = 0, front.push_back(v);
    for (int layer = 1; !front.empty(); ++layer)
    {
        std::vector<label> next;
        for (label p : front)
            for (label q : nbr[p])
                if (d[q] < 0) d[q] = layer, next.push_back(q);
        front.swap(next);
    }
    return d;
}

// Sum of the outward face area vectors of every cell (zero for a closed cell).
double worstOpenCell(const PolyMesh& m)
{
    std::vector<Vector> sum(m.nCells(), Vector::Zero());
    for (label f = 0; f < m.nFaces(); ++f)
    {
        Point c;
        Vector a;
        faceCentreAndArea(m.points, m.face(f), c, a);
        sum[m.owner[f]] += a;
        if (f < m.nInternalFaces()) sum[m.neighbour[f]] -= a;
    }
    double worst = 0.0;
    for (const Vector& s : sum) worst = std::max(worst, s.norm());
    return worst;
}

PolyMesh rotatedBlock(int n)
{
    PolyMesh m = test::hexBlock(n, -1.05, 1.05);
    const Eigen::Matrix3d rot =
        (Eigen::AngleAxisd(0.15, Vector::UnitZ()) * Eigen::AngleAxisd(0.1, Vector::UnitX()))
            .toRotationMatrix();
    for (Point& p : m.points) p = rot * p;
    return m;
}
} // namespace

TEST(FittingBand, EdgeDistanceIsTheBreadthFirstDistanceWhateverTheThreads)
{
    const PolyMesh m = test::hexBlock(13, 0.0, 1.0);
    const std::vector<int> ref = referenceDistance(m);
    for (int threads : {1, 2})
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        const std::vector<unsigned char> d = boundaryEdgeDistance(m, 250);
        ASSERT_EQ(d.size(), ref.size());
        for (label p = 0; p < m.nPoints(); ++p) ASSERT_EQ(int(d[p]), ref[p]) << "point " << p;
        // The cap holds deeper points at the cap.
        const std::vector<unsigned char> capped = boundaryEdgeDistance(m, 3);
        for (label p = 0; p < m.nPoints(); ++p) ASSERT_EQ(int(capped[p]), std::min(ref[p], 3));
    }
}

TEST(FittingBand, HoldsTheCellsOfMovablePointsAndOneRingAroundThem)
{
    const PolyMesh m = test::hexBlock(16, 0.0, 1.0);
    const int depth = 3;
    const std::optional<FittingBand> band = fittingBand(m, depth);
    ASSERT_TRUE(band);
    const std::vector<int> d = referenceDistance(m);
    const PolyMesh& b = band->mesh;

    // Cells: those with a point within depth, and their face neighbours.
    std::vector<char> inner(m.nCells(), 0), expected(m.nCells(), 0);
    for (label f = 0; f < m.nFaces(); ++f)
    {
        for (label v : m.face(f))
        {
            if (d[v] > depth) continue;
            inner[m.owner[f]] = 1;
            if (f < m.nInternalFaces()) inner[m.neighbour[f]] = 1;
        }
    }
    for (label c = 0; c < m.nCells(); ++c) expected[c] = inner[c];
    for (label f = 0; f < m.nInternalFaces(); ++f)
    {
        if (inner[m.owner[f]] || inner[m.neighbour[f]])
            expected[m.owner[f]] = expected[m.neighbour[f]] = 1;
    }
    std::vector<label> expectedCells;
    for (label c = 0; c < m.nCells(); ++c)
        if (expected[c]) expectedCells.push_back(c);
    EXPECT_EQ(band->fullCell, expectedCells);
    EXPECT_LT(b.nCells(), m.nCells());
    EXPECT_EQ(b.nCells(), static_cast<label>(expectedCells.size()));

    // Points: frozen exactly beyond depth; every point of a closing face frozen.
    ASSERT_EQ(band->frozen.size(), band->fullPoint.size());
    label nMovable = 0;
    for (std::size_t i = 0; i < band->fullPoint.size(); ++i)
    {
        EXPECT_EQ(b.points[i], m.points[band->fullPoint[i]]);
        EXPECT_EQ(band->frozen[i] != 0, d[band->fullPoint[i]] > depth);
        nMovable += !band->frozen[i];
    }
    EXPECT_EQ(band->nMovablePoints, nMovable);
    for (label f = band->boundaryEnd; f < b.nFaces(); ++f)
        for (label v : b.face(f)) EXPECT_TRUE(band->frozen[v]) << "band face " << f;

    // The real boundary first (same patches, same size), then the closing patch; every
    // band cell closed, so the closing faces point out of the band.
    EXPECT_EQ(band->boundaryEnd - b.nInternalFaces(), m.nBoundaryFaces());
    ASSERT_EQ(b.patches.size(), m.patches.size() + 1);
    EXPECT_EQ(b.patches[0].start, b.nInternalFaces());
    EXPECT_EQ(b.patches[0].size, m.patches[0].size);
    EXPECT_EQ(b.patches.back().name, FittingBand::bandPatchName);
    EXPECT_EQ(b.patches.back().start, band->boundaryEnd);
    EXPECT_EQ(b.patches.back().start + b.patches.back().size, b.nFaces());
    EXPECT_LT(worstOpenCell(b), 1e-12);
    for (label f = 0; f < b.nInternalFaces(); ++f) EXPECT_LT(b.owner[f], b.neighbour[f]);

    // The full mesh can give up the band's faces while the band is fitted, and get them back.
    {
        PolyMesh split = m;
        FittingBand released = *band;
        released.releaseFaces(split);
        EXPECT_LT(split.faceVertices.size(), m.faceVertices.size());
        EXPECT_LT(split.owner.size(), m.owner.size());
        EXPECT_LT(split.neighbour.size(), m.neighbour.size());
        EXPECT_EQ(split.owner.size(), split.neighbour.size()); // internal faces outside only
        released.restoreFaces(split);
        EXPECT_EQ(split.faceOffsets, m.faceOffsets);
        EXPECT_EQ(split.faceVertices, m.faceVertices);
        EXPECT_EQ(split.owner, m.owner);
        EXPECT_EQ(split.neighbour, m.neighbour);
    }

    // The full mesh gives up the band's points while the band is fitted; putting them back
    // puts moved points where the band has them and the others where they were.
    PolyMesh full = m;
    FittingBand moved = *band;
    moved.releasePoints(full);
    EXPECT_EQ(full.points.size(), m.points.size() - moved.fullPoint.size());
    for (std::size_t i = 0; i < moved.fullPoint.size(); ++i)
        if (!moved.frozen[i]) moved.mesh.points[i] += Vector(0.001, 0.0, 0.0);
    moved.restorePoints(full);
    ASSERT_EQ(full.points.size(), m.points.size());
    for (label p = 0; p < m.nPoints(); ++p)
    {
        const bool shifted = d[p] <= depth;
        EXPECT_EQ(full.points[p],
                  shifted ? Point(m.points[p] + Vector(0.001, 0.0, 0.0)) : m.points[p]);
    }
}

TEST(FittingBand, NoBandWhenItWouldHoldEveryCell)
{
    const PolyMesh m = test::hexBlock(6, 0.0, 1.0);
    EXPECT_FALSE(fittingBand(m, 5));
    EXPECT_THROW(fittingBand(m, 0), std::invalid_argument);
}

// Where the lattice beyond the band is not orthogonal (here sheared), the orthogonaliser of
// a whole-mesh fit would work there: no band.
TEST(FittingBand, NoBandWhereTheCellsBeyondAreNotOrthogonal)
{
    const PolyMesh cubes = test::hexBlock(16, 0.0, 1.0);
    double beyond = -1.0;
    EXPECT_TRUE(fittingBand(cubes, 3, 1.0, &beyond));
    EXPECT_LT(beyond, 1e-6);

    PolyMesh sheared = cubes;
    for (Point& p : sheared.points) p.x() += 0.2 * p.y();
    const std::vector<unsigned char> d = boundaryEdgeDistance(sheared, 250);
    const double angle = nonOrthogonalityBeyond(sheared, d, 3);
    EXPECT_NEAR(angle, std::atan(0.2) * 180.0 / pi, 1e-6);
    EXPECT_FALSE(fittingBand(sheared, 3, 1.0, &beyond));
    EXPECT_DOUBLE_EQ(beyond, angle);
    EXPECT_TRUE(fittingBand(sheared, 3, 15.0));
}

TEST(FittingBand, MessagesNameTheFullMeshPointsAndCells)
{
    const PolyMesh m = test::hexBlock(16, 0.0, 1.0);
    const std::optional<FittingBand> band = fittingBand(m, 2);
    ASSERT_TRUE(band);
    const label p = 7, c = 5;
    const std::string line = "point " + std::to_string(p) + " at (0 0 0) released: cell " +
                             std::to_string(c) + " stays inverted; checkpoint 3";
    EXPECT_EQ(band->fullNumbers(line),
              "point " + std::to_string(band->fullPoint[p]) + " at (0 0 0) released: cell " +
                  std::to_string(band->fullCell[c]) + " stays inverted; checkpoint 3");
}

// Packed into bits for the fitting, the point map names the same points and comes back as it was.
TEST(FittingBand, PackedPointMapNamesTheSamePoints)
{
    const PolyMesh m = test::hexBlock(16, 0.0, 1.0);
    std::optional<FittingBand> band = fittingBand(m, 2);
    ASSERT_TRUE(band);
    const std::vector<label> map = band->fullPoint;
    ASSERT_GT(map.size(), std::size_t(200));
    band->packPointMap();
    EXPECT_TRUE(band->fullPoint.empty());
    for (label p : {label(0), label(1), label(63), label(64), label(199), label(map.size() - 1)})
    {
        EXPECT_EQ(band->fullNumbers("point " + std::to_string(p)),
                  "point " + std::to_string(map[p]));
    }
    const label past = static_cast<label>(map.size());
    EXPECT_EQ(band->fullNumbers("point " + std::to_string(past)), "point " + std::to_string(past));
    band->unpackPointMap();
    EXPECT_EQ(band->fullPoint, map);
}

// Fitting on a band: the points beyond it stay, the fit is valid and on the surface, and the
// caller's template journal holds every moved point by its full-mesh number.
TEST(FittingBand, FitOnABandMovesOnlyTheBand)
{
    const PolyMesh start = rotatedBlock(20);
    const TriSurface box = test::boxSurface(4, 1.0, false);
    BruteForceNearest nearest(box);
    const int depth = 4;
    const std::vector<unsigned char> d = boundaryEdgeDistance(start, 250);

    BoundaryFitterOptions options;
    PolyMesh noBand = start;
    options.bandDepth = 0;
    const BoundaryFitterResult rn = fitBoundary(noBand, nearest, options);

    PolyMesh m = start;
    PointJournal journal(m.nPoints());
    options.bandDepth = depth;
    options.templateJournal = &journal;
    const BoundaryFitterResult r = fitBoundary(m, nearest, options);
    EXPECT_LT(r.nBandCells, m.nCells());
    label nMoved = 0;
    for (label p = 0; p < m.nPoints(); ++p)
    {
        if (d[p] > depth)
        {
            EXPECT_EQ(m.points[p], start.points[p]) << "point " << p;
        }
        nMoved += !(m.points[p] == start.points[p]);
    }
    EXPECT_GT(nMoved, 0);
    // As close to the surface as the fit of the whole mesh (this block does not reach the
    // sharp box everywhere either way). The band numbers its points and cells its own way, so
    // its sweeps and sums go in another order: the same farthest point came out 2e-8 of its
    // size apart (0.51398224 against 0.51398223), so the two are compared to 1e-6, not to the
    // bit.
    EXPECT_LE(r.distance.maxRelativeDistance,
              std::max(rn.distance.maxRelativeDistance, fidelityTolerance) + 1e-6)
        << std::setprecision(17) << r.distance.maxRelativeDistance << " "
        << rn.distance.maxRelativeDistance;
    EXPECT_LE(r.distance.nAboveTolerance, rn.distance.nAboveTolerance);

    const MeshAddressing addr(m);
    const MeshStats st = meshStats(m, addr);
    EXPECT_EQ(st.nInvertedTets, 0);
    EXPECT_LE(st.maxNonOrtho, options.guard.maxNonOrtho + 1e-9);
    EXPECT_LE(st.maxSkewness, options.guard.maxSkewness + 1e-9);

    PolyMesh back = m;
    journal.restore(back.points);
    EXPECT_EQ(back.points, start.points);

    // With the band as deep as the block, the whole mesh is fitted, as without a band.
    PolyMesh whole = start;
    options.templateJournal = nullptr;
    options.bandDepth = 30;
    const BoundaryFitterResult rw = fitBoundary(whole, nearest, options);
    EXPECT_EQ(rw.nBandCells, whole.nCells());
    EXPECT_EQ(whole.points, noBand.points);
    // Without the band, points deeper than depth do move: the band is what held them.
    label nDeepMoved = 0;
    for (label p = 0; p < start.nPoints(); ++p)
        nDeepMoved += d[p] > depth && !(noBand.points[p] == start.points[p]);
    EXPECT_GT(nDeepMoved, 0);
}
