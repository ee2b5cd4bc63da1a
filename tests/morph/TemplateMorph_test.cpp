// dualAndMorph and peelUnmorphableCells: every boundary cell ends with exactly one
// boundary face, on blocks, stair-stepped blocks and jittered meshes; the peels are few
// and only where the boundary of a cell cannot be one face; 1 and 2 threads agree.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <vector>

#include "../dual/MeshChecks.hpp"
#include "../dual/TetFixtures.hpp"
#include "core/Error.hpp"
#include "dual/PolyDual.hpp"
#include "morph/TemplateMorph.hpp"

using namespace pm;
using namespace pm::test;

namespace
{
std::vector<label> boundaryFacesPerCell(const PolyMesh& m)
{
    std::vector<label> n(m.nCells(), 0);
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f) ++n[m.owner[f]];
    return n;
}

void expectValidWithOneBoundaryFacePerCell(const PolyMesh& m)
{
    const MeshReport r = checkMesh(m);
    EXPECT_GT(r.nCells, 0);
    EXPECT_EQ(r.nOpenCells, 0);
    EXPECT_LT(r.maxOpenness, 1e-9);
    EXPECT_EQ(r.nNegativeTets, 0);
    EXPECT_EQ(r.nNegativePyramids, 0);
    EXPECT_EQ(r.nUnusedPoints, 0);
    EXPECT_EQ(r.nBadOrder, 0);
    EXPECT_EQ(r.nBadBoundaryEdges, 0);
    EXPECT_GT(r.minVolume, 0);
    label boundaryCells = 0;
    for (label n : boundaryFacesPerCell(m))
    {
        EXPECT_LE(n, 1);
        boundaryCells += n > 0;
    }
    EXPECT_EQ(boundaryCells, m.nBoundaryFaces());
}

// Tets of t whose centroid fails keep() are dropped (a stair-stepped domain).
Tets carve(const Tets& t, const std::function<bool(const Point&)>& keep)
{
    Tets out;
    out.points = t.points;
    for (const auto& tet : t.tets)
    {
        const Point c =
            0.25 * (t.points[tet[0]] + t.points[tet[1]] + t.points[tet[2]] + t.points[tet[3]]);
        if (keep(c)) out.tets.push_back(tet);
    }
    return out;
}

// The L-shaped block with a slot (concave edge along z): its peels leave a few pits.
Tets slottedBlock()
{
    return carve(bccBlock(14),
                 [](const Point& c)
                 {
                     const bool notch = c.x() > 9 && c.y() > 9;
                     const bool slot = c.x() > 5 && c.x() < 7 && c.z() > 8;
                     return !notch && !slot;
                 });
}
} // namespace

TEST(TemplateMorph, BccBlockEdgesAreChamferedAndEveryCellHasOneBoundaryFace)
{
    const int n = 6;
    const Tets t = bccBlock(n);
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    const PolyMesh plain = polyDual(tm);
    TemplateMorphStats stats;
    const PolyMesh m = dualAndMorph(tm, {}, {}, &stats);
    expectValidWithOneBoundaryFacePerCell(m);
    EXPECT_EQ(stats.nMultiFaceCells, 0);
    EXPECT_EQ(stats.morph.nSplitBack, 0);
    EXPECT_EQ(stats.morph.nStillBad, 0);
    // The plain morph leaves the cells diagonally inside each box edge with 2 or 3
    // faces; peeling the corner cells of the 12 edges joins them. Nothing else goes.
    EXPECT_GT(stats.links.nPeeled, 0);
    EXPECT_EQ(m.nCells(), plain.nCells() - stats.links.nPeeled);
    EXPECT_LE(stats.links.nPeeled, 12 * n);
    EXPECT_EQ(stats.links.nTooFew, 0);
    EXPECT_LT(stats.morph.maxWarpAngle, 60.0);
    // The morph drops the points its merged faces no longer use (the edge points): the
    // result keeps no room for them.
    EXPECT_GT(stats.morph.nRemovedPoints, 0);
    EXPECT_EQ(m.points.capacity(), m.points.size());
}

TEST(TemplateMorph, StairSteppedBlockWithConcaveEdgesAndASlot)
{
    // An L-shaped block (concave edge along z) with a slot two cells wide cut into it.
    const Tets t = slottedBlock();
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    TemplateMorphStats stats;
    const PolyMesh m = dualAndMorph(tm, {}, {}, &stats);
    expectValidWithOneBoundaryFacePerCell(m);
    EXPECT_EQ(stats.nMultiFaceCells, 0);
    // Few cells peeled: the domain keeps its shape.
    EXPECT_LT(stats.links.nPeeled, stats.links.nInternal / 5);
}

