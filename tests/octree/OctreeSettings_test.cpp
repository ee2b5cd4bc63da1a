// OctreeSettings: the cfMesh keywords as read from a meshDict, and every bad setting
// stopping with a FatalError before any work.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "TestScratch.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "octree/OctreeSettings.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
struct CaseDir
{
    fs::path dir;
    CaseDir()
    {
        dir = pm::test::scratchPath("octree_settings");
        fs::create_directories(dir);
        std::ofstream(dir / "geom.stl") << "solid a\nendsolid a\n";
    }
    ~CaseDir() { fs::remove_all(dir); }
};

OctreeSettings read(const std::string& text, const fs::path& caseDir)
{
    return readOctreeSettings(Dictionary::parse(text, "meshDict"), caseDir);
}

std::string errorOf(const std::string& text, const fs::path& caseDir)
{
    try
    {
        read(text, caseDir);
    }
    catch (const FatalError& e)
    {
        return e.what();
    }
    return "";
}
} // namespace

TEST(OctreeSettings, ReadsTheCfMeshKeywords)
{
    CaseDir c;
    const OctreeSettings s = read(R"(
surfaceFile "geom.stl";
maxCellSize 0.2;
minCellSize 0.05;
boundaryCellSize 0.1;
boundaryCellSizeRefinementThickness 0.3;
localRefinement
{
    "inlet.*" { cellSize 0.02; refinementThickness 0.1; }
    wall { additionalRefinementLevels 2; }
}
objectRefinements
{
    b { type box; centre (0 0 0); lengthX 1; lengthY 2; lengthZ 3; cellSize 0.05; }
    s { type sphere; centre (1 1 1); radius 0.5; additionalRefinementLevels 1; }
    c { type cone; p0 (0 0 0); p1 (1 0 0); radius0 0.1; radius1 0.2; cellSize 0.05; }
    l { type line; p0 (0 0 0); p1 (0 1 0); cellSize 0.05; refinementThickness 0.01; }
    h { type hollowCone; p0 (0 0 0); p1 (0 0 1); radius0_Inner 0.1; radius0_Outer 0.2;
        radius1_Inner 0.1; radius1_Outer 0.3; cellSize 0.05; }
}
locationInMesh (0.1 0.2 0.3);
)",
                                  c.dir);
    EXPECT_DOUBLE_EQ(s.maxCellSize, 0.2);
    EXPECT_DOUBLE_EQ(*s.minCellSize, 0.05);
    EXPECT_DOUBLE_EQ(*s.boundaryCellSize, 0.1);
    EXPECT_DOUBLE_EQ(s.boundaryThickness, 0.3);
    ASSERT_EQ(s.localRefinement.size(), 2u);
    EXPECT_EQ(s.localRefinement[0].pattern, "inlet.*");
    EXPECT_DOUBLE_EQ(s.localRefinement[0].size.cellSize, 0.02);
    EXPECT_DOUBLE_EQ(s.localRefinement[0].size.thickness, 0.1);
    EXPECT_EQ(s.localRefinement[1].size.additionalLevels, 2);
    ASSERT_EQ(s.objects.size(), 5u);
    EXPECT_EQ(s.objects[0].type, ObjectRefinement::Type::box);
    EXPECT_DOUBLE_EQ(s.objects[0].lengths.z(), 3.0);
    EXPECT_EQ(s.objects[1].size.additionalLevels, 1);
    EXPECT_DOUBLE_EQ(s.objects[2].radius1, 0.2);
    EXPECT_DOUBLE_EQ(s.objects[3].size.thickness, 0.01);
    EXPECT_DOUBLE_EQ(s.objects[4].radius1, 0.3);
    EXPECT_DOUBLE_EQ(s.objects[4].radius1Inner, 0.1);
    ASSERT_TRUE(s.locationInMesh);
    EXPECT_DOUBLE_EQ(s.locationInMesh->z(), 0.3);
    // minCellSize switches automatic refinement on, as in cfMesh.
    EXPECT_TRUE(s.automatic.curvature);
    EXPECT_TRUE(s.automatic.proximity);
    EXPECT_DOUBLE_EQ(s.automatic.minCellSize, 0.05);
    EXPECT_EQ(s.surfaceFile, c.dir / "geom.stl");
}

