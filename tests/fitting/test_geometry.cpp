#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/SafeMove.hpp"

using namespace pm;

TEST(CellGeometry, UnitCubeCells)
{
    PolyMesh m = test::hexBlock(3, 0.0, 3.0);
    MeshAddressing addr(m);
    EXPECT_EQ(m.nCells(), 27);
    EXPECT_EQ(addr.boundaryPoints.size(), 64u - 8u); // all but the 2x2x2 interior points
    for (label c = 0; c < m.nCells(); ++c)
    {
        const CellFigures s = cellShape(m, addr, m.points, c);
        EXPECT_NEAR(s.volume, 1.0, 1e-12);
        EXPECT_NEAR(s.tetQuality, 1.0, 1e-12); // 24 equal tets
        const int i = c % 3, j = (c / 3) % 3, k = c / 9;
        EXPECT_NEAR((s.centre - Point(i + 0.5, j + 0.5, k + 0.5)).norm(), 0.0, 1e-12);
    }
    const MeshStats st = meshStats(m, addr);
    EXPECT_NEAR(st.maxNonOrtho, 0.0, 1e-6);
    EXPECT_NEAR(st.maxSkewness, 0.0, 1e-9);
    EXPECT_EQ(st.nInvertedTets, 0);
}

TEST(CellGeometry, InvertedTetsCounted)
{
    PolyMesh m = test::hexBlock(3, 0.0, 3.0);
    MeshAddressing addr(m);
    // Push interior point (1,1,1) through the opposite corner region of cell (0,0,0).
    const label p = 1 + 4 * (1 + 4 * 1);
    ASSERT_FALSE(addr.isBoundaryPoint[p]);
    m.points[p] = Point(-0.2, -0.2, -0.2);
    const MeshStats st = meshStats(m, addr);
    EXPECT_GT(st.nInvertedTets, 0);
    EXPECT_GT(st.nBadCells, 0);
    EXPECT_LT(st.minTetQuality, 0.0);
}

// The geometry kept up to date point move by point move is bit for bit a fresh build, on
// both update paths (a few points moved: by their cells; many: a pass over every face).
TEST(CellGeometry, UpdateEqualsRebuildBitForBit)
{
    PolyMesh m = test::hexBlock(6, 0.0, 1.0);
    MeshAddressing addr(m);
    FittingGeometry geom(m, addr);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-0.02, 0.02);
    std::vector<label> interior;
    for (label p = 0; p < m.nPoints(); ++p)
        if (!addr.isBoundaryPoint[p]) interior.push_back(p);
    for (std::size_t nMoved : {std::size_t(3), interior.size()})
    {
        std::vector<label> moved(interior.begin(), interior.begin() + nMoved);
        for (label p : moved) m.points[p] += Vector(jitter(rng), jitter(rng), jitter(rng));
        geom.update(m, addr, moved);
        const FittingGeometry fresh(m, addr);
        for (label f = 0; f < m.nFaces(); ++f)
        {
            EXPECT_EQ(geom.faceCentres[f], fresh.faceCentres[f]) << "face " << f;
            EXPECT_EQ(geom.faceAreas[f], fresh.faceAreas[f]) << "face " << f;
        }
        for (label c = 0; c < m.nCells(); ++c)
        {
            EXPECT_EQ(geom.cells[c].centre, fresh.cells[c].centre) << "cell " << c;
            EXPECT_EQ(geom.cells[c].volume, fresh.cells[c].volume) << "cell " << c;
            EXPECT_EQ(geom.cells[c].tetQuality, fresh.cells[c].tetQuality) << "cell " << c;
            // And the same as the cell made on its own from the points.
            const CellFigures own = cellShape(m, addr, m.points, c);
            EXPECT_EQ(geom.cells[c].centre, own.centre) << "cell " << c;
            EXPECT_EQ(geom.cells[c].minTetVolume, own.minTetVolume) << "cell " << c;
        }
    }
}

TEST(SafeMove, BacksOffInvertingMove)
{
    PolyMesh m = test::hexBlock(3, 0.0, 3.0);
    MeshAddressing addr(m);
    const label p = 1 + 4 * (1 + 4 * 1);
    const label q = 2 + 4 * (2 + 4 * 2);
    std::vector<Point> trial = m.points;
    trial[p] = Point(-0.5, -0.5, -0.5); // would invert cell (0,0,0)
    trial[q] = Point(2.1, 2.0, 2.0);    // harmless
    const SafeMoveResult r = moveSafely(m, addr, trial);
    EXPECT_EQ(r.nRequested, 2);
    EXPECT_EQ(r.nFull, 1);
    EXPECT_EQ(r.nPartial + r.nReverted, 1);
    EXPECT_EQ(m.points[q], Point(2.1, 2.0, 2.0));
    EXPECT_NE(m.points[p], Point(-0.5, -0.5, -0.5));
    EXPECT_EQ(meshStats(m, addr).nInvertedTets, 0);
}

