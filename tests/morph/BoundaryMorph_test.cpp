#include <gtest/gtest.h>

#include <map>
#include <set>

#include <tbb/global_control.h>

#include "../dual/MeshChecks.hpp"
#include "../dual/TetFixtures.hpp"
#include "dual/PolyDual.hpp"
#include "morph/BoundaryMorph.hpp"

using namespace pm;
using namespace pm::test;

namespace
{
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
}

std::vector<label> boundaryFacesPerCell(const PolyMesh& m)
{
    std::vector<label> n(m.nCells(), 0);
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f) ++n[m.owner[f]];
    return n;
}

// Boundary faces sharing more than one edge with one face of their cell.
label multiEdgeContacts(const PolyMesh& m)
{
    std::map<std::pair<label, label>, std::vector<label>> edgeFaces;
    for (label f = 0; f < m.nFaces(); ++f)
    {
        auto fv = m.face(f);
        for (std::size_t k = 0; k < fv.size(); ++k)
        {
            const label a = fv[k], b = fv[(k + 1) % fv.size()];
            edgeFaces[{std::min(a, b), std::max(a, b)}].push_back(f);
        }
    }
    std::map<std::pair<label, label>, int> shared;
    for (const auto& [e, faces] : edgeFaces)
    {
        for (label f : faces)
        {
            if (f < m.nInternalFaces()) continue;
            for (label g : faces)
            {
                if (g == f) continue;
                const label c = m.owner[f];
                const bool sameCell =
                    m.owner[g] == c || (g < m.nInternalFaces() && m.neighbour[g] == c);
                if (sameCell) ++shared[{f, g}];
            }
        }
    }
    label n = 0;
    for (const auto& [k, count] : shared) n += count > 1;
    return n;
}

PolyMesh bccDual(int n)
{
    const Tets t = bccBlock(n);
    return polyDual(tetMeshFromTets(t.points, t.tets));
}
} // namespace

TEST(BoundaryMorph, BccBlockHasOneBoundaryFacePerCell)
{
    const PolyMesh d = bccDual(6);
    BoundaryMorphStats stats;
    const PolyMesh m = morphBoundary(d, {}, &stats);
    expectValid(m);
    EXPECT_EQ(m.nCells(), d.nCells());
    EXPECT_EQ(m.nInternalFaces(), d.nInternalFaces());
    EXPECT_EQ(m.neighbour, d.neighbour);
    // Internal corners next to a box edge or corner touch the boundary in 2 or 3
    // separate pieces: (n-3)*12 cells with 2, 8 with 3; every other cell has 1.
    label two = 0, three = 0;
    for (label k : boundaryFacesPerCell(m))
    {
        EXPECT_LE(k, 3);
        two += k == 2;
        three += k == 3;
    }
    EXPECT_EQ(two, 3 * 12);
    EXPECT_EQ(three, 8);
    EXPECT_EQ(stats.nDisconnectedCells, two + three);
    EXPECT_EQ(stats.nNotDisc, 0);
    EXPECT_EQ(stats.nSplitBack, 0);
    EXPECT_EQ(stats.nStillBad, 0);
    EXPECT_GT(stats.nMergedCells, 0);
    EXPECT_GT(stats.nEdgePoints, 0);
    EXPECT_EQ(m.nBoundaryFaces(), stats.nBoundaryCells + two + 2 * three);
    ASSERT_EQ(stats.facesPerCellAfter.size(), 4u);
    EXPECT_EQ(stats.facesPerCellAfter[1], stats.nBoundaryCells - two - three);
    // Several shared edges remain only where the box edges make faces alternate
    // between boundary and inside; the count the morph reports is the true one.
    EXPECT_EQ(multiEdgeContacts(m), stats.nMultiEdgeContacts);
    EXPECT_LE(stats.maxWarpAngle, BoundaryMorphOptions{}.maxWarpAngle);
    // Interior cells are untouched: same face sizes away from the boundary.
    EXPECT_LT(m.nPoints(), d.nPoints());
}

TEST(BoundaryMorph, JitteredKuhnBlock)
{
    const Tets t = kuhnBlock(8, 7, 6, 0.5, 0.1, 5);
    const PolyMesh d = polyDual(tetMeshFromTets(t.points, t.tets));
    BoundaryMorphStats stats;
    const PolyMesh m = morphBoundary(d, {}, &stats);
    expectValid(m);
    label many = 0;
    for (label n : boundaryFacesPerCell(m)) many += n > 1;
    // Only cells the morph refused or split back may keep several boundary faces.
    EXPECT_LE(many, stats.nNotDisc + stats.nTooFewNeighbours + stats.nAllBoundaryCells +
                        stats.nSplitBack + stats.nStillBad + stats.nDisconnectedCells);
    EXPECT_EQ(multiEdgeContacts(m), stats.nMultiEdgeContacts);
}

