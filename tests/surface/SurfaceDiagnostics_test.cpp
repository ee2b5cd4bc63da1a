// Diagnostics and feature edges on surfaces whose answers are known on paper (cubes,
// spheres, deliberately broken copies) and on the shared cut cube.
#include <gtest/gtest.h>

#include <sstream>
#include <tbb/global_control.h>

#include "SurfaceTestUtils.hpp"
#include "surface/FeatureEdges.hpp"
#include "surface/SurfaceDiagnostics.hpp"
#include "surface/SurfaceEdges.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/TriangleGeometry.hpp"

using namespace pm;

namespace
{
// Every pair, no search structure: the oracle for selfIntersectingPairs.
std::vector<std::array<label, 2>> bruteForcePairs(const TriSurface& s)
{
    TriSurface two;
    std::vector<std::array<label, 2>> pairs;
    for (label i = 0; i < s.nTriangles(); ++i)
        for (label j = i + 1; j < s.nTriangles(); ++j)
        {
            // Reuse the library's pair test on a two-triangle surface with shared points.
            two.points = s.points;
            two.triangles = {s.triangles[i], s.triangles[j]};
            two.trianglePatch = {0, 0};
            two.patches = {{"p", "patch"}};
            if (!selfIntersectingPairs(two).empty()) pairs.push_back({i, j});
        }
    return pairs;
}

void appendShifted(TriSurface& a, const TriSurface& b, const Vector& shift)
{
    const label off = a.nPoints();
    for (const Point& p : b.points) a.points.push_back(p + shift);
    for (auto f : b.triangles)
    {
        for (label& v : f) v += off;
        a.triangles.push_back(f);
        a.trianglePatch.push_back(0);
    }
    if (a.patches.empty()) a.patches = {{"p", "patch"}};
}
} // namespace

TEST(SurfaceEdges, cubeTopology)
{
    const TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 1);
    const SurfaceEdges e(s);
    EXPECT_EQ(e.nEdges(), 18); // 12 cube edges + 6 face diagonals
    for (label i = 0; i < e.nEdges(); ++i) EXPECT_EQ(e.nFaces(i), 2);
    EXPECT_NE(e.find(0, s.triangles[0][1]), noLabel);
}

TEST(SurfaceDiagnostics, cleanCube)
{
    const TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 3, true);
    const SurfaceDiagnostics d = diagnoseSurface(s);
    EXPECT_EQ(d.nTriangles, 108);
    EXPECT_EQ(d.nPoints, 56);
    EXPECT_TRUE(d.closed());
    EXPECT_TRUE(d.clean());
    EXPECT_EQ(d.connectedParts, 1);
    EXPECT_EQ(d.consistentZones, 1);
    EXPECT_EQ(d.openMeshFaces, 108);
    EXPECT_EQ(d.openMeshRejectedFaces, 0);
    EXPECT_EQ(d.patchSizes, (std::vector<label>{18, 18, 18, 18, 18, 18}));
    std::ostringstream os;
    printDiagnostics(os, d);
    EXPECT_NE(os.str().find("free of defects"), std::string::npos);
}

TEST(SurfaceDiagnostics, brokenCopiesAreCounted)
{
    TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 2);
    // One flipped triangle: its 3 edges disagree, it forms its own zone.
    std::swap(s.triangles[5][1], s.triangles[5][2]);
    // A duplicate of triangle 0 (3 non-manifold edges) and a collapsed triangle.
    s.triangles.push_back(s.triangles[0]);
    s.trianglePatch.push_back(0);
    s.triangles.push_back({s.triangles[1][0], s.triangles[1][0], s.triangles[1][1]});
    s.trianglePatch.push_back(0);
    SurfaceDiagnostics d = diagnoseSurface(s);
    EXPECT_EQ(d.orientationDisagreements, 3);
    EXPECT_EQ(d.duplicateTriangles, 1);
    EXPECT_EQ(d.collapsedTriangles, 1);
    EXPECT_EQ(d.degenerateTriangles, 1);
    EXPECT_EQ(d.illegalTriangles, 2);
    EXPECT_EQ(d.nonManifoldEdges, 3);
    // Zones split at non-manifold and disagreeing edges: the rest, the flipped triangle,
    // triangle 0 and its duplicate (all their edges are non-manifold), the collapsed one.
    EXPECT_EQ(d.consistentZones, 5);
    EXPECT_GE(d.openMeshRejectedFaces, 2);
    EXPECT_FALSE(d.clean());

    // Remove one triangle: 3 open edges.
    TriSurface h = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 2);
    h.triangles.erase(h.triangles.begin() + 7);
    h.trianglePatch.pop_back();
    d = diagnoseSurface(h);
    EXPECT_EQ(d.openEdges, 3);
    EXPECT_FALSE(d.closed());
}

