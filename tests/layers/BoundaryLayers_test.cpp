// Prism layers on hand-made meshes: cell and face counts known on paper, thicknesses
// that follow the ratio, border points that slide in the unlayered patch, every check
// of checkMesh passing, the dictionary's errors, and 1 vs 2 threads.
#include <cmath>
#include <cstdint>
#include <iostream>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "TestNoise.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "layers/BoundaryLayers.hpp"
#include "mesh/MeshBuilders.hpp"
#include "quality/MeshQuality.hpp"

using namespace pm;

namespace
{
BoundaryLayerSettings layersOn(const PolyMesh& m, label nLayers, double ratio = 1.0,
                               const std::vector<std::string>& without = {})
{
    BoundaryLayerSettings s;
    s.patches.resize(m.patches.size());
    for (std::size_t p = 0; p < m.patches.size(); ++p)
    {
        const bool skip =
            std::find(without.begin(), without.end(), m.patches[p].name) != without.end();
        s.patches[p].nLayers = skip ? 0 : nLayers;
        s.patches[p].thicknessRatio = ratio;
    }
    return s;
}

void expectMeshOK(const PolyMesh& m)
{
    const CheckMeshResults r = checkMeshQuality(m);
    std::string failed;
    for (const auto& f : r.failedChecks) failed += f + " ";
    EXPECT_TRUE(r.meshOK()) << failed;
}
} // namespace

TEST(BoundaryLayers, CubeGetsAStackOnEveryFace)
{
    const PolyMesh box = makeBoxMesh(4, 4, 4);
    BoundaryLayerStats stats;
    const PolyMesh m = insertBoundaryLayers(box, layersOn(box, 3, 1.2), &stats);
    ASSERT_TRUE(stats.inserted) << stats.reason;
    const label nBoundary = 6 * 16;
    EXPECT_EQ(stats.nLayeredFaces, nBoundary);
    EXPECT_EQ(m.nCells(), 64 + 3 * nBoundary);
    EXPECT_EQ(m.nBoundaryFaces(), nBoundary);
    // Points: the originals plus 3 per boundary point (6*25 - 12*5 + 8 = 98 of them).
    EXPECT_EQ(m.nPoints(), box.nPoints() + 3 * 98);
    // Internal faces: the old ones, the old boundary faces and 2 between layers per
    // stack, and 3 side faces per boundary edge: a 4x4 side has 40 edges, the 12 box
    // edges (4 segments each) are shared by two sides: 6*40 - 12*4 = 192 edges.
    const label sideEdges = 6 * 40 - 12 * 4;
    EXPECT_EQ(m.nInternalFaces(), box.nInternalFaces() + nBoundary * 3 + sideEdges * 3);
    for (std::size_t p = 0; p < m.patches.size(); ++p)
    {
        EXPECT_EQ(m.patches[p].size, 16) << m.patches[p].name;
    }
    expectMeshOK(m);
    // The wall is where it was: the bounding box is unchanged.
    Point lo = m.points[0], hi = m.points[0];
    for (const Point& p : m.points)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    EXPECT_NEAR(lo.minCoeff(), 0.0, 1e-12);
    EXPECT_NEAR(hi.maxCoeff(), 1.0, 1e-12);
}

TEST(BoundaryLayers, ThicknessesGrowByTheRatioFromTheWall)
{
    const PolyMesh box = makeBoxMesh(6, 6, 6);
    BoundaryLayerSettings s = layersOn(box, 3, 1.5);
    s.thicknessFraction = 0.5;
    const PolyMesh m = insertBoundaryLayers(box, s);
    // The point at the middle of the zMin face: its stack goes straight up in z (the last
    // orthogonality pass may move its points sideways a little, never in depth).
    const Point mid(0.5, 0.5, 0.0);
    std::vector<double> z;
    for (const Point& p : m.points)
    {
        if (std::abs(p.x() - 0.5) < 1e-3 && std::abs(p.y() - 0.5) < 1e-3 && p.z() < 0.3)
        {
            z.push_back(p.z());
        }
    }
    std::sort(z.begin(), z.end());
    // Wall, 3 layer levels, then the first template point above (at 1/6).
    ASSERT_GE(z.size(), 4u);
    const double t1 = z[1] - z[0], t2 = z[2] - z[1], t3 = z[3] - z[2];
    EXPECT_NEAR(z[0], mid.z(), 1e-12);
    EXPECT_NEAR(t2 / t1, 1.5, 1e-9);
    EXPECT_NEAR(t3 / t2, 1.5, 1e-9);
    // Stack = half the face size (1/6).
    EXPECT_NEAR(t1 + t2 + t3, 0.5 / 6.0, 1e-9);
}

