// Case: the paths of a case directory, surfaceFile resolution, and the OpenFOAM files
// written so that OpenFOAM's blockMesh and checkMesh accept a case.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "TestScratch.hpp"
#include "core/ArgList.hpp"
#include "core/Case.hpp"
#include "core/Error.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
fs::path freshDir(const std::string& name)
{
    const fs::path dir = pm::test::scratchPath("case_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

int run(const std::string& command)
{
    return std::system(command.c_str());
}
} // namespace

TEST(Case, Paths)
{
    const Case c("/some/case");
    EXPECT_EQ(c.meshDictFile(), fs::path("/some/case/system/meshDict"));
    EXPECT_EQ(c.controlDictFile(), fs::path("/some/case/system/controlDict"));
    EXPECT_EQ(c.polyMeshDir(), fs::path("/some/case/constant/polyMesh"));
    EXPECT_EQ(c.triSurfaceDir(), fs::path("/some/case/constant/triSurface"));
    EXPECT_EQ(Case().root(), fs::path("."));
}

TEST(Case, FromArgListCaseOption)
{
    const fs::path dir = freshDir("args");
    ArgList args("testUtility", "");
    std::string dirText = dir.string();
    char* argv[] = {const_cast<char*>("testUtility"), const_cast<char*>("-case"), dirText.data()};
    ASSERT_TRUE(args.parse(3, argv));
    EXPECT_EQ(Case(args).root(), dir);
    fs::remove_all(dir);
}

TEST(Case, MeshDictAndSurfaceFile)
{
    const fs::path dir = freshDir("surface");
    const Case c(dir);
    const FatalError noDict = [&]
    {
        try
        {
            c.readMeshDict();
        }
        catch (const FatalError& e)
        {
            return e;
        }
        return FatalError("none");
    }();
    EXPECT_NE(noDict.message().find("cannot find system/meshDict"), std::string::npos);

    fs::create_directories(dir / "system");
    std::ofstream(dir / "system" / "meshDict") << "surfaceFile \"geom.stl\";\nmaxCellSize 1;\n";
    EXPECT_EQ(c.readMeshDict().get<std::string>("surfaceFile"), "geom.stl");

    EXPECT_THROW(c.surfaceFile("geom.stl"), FatalError);
    fs::create_directories(c.triSurfaceDir());
    std::ofstream(c.triSurfaceDir() / "geom.stl") << "solid\nendsolid\n";
    EXPECT_EQ(c.surfaceFile("geom.stl"), c.triSurfaceDir() / "geom.stl");
    std::ofstream(dir / "geom.stl") << "solid\nendsolid\n"; // the case directory comes first
    EXPECT_EQ(c.surfaceFile("geom.stl"), dir / "geom.stl");
    EXPECT_EQ(c.surfaceFile((dir / "geom.stl").string()), dir / "geom.stl");
    EXPECT_FALSE(c.hasPolyMesh());
    fs::remove_all(dir);
}

TEST(Case, WritesOnlyMissingOpenFoamFiles)
{
    const fs::path dir = freshDir("stubs");
    const Case c(dir);
    fs::create_directories(c.systemDir());
    std::ofstream(c.systemDir() / "fvSchemes") << "mine 1;\n";
    const auto written = c.writeOpenFoamFiles();
    EXPECT_EQ(written.size(), 2u);
    EXPECT_EQ(Dictionary::readFile(c.systemDir() / "fvSchemes").get<label>("mine"), 1);
    const Dictionary control = Dictionary::readFile(c.controlDictFile());
    EXPECT_EQ(control.subDict("FoamFile").get<std::string>("object"), "controlDict");
    EXPECT_TRUE(control == Case::defaultControlDict());
    EXPECT_TRUE(c.writeOpenFoamFiles().empty()); // nothing more to write
    fs::remove_all(dir);
}

TEST(Case, OpenFoamBlockMeshAndCheckMeshAcceptTheCase)
{
    if (!fs::exists("/usr/bin/blockMesh") || !fs::exists("/usr/bin/checkMesh") ||
        !fs::is_directory("/usr/share/openfoam"))
        GTEST_SKIP() << "OpenFOAM (/usr/bin/blockMesh, checkMesh) is not installed";
    const fs::path dir = freshDir("openfoam");
    const Case c(dir);
    c.writeOpenFoamFiles();
    Dictionary block = Dictionary::parse(R"(
FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
scale 1;
vertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1));
blocks (hex (0 1 2 3 4 5 6 7) (3 3 3) simpleGrading (1 1 1));
edges ();
boundary ( walls { type wall; faces ((0 3 2 1) (4 5 6 7) (0 1 5 4) (2 3 7 6) (0 4 7 3) (1 2 6 5)); } );
)",
                                         "blockMeshDict");
    block.writeFile(c.systemDir() / "blockMeshDict"); // our writer's output, read by OpenFOAM
    const std::string env = "WM_PROJECT_DIR=/usr/share/openfoam ";
    const std::string quiet = " > " + (dir / "log").string() + " 2>&1";
    ASSERT_EQ(run(env + "/usr/bin/blockMesh -case " + dir.string() + quiet), 0)
        << "blockMesh failed, see " << dir / "log";
    EXPECT_TRUE(c.hasPolyMesh());
    ASSERT_EQ(run(env + "/usr/bin/checkMesh -case " + dir.string() + quiet), 0)
        << "checkMesh failed, see " << dir / "log";
    fs::remove_all(dir);
}