TEST(SurfaceDiagnostics, partsAndSelfIntersections)
{
    const TriSurface cube = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 2);
    TriSurface apart = cube, overlap = cube;
    appendShifted(apart, cube, Vector(3, 0, 0));
    appendShifted(overlap, cube, Vector(0.5, 0.25, 0.3));
    SurfaceDiagnostics d = diagnoseSurface(apart);
    EXPECT_EQ(d.connectedParts, 2);
    EXPECT_EQ(d.selfIntersectingPairs, 0);
    d = diagnoseSurface(overlap);
    EXPECT_EQ(d.connectedParts, 2);
    EXPECT_GT(d.selfIntersectingPairs, 0);
    // The search finds exactly the pairs the all-pairs loop finds.
    const auto fast = selfIntersectingPairs(overlap);
    EXPECT_EQ(fast, bruteForcePairs(overlap));
    // The clean sphere does not intersect itself.
    EXPECT_EQ(diagnoseSurface(test::makeIcoSphere(Point(0, 0, 0), 1, 3)).selfIntersectingPairs, 0);
}

TEST(SurfaceDiagnostics, vertexNormalsOfSphere)
{
    const TriSurface s = test::makeIcoSphere(Point(1, 2, 3), 2.0, 3);
    label rejected = -1;
    const auto n = vertexNormals(s, &rejected);
    EXPECT_EQ(rejected, 0);
    for (label i = 0; i < s.nPoints(); ++i)
        EXPECT_GT(n[i].dot((s.points[i] - Point(1, 2, 3)).normalized()), 0.99);
}

TEST(FeatureEdges, cubeHasTwelveChainsAndEightCorners)
{
    for (int n : {1, 4})
    {
        const TriSurface s = test::makeCube(Point(0, 0, 0), Point(2, 1, 1), n);
        const FeatureEdges f = findFeatureEdges(s);
        EXPECT_EQ(f.nEdges(), 12 * n);
        EXPECT_EQ(f.chains.size(), 12u);
        EXPECT_EQ(f.corners.size(), 8u);
        EXPECT_EQ(f.count(FeatureEdges::sharp), 12 * n);
        for (const auto& c : f.chains) EXPECT_EQ(c.size(), static_cast<size_t>(n + 1));
        // A flipped triangle does not create features.
        TriSurface flipped = s;
        std::swap(flipped.triangles[3][0], flipped.triangles[3][1]);
        EXPECT_EQ(findFeatureEdges(flipped).nEdges(), 12 * n);
    }
    // Angle rule at its edge: 90 degree edges are features below 90, not above.
    const TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 1);
    FeatureEdgeOptions o;
    o.featureAngle = 89;
    EXPECT_EQ(findFeatureEdges(s, o).nEdges(), 12);
    o.featureAngle = 91;
    EXPECT_EQ(findFeatureEdges(s, o).nEdges(), 0);
    EXPECT_DOUBLE_EQ(FeatureEdgeOptions::fromIncludedAngle(150).featureAngle, 30);
}