TEST(BoundaryLayers, FirstLayerCap)
{
    const PolyMesh box = makeBoxMesh(4, 4, 4);
    BoundaryLayerSettings s = layersOn(box, 2, 1.0);
    for (auto& p : s.patches) p.maxFirstLayerThickness = 0.01;
    BoundaryLayerStats stats;
    insertBoundaryLayers(box, s, &stats);
    ASSERT_TRUE(stats.inserted);
    EXPECT_NEAR(stats.maxThickness, 0.02, 1e-12);
}

TEST(BoundaryLayers, UnlayeredPatchesTakeTheSideFaces)
{
    // A channel: layers on the four walls, none on the inlet (xMin) and outlet (xMax).
    const PolyMesh box = makeBoxMesh(8, 4, 4);
    BoundaryLayerStats stats;
    const PolyMesh m = insertBoundaryLayers(box, layersOn(box, 2, 1.2, {"xMin", "xMax"}), &stats);
    ASSERT_TRUE(stats.inserted) << stats.reason;
    EXPECT_EQ(stats.nLayeredFaces, 4 * 32);
    // Inlet: its 16 faces plus 2 side quads per border edge (4 sides x 4 edges).
    EXPECT_EQ(m.patches[0].size, 16 + 2 * 16);
    EXPECT_EQ(m.patches[1].size, 16 + 2 * 16);
    EXPECT_GT(stats.nBorderPoints, 0);
    expectMeshOK(m);
    // The inlet stays flat: every point of xMin faces still has x = 0.
    for (label f = m.patches[0].start; f < m.patches[0].start + m.patches[0].size; ++f)
    {
        for (label v : m.face(f)) EXPECT_NEAR(m.points[v].x(), 0.0, 1e-12);
    }
}

// Cells four times as tall as wide along the sides: at the box edges the area-weighted
// normal leaned the bottom's stacks nearly flat (65 degrees between layers); the
// angle-weighted one there keeps every stack, and every face within the bound.
TEST(BoundaryLayers, FlatCellsKeepEveryStackAtTheBoxEdges)
{
    const PolyMesh box = makeBoxMesh(8, 8, 2);
    BoundaryLayerStats stats;
    const PolyMesh m = insertBoundaryLayers(box, layersOn(box, 3, 1.2), &stats);
    ASSERT_TRUE(stats.inserted) << stats.reason;
    EXPECT_EQ(stats.nDroppedFaces, 0);
    EXPECT_EQ(stats.nLayeredFaces, box.nBoundaryFaces());
    const CheckMeshResults r = checkMeshQuality(m);
    EXPECT_LE(r.maxNonOrth, BoundaryLayerSettings().targetNonOrthogonality);
    expectMeshOK(m);
}

