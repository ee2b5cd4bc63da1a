// Tolerance of bad geometry: surfaces made dirty on purpose from clean ones, each defect on
// its own (tutorials/dirtyAssembly mixes mild ones in one case), meshed by polyMesher and
// judged by OpenFOAM's checkMesh (our own when OpenFOAM is absent). Besides "Mesh OK" the
// mesh volume is compared with the volume known on paper: a hole that leaked, a region
// chosen wrongly or a wall fitted to the wrong copy shows there.
#include <gtest/gtest.h>

#include "IntegrationHelpers.hpp"
#include "TestScratch.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "mesh/PolyMeshIO.hpp"
#include "quality/MeshGeometry.hpp"
#include "surface/SurfaceEdges.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfacePrimitives.hpp"

namespace fs = std::filesystem;
using namespace pm::itest;
using namespace pm;

namespace
{
const fs::path binDir = PM_BIN_DIR;

// The volumes on paper are of the exact shapes; the triangulations lose a little.
constexpr double sphereVolume(double r)
{
    return 4.0 / 3.0 * M_PI * r * r * r;
}

// A case in a directory of its own (tests run in parallel processes).
fs::path writeCase(const std::string& name, const TriSurface& surface, const std::string& dict)
{
    const fs::path dir = pm::test::scratchPath("dirty_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir / "system");
    fs::create_directories(dir / "constant" / "triSurface");
    writeSurface(dir / "constant" / "triSurface" / (name + ".stl"), surface);
    std::ofstream(dir / "system" / "meshDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
        << "surfaceFile \"constant/triSurface/" << name << ".stl\";\n"
        << dict << "\n";
    // OpenFOAM's checkMesh needs a controlDict.
    std::ofstream(dir / "system" / "controlDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n"
           "application simpleFoam; startFrom startTime; startTime 0; stopAt endTime;\n"
           "endTime 1; deltaT 1; writeControl timeStep; writeInterval 1;\n";
    return dir;
}

struct Judgement
{
    bool ok = false;
    double volume = -1, maxNonOrth = -1, maxSkewness = -1;
    double fidelityMax = -1; // the last fitting's farthest boundary point, over the local size
    std::string log;
};

// polyMesher, then checkMesh: OpenFOAM's if installed, ours otherwise.
Judgement meshAndCheck(const fs::path& dir)
{
    Judgement j;
    const CommandResult mesher = run((binDir / "polyMesher").string() + " -case " + dir.string());
    EXPECT_EQ(mesher.status, 0) << mesher.output;
    if (mesher.status != 0) return j;
    // Points the fitting left off the surface are warned of, and only then (the last fitting's
    // fidelity line: a fitting may be run twice).
    const std::regex above("; ([0-9]+) points above 0.05");
    std::smatch m;
    std::string last;
    for (auto it = mesher.output.cbegin(); std::regex_search(it, mesher.output.cend(), m, above);
         it = m[0].second)
        last = m[1];
    const std::regex farthest("distance to the surface / local size: max ([0-9.eE+-]+)");
    for (auto it = mesher.output.cbegin(); std::regex_search(it, mesher.output.cend(), m, farthest);
         it = m[0].second)
        j.fidelityMax = std::stod(m[1]);
    const bool warned = mesher.output.find("boundary points lie farther than") != std::string::npos;
    if (!last.empty())
    {
        EXPECT_EQ(warned, last != "0") << mesher.output;
    }
    std::cout << "    points off the surface: " << (last.empty() ? "?" : last)
              << (warned ? " (warned)" : "") << std::endl;
    const bool openFoam = fs::exists("/usr/bin/checkMesh");
    const CommandResult check =
        run(openFoam ? "WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh -case " + dir.string()
                     : (binDir / "checkMesh").string() + " -case " + dir.string());
    j.log = check.output;
    j.ok = check.output.find("Mesh OK.") != std::string::npos;
    j.volume = figure(check.output, "Total volume = ([0-9.eE+-]+)");
    j.maxNonOrth = figure(check.output, "Mesh non-orthogonality Max: ([0-9.eE+-]+)");
    j.maxSkewness = figure(check.output, "Max skewness = ([0-9.eE+-]+)");
    std::cout << "    " << dir.filename().string() << (openFoam ? " (OpenFOAM" : " (our")
              << " checkMesh): " << (j.ok ? "Mesh OK" : "FAILED") << ", volume " << j.volume
              << ", max non-orthogonality " << j.maxNonOrth << ", max skewness " << j.maxSkewness
              << std::endl;
    return j;
}

void expectValid(const Judgement& j, double expectedVolume, double relTol)
{
    EXPECT_TRUE(j.ok) << j.log;
    EXPECT_NEAR(j.volume, expectedVolume, relTol * expectedVolume) << j.log;
    EXPECT_GT(j.maxNonOrth, 0.0);
    EXPECT_LT(j.maxNonOrth, 70.0) << j.log;
    EXPECT_LT(j.maxSkewness, 4.0) << j.log;
}

// The largest extent of a connected set of open edges (one hole), by brute force.
double largestHoleDiameter(const TriSurface& s, int* nHoles)
{
    const SurfaceEdges edges(s);
    std::vector<std::array<label, 2>> open;
    for (label e = 0; e < edges.nEdges(); ++e)
        if (edges.nFaces(e) == 1) open.push_back(edges.edges[e]);
    // Union of the open edges' points.
    std::map<label, label> parent;
    auto find = [&](label a)
    {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    for (const auto& e : open)
    {
        parent.try_emplace(e[0], e[0]);
        parent.try_emplace(e[1], e[1]);
        parent[find(e[0])] = find(e[1]);
    }
    std::map<label, std::vector<label>> holes;
    for (const auto& [p, unused] : parent) holes[find(p)].push_back(p);
    double largest = 0;
    for (const auto& [root, pts] : holes)
        for (label a : pts)
            for (label b : pts) largest = std::max(largest, (s.points[a] - s.points[b]).norm());
    *nHoles = static_cast<int>(holes.size());
    return largest;
}
} // namespace

// (a) A sphere with holes punched in it, each narrower than the cell size: the octree
// seals them, the fitted boundary spans them and the volume is the sphere's.
TEST(DirtySurfaces, HolesSmallerThanTheCellSize)
{
    const double cell = 0.1;
    TriSurface s = makeSphere(Point(0, 0, 0), 1.0, 6, "wall");
    punchHoles(s, 8, 0.025, 11);
    int nHoles = 0;
    const double diameter = largestHoleDiameter(s, &nHoles);
    ASSERT_GE(nHoles, 6) << "the holes should be apart";
    ASSERT_GT(diameter, 0.5 * cell);
    ASSERT_LT(diameter, cell) << "the test wants holes smaller than the cell size";
    const fs::path dir = writeCase("holes", s, "maxCellSize " + std::to_string(cell) + ";");
    expectValid(meshAndCheck(dir), sphereVolume(1.0), 0.01);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// (a') Holes where the fitting has the least freedom: on a corner, across a sharp edge
// and in the middle of a face of a box, each narrower than the cell size.
TEST(DirtySurfaces, HolesOnCornersAndEdges)
{
    const double cell = 0.08;
    TriSurface s = makeBox(Point(0, 0, 0), Point(1, 1, 1), 40, "box");
    const std::vector<Point> holes = {Point(1, 1, 1), Point(0.5, 0, 0), Point(0, 0.3, 1),
                                      Point(0.5, 0.5, 0), Point(1, 0.61, 0.37)};
    std::vector<std::array<label, 3>> kept;
    std::vector<label> keptPatch;
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        bool inHole = false;
        for (const Point& h : holes) inHole = inHole || (s.centre(t) - h).norm() < 0.03;
        if (inHole) continue;
        kept.push_back(s.triangles[t]);
        keptPatch.push_back(s.trianglePatch[t]);
    }
    s.triangles.swap(kept);
    s.trianglePatch.swap(keptPatch);
    int nHoles = 0;
    const double diameter = largestHoleDiameter(s, &nHoles);
    ASSERT_EQ(nHoles, int(holes.size()));
    ASSERT_LT(diameter, cell) << "the test wants holes smaller than the cell size";
    const fs::path dir = writeCase("boxHoles", s, "maxCellSize " + std::to_string(cell) + ";");
    expectValid(meshAndCheck(dir), 1.0, 0.01);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// (b) Two overlapping spheres, the second one given twice (once exactly, once finer and
// under another patch name): the domain is the union, walls inside it are ignored.
TEST(DirtySurfaces, OverlappingDuplicateParts)
{
    TriSurface s = makeSphere(Point(0, 0, 0), 1.0, 5, "big");
    appendSurface(s, makeSphere(Point(1.0, 0, 0), 0.6, 4, "small"));
    appendSurface(s, makeSphere(Point(1.0, 0, 0), 0.6, 4, "small"));
    appendSurface(s, makeSphere(Point(1.0, 0, 0), 0.6, 5, "smallCopy"));
    // Union of the spheres: both volumes less the lens they share (centres d apart).
    const double R = 1.0, r = 0.6, d = 1.0;
    const double lens = M_PI * std::pow(R + r - d, 2) *
                        (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) /
                        (12 * d);
    const fs::path dir = writeCase("overlap", s, "maxCellSize 0.1;");
    expectValid(meshAndCheck(dir), sphereVolume(R) + sphereVolume(r) - lens, 0.015);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// (c) A small box stuck through the wall of a big one: a self-intersecting surface whose
// inner part must not matter. The union has concave edges where the two meet.
TEST(DirtySurfaces, SelfIntersectingAppendage)
{
    TriSurface s = makeBox(Point(0, 0, 0), Point(1, 1, 1), 4, "body");
    appendSurface(s, makeBox(Point(0.7, 0.42, 0.38), Point(1.32, 0.62, 0.58), 2, "appendage"));
    const double outside = 0.32 * 0.2 * 0.2;
    const fs::path dir = writeCase("appendage", s, "maxCellSize 0.05;");
    const Judgement j = meshAndCheck(dir);
    expectValid(j, 1.0 + outside, 0.004);
    // Every boundary face lies on the union's surface: none inside either box by more than a
    // quarter of the cell size. The walls each part has inside the other are not boundary: the
    // concave-corner peel took them for the solid's corners and left cavities along them, up
    // to 0.155 deep, whose points the fitting could not bring to the surface (145 points off,
    // up to 4 local sizes), and the feature capture followed the edges buried in the body.
    const PolyMesh mesh = readPolyMesh(dir / "constant" / "polyMesh");
    const std::array<std::array<Point, 2>, 2> boxes = {
        {{Point(0, 0, 0), Point(1, 1, 1)}, {Point(0.7, 0.42, 0.38), Point(1.32, 0.62, 0.58)}}};
    double deepest = -1.0;
    for (label f = mesh.nInternalFaces(); f < mesh.nFaces(); ++f)
    {
        Point c;
        Vector area;
        faceCentreAndArea(mesh, f, c, area);
        for (const auto& [lo, hi] : boxes)
            deepest = std::max(deepest, std::min((c - lo).minCoeff(), (hi - c).minCoeff()));
    }
    EXPECT_LT(deepest, 0.25 * 0.05);
    EXPECT_GE(j.fidelityMax, 0.0);
    EXPECT_LT(j.fidelityMax, 0.5);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// (d) External flow, a sphere in a far-field box, a third of all triangles flipped and no
// locationInMesh: the orientation vote must still pick the fluid, not the sphere's inside.
TEST(DirtySurfaces, FlippedTriangles)
{
    TriSurface s = makeBox(Point(-2, -2, -2), Point(2, 2, 2), 4, "farField");
    TriSurface body = makeSphere(Point(0.1, 0.05, 0), 0.5, 5, "body");
    flipAll(body); // normals out of the fluid: into the sphere
    appendSurface(s, body);
    flipRandomTriangles(s, 0.3, 5);
    const fs::path dir =
        writeCase("flipped", s, "maxCellSize 0.4;\nlocalRefinement { body { cellSize 0.1; } }");
    expectValid(meshAndCheck(dir), 64.0 - sphereVolume(0.5), 0.005);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// (e) A real machined part polyMesher has never seen: OpenFOAM's flange (snappyHexMesh's
// tutorial geometry), read by path, sharp convex and concave edges and small holes.
TEST(DirtySurfaces, OpenFoamFlange)
{
    const fs::path flange = "/usr/share/doc/openfoam-examples/examples/resources/geometry/"
                            "flange.stl.gz";
    if (!fs::exists(flange)) GTEST_SKIP() << flange << " is absent (Debian openfoam-examples)";
    const TriSurface s = readSurface(flange);
    const fs::path dir = writeCase("flange", s, "maxCellSize 0.0012;");
    // The flange's volume, from the divergence theorem on its (closed) surface.
    double volume = 0;
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        const auto& tri = s.triangles[t];
        volume += s.points[tri[0]].dot(s.points[tri[1]].cross(s.points[tri[2]])) / 6.0;
    }
    expectValid(meshAndCheck(dir), std::abs(volume), 0.02);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// (f) surfaceAddBox around a body whose normals all point the wrong way (into the fluid, as
// a CAD export of the solid has them): the box it adds and the locationInMesh it prints
// give the fluid, whatever the body's orientation.
TEST(DirtySurfaces, FarFieldBoxAroundAnInsideOutBody)
{
    const fs::path dir = writeCase("addBox", makeSphere(Point(0, 0, 0), 0.5, 4, "body"),
                                   "maxCellSize 0.3;\n"
                                   "localRefinement { \"(?!farField).*\" { cellSize 0.075; } }");
    const fs::path surface = dir / "constant" / "triSurface" / "addBox.stl";
    const CommandResult add = run((binDir / "surfaceAddBox").string() + " " + surface.string() +
                                  " " + surface.string() + " -margins 1");
    ASSERT_EQ(add.status, 0) << add.output;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(add.output, m, std::regex("locationInMesh \\([^)]*\\);")))
        << add.output;
    std::ofstream(dir / "system" / "meshDict", std::ios::app) << m[0] << "\n";
    // The box spans the sphere's bounding box plus one diameter on each side.
    expectValid(meshAndCheck(dir), 27.0 - sphereVolume(0.5), 0.005);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// (g) A machined T-block exported inside out (every normal into the part, the fluid): the
// region is the only closed one, and the feature curves' concavity is taken from the mesh, not
// from the normals, so its two concave edges stay concave (main took 22 of its 24 edges as
// concave, and with the concave-corner peel's orientation taken from the normals where the
// nearest wall is edge-on to the template, left 11 points off the surface there).
TEST(DirtySurfaces, InsideOutPartKeepsItsConcaveEdges)
{
    TriSurface s = makeExtrudedPolygon(
        {{0, 0}, {3, 0}, {3, 1}, {2, 1}, {2, 2.5}, {1, 2.5}, {1, 1}, {0, 1}}, 0, 1, "block");
    flipAll(s);
    const fs::path dir =
        writeCase("insideOutPart", s, "maxCellSize 0.1;\nboundaryCellSize 0.05;\nfeatureAngle 45;");
    const CommandResult mesher = run((binDir / "polyMesher").string() + " -case " + dir.string());
    ASSERT_EQ(mesher.status, 0) << mesher.output;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(mesher.output, m,
                                  std::regex("feature chains: (\\d+) curves \\((\\d+) concave\\)")))
        << mesher.output;
    EXPECT_EQ(std::stoi(m[1]), 24);
    EXPECT_EQ(std::stoi(m[2]), 2) << "concave curves of the inside-out T-block";
    // And the boundary on the surface (main: 11 points off at the concave edges).
    ASSERT_TRUE(std::regex_search(mesher.output, m, std::regex("; (\\d+) points above 0.05")))
        << mesher.output;
    EXPECT_EQ(std::stoi(m[1]), 0) << "points off the surface";
    expectValid(meshAndCheck(dir), 4.5, 0.01);
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}