TEST(NearestSurface, TriangleClosestPointMatchesSampling)
{
    std::mt19937 gen(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 200; ++trial)
    {
        const Point a(u(gen), u(gen), u(gen)), b(u(gen), u(gen), u(gen)), c(u(gen), u(gen), u(gen));
        const Point p(2 * u(gen), 2 * u(gen), 2 * u(gen));
        const Point q = closestPointOnTriangle(p, a, b, c);
        const double d = (q - p).norm();
        // Brute force over barycentric samples: nothing is closer than q.
        double best = GREAT;
        const int n = 60;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j)
            {
                const double s = double(i) / n, t = double(j) / n;
                best = std::min(best, (a + s * (b - a) + t * (c - a) - p).norm());
            }
        EXPECT_LE(d, best + 1e-12);
        EXPECT_GE(d, best - 0.05); // q is on the triangle, near the best sample
    }
}

// Edge neighbours are stored near the boundary only; every row, stored or worked out
// when asked for, is the one a full table of the face edges gives.
TEST(MeshAddressing, PointNeighboursStoredNearTheBoundaryOrComputed)
{
    PolyMesh m = test::hexBlock(10, 0.0, 1.0);
    const MeshAddressing addr(m);
    std::vector<std::vector<label>> full(m.nPoints());
    for (label f = 0; f < m.nFaces(); ++f)
    {
        const auto fv = m.face(f);
        for (std::size_t i = 0; i < fv.size(); ++i)
        {
            const label a = fv[i], b = fv[(i + 1) % fv.size()];
            full[a].push_back(b);
            full[b].push_back(a);
        }
    }
    // Points 4 or more edges from the boundary (indices 4..6 in each direction) have
    // no stored row.
    EXPECT_EQ(addr.pointPoints.near.rows.size(), std::size_t(11 * 11 * 11 - 3 * 3 * 3));
    for (label p = 0; p < m.nPoints(); ++p)
    {
        std::sort(full[p].begin(), full[p].end());
        full[p].erase(std::unique(full[p].begin(), full[p].end()), full[p].end());
        const auto row = addr.pointPoints[p];
        EXPECT_EQ(std::vector<label>(row.begin(), row.end()), full[p]) << "point " << p;
    }
}

// Rows set aside are worked out when asked for, and come back as they were stored (more rows
// than one block of the rebuild, so the blocks' copies meet).
TEST(MeshAddressing, NearRowsSetAsideComeBackTheSame)
{
    const PolyMesh m = test::hexBlock(18, 0.0, 1.0);
    MeshAddressing addr(m);
    const SparseCsrList stored = addr.pointPoints.near;
    ASSERT_GT(stored.rows.size(), std::size_t(4096));
    addr.restoreNearRows(); // nothing set aside: the rows stay
    EXPECT_EQ(addr.pointPoints.near.byRow.list, stored.byRow.list);
    addr.setNearRowsAside();
    EXPECT_TRUE(addr.pointPoints.near.rows.empty());
    EXPECT_TRUE(addr.pointPoints.near.byRow.list.empty());
    for (std::size_t s = 0; s < stored.rows.size(); s += 97)
    {
        const auto row = addr.pointPoints[stored.rows[s]];
        const auto want = stored.byRow[static_cast<label>(s)];
        EXPECT_EQ(std::vector<label>(row.begin(), row.end()),
                  std::vector<label>(want.begin(), want.end()));
    }
    addr.restoreNearRows();
    EXPECT_EQ(addr.pointPoints.near.rows, stored.rows);
    EXPECT_EQ(addr.pointPoints.near.byRow.offsets, stored.byRow.offsets);
    EXPECT_EQ(addr.pointPoints.near.byRow.list, stored.byRow.list);
}

// A journal never holds a point twice: room for every point is taken at once, so the
// entries are never copied as it fills (the old and new buffer at once were a peak).
TEST(PointJournal, FillsWithoutMovingItsEntries)
{
    const label n = 1000;
    PointJournal j(n);
    const Point* start = j.start.data();
    const label* points = j.points.data();
    for (label p = n - 1; p >= 0; --p)
    {
        j.record(p, Point(p, 0.0, 0.0));
        j.record(p, Point(-1.0, 0.0, 0.0)); // the first position stays
    }
    ASSERT_EQ(j.points.size(), std::size_t(n));
    EXPECT_EQ(j.start.data(), start);
    EXPECT_EQ(j.points.data(), points);
    EXPECT_EQ(j.points.front(), n - 1);
    EXPECT_EQ(j.start.front(), Point(n - 1, 0.0, 0.0));
    std::vector<Point> positions(n, Point::Zero());
    j.restore(positions);
    for (label p = 0; p < n; ++p) EXPECT_EQ(positions[p], Point(p, 0.0, 0.0));
}