// A box whose points (wall points within their wall) are shaken by 0.4 of the cell size:
// skewed wall faces as the fitting leaves them. The layers may not raise the maximum
// non-orthogonality beyond 50 degrees or the input's own, and they end at a few faces
// only (one stack of two across a skewed edge, not a hole around it): before, 57 degrees
// with 24 of 384 faces left without layers.
TEST(BoundaryLayers, ShakenBoxLayersDoNotRaiseTheMaximumNonOrthogonality)
{
    PolyMesh box = makeBoxMesh(8, 8, 8);
    for (std::size_t i = 0; i < box.points.size(); ++i)
    {
        Point& p = box.points[i];
        for (int c = 0; c < 3; ++c)
        {
            const bool onWall = std::abs(p[c]) < 1e-12 || std::abs(p[c] - 1.0) < 1e-12;
            if (!onWall) p[c] += 0.4 / 8.0 * test::noise(i, c);
        }
    }
    const CheckMeshResults before = checkMeshQuality(box);
    ASSERT_TRUE(before.meshOK());
    ASSERT_GT(before.maxNonOrth, 40.0); // the shaking did skew it
    BoundaryLayerStats stats;
    const PolyMesh m = insertBoundaryLayers(box, layersOn(box, 3, 1.2), &stats);
    ASSERT_TRUE(stats.inserted) << stats.reason;
    const CheckMeshResults after = checkMeshQuality(m);
    const double bound =
        std::max(BoundaryLayerSettings().targetNonOrthogonality, before.maxNonOrth);
    EXPECT_LE(after.maxNonOrth, bound + 1e-9);
    EXPECT_LT(after.maxSkewness, 4.0);
    EXPECT_LE(stats.nDroppedFaces, box.nBoundaryFaces() / 20) << stats.nDroppedFaces;
    expectMeshOK(m);
}

// A shaken box (interior points by 0.25 of a cell) with and without the inward move spread
// over the interior points behind the layer, orthogonaliser and polish off. With thin first cells
// (their inner points at 0.6 of a cell from the wall, as a fitted boundary leaves them) the first
// rings of interior points move (the farther, the less), the points past the last ring stay,
// and the average non-orthogonality falls at the same stacks (10.66 -> 9.49). In a box of
// cubes shaken by 0.3 of a cell, squeezing more cells costs more than the first ones gain
// (10.10 -> 10.19 with the spread kept): it is not kept, the mesh is as without it.
TEST(BoundaryLayers, SpreadingTheSqueezeLowersTheAverageNonOrthogonality)
{
    for (const bool thinFirstCells : {true, false})
    {
        const label n = 14;
        const double h = 1.0 / n;
        PolyMesh box = makeBoxMesh(n, n, n);
        for (std::size_t i = 0; i < box.points.size(); ++i)
        {
            Point& p = box.points[i];
            for (int c = 0; c < 3; ++c)
            {
                const bool onWall = std::abs(p[c]) < 1e-12 || std::abs(p[c] - 1.0) < 1e-12;
                if (onWall) continue;
                if (thinFirstCells && std::abs(p[c] - h) < 1e-9) p[c] = 0.6 * h;
                if (thinFirstCells && std::abs(p[c] - (1.0 - h)) < 1e-9) p[c] = 1.0 - 0.6 * h;
                p[c] += (thinFirstCells ? 0.25 : 0.3) * h * test::noise(i, c);
            }
        }
        BoundaryLayerSettings spread = layersOn(box, 3, 1.2), plain = spread;
        plain.spreadRings = 0;
        spread.orthogonaliseBehind = plain.orthogonaliseBehind = false;
        spread.polishRings = plain.polishRings = -1;
        ASSERT_EQ(spread.spreadRings, 4);
        BoundaryLayerStats sSpread, sPlain;
        const PolyMesh a = insertBoundaryLayers(box, spread, &sSpread);
        const PolyMesh b = insertBoundaryLayers(box, plain, &sPlain);
        ASSERT_TRUE(sSpread.inserted && sPlain.inserted) << sSpread.reason << sPlain.reason;
        EXPECT_EQ(sSpread.nLayeredFaces, sPlain.nLayeredFaces);
        EXPECT_EQ(sPlain.nSpreadMoved, 0);
        EXPECT_GT(sSpread.nSpreadMoved, 0);
        const CheckMeshResults ra = checkMeshQuality(a), rb = checkMeshQuality(b);
        std::cout << "    " << (thinFirstCells ? "thin first cells" : "cubes")
                  << ": average non-orthogonality " << rb.avgNonOrth << " -> " << ra.avgNonOrth
                  << ", max " << rb.maxNonOrth << " -> " << ra.maxNonOrth << std::endl;
        EXPECT_LE(ra.maxNonOrth, std::max(rb.maxNonOrth, spread.targetNonOrthogonality) + 1e-9);
        expectMeshOK(a);
        if (!thinFirstCells)
        {
            EXPECT_EQ(sSpread.nSpreadUndone, sSpread.nSpreadMoved);
            EXPECT_EQ(a.points, b.points);
            continue;
        }
        EXPECT_LT(ra.avgNonOrth, rb.avgNonOrth - 0.5);
        // The input's interior points by their distance (in cells) from the nearest wall.
        double moveNear = 0.0, moveFar = 0.0;
        for (label v = 0; v < box.nPoints(); ++v)
        {
            const Point& p = box.points[v];
            double wall = 1.0;
            for (int c = 0; c < 3; ++c) wall = std::min({wall, p[c], 1.0 - p[c]});
            if (wall < 1e-12) continue; // on a wall
            EXPECT_EQ(b.points[v], p);
            const double move = (a.points[v] - p).norm();
            if (wall < 0.7 * h) moveNear = std::max(moveNear, move);
            if (wall > 5.5 * h) moveFar = std::max(moveFar, move);
        }
        EXPECT_GT(moveNear, 0.0);
        EXPECT_EQ(moveFar, 0.0);
    }
}