// CAD seams: vertices not welded (each triangle with its own corners, moved by 1e-5) and a
// T-junction (one triangle split at the middle of an edge its neighbour keeps whole) leave
// open edges along other open edges. They are no open edges of the body: only the cube's
// twelve sharp edges are features, each once.
TEST(FeatureEdges, seamsOfUnweldedVerticesAndTJunctionsAreNoFeatures)
{
    const int n = 3;
    const TriSurface cube = test::makeCube(Point(0, 0, 0), Point(2, 1, 1), n);
    TriSurface loose;
    loose.patches = cube.patches;
    unsigned seed = 1;
    auto jitter = [&seed]()
    {
        seed = seed * 1103515245u + 12345u;
        return 1e-5 * (double((seed >> 8) % 2001) / 1000.0 - 1.0);
    };
    for (label t = 0; t < cube.nTriangles(); ++t)
    {
        std::array<label, 3> tri;
        for (int k = 0; k < 3; ++k)
        {
            tri[k] = loose.nPoints();
            loose.points.push_back(cube.points[cube.triangles[t][k]] +
                                   Point(jitter(), jitter(), jitter()));
        }
        loose.triangles.push_back(tri);
        loose.trianglePatch.push_back(cube.trianglePatch[t]);
    }
    const FeatureEdges fl = findFeatureEdges(loose);
    EXPECT_EQ(fl.count(FeatureEdges::open), 0);
    EXPECT_EQ(fl.count(FeatureEdges::sharp), 12 * n);
    EXPECT_EQ(fl.nEdges(), 12 * n);
    EXPECT_FALSE(fl.seams.empty());

    // T-junctions: every triangle split at the middle of its first edge, whether or not the
    // neighbour across it is split at the same point.
    TriSurface tj;
    tj.patches = cube.patches;
    tj.points = cube.points;
    for (label t = 0; t < cube.nTriangles(); ++t)
    {
        const auto& tr = cube.triangles[t];
        if (t % 3 == 0)
        {
            const label m = tj.nPoints();
            tj.points.push_back(0.5 * (cube.points[tr[0]] + cube.points[tr[1]]));
            tj.triangles.push_back({tr[0], m, tr[2]});
            tj.triangles.push_back({m, tr[1], tr[2]});
            tj.trianglePatch.push_back(cube.trianglePatch[t]);
        }
        else
            tj.triangles.push_back(tr);
        tj.trianglePatch.push_back(cube.trianglePatch[t]);
    }
    const FeatureEdges ft = findFeatureEdges(tj);
    EXPECT_EQ(ft.count(FeatureEdges::open), 0);
    // Each sharp segment once: split ones count as two halves, the unsplit edge along them
    // is left out.
    double sharpLength = 0.0;
    for (const auto& e : ft.edges) sharpLength += (tj.points[e[1]] - tj.points[e[0]]).norm();
    EXPECT_NEAR(sharpLength, 4 * (2.0 + 1.0 + 1.0), 1e-9);
}

// Collapsed triangles (two equal corners) and zero-area slivers on an edge, as exports leave
// them, do not make the edge non-manifold: the cube keeps its twelve sharp edges only.
TEST(FeatureEdges, zeroAreaTrianglesMakeNoNonManifoldEdges)
{
    const int n = 2;
    TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), n);
    const label nT = s.nTriangles();
    for (label t = 0; t < nT; t += 2)
    {
        const auto tr = s.triangles[t];
        // Split at the middle of its first edge: a zero-area sliver on that edge and two
        // halves; and a collapsed triangle on the same edge.
        const label m = s.nPoints();
        s.points.push_back(0.5 * (s.points[tr[0]] + s.points[tr[1]]));
        s.triangles[t] = {tr[0], tr[1], m};
        s.triangles.push_back({tr[1], tr[2], m});
        s.triangles.push_back({tr[2], tr[0], m});
        s.triangles.push_back({tr[0], tr[0], tr[1]});
        for (int k = 0; k < 3; ++k) s.trianglePatch.push_back(s.trianglePatch[t]);
    }
    const FeatureEdges f = findFeatureEdges(s);
    EXPECT_EQ(f.count(FeatureEdges::nonManifold), 0);
    EXPECT_EQ(f.count(FeatureEdges::sharp), 12 * n);
    EXPECT_EQ(f.corners.size(), 8u);
}

TEST(FeatureEdges, sphereHasNoneAndLoopsAreChains)
{
    const TriSurface s = test::makeIcoSphere(Point(0, 0, 0), 1, 3);
    const FeatureEdges f = findFeatureEdges(s);
    EXPECT_EQ(f.nEdges(), 0);
    EXPECT_TRUE(f.corners.empty());
    // Cut a cap off: the hole rim is one closed chain of open edges with no corner.
    TriSurface cut = s;
    TriSurface kept;
    kept.points = s.points;
    kept.patches = s.patches;
    for (label t = 0; t < s.nTriangles(); ++t)
        if (s.centre(t)[2] < 0.9)
        {
            kept.triangles.push_back(s.triangles[t]);
            kept.trianglePatch.push_back(0);
        }
    const FeatureEdges g = findFeatureEdges(kept);
    EXPECT_GT(g.nEdges(), 3);
    EXPECT_EQ(g.count(FeatureEdges::open), g.nEdges());
    ASSERT_EQ(g.chains.size(), 1u);
    EXPECT_EQ(g.chains[0].front(), g.chains[0].back());
    EXPECT_TRUE(g.corners.empty());
}