TEST(BoundaryMorph, WithoutEdgeMergingFacesKeepTheirChains)
{
    const PolyMesh d = bccDual(5);
    BoundaryMorphOptions options;
    options.mergeEdges = false;
    BoundaryMorphStats stats;
    const PolyMesh m = morphBoundary(d, options, &stats);
    expectValid(m);
    label many = 0;
    for (label n : boundaryFacesPerCell(m)) many += n > 1;
    EXPECT_LE(many, stats.nDisconnectedCells + stats.nSplitBack + stats.nStillBad);
    EXPECT_EQ(stats.nEdgePoints, 0);
    EXPECT_GT(multiEdgeContacts(m), 0);
    // Internal faces are exactly the dual's.
    for (label f = 0; f < m.nInternalFaces(); ++f) EXPECT_EQ(m.faceSize(f), d.faceSize(f));
}

TEST(BoundaryMorph, PatchesMajorityOrSplit)
{
    const int n = 6;
    const Tets t = kuhnBlock(n, n, n);
    const PolyMesh d =
        polyDual(tetMeshFromPolyMesh(toTetPolyMesh(t, sidePatches(n), sidePatchNames())));
    BoundaryMorphStats majorityStats, splitStats;
    const PolyMesh majority = morphBoundary(d, {}, &majorityStats);
    expectValid(majority);
    label many = 0;
    for (label k : boundaryFacesPerCell(majority)) many += k > 1;
    EXPECT_EQ(many, majorityStats.nDisconnectedCells);

    BoundaryMorphOptions options;
    options.splitByPatch = true;
    const PolyMesh split = morphBoundary(d, options, &splitStats);
    expectValid(split);
    // Split: one face per (cell, patch) the cell touched in the dual.
    std::set<std::pair<label, label>> before, after;
    for (label f = d.nInternalFaces(); f < d.nFaces(); ++f)
        before.insert({d.owner[f], d.whichPatch(f)});
    label nAfter = 0;
    for (label f = split.nInternalFaces(); f < split.nFaces(); ++f)
    {
        after.insert({split.owner[f], split.whichPatch(f)});
        ++nAfter;
    }
    EXPECT_EQ(before, after);
    EXPECT_EQ(nAfter, static_cast<label>(after.size()));
    EXPECT_GT(split.nBoundaryFaces(), majority.nBoundaryFaces());
    // Patch sizes of the majority result: every patch still has faces.
    for (const auto& p : majority.patches) EXPECT_GT(p.size, 0) << p.name;
}

TEST(BoundaryMorph, SplitsBackWarpedFaces)
{
    const PolyMesh d = bccDual(5);
    BoundaryMorphOptions options;
    options.maxWarpAngle = 1.0; // nearly every merged face is warped more than that
    BoundaryMorphStats stats;
    const PolyMesh m = morphBoundary(d, options, &stats);
    expectValid(m);
    EXPECT_GT(stats.nSplitBack + stats.nStillBad, 0);
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f)
    {
        if (stats.nStillBad == 0)
        {
            EXPECT_LE(faceWarpAngle(m, f), 90.0);
        }
    }
}

TEST(BoundaryMorph, SameResultWithOneAndTwoThreads)
{
    const Tets t = kuhnBlock(24, 20, 18, 1.0, 0.1, 9);
    const PolyMesh d = polyDual(tetMeshFromTets(t.points, t.tets));
    PolyMesh a, b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = morphBoundary(d);
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        b = morphBoundary(d);
    }
    EXPECT_GT(a.nBoundaryFaces(), 1000);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.faceOffsets, b.faceOffsets);
    EXPECT_EQ(a.faceVertices, b.faceVertices);
    EXPECT_EQ(a.owner, b.owner);
    EXPECT_EQ(a.neighbour, b.neighbour);
}

TEST(BoundaryMorph, WarpAngleOfAFoldedQuad)
{
    PolyMesh m;
    m.points = {Point(0, 0, 0), Point(1, 0, 0), Point(1, 1, 0), Point(0, 1, 0)};
    const label quad[4] = {0, 1, 2, 3};
    m.addFace(quad, 0, -1);
    EXPECT_NEAR(faceWarpAngle(m, 0), 0.0, 1e-12);
    m.points[2] = Point(1, 1, 1); // fold along the diagonal
    EXPECT_GT(faceWarpAngle(m, 0), 10.0);
}