// The shaken box of the test above (thin first cells), layered with and without the last
// orthogonality pass: the same stacks, a lower average, maxima no higher, every check passing,
// the surface points where they were.
TEST(BoundaryLayers, PolishLowersTheAverageWithinTheMaxima)
{
    const label n = 14;
    const double h = 1.0 / n;
    PolyMesh box = makeBoxMesh(n, n, n);
    for (std::size_t i = 0; i < box.points.size(); ++i)
    {
        Point& p = box.points[i];
        for (int c = 0; c < 3; ++c)
        {
            const bool onWall = std::abs(p[c]) < 1e-12 || std::abs(p[c] - 1.0) < 1e-12;
            if (onWall) continue;
            if (std::abs(p[c] - h) < 1e-9) p[c] = 0.6 * h;
            if (std::abs(p[c] - (1.0 - h)) < 1e-9) p[c] = 1.0 - 0.6 * h;
            p[c] += 0.25 * h * test::noise(i, c);
        }
    }
    BoundaryLayerSettings polish = layersOn(box, 3, 1.2), plain = polish;
    plain.polishRings = -1;
    ASSERT_EQ(polish.polishRings, 3);
    BoundaryLayerStats sPolish, sPlain;
    const PolyMesh a = insertBoundaryLayers(box, polish, &sPolish);
    const PolyMesh b = insertBoundaryLayers(box, plain, &sPlain);
    ASSERT_TRUE(sPolish.inserted && sPlain.inserted) << sPolish.reason << sPlain.reason;
    EXPECT_EQ(sPolish.nLayeredFaces, sPlain.nLayeredFaces);
    EXPECT_EQ(sPlain.nPolishPoints, 0);
    EXPECT_GT(sPolish.nPolishMoves, 0);
    EXPECT_LT(sPolish.polishSumAfter, sPolish.polishSumBefore);
    const CheckMeshResults ra = checkMeshQuality(a), rb = checkMeshQuality(b);
    std::cout << "    average non-orthogonality " << rb.avgNonOrth << " -> " << ra.avgNonOrth
              << ", max " << rb.maxNonOrth << " -> " << ra.maxNonOrth << ", skewness "
              << rb.maxSkewness << " -> " << ra.maxSkewness << std::endl;
    EXPECT_LT(ra.avgNonOrth, rb.avgNonOrth - 0.5);
    EXPECT_LE(ra.maxNonOrth, rb.maxNonOrth + 1e-9);
    EXPECT_LE(ra.maxSkewness, rb.maxSkewness + 1e-9);
    expectMeshOK(a);
    ASSERT_EQ(a.nPoints(), b.nPoints());
    for (label f = a.nInternalFaces(); f < a.nFaces(); ++f)
    {
        for (label v : a.face(f)) EXPECT_EQ(a.points[v], b.points[v]);
    }
}

