#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "MeshChecks.hpp"
#include "TetFixtures.hpp"
#include "core/Error.hpp"
#include "dual/PolyDual.hpp"

using namespace pm;
using namespace pm::test;

namespace
{
// Every invariant a valid dual must satisfy, for a domain homeomorphic to a ball.
void expectValid(const PolyMesh& d)
{
    const MeshReport r = checkMesh(d);
    EXPECT_GT(r.nCells, 0);
    EXPECT_LT(r.maxOpenness, 1e-9);
    EXPECT_EQ(r.nOpenCells, 0);
    EXPECT_EQ(r.nNegativeTets, 0);
    EXPECT_EQ(r.nNegativePyramids, 0);
    EXPECT_EQ(r.nUnusedPoints, 0);
    EXPECT_EQ(r.nDuplicateFaces, 0);
    EXPECT_EQ(r.nBadOrder, 0);
    EXPECT_EQ(r.nBadBoundaryEdges, 0);
    EXPECT_EQ(r.eulerBoundary, 2);
    EXPECT_GT(r.minVolume, 0);
    EXPECT_NEAR(r.volume, r.boundaryVolume, 1e-9 * std::abs(r.volume));
    label covered = d.nInternalFaces();
    for (const auto& p : d.patches)
    {
        EXPECT_EQ(p.start, covered);
        covered += p.size;
    }
    EXPECT_EQ(covered, d.nFaces());
    for (label f = d.nInternalFaces(); f + 1 < d.nFaces(); ++f)
    {
        if (d.whichPatch(f) == d.whichPatch(f + 1))
        {
            EXPECT_LE(d.owner[f], d.owner[f + 1]);
        }
    }
}

bool onBox(const Point& p, double L)
{
    for (int k = 0; k < 3; ++k)
    {
        if (std::abs(p[k]) < 1e-12 || std::abs(p[k] - L) < 1e-12) return true;
    }
    return false;
}

// Cell index of each tet-mesh vertex (-1 for boundary vertices), as the dual numbers them.
std::vector<label> cellOfVertex(const Tets& t, double L)
{
    std::vector<label> cell(t.points.size(), -1);
    label n = 0;
    for (std::size_t v = 0; v < t.points.size(); ++v)
    {
        if (!onBox(t.points[v], L)) cell[v] = n++;
    }
    return cell;
}

struct CellShape
{
    label quads = 0, hexagons = 0, other = 0;
};

std::vector<CellShape> cellShapes(const PolyMesh& d)
{
    std::vector<CellShape> s(d.nCells());
    for (label f = 0; f < d.nFaces(); ++f)
    {
        const label n = d.faceSize(f);
        const label cells[2] = {d.owner[f], f < d.nInternalFaces() ? d.neighbour[f] : -1};
        for (label c : cells)
        {
            if (c < 0) continue;
            if (n == 4)
                ++s[c].quads;
            else if (n == 6)
                ++s[c].hexagons;
            else
                ++s[c].other;
        }
    }
    return s;
}
} // namespace

TEST(PolyDual, BccInteriorCellsAreTruncatedOctahedra)
{
    const int n = 6;
    const Tets t = bccBlock(n);
    const PolyMesh tetMesh = toTetPolyMesh(t);
    PolyDualStats stats;
    const PolyMesh d = polyDual(tetMeshFromPolyMesh(tetMesh), {}, &stats);
    expectValid(d);
    // Internal vertices: interior corners (n-1)^3 and all centres n^3.
    EXPECT_EQ(d.nCells(), (n - 1) * (n - 1) * (n - 1) + n * n * n);
    EXPECT_EQ(stats.nInternalVertices, d.nCells());

    const auto cell = cellOfVertex(t, n);
    const auto shapes = cellShapes(d);
    const MeshReport r = checkMesh(d);
    label checked = 0;
    for (std::size_t v = 0; v < t.points.size(); ++v)
    {
        const Point& p = t.points[v];
        // Corners off the box and centres of cubes with no boundary face: every tet
        // around them is a BCC tet.
        if ((p.array() < 0.9).any() || (p.array() > n - 0.9).any()) continue;
        const label c = cell[v];
        ASSERT_GE(c, 0);
        EXPECT_EQ(shapes[c].quads, 6) << "cell " << c;
        EXPECT_EQ(shapes[c].hexagons, 8) << "cell " << c;
        EXPECT_EQ(shapes[c].other, 0) << "cell " << c;
        // Every vertex of a BCC lattice is equivalent: each cell holds h^3 / 2.
        EXPECT_NEAR(r.cellVolume[c], 0.5, 1e-12);
        EXPECT_NEAR((r.cellCentre[c] - p).norm(), 0.0, 1e-12);
        ++checked;
    }
    EXPECT_EQ(checked, (n - 1) * (n - 1) * (n - 1) + (n - 2) * (n - 2) * (n - 2));
}