TEST(FeatureEdges, patchBordersAndGivenEdges)
{
    // Six patches on a cube: every feature edge is also a patch border.
    const TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 2, true);
    const FeatureEdges f = findFeatureEdges(s);
    EXPECT_EQ(f.nEdges(), 24);
    EXPECT_EQ(f.count(FeatureEdges::patchBorder), 24);
    // A flat edge listed as given by the file is kept.
    TriSurface g = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 2);
    const SurfaceEdges e(g);
    label flat = noLabel;
    for (label i = 0; i < e.nEdges() && flat == noLabel; ++i)
    {
        const Vector n0 = g.areaNormal(*e.facesBegin(i)).normalized();
        const Vector n1 = g.areaNormal(*(e.facesBegin(i) + 1)).normalized();
        if (n0.dot(n1) > 0.999) flat = i;
    }
    ASSERT_NE(flat, noLabel);
    g.featureEdges.push_back(e.edges[flat]);
    const FeatureEdges fg = findFeatureEdges(g);
    EXPECT_EQ(fg.nEdges(), 25);
    EXPECT_EQ(fg.count(FeatureEdges::given), 1);
}

TEST(FeatureEdges, cutCubeSharpEdges)
{
    const auto path = test::sharedCase("cutCubeOctree/geom1.stl");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared cases absent";
    const TriSurface s = readSurface(path);
    const FeatureEdges f = findFeatureEdges(s);
    // OpenFOAM's surfaceFeatureExtract at includedAngle 135 finds 30 edges on this file.
    EXPECT_EQ(f.nEdges(), 30);
    // The geometric rule alone finds exactly the edges whose faces meet at more than 45
    // degrees; check each against the definition.
    FeatureEdgeOptions geometric;
    geometric.patchBorders = false;
    const FeatureEdges g = findFeatureEdges(s, geometric);
    const SurfaceEdges e(s);
    label sharp = 0;
    for (label i = 0; i < e.nEdges(); ++i)
    {
        const Vector n0 = s.areaNormal(*e.facesBegin(i)).normalized();
        const Vector n1 = s.areaNormal(*(e.facesBegin(i) + 1)).normalized();
        const bool isSharp = n0.dot(n1) < std::cos(pi / 4);
        sharp += isSharp;
        const bool found = std::binary_search(g.edges.begin(), g.edges.end(), e.edges[i]);
        EXPECT_EQ(found, isSharp) << "edge " << i;
    }
    EXPECT_EQ(g.nEdges(), sharp);
    EXPECT_GT(sharp, 12);
    // Corners of the cut cube: every feature point of degree 3 or more.
    EXPECT_GE(f.corners.size(), 8u);
}

TEST(FeatureEdges, edgeMeshFormat)
{
    const TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1), 1);
    const FeatureEdges f = findFeatureEdges(s);
    const std::string text = formatEdgeMesh(s, f, "box.eMesh");
    EXPECT_NE(text.find("class       featureEdgeMesh;"), std::string::npos);
    EXPECT_NE(text.find("\n8\n("), std::string::npos);  // 8 points
    EXPECT_NE(text.find("\n12\n("), std::string::npos); // 12 edges
    const std::string vtk = formatFeaturesVtk(s, f);
    EXPECT_NE(vtk.find("LINES 12 36"), std::string::npos);
    EXPECT_NE(vtk.find("VERTICES 8 16"), std::string::npos);
}

TEST(SurfaceDiagnostics, selfIntersectionsIndependentOfThreads)
{
    const TriSurface sphere = test::makeIcoSphere(Point(0, 0, 0), 1.0, 3);
    TriSurface two = sphere;
    appendShifted(two, sphere, Vector(0.7, 0.2, 0.1));
    std::vector<std::array<label, 2>> one, many;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = selfIntersectingPairs(two);
    }
    many = selfIntersectingPairs(two);
    EXPECT_FALSE(one.empty());
    EXPECT_EQ(one, many);
    // The intersection curve of two spheres is a closed loop: every pair has one
    // triangle from each sphere.
    for (const auto& p : one)
        EXPECT_TRUE(p[0] < sphere.nTriangles() && p[1] >= sphere.nTriangles());
}

TEST(FeatureEdges, fmsGivenEdgesAreKept)
{
    const auto path = test::sharedCase("sBendOctree/sBend.fms");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared cases absent";
    const TriSurface s = readSurface(path);
    const FeatureEdges f = findFeatureEdges(s);
    EXPECT_EQ(f.givenNotOnSurface, 0);
    EXPECT_EQ(f.count(FeatureEdges::given), static_cast<label>(s.featureEdges.size()));
    for (const auto& g : s.featureEdges)
        EXPECT_TRUE(
            std::binary_search(f.edges.begin(), f.edges.end(),
                               std::array<label, 2>{std::min(g[0], g[1]), std::max(g[0], g[1])}));
}