TEST(BoundaryLayers, NoLayersAskedLeavesTheMesh)
{
    const PolyMesh box = makeBoxMesh(2, 2, 2);
    BoundaryLayerStats stats;
    const PolyMesh m = insertBoundaryLayers(box, layersOn(box, 0), &stats);
    EXPECT_FALSE(stats.inserted);
    EXPECT_EQ(m.nCells(), box.nCells());
}

TEST(BoundaryLayers, DictionaryAsCfMeshWritesIt)
{
    const PolyMesh box = makeBoxMesh(2, 2, 2);
    const Dictionary d = Dictionary::parse(R"(
        nLayers 1;
        thicknessRatio 1.1;
        patchBoundaryLayers
        {
            "y.*" { nLayers 3; thicknessRatio 1.3; }
            zMax { nLayers 0; }
        }
    )",
                                           "meshDict");
    const BoundaryLayerSettings s = readBoundaryLayerSettings(d, box.patches);
    ASSERT_EQ(s.patches.size(), 6u);
    EXPECT_EQ(s.patches[0].nLayers, 1);
    EXPECT_DOUBLE_EQ(s.patches[0].thicknessRatio, 1.1);
    EXPECT_EQ(s.patches[2].nLayers, 3);
    EXPECT_DOUBLE_EQ(s.patches[3].thicknessRatio, 1.3);
    EXPECT_EQ(s.patches[5].nLayers, 0);
    EXPECT_TRUE(s.any());
    EXPECT_DOUBLE_EQ(s.targetNonOrthogonality, BoundaryLayerSettings{}.targetNonOrthogonality);
    EXPECT_DOUBLE_EQ(readBoundaryLayerSettings(
                         Dictionary::parse("targetNonOrthogonality 42;", "meshDict"), box.patches)
                         .targetNonOrthogonality,
                     42.0);
}

// The fitting weighs the boundary edges when layers will come: asked for globally or by a
// patch entry, not when every nLayers is 0.
TEST(BoundaryLayers, AsksForLayers)
{
    auto asks = [](const char* text) { return asksForLayers(Dictionary::parse(text, "meshDict")); };
    EXPECT_TRUE(asks("nLayers 2;"));
    EXPECT_FALSE(asks("nLayers 0;"));
    EXPECT_FALSE(asks("thicknessRatio 1.2;"));
    EXPECT_TRUE(asks("nLayers 0; patchBoundaryLayers { walls { nLayers 3; } }"));
    EXPECT_FALSE(asks("nLayers 0; patchBoundaryLayers { walls { nLayers 0; } }"));
}

TEST(BoundaryLayers, BadDictionaryValuesNameTheLine)
{
    const std::vector<Patch> none;
    for (const char* text : {"nLayers -1;", "thicknessRatio 0.5;", "maxFirstLayerThickness 0;",
                             "thicknessFraction 0.95;", "targetNonOrthogonality 95;",
                             "targetNonOrthogonality 5;", "patchBoundaryLayers { walls 3; }",
                             "patchBoundaryLayers { walls { thicknessRatio 0; } }"})
    {
        const Dictionary d = Dictionary::parse(std::string("\n") + text, "meshDict");
        try
        {
            readBoundaryLayerSettings(d, none);
            ADD_FAILURE() << "accepted: " << text;
        }
        catch (const FatalError& e)
        {
            // The value sits on the dictionary's second line.
            EXPECT_NE(std::string(e.what()).find("meshDict:2"), std::string::npos) << e.what();
        }
    }
}

TEST(BoundaryLayers, SameResultWithOneAndTwoThreads)
{
    const PolyMesh box = makeBoxMesh(10, 8, 6);
    PolyMesh a, b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = insertBoundaryLayers(box, layersOn(box, 3, 1.2, {"zMax"}));
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        b = insertBoundaryLayers(box, layersOn(box, 3, 1.2, {"zMax"}));
    }
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.faceVertices, b.faceVertices);
    EXPECT_EQ(a.owner, b.owner);
    EXPECT_EQ(a.neighbour, b.neighbour);
}