TEST(PolyDual, KuhnBlockCellsHaveOneFacePerEdge)
{
    const int n = 5;
    const Tets t = kuhnBlock(n, n, n);
    const PolyMesh d = polyDual(tetMeshFromTets(t.points, t.tets));
    expectValid(d);
    EXPECT_EQ(d.nCells(), (n - 1) * (n - 1) * (n - 1));
    const auto cell = cellOfVertex(t, n);
    const MeshReport r = checkMesh(d);
    std::vector<label> faces(d.nCells(), 0);
    for (label f = 0; f < d.nFaces(); ++f)
    {
        ++faces[d.owner[f]];
        if (f < d.nInternalFaces()) ++faces[d.neighbour[f]];
    }
    for (std::size_t v = 0; v < t.points.size(); ++v)
    {
        if (cell[v] < 0) continue;
        // Freudenthal: every vertex has 14 neighbours; interior cells hold h^3.
        EXPECT_EQ(faces[cell[v]], 14);
        const Point& p = t.points[v];
        if ((p.array() >= 2).all() && (p.array() <= n - 2).all())
        {
            EXPECT_NEAR(r.cellVolume[cell[v]], 1.0, 1e-12);
        }
    }
    // The faces of one cell sum to the cell volume; the dual domain is the union of
    // the dual cells, short of the boundary layer of half tets.
    EXPECT_LT(r.volume, double(n * n * n));
}

TEST(PolyDual, JitteredKuhnBlockIsValid)
{
    const Tets t = kuhnBlock(7, 5, 6, 0.1, 0.12, 3);
    const PolyMesh d = polyDual(tetMeshFromPolyMesh(toTetPolyMesh(t)));
    expectValid(d);
    EXPECT_EQ(d.nCells(), 6 * 4 * 5);
}

TEST(PolyDual, PolyMeshAndBareTetsGiveTheSameDual)
{
    const Tets t = kuhnBlock(4, 4, 4, 1.0, 0.1, 11);
    const PolyMesh a = polyDual(tetMeshFromPolyMesh(toTetPolyMesh(t)));
    const PolyMesh b = polyDual(tetMeshFromTets(t.points, t.tets));
    // Same cells, faces and owners; the face loops may start at a different point
    // numbering, so compare the geometry of each face.
    ASSERT_EQ(a.nFaces(), b.nFaces());
    ASSERT_EQ(a.nInternalFaces(), b.nInternalFaces());
    EXPECT_EQ(a.owner, b.owner);
    EXPECT_EQ(a.neighbour, b.neighbour);
    EXPECT_EQ(a.faceOffsets, b.faceOffsets);
    for (label f = 0; f < a.nFaces(); ++f)
    {
        const FaceGeom ga = faceGeom(a, f), gb = faceGeom(b, f);
        EXPECT_NEAR((ga.centre - gb.centre).norm(), 0, 1e-12);
        EXPECT_NEAR((ga.area - gb.area).norm(), 0, 1e-12);
    }
}