TEST(OctreeSettings, AutomaticRefinementKeywords)
{
    CaseDir c;
    const OctreeSettings s = read(R"(
surfaceFile "geom.stl";
maxCellSize 1;
minCellSize 0.1;
curvatureRefinement { enabled no; }
proximityRefinement { cellsAcrossGap 4; }
)",
                                  c.dir);
    EXPECT_FALSE(s.automatic.curvature);
    EXPECT_TRUE(s.automatic.proximity);
    EXPECT_DOUBLE_EQ(s.automatic.cellsAcrossGap, 4.0);
    const OctreeSettings none = read("surfaceFile \"geom.stl\"; maxCellSize 1;", c.dir);
    EXPECT_FALSE(none.automatic.curvature || none.automatic.proximity);
}

TEST(OctreeSettings, BadSettingsAreFatalAndSayWhy)
{
    CaseDir c;
    const auto& d = c.dir;
    EXPECT_NE(errorOf("surfaceFile \"geom.stl\";", d).find("maxCellSize"), std::string::npos);
    EXPECT_NE(errorOf("surfaceFile \"geom.stl\"; maxCellSize 0;", d).find("positive"),
              std::string::npos);
    EXPECT_NE(errorOf("surfaceFile \"geom.stl\"; maxCellSize -1;", d).find("maxCellSize"),
              std::string::npos);
    EXPECT_NE(errorOf("surfaceFile \"geom.stl\"; maxCellSize 1; minCellSize 2;", d)
                  .find("larger than maxCellSize"),
              std::string::npos);
    EXPECT_NE(errorOf("surfaceFile \"missing.stl\"; maxCellSize 1;", d).find("does not exist"),
              std::string::npos);
    EXPECT_NE(errorOf("maxCellSize 1;", d).find("surfaceFile"), std::string::npos);
    EXPECT_NE(errorOf(R"(surfaceFile "geom.stl"; maxCellSize 1;
objectRefinements { s { type sphere; centre (0 0 0); radius -1; cellSize 0.1; } })",
                      d)
                  .find("radius"),
              std::string::npos);
    EXPECT_NE(errorOf(R"(surfaceFile "geom.stl"; maxCellSize 1;
objectRefinements { s { type cone; p0 (0 0 0); p1 (1 0 0); radius0 1; radius1 -0.5; cellSize 0.1; } })",
                      d)
                  .find("radius"),
              std::string::npos);
    EXPECT_NE(errorOf(R"(surfaceFile "geom.stl"; maxCellSize 1;
objectRefinements { s { type torus; cellSize 0.1; } })",
                      d)
                  .find("unknown object type"),
              std::string::npos);
    EXPECT_NE(errorOf(R"(surfaceFile "geom.stl"; maxCellSize 1;
localRefinement { wall { cellSize -0.1; } })",
                      d)
                  .find("cellSize"),
              std::string::npos);
    EXPECT_NE(errorOf(R"(surfaceFile "geom.stl"; maxCellSize 1;
localRefinement { wall { refinementThickness 1; } })",
                      d)
                  .find("cellSize or additionalRefinementLevels"),
              std::string::npos);
    EXPECT_NE(errorOf(R"(surfaceFile "geom.stl"; maxCellSize 1;
surfaceMeshRefinement { r { surfaceFile "nothere.stl"; cellSize 0.1; } })",
                      d)
                  .find("does not exist"),
              std::string::npos);
}

TEST(OctreeSettings, UnknownAndUnimplementedKeywordsAreWarnedAbout)
{
    CaseDir c;
    setInfoQuiet(true);
    const auto before = warningCount();
    ::testing::internal::CaptureStderr();
    read(R"(
surfaceFile "geom.stl";
maxCellSize 1;
anisotropicSources { p { type plane; } }
someTypo 3;
boundaryLayers { nLayers 3; }
localRefinement { wall { cellSize 0.5; cellSizee 2; } }
objectRefinements { s { type sphere; centre (0 0 0); radius 1; cellSize 0.1; radiusTypo 2; } }
)",
         c.dir);
    const std::string err = ::testing::internal::GetCapturedStderr();
    // anisotropicSources, someTypo, cellSizee, radiusTypo; boundaryLayers belongs to a
    // later stage.
    EXPECT_EQ(warningCount() - before, 4) << err;
    // Each warning names its keyword (and where it is), so the user can find it.
    for (const char* k : {"'anisotropicSources'", "'someTypo'", "'cellSizee'", "'radiusTypo'"})
        EXPECT_NE(err.find(k), std::string::npos) << k << " not named in:\n" << err;
    EXPECT_NE(err.find("not implemented"), std::string::npos) << err;
    EXPECT_NE(err.find("'someTypo' (meshDict:5)"), std::string::npos) << err;
    EXPECT_EQ(err.find("boundaryLayers"), std::string::npos) << err;
    setInfoQuiet(false);
}
