// The cfMesh meshDicts of the shared cases read as given, and the entries the mesher
// needs come out right (regex keys of localRefinement and renameBoundary included).
#include <gtest/gtest.h>

#include <filesystem>

#include "core/Dictionary.hpp"
#include "core/Error.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
const fs::path casesDir = fs::path(PM_SHARED_DIR) / "cases";

Dictionary readCase(const std::string& name)
{
    return Dictionary::readFile(casesDir / name / "system" / "meshDict");
}
} // namespace

TEST(MeshDictCases, EveryMeshDictParsesAndRoundTrips)
{
    if (!fs::is_directory(casesDir)) GTEST_SKIP() << "no " << casesDir;
    int count = 0;
    for (const auto& entry : fs::directory_iterator(casesDir))
    {
        const fs::path file = entry.path() / "system" / "meshDict";
        if (!fs::exists(file)) continue;
        SCOPED_TRACE(file.string());
        const Dictionary d = Dictionary::readFile(file);
        EXPECT_EQ(d.subDict("FoamFile").get<std::string>("object"), "meshDict");
        EXPECT_GT(d.get<double>("maxCellSize"), 0.0);
        EXPECT_FALSE(d.get<std::string>("surfaceFile").empty());
        EXPECT_TRUE(d == Dictionary::parse(d.write(), "written"));
        ++count;
    }
    EXPECT_GE(count, 8);
}

TEST(MeshDictCases, MultipleOrificesRegexRefinement)
{
    if (!fs::is_directory(casesDir / "multipleOrifices")) GTEST_SKIP() << "case absent";
    const Dictionary d = readCase("multipleOrifices");
    EXPECT_EQ(d.get<std::string>("surfaceFile"), "multipleOrifices.stl");
    EXPECT_DOUBLE_EQ(d.get<double>("maxCellSize"), 5.0);
    EXPECT_FALSE(d.found("boundaryCellSize")); // commented out
    const Dictionary& local = d.subDict("localRefinement");
    EXPECT_DOUBLE_EQ(local.subDict("orifice01_a").get<double>("cellSize"), 0.1);
    EXPECT_DOUBLE_EQ(local.subDict("orifice02").get<double>("cellSize"), 0.2);
    EXPECT_DOUBLE_EQ(local.subDict("orifice05x").get<double>("cellSize"), 0.3);
    EXPECT_EQ(local.findDict("orifice07"), nullptr);
    EXPECT_DOUBLE_EQ(local.subDict("tubes3").get<double>("cellSize"), 0.4);
    EXPECT_EQ(d.subDict("boundaryLayers").get<label>("nLayers"), 1);
    const Dictionary& rename = d.subDict("renameBoundary");
    EXPECT_EQ(rename.get<std::string>("defaultName"), "fixedWalls");
    EXPECT_EQ(rename.get<std::string>("defaultType"), "wall");
    EXPECT_EQ(rename.subDict("newPatchNames").subDict("inlet_1").get<std::string>("newName"),
              "inlet");
    EXPECT_EQ(rename.subDict("newPatchNames").subDict("outlet").get<std::string>("newType"),
              "patch");
    EXPECT_TRUE(d.subDict("workflowControls").empty()); // only comments inside
}

TEST(MeshDictCases, SingleOrificeAndSocket)
{
    if (!fs::is_directory(casesDir / "singleOrifice")) GTEST_SKIP() << "case absent";
    const Dictionary s = readCase("singleOrifice");
    EXPECT_DOUBLE_EQ(s.get<double>("minCellSize"), 0.5);
    const Dictionary& plane = s.subDict("anisotropicSources").subDict("Plane");
    EXPECT_EQ(plane.get<std::string>("type"), "plane");
    EXPECT_DOUBLE_EQ((plane.get<std::array<double, 3>>("origin")[2]), -20.0);
    const Dictionary& layers = s.subDict("boundaryLayers").subDict("patchBoundaryLayers");
    EXPECT_EQ(layers.subDict("orificeRegion3").get<label>("nLayers"), 4);
    EXPECT_DOUBLE_EQ(layers.subDict("fixedWalls").get<double>("maxFirstLayerThickness"), 0.5);
    EXPECT_FALSE(layers.subDict("fixedWalls").get<bool>("allowDiscontinuity"));

    const Dictionary k = readCase("socketOctree");
    EXPECT_DOUBLE_EQ(k.get<double>("maxCellSize"), 9.0);
    EXPECT_EQ(
        k.subDict("localRefinement").subDict("patch15").get<label>("additionalRefinementLevels"),
        1);
    EXPECT_EQ(k.get<std::string>("surfaceFile"), "socket.fms");
}

TEST(MeshDictCases, ObjectRefinementsOfACfMeshDict)
{
    // objectRefinements as cfMesh documents them (none of the shared cases has one).
    const Dictionary d = Dictionary::parse(R"(
objectRefinements
{
    box1 { type box; cellSize 0.1; centre (0 0 0); lengthX 1; lengthY 2; lengthZ 3; }
    sphere1 { type sphere; additionalRefinementLevels 2; centre (1 1 1); radius 0.5; }
    cone1 { type cone; cellSize 0.2; p0 (0 0 0); p1 (1 0 0); radius0 0.1; radius1 0.3; }
    line1 { type line; cellSize 0.05; p0 (0 0 0); p1 (0 0 1); refinementThickness 0.2; }
}
)",
                                           "meshDict");
    const Dictionary& obj = d.subDict("objectRefinements");
    EXPECT_EQ(obj.keys(), (std::vector<std::string>{"box1", "sphere1", "cone1", "line1"}));
    EXPECT_DOUBLE_EQ(obj.subDict("box1").get<double>("lengthZ"), 3.0);
    EXPECT_EQ(obj.subDict("sphere1").get<label>("additionalRefinementLevels"), 2);
    EXPECT_DOUBLE_EQ((obj.subDict("cone1").get<std::array<double, 3>>("p1")[0]), 1.0);
    EXPECT_DOUBLE_EQ(obj.subDict("line1").get<double>("refinementThickness"), 0.2);
}
