// The crease where two parts of a surface cross (surface/SurfaceIntersections): a ball and
// a box that poke through the side x = 2 of the far-field box. The crossing curves on that
// side are no edges of the triangulation; the feature capture must follow them with mesh
// edges (before it knew them, no sample of either was on a mesh edge), the mesh must pass
// OpenFOAM's checkMesh and be the same with 1 and 2 threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "../fitting/CurveCoverage.hpp"
#include "IntegrationHelpers.hpp"
#include "TestScratch.hpp"
#include "fitting/FeatureChains.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/Projection.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfaceIntersections.hpp"

namespace fs = std::filesystem;
using namespace pm;
using namespace pm::itest;

namespace
{
const fs::path binDir = PM_BIN_DIR;

// The far-field box [-2, 2]^3 with body (a surfaceGenerate part named body) through its
// side x = 2, meshed at cell size 0.1 next to the body.
fs::path piercedCase(const std::string& name, const std::string& body,
                     const std::string& extra = "")
{
    const fs::path c = pm::test::scratchPath("crossings_" + name);
    fs::remove_all(c);
    fs::create_directories(c / "system");
    std::ofstream(c / "system" / "surfaceGenerateDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object surfaceGenerateDict; }\n"
           "output \"body.stl\";\n"
           "parts\n{\n"
           "    farField { type box; min (-2 -2 -2); max (2 2 2); divisions 2; patch farField; }\n"
           "    body { "
        << body << " patch body; flip true; }\n}\n";
    std::ofstream(c / "system" / "meshDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
           "surfaceFile \"body.stl\";\nmaxCellSize 0.4;\n"
           "localRefinement { body { cellSize 0.1; } }\n"
        << extra;
    const CommandResult g = run((binDir / "surfaceGenerate").string() + " -case " + c.string());
    EXPECT_EQ(g.status, 0) << g.output;
    return c;
}

// The mesh's mean boundary edge length and the samples of curve not on mesh edges.
int uncoveredSamples(const PolyMesh& m, const FeatureCurve& curve)
{
    const MeshAddressing addr(m);
    return pm::test::uncoveredOnCurve(m, addr, curve, 1e-3 * pm::test::meanBoundarySize(m, addr));
}

// Samples of the crossing rectangle (x = 2, y in [-0.5, 0.5], z in [-0.4, 0.6]) not on mesh
// edges, of 39 per side.
int uncoveredOnRectangle(const fs::path& caseDir)
{
    const PolyMesh m = readPolyMesh(caseDir / "constant" / "polyMesh");
    const MeshAddressing addr(m);
    const double meanSize = pm::test::meanBoundarySize(m, addr);
    const Point corner[4] = {Point(2, -0.5, -0.4), Point(2, 0.5, -0.4), Point(2, 0.5, 0.6),
                             Point(2, -0.5, 0.6)};
    int uncovered = 0;
    for (int k = 0; k < 4; ++k)
    {
        FeatureCurve side;
        side.points = {corner[k], corner[(k + 1) % 4]};
        side.arcLength = {0.0, (corner[(k + 1) % 4] - corner[k]).norm()};
        const int u = pm::test::uncoveredOnCurve(m, addr, side, 1e-3 * meanSize);
        if (u > 0)
            std::cout << "    side " << corner[k].transpose() << " -> "
                      << corner[(k + 1) % 4].transpose() << ": " << u << " of 39 off mesh edges\n";
        uncovered += u;
    }
    return uncovered;
}

struct Meshed
{
    fs::path caseDir;
    CommandResult log;
};

// The case meshed with 1 and with 2 threads: the same bytes, exit 0, Mesh OK, on the surface.
Meshed meshTwice(const std::string& name, const std::string& body)
{
    const fs::path one = piercedCase(name + "1", body), two = piercedCase(name + "2", body);
    Meshed r{one, run((binDir / "polyMesher").string() + " -case " + one.string() + " -threads 1")};
    const CommandResult r2 =
        run((binDir / "polyMesher").string() + " -case " + two.string() + " -threads 2");
    EXPECT_EQ(r.log.status, 0) << r.log.output;
    EXPECT_EQ(r2.status, 0) << r2.output;
    EXPECT_EQ(polyMeshBytes(one), polyMeshBytes(two)) << "the mesh differs between 1 and 2 threads";
    EXPECT_LT(figure(r.log.output, "fidelity: .*distance to the surface / local size: max "
                                   "([0-9.eE+-]+)"),
              0.05);
    if (fs::exists("/usr/bin/checkMesh"))
    {
        const CommandResult check =
            run("WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh -case " + one.string());
        EXPECT_NE(check.output.find("Mesh OK."), std::string::npos) << check.output;
    }
    return r;
}
} // namespace

// A smooth crossing (a circle, convex seen from the mesh): followed all along.
TEST(CrossingCapture, BallThroughTheFarFieldIsFollowedAllAlongTheCrossing)
{
    const Meshed m =
        meshTwice("ball", "type sphere; centre (2.15 0.03 -0.02); radius 0.6; levels 4;");
    ASSERT_EQ(m.log.status, 0);
    EXPECT_NE(m.log.output.find("3 pieces of 1 curves where the surface crosses itself"),
              std::string::npos)
        << m.log.output;
    const TriSurface s = readSurface(m.caseDir / "body.stl");
    const SurfaceIntersections x = surfaceIntersections(s);
    ASSERT_EQ(x.curves.size(), 1u);
    for (const Point& p : x.curves[0].points) EXPECT_NEAR(p.x(), 2.0, 1e-9);
    FeatureCurves fc;
    appendCrossingCurves(fc, x.curves);
    const PolyMesh mesh = readPolyMesh(m.caseDir / "constant" / "polyMesh");
    int uncovered = 0;
    for (const FeatureCurve& c : fc.curves) uncovered += uncoveredSamples(mesh, c);
    EXPECT_EQ(uncovered, 0);
}

// A box through the far field: its four long edges pierce the side, each at a corner of the
// crossing rectangle, and are cut there (the pieces outside the box are not followed). Those
// corners are nodes where a concave curve (the body's edge, seen from the mesh) meets two
// convex ones, the cut cube's hard case (see features_test.cpp): their node points are given a
// second face of the side (fitting/ReflexNodes, by the face's place: a crossing node has no
// surface point to measure its regions' angles at), and 7 of the 156 samples are missed (13
// before), 6 of them along the side z = 0.6.
TEST(CrossingCapture, BoxThroughTheFarFieldIsMostlyFollowedAlongTheCrossing)
{
    const Meshed m = meshTwice("box", "type box; min (1 -0.5 -0.4); max (3 0.5 0.6); divisions 3;");
    ASSERT_EQ(m.log.status, 0);
    // One crossing loop in four pieces, one per side (its corners turn by 90 degrees); the
    // 12 + 12 box edges, four of them cut in two.
    EXPECT_NE(m.log.output.find("32 curves (16 concave)"), std::string::npos) << m.log.output;
    EXPECT_NE(m.log.output.find("4 pieces of 1 curves where the surface crosses itself"),
              std::string::npos)
        << m.log.output;
    EXPECT_NE(m.log.output.find(", 4 of them found on the mesh"), std::string::npos)
        << m.log.output;
    // The rectangle's corners are reflex nodes of the crossing, all four opened.
    EXPECT_NE(m.log.output.find("4 nodes where a region is reflex had one face of it, 4 of them "
                                "given a second"),
              std::string::npos)
        << m.log.output;
    EXPECT_LE(uncoveredOnRectangle(m.caseDir), 0.05 * 4 * 39);
}

// followSurfaceCrossings no: the crossing is not looked for, and the mesh cuts the crease.
TEST(CrossingCapture, FollowSurfaceCrossingsNoLeavesTheCrossing)
{
    const fs::path c =
        piercedCase("ballOff", "type sphere; centre (2.15 0.03 -0.02); radius 0.6; levels 4;",
                    "followSurfaceCrossings no;\n");
    const CommandResult r = run((binDir / "polyMesher").string() + " -case " + c.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.find("crosses itself"), std::string::npos) << r.output;
    FeatureCurves fc;
    appendCrossingCurves(fc, surfaceIntersections(readSurface(c / "body.stl")).curves);
    const PolyMesh mesh = readPolyMesh(c / "constant" / "polyMesh");
    int uncovered = 0;
    for (const FeatureCurve& curve : fc.curves) uncovered += uncoveredSamples(mesh, curve);
    EXPECT_GT(uncovered, 100); // of 117: the boundary faces straddle the crease
}

// A crossing whose parts meet at less than the feature angle is a shallow crease, as a surface
// edge between such triangles is no feature: a ball that barely pokes through the side (its
// surface meets the side at 34 degrees) is not followed, and the mesh is still valid.
TEST(CrossingCapture, ShallowCrossingIsNotFollowed)
{
    const fs::path c =
        piercedCase("ballShallow", "type sphere; centre (2.5 0.03 -0.02); radius 0.6; levels 4;");
    const CommandResult r = run((binDir / "polyMesher").string() + " -case " + c.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("1 curves where the surface crosses itself"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("1 of those curves not followed: their parts meet at less than the "
                            "feature angle"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("Mesh OK."), std::string::npos) << r.output;
}