TEST(PolyDual, PatchesFollowTheTetMeshBoundary)
{
    const int n = 6;
    const Tets t = kuhnBlock(n, n, n);
    const PolyMesh tetMesh = toTetPolyMesh(t, sidePatches(n), sidePatchNames());
    const PolyMesh d = polyDual(tetMeshFromPolyMesh(tetMesh));
    expectValid(d);
    ASSERT_EQ(d.patches.size(), 6u);
    label checked = 0;
    for (label f = d.nInternalFaces(); f < d.nFaces(); ++f)
    {
        const Point c = faceGeom(d, f).centre;
        // Distance to each side; only faces clearly nearer one side are unambiguous.
        double dist[6] = {c.x(), n - c.x(), c.y(), n - c.y(), c.z(), n - c.z()};
        int best = int(std::min_element(dist, dist + 6) - dist);
        double second = GREAT;
        for (int s = 0; s < 6; ++s)
        {
            if (s != best) second = std::min(second, dist[s]);
        }
        if (second - dist[best] < 0.5) continue;
        EXPECT_EQ(d.whichPatch(f), best) << "face " << f;
        ++checked;
    }
    EXPECT_GT(checked, 100);
    for (const auto& p : d.patches) EXPECT_GT(p.size, 0) << p.name;
}

TEST(PolyDual, PatchesFromACallback)
{
    const int n = 4;
    const Tets t = kuhnBlock(n, n, n);
    PolyDualOptions options;
    options.patchOfFace = [](const Point& c) { return c.z() > 2.0 ? label(1) : label(0); };
    options.patches.resize(3);
    options.patches[0].name = "low";
    options.patches[1].name = "high";
    options.patches[2].name = "unused";
    PolyMesh d = polyDual(tetMeshFromTets(t.points, t.tets), options);
    expectValid(d);
    ASSERT_EQ(d.patches.size(), 3u);
    EXPECT_EQ(d.patches[2].size, 0);
    for (label f = d.nInternalFaces(); f < d.nFaces(); ++f)
    {
        // The callback is given the average of the face's points.
        Point avg = Point::Zero();
        for (label v : d.face(f)) avg += d.points[v];
        avg /= double(d.faceSize(f));
        EXPECT_EQ(d.whichPatch(f), avg.z() > 2.0 ? 1 : 0);
    }
    options.keepEmptyPatches = false;
    d = polyDual(tetMeshFromTets(t.points, t.tets), options);
    EXPECT_EQ(d.patches.size(), 2u);
    options.patchOfFace = [](const Point&) { return label(7); };
    EXPECT_THROW(polyDual(tetMeshFromTets(t.points, t.tets), options), FatalError);
}

TEST(PolyDual, SameResultWithOneAndTwoThreads)
{
    const Tets t = bccBlock(14);
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    PolyMesh a, b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = polyDual(tm);
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        b = polyDual(tm);
    }
    EXPECT_GT(a.nFaces(), 10000);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.faceOffsets, b.faceOffsets);
    EXPECT_EQ(a.faceVertices, b.faceVertices);
    EXPECT_EQ(a.owner, b.owner);
    EXPECT_EQ(a.neighbour, b.neighbour);
}

TEST(PolyDual, RejectsCellsThatAreNotTets)
{
    PolyMesh m = toTetPolyMesh(kuhnBlock(1, 1, 1));
    m.faceVertices.insert(m.faceVertices.begin() + m.faceOffsets[1], m.faceVertices[0]);
    for (std::size_t i = 1; i < m.faceOffsets.size(); ++i) ++m.faceOffsets[i];
    EXPECT_THROW(tetMeshFromPolyMesh(m), FatalError);
}

TEST(PolyDual, Histograms)
{
    const PolyMesh d = polyDual(tetMeshFromTets(bccBlock(4).points, bccBlock(4).tets));
    const auto sizes = faceSizeHistogram(d);
    label total = 0;
    for (label n : sizes) total += n;
    EXPECT_EQ(total, d.nFaces());
    const auto perCell = boundaryFacesPerCellHistogram(d);
    label bfaces = 0;
    for (std::size_t k = 0; k < perCell.size(); ++k) bfaces += label(k) * perCell[k];
    EXPECT_EQ(bfaces, d.nBoundaryFaces());
}
