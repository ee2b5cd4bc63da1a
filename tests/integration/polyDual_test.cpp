// polyDual on tet meshes made by OpenFOAM (gmshToFoam) and by us (BCC lattice, and the
// octreeMesh templates of the shared cases where octreeMesh exists): OpenFOAM's own
// checkMesh must say "Mesh OK" on the plain and on the morphed dual.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../dual/TetFixtures.hpp"
#include "TestScratch.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace fs = std::filesystem;

namespace
{
const fs::path binDir = PM_BIN_DIR;
const fs::path sourceDir = PM_SOURCE_DIR;

std::string readAll(const fs::path& file)
{
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Runs a command, its output in log; returns the exit status.
int run(const std::string& command, const fs::path& log)
{
    const std::string full =
        "env WM_PROJECT_DIR=/usr/share/openfoam " + command + " > " + log.string() + " 2>&1";
    return std::system(full.c_str());
}

void writeFoamFiles(const fs::path& caseDir)
{
    fs::create_directories(caseDir / "system");
    const std::string header = "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class "
                               "dictionary;\n    object ";
    std::ofstream(caseDir / "system/controlDict")
        << header << "controlDict;\n}\napplication simpleFoam;\nstartFrom startTime;\n"
        << "startTime 0;\nstopAt endTime;\nendTime 1;\ndeltaT 1;\nwriteControl timeStep;\n"
        << "writeInterval 1;\nwriteFormat binary;\nwritePrecision 12;\n";
    std::ofstream(caseDir / "system/fvSchemes")
        << header << "fvSchemes;\n}\nddtSchemes { default steadyState; }\n"
        << "gradSchemes { default Gauss linear; }\ndivSchemes { default none; }\n"
        << "laplacianSchemes { default Gauss linear corrected; }\n"
        << "interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n";
    std::ofstream(caseDir / "system/fvSolution") << header << "fvSolution;\n}\n";
}

bool haveOpenFoam()
{
    return fs::exists("/usr/bin/checkMesh") && fs::exists("/usr/share/openfoam");
}

fs::path freshCase(const std::string& name)
{
    const fs::path dir = pm::test::scratchPath("polyDual_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir / "constant");
    writeFoamFiles(dir);
    return dir;
}

// polyDual (with extra arguments) on a copy of the tet mesh, then OpenFOAM's checkMesh.
void dualAndCheck(const fs::path& caseDir, const fs::path& tetMesh, const std::string& extra)
{
    SCOPED_TRACE(caseDir.string() + " polyDual " + extra);
    const fs::path polyMesh = caseDir / "constant/polyMesh";
    fs::remove_all(polyMesh);
    fs::copy(tetMesh, polyMesh, fs::copy_options::recursive);
    const fs::path log = caseDir / ("polyDual" + extra + ".log");
    ASSERT_EQ(run((binDir / "polyDual").string() + " -case " + caseDir.string() + " " + extra, log),
              0)
        << readAll(log);
    const std::string out = readAll(log);
    if (extra.find("-noMorph") == std::string::npos)
    {
        EXPECT_NE(out.find("Boundary faces per cell (after morph)"), std::string::npos) << out;
        // The morph's promise, read back from the written mesh: one boundary face per cell
        // (with -splitByPatch, one per patch the cell touches).
        if (extra.find("-splitByPatch") == std::string::npos)
        {
            const pm::PolyMesh m = pm::readPolyMesh(polyMesh);
            std::vector<pm::label> perCell(m.nCells(), 0);
            pm::label multi = 0;
            for (pm::label f = m.nInternalFaces(); f < m.nFaces(); ++f)
            {
                multi += ++perCell[m.owner[f]] == 2;
            }
            EXPECT_EQ(multi, 0) << "cells with several boundary faces\n" << out;
        }
    }
    const fs::path checkLog = caseDir / ("checkMesh" + extra + ".log");
    run("/usr/bin/checkMesh -case " + caseDir.string(), checkLog);
    const std::string check = readAll(checkLog);
    EXPECT_NE(check.find("Mesh OK."), std::string::npos) << out << check;
}
} // namespace

TEST(PolyDualUtility, GmshToFoamTetMesh)
{
    if (!haveOpenFoam() || !fs::exists("/usr/bin/gmshToFoam"))
    {
        GTEST_SKIP() << "OpenFOAM (checkMesh, gmshToFoam) not installed";
    }
    if (std::system("python3 -c 1 > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
    const fs::path dir = freshCase("gmsh");
    const fs::path msh = dir / "tets.msh";
    ASSERT_EQ(run("python3 " + (sourceDir / "bench/polyDual/make_tet_gmsh.py").string() + " 12 " +
                      msh.string() + " 0.15",
                  dir / "make.log"),
              0);
    ASSERT_EQ(run("/usr/bin/gmshToFoam -case " + dir.string() + " " + msh.string(),
                  dir / "gmshToFoam.log"),
              0)
        << readAll(dir / "gmshToFoam.log");
    fs::remove_all(dir / "tetMesh");
    fs::copy(dir / "constant/polyMesh", dir / "tetMesh", fs::copy_options::recursive);
    // gmshToFoam leaves zone files the dual does not carry over.
    for (const char* zone : {"cellZones", "faceZones", "pointZones", "sets"})
    {
        fs::remove_all(dir / "tetMesh" / zone);
    }
    dualAndCheck(dir, dir / "tetMesh", "-noMorph");
    dualAndCheck(dir, dir / "tetMesh", "");
    dualAndCheck(dir, dir / "tetMesh", "-splitByPatch");
}

// With system/meshDict naming a surface, the boundary faces take the patch of the
// nearest surface triangle: a unit box whose six sides are six STL solids.
TEST(PolyDualUtility, PatchesFromTheMeshDictSurface)
{
    if (!haveOpenFoam()) GTEST_SKIP() << "OpenFOAM checkMesh not installed";
    const fs::path dir = freshCase("surface");
    const pm::test::Tets t = pm::test::kuhnBlock(8, 8, 8, 0.125, 0.1);
    pm::writePolyMesh(pm::test::toTetPolyMesh(t), dir / "tetMesh");
    fs::create_directories(dir / "constant/triSurface");
    {
        std::ofstream stl(dir / "constant/triSurface/box.stl");
        const char* names[6] = {"left", "right", "front", "back", "bottom", "top"};
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side)
            {
                stl << "solid " << names[2 * axis + side] << "\n";
                const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
                double q[4][3];
                const int loop[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
                for (int k = 0; k < 4; ++k)
                {
                    q[k][axis] = side;
                    q[k][a1] = loop[k][0];
                    q[k][a2] = loop[k][1];
                }
                for (const auto& tri : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}})
                {
                    stl << " facet normal 0 0 0\n  outer loop\n";
                    for (int k : tri)
                    {
                        stl << "   vertex " << q[k][0] << ' ' << q[k][1] << ' ' << q[k][2] << "\n";
                    }
                    stl << "  endloop\n endfacet\n";
                }
                stl << "endsolid " << names[2 * axis + side] << "\n";
            }
    }
    std::ofstream(dir / "system/meshDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
        << "surfaceFile \"constant/triSurface/box.stl\";\nmaxCellSize 0.1;\n";
    dualAndCheck(dir, dir / "tetMesh", "");
    const std::string boundary = readAll(dir / "constant/polyMesh/boundary");
    for (const char* name : {"left", "right", "front", "back", "bottom", "top"})
    {
        EXPECT_NE(boundary.find(name), std::string::npos) << boundary;
    }
    EXPECT_EQ(boundary.find("walls"), std::string::npos) << boundary;
    // -noSurface keeps the tet mesh's own patch.
    dualAndCheck(dir, dir / "tetMesh", "-noSurface");
    EXPECT_NE(readAll(dir / "constant/polyMesh/boundary").find("walls"), std::string::npos);
}

TEST(PolyDualUtility, BccTetMesh)
{
    if (!haveOpenFoam()) GTEST_SKIP() << "OpenFOAM checkMesh not installed";
    const fs::path dir = freshCase("bcc");
    const pm::test::Tets t = pm::test::bccBlock(10, 0.1);
    pm::writePolyMesh(pm::test::toTetPolyMesh(t), dir / "tetMesh");
    dualAndCheck(dir, dir / "tetMesh", "-noMorph");
    dualAndCheck(dir, dir / "tetMesh", "");
}

TEST(PolyDualUtility, RejectsAMeshThatIsNotTetrahedral)
{
    const fs::path dir = freshCase("hex");
    // One hex: 8 points, 6 quads.
    pm::PolyMesh m;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i) m.points.emplace_back(i, j, k);
    const pm::label faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                   {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : faces) m.addFace(f, 0, -1);
    pm::Patch p;
    p.name = "walls";
    p.start = 0;
    p.size = 6;
    m.patches.push_back(p);
    m.setNCells(1);
    pm::writePolyMesh(m, dir / "constant/polyMesh");
    const fs::path log = dir / "polyDual.log";
    EXPECT_NE(run((binDir / "polyDual").string() + " -case " + dir.string(), log), 0);
    EXPECT_NE(readAll(log).find("tetrahedral"), std::string::npos) << readAll(log);
}

// The tet templates of the shared cases, where octreeMesh exists.
TEST(PolyDualUtility, SharedCaseTemplates)
{
    const fs::path cases = fs::path(PM_SHARED_DIR) / "cases";
    if (!haveOpenFoam()) GTEST_SKIP() << "OpenFOAM checkMesh not installed";
    if (!fs::exists(cases)) GTEST_SKIP() << "no " << cases;
    ASSERT_TRUE(fs::exists(binDir / "octreeMesh")) << "octreeMesh not built";
    const char* only = std::getenv("PM_POLYDUAL_CASES"); // e.g. "cutCubeOctree" to limit
    int done = 0;
    for (const auto& entry : fs::directory_iterator(cases))
    {
        const std::string name = entry.path().filename().string();
        if (only && std::string(only).find(name) == std::string::npos) continue;
        // sawOctree's 6.9 M tetrahedra take minutes: bench/polyDual measures it; name it in
        // PM_POLYDUAL_CASES to include it here.
        if (!only && name == "sawOctree") continue;
        if (!fs::exists(entry.path() / "system/meshDict")) continue;
        const fs::path dir = pm::test::scratchPath("polyDual_case_" + name);
        fs::remove_all(dir);
        fs::copy(entry.path(), dir, fs::copy_options::recursive);
        writeFoamFiles(dir);
        fs::remove_all(dir / "constant/polyMesh");
        const fs::path log = dir / "octreeMesh.log";
        if (run((binDir / "octreeMesh").string() + " -case " + dir.string(), log) != 0)
        {
            ADD_FAILURE() << name << ": octreeMesh failed\n" << readAll(log);
            continue;
        }
        fs::copy(dir / "constant/polyMesh", dir / "tetMesh", fs::copy_options::recursive);
        dualAndCheck(dir, dir / "tetMesh", "-noMorph");
        dualAndCheck(dir, dir / "tetMesh", "");
        ++done;
    }
    if (done == 0) GTEST_SKIP() << "no case with a meshDict";
}
