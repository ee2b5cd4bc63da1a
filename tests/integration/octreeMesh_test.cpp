// octreeMesh on every shared case, its meshDict as given: it must finish, print the
// figures issue 4 asks for (leaves per level, kept leaves, tetrahedra, points, dihedral
// angles, time per step, peak memory; the counts agree with checkMesh's), and OpenFOAM's
// own checkMesh must say "Mesh OK." on the tetrahedral template it writes. Also: the
// same polyMesh bytes with 1 and 2 threads, bad settings stopping before the surface is
// read, unknown keywords warned about by name. The cases are read-only, so each runs in
// a temporary copy (surface files linked).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "IntegrationHelpers.hpp"
#include "TestScratch.hpp"
#include "core/Log.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfacePrimitives.hpp"

namespace fs = std::filesystem;

namespace
{
const fs::path casesDir = fs::path(PM_SHARED_DIR) / "cases";
const fs::path binDir = PM_BIN_DIR;

std::string slurp(const fs::path& p)
{
    std::ifstream is(p);
    std::stringstream ss;
    ss << is.rdbuf();
    return ss.str();
}

// A writable copy of the case: system/ copied, the rest linked.
fs::path copyCase(const fs::path& src)
{
    const fs::path dst = pm::test::scratchPath("octreeMesh_" + src.filename().string());
    fs::remove_all(dst);
    fs::create_directories(dst / "system");
    for (const auto& e : fs::directory_iterator(src))
    {
        if (e.path().filename() == "system" || e.path().filename() == "constant") continue;
        fs::create_symlink(e.path(), dst / e.path().filename());
    }
    for (const auto& e : fs::directory_iterator(src / "system"))
        fs::copy_file(e.path(), dst / "system" / e.path().filename());
    if (!fs::exists(dst / "system" / "controlDict"))
    {
        std::ofstream(dst / "system" / "controlDict")
            << "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n"
               "application octreeMesh;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\n"
               "endTime 1;\ndeltaT 1;\nwriteControl timeStep;\nwriteInterval 1;\n";
    }
    // checkMesh reads these too.
    if (!fs::exists(dst / "system" / "fvSchemes"))
    {
        std::ofstream(dst / "system" / "fvSchemes")
            << "FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }\n"
               "ddtSchemes { default steadyState; }\ngradSchemes { default Gauss linear; }\n"
               "divSchemes { default none; }\n"
               "laplacianSchemes { default Gauss linear corrected; }\n"
               "interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n";
    }
    if (!fs::exists(dst / "system" / "fvSolution"))
    {
        std::ofstream(dst / "system" / "fvSolution")
            << "FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }\n"
               "solvers {}\n";
    }
    return dst;
}

int run(const std::string& command, const fs::path& log)
{
    const int rc = std::system((command + " > " + log.string() + " 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
} // namespace

class OctreeMeshCase : public ::testing::TestWithParam<std::string>
{
};

TEST_P(OctreeMeshCase, FinishesAndOpenFoamCheckMeshSaysOK)
{
    const fs::path src = casesDir / GetParam();
    if (!fs::exists(src / "system" / "meshDict")) GTEST_SKIP() << src << " is not there";
    if (!fs::exists("/usr/bin/checkMesh")) GTEST_SKIP() << "OpenFOAM's checkMesh is not installed";
    const fs::path dir = copyCase(src);
    const int rc =
        run((binDir / "octreeMesh").string() + " -case " + dir.string(), dir / "log.octreeMesh");
    ASSERT_EQ(rc, 0) << slurp(dir / "log.octreeMesh");
    const std::string log = slurp(dir / "log.octreeMesh");
    using pm::itest::figure;
    // Leaves per level: the table header and at least one row "level size leaves kept".
    EXPECT_NE(log.find("level   cell size      leaves        kept"), std::string::npos) << log;
    EXPECT_GT(figure(log, R"(\n    \d+\t[0-9.e+-]+\t(\d+)\t\d+\n)"), 0) << log;
    const double kept = figure(log, R"(kept leaves (\d+) of \d+; octree [0-9.e+-]+ s)");
    EXPECT_GT(kept, 0) << log;
    const double nTets = figure(log, R"(Tetrahedral template: (\d+) tetrahedra)");
    const double nPoints = figure(log, R"(Tetrahedral template: \d+ tetrahedra, (\d+) points in)");
    const double minDihedral = figure(log, R"(dihedral angles min ([0-9.e+-]+) max)");
    const double maxDihedral = figure(log, R"(dihedral angles min [0-9.e+-]+ max ([0-9.e+-]+))");
    EXPECT_GT(minDihedral, 0.0) << log;
    EXPECT_LT(minDihedral, maxDihedral) << log;
    EXPECT_LT(maxDihedral, 180.0) << log;
    // Time per step and peak memory.
    EXPECT_GE(figure(log, R"(points in ([0-9.e+-]+) s \()"), 0.0) << log;
    EXPECT_GE(figure(log, R"(\(polyMesh ([0-9.e+-]+) s, write [0-9.e+-]+ s\))"), 0.0) << log;
    EXPECT_GT(figure(log, R"(peak memory ([0-9.]+) [KMG]iB \(([0-9.e+-]+) bytes per tetrahedron)"),
              0.0)
        << log;
    const int rcCheck =
        run("env WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh -case " + dir.string(),
            dir / "log.checkMesh");
    const std::string check = slurp(dir / "log.checkMesh");
    EXPECT_EQ(rcCheck, 0) << check;
    EXPECT_NE(check.find("Mesh OK."), std::string::npos) << check;
    // What octreeMesh says it wrote is what checkMesh read: one cell per tetrahedron.
    EXPECT_EQ(figure(check, R"(\n\s*cells:\s*(\d+))"), nTets) << check;
    EXPECT_EQ(figure(check, R"(\n\s*points:\s*(\d+))"), nPoints) << check;
    EXPECT_EQ(figure(check, R"(\n\s*tetrahedra:\s*(\d+))"), nTets) << check;
    if (!HasFailure()) fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(SharedCases, OctreeMeshCase,
                         ::testing::Values("cutCubeOctree", "socketOctree", "sBendOctree",
                                           "elbow_90degree", "singleOrifice", "multipleOrifices",
                                           "asmoOctree"));
// sawOctree (6.9 M tetrahedra) is measured in bench/octree, not here: it alone would take
// minutes of the test budget.

TEST(OctreeMesh, BadMeshDictStopsBeforeAnyWork)
{
    const fs::path dir = pm::test::scratchPath("octreeMesh_bad");
    fs::remove_all(dir);
    fs::create_directories(dir / "system");
    std::ofstream(dir / "system" / "meshDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
           "surfaceFile \"missing.stl\";\nmaxCellSize -1;\n";
    const int rc = run((binDir / "octreeMesh").string() + " -case " + dir.string(), dir / "log");
    const std::string log = slurp(dir / "log");
    EXPECT_NE(rc, 0);
    EXPECT_NE(log.find("maxCellSize"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "constant" / "polyMesh"));
    fs::remove_all(dir);
}

// Issue 4: "the output is identical with 1 and 2 threads", end to end: the polyMesh
// octreeMesh writes, byte for byte, on shared cases with localRefinement by patch and
// by subset (sBend, socket) and with automatic refinement (cutCube has minCellSize).
TEST(OctreeMesh, SamePolyMeshWithOneAndTwoThreads)
{
    for (const char* name : {"sBendOctree", "socketOctree", "cutCubeOctree"})
    {
        SCOPED_TRACE(name);
        const fs::path src = casesDir / name;
        if (!fs::exists(src / "system" / "meshDict")) GTEST_SKIP() << src << " is not there";
        const fs::path one = copyCase(src);
        const fs::path two = one.string() + "_2";
        fs::remove_all(two);
        fs::rename(one, two);
        const fs::path first = copyCase(src);
        ASSERT_EQ(run((binDir / "octreeMesh").string() + " -threads 1 -case " + first.string(),
                      first / "log"),
                  0)
            << slurp(first / "log");
        ASSERT_EQ(run((binDir / "octreeMesh").string() + " -threads 2 -case " + two.string(),
                      two / "log"),
                  0)
            << slurp(two / "log");
        const std::string a = pm::itest::polyMeshBytes(first), b = pm::itest::polyMeshBytes(two);
        EXPECT_GT(a.size(), 1000u);
        EXPECT_TRUE(a == b) << "polyMesh differs between 1 and 2 threads";
        if (!HasFailure())
        {
            fs::remove_all(first);
            fs::remove_all(two);
        }
    }
}

namespace
{
// A case with a small closed box surface and the given meshDict body.
fs::path boxCase(const std::string& name, const std::string& dictBody)
{
    const fs::path dir = pm::test::scratchPath("octreeMesh_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir / "system");
    pm::setInfoQuiet(true);
    pm::writeSurface(dir / "box.stl",
                     pm::makeBox(pm::Point(0, 0, 0), pm::Point(1, 1, 1), 2, "walls"));
    pm::setInfoQuiet(false);
    std::ofstream(dir / "system" / "meshDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
        << dictBody;
    return dir;
}
} // namespace

// Issue 4: bad settings stop with a clear error before any work. Each meshDict has one
// mistake; octreeMesh must exit non-zero, name the keyword (and the meshDict), not read
// the surface ("Read <file>: ..." is its first line of work) and write no polyMesh.
TEST(OctreeMesh, EachBadSettingStopsBeforeTheSurfaceIsRead)
{
    struct Bad
    {
        const char* name;
        std::string dict;
        std::vector<std::string> expected;
    };
    const std::vector<Bad> cases = {
        {"noMax", "surfaceFile \"box.stl\";\n", {"maxCellSize"}},
        {"zeroMax",
         "surfaceFile \"box.stl\";\nmaxCellSize 0;\n",
         {"maxCellSize", "positive", "line 3"}},
        {"negativeMax",
         "surfaceFile \"box.stl\";\nmaxCellSize -0.5;\n",
         {"maxCellSize", "positive", "line 3"}},
        {"minAboveMax",
         "surfaceFile \"box.stl\";\nmaxCellSize 0.2;\nminCellSize 0.5;\n",
         {"minCellSize", "larger than maxCellSize", "line 4"}},
        {"negativeRadius",
         "surfaceFile \"box.stl\";\nmaxCellSize 0.2;\nobjectRefinements\n{\n    ball\n    {\n"
         "        type sphere;\n        centre (0.5 0.5 0.5);\n        radius -0.1;\n"
         "        cellSize 0.05;\n    }\n}\n",
         {"radius", "ball", "line 10"}},
        {"negativeConeRadius",
         "surfaceFile \"box.stl\";\nmaxCellSize 0.2;\nobjectRefinements { c { type cone; "
         "p0 (0 0 0); p1 (1 0 0); radius0 0.1; radius1 -0.1; cellSize 0.05; } }\n",
         {"radius1", "line 4"}},
        {"missingSurface",
         "surfaceFile \"nothere.stl\";\nmaxCellSize 0.2;\n",
         {"nothere.stl", "does not exist", "line 2"}},
    };
    for (const Bad& c : cases)
    {
        SCOPED_TRACE(c.name);
        const fs::path dir = boxCase(std::string("bad_") + c.name, c.dict);
        const int rc =
            run((binDir / "octreeMesh").string() + " -case " + dir.string(), dir / "log");
        const std::string log = slurp(dir / "log");
        EXPECT_NE(rc, 0) << log;
        EXPECT_NE(log.find("From file: " + (dir / "system" / "meshDict").string()),
                  std::string::npos)
            << log;
        for (const std::string& e : c.expected)
            EXPECT_NE(log.find(e), std::string::npos) << e << " in\n" << log;
        EXPECT_EQ(log.find("Read "), std::string::npos) << "work started:\n" << log;
        EXPECT_FALSE(fs::exists(dir / "constant" / "polyMesh"));
        if (!HasFailure()) fs::remove_all(dir);
    }
}

// Issue 4: unimplemented or unknown meshDict keywords are warned about by name, never
// ignored silently; the run goes on.
TEST(OctreeMesh, UnknownKeywordsAreWarnedAboutByName)
{
    const fs::path dir =
        boxCase("unknown", "surfaceFile \"box.stl\";\nmaxCellSize 0.25;\n"
                           "maxCelSize 0.1;\nanisotropicSources { }\n"
                           "localRefinement { walls { cellSize 0.125; thickness 1; } }\n");
    const int rc =
        run((binDir / "octreeMesh").string() + " -noTemplate -case " + dir.string(), dir / "log");
    const std::string log = slurp(dir / "log");
    ASSERT_EQ(rc, 0) << log;
    EXPECT_NE(log.find("Warning : unknown meshDict keyword 'maxCelSize' ("), std::string::npos)
        << log;
    EXPECT_NE(log.find("'anisotropicSources'"), std::string::npos) << log;
    EXPECT_NE(log.find("not implemented"), std::string::npos) << log;
    EXPECT_NE(log.find("unknown keyword 'thickness'"), std::string::npos) << log;
    if (!HasFailure()) fs::remove_all(dir);
}

// Issue 4: -writeOctree writes the kept leaves as VTK: one voxel per kept leaf, with
// the level and status (inside / boundary) of each.
TEST(OctreeMesh, WriteOctreeWritesTheKeptLeavesAsVtk)
{
    const fs::path dir = boxCase("writeOctree", "surfaceFile \"box.stl\";\nmaxCellSize 0.25;\n"
                                                "boundaryCellSize 0.125;\n");
    const int rc =
        run((binDir / "octreeMesh").string() + " -writeOctree -noTemplate -case " + dir.string(),
            dir / "log");
    const std::string log = slurp(dir / "log");
    ASSERT_EQ(rc, 0) << log;
    const double kept = pm::itest::figure(log, R"(kept leaves (\d+) of)");
    ASSERT_GT(kept, 0) << log;
    const std::string vtk = slurp(dir / "VTK" / "octreeLeaves.vtk");
    const long n = static_cast<long>(kept);
    EXPECT_NE(vtk.find("CELLS " + std::to_string(n) + " " + std::to_string(9 * n) + "\n"),
              std::string::npos)
        << vtk.substr(0, 300);
    EXPECT_NE(vtk.find("CELL_TYPES " + std::to_string(n) + "\n"), std::string::npos);
    EXPECT_NE(vtk.find("SCALARS level int 1"), std::string::npos);
    EXPECT_NE(vtk.find("SCALARS status int 1"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "constant" / "polyMesh")); // -noTemplate
    if (!HasFailure()) fs::remove_all(dir);
}