TEST(TemplateMorph, JitteredKuhnBlockWithPatches)
{
    const int n = 8;
    const Tets t = kuhnBlock(n, n, n, 1.0, 0.15, 3);
    const TetMesh tm = tetMeshFromPolyMesh(toTetPolyMesh(t, sidePatches(n), sidePatchNames()));
    TemplateMorphStats stats;
    const PolyMesh m = dualAndMorph(tm, {}, {}, &stats);
    expectValidWithOneBoundaryFacePerCell(m);
    EXPECT_EQ(m.patches.size(), 6u);
    // The peeled vertices are inside the mesh; their faces still get a side patch.
    for (const auto& p : m.patches) EXPECT_GT(p.size, 0) << p.name;
}

TEST(TemplateMorph, WithoutPeelingCellsKeepSeveralFaces)
{
    const Tets t = bccBlock(6);
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    TemplateMorphOptions options;
    options.peel = false;
    TemplateMorphStats stats;
    const PolyMesh m = dualAndMorph(tm, {}, options, &stats);
    EXPECT_GT(stats.nMultiFaceCells, 0);
    EXPECT_EQ(stats.links.nPeeled, 0);
    EXPECT_EQ(m.nCells(), polyDual(tm).nCells());
}

TEST(TemplateMorph, PeelingIsIdempotent)
{
    const Tets t = carve(bccBlock(8), [](const Point& c) { return !(c.x() > 5 && c.z() > 5); });
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    std::vector<char> cells;
    MorphableCellsStats first, second;
    peelUnmorphableCells(tm, cells, &first);
    const std::vector<char> once = cells;
    peelUnmorphableCells(tm, cells, &second);
    EXPECT_EQ(cells, once);
    EXPECT_GT(first.nPeeled, 0);
    EXPECT_EQ(second.nPeeled, first.nPeeled);
    EXPECT_EQ(second.nSeveralPieces + second.nTooFew, 0);
}

TEST(TemplateMorph, ASlabTooThinForCellsIsAnError)
{
    // One layer of BCC cells: no cell can have a single boundary face.
    const Tets t = carve(bccBlock(6), [](const Point& c) { return c.z() < 1.0; });
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    EXPECT_THROW(dualAndMorph(tm, {}), FatalError);
}

TEST(TemplateMorph, SameResultWithOneAndTwoThreads)
{
    const Tets t = carve(kuhnBlock(20, 18, 16, 1.0, 0.1, 9),
                         [](const Point& c) { return !(c.x() > 12 && c.y() > 9); });
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    PolyMesh a, b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = dualAndMorph(tm, {});
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        b = dualAndMorph(tm, {});
    }
    EXPECT_GT(a.nBoundaryFaces(), 500);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.faceOffsets, b.faceOffsets);
    EXPECT_EQ(a.faceVertices, b.faceVertices);
    EXPECT_EQ(a.owner, b.owner);
    EXPECT_EQ(a.neighbour, b.neighbour);
}

TEST(TemplateMorph, PitsLeftByThePeelsGetTheirCellsBack)
{
    const Tets t = slottedBlock();
    const TetMesh tm = tetMeshFromTets(t.points, t.tets);
    std::vector<char> without, with;
    MorphableCellsStats sWithout, sWith;
    peelUnmorphableCells(tm, without, &sWithout, false);
    peelUnmorphableCells(tm, with, &sWith, true);
    EXPECT_EQ(sWithout.nRefilled, 0);
    ASSERT_GT(sWith.nRefilled, 0);
    EXPECT_EQ(sWith.nPeeled, sWithout.nPeeled - sWith.nRefilled);
    // The refill only gives cells back, each to a vertex most of whose neighbours have one.
    std::vector<std::vector<label>> nbrs(tm.nPoints());
    for (const auto& tet : tm.tets)
    {
        for (label a : tet)
        {
            for (label b : tet)
            {
                if (a != b) nbrs[a].push_back(b);
            }
        }
    }
    label nGiven = 0;
    for (label v = 0; v < tm.nPoints(); ++v)
    {
        EXPECT_GE(with[v], without[v]) << "vertex " << v << " lost its cell";
        if (with[v] == without[v]) continue;
        ++nGiven;
        auto& n = nbrs[v];
        std::sort(n.begin(), n.end());
        n.erase(std::unique(n.begin(), n.end()), n.end());
        label nWithCell = 0;
        for (label x : n) nWithCell += with[x] != 0;
        EXPECT_GT(2 * nWithCell, static_cast<label>(n.size())) << "vertex " << v;
    }
    EXPECT_EQ(nGiven, sWith.nRefilled);
    // And the morph still gives every boundary cell one boundary face.
    TemplateMorphStats stats;
    const PolyMesh m = dualAndMorph(tm, {}, {}, &stats);
    EXPECT_EQ(stats.links.nRefilled, sWith.nRefilled);
    expectValidWithOneBoundaryFacePerCell(m);
    EXPECT_EQ(stats.nMultiFaceCells, 0);
}
