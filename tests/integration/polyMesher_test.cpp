// The whole chain as a user runs it: the tutorials' generated surfaces and the shared
// cfMesh cases through polyMesher, judged by OpenFOAM's own checkMesh; the same bytes
// with 1 and 2 threads; bad settings stop before anything is written; and OpenFOAM's
// solvers run on the pipe-bend mesh.
#include <gtest/gtest.h>

#include "IntegrationHelpers.hpp"
#include "TestScratch.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using namespace pm::itest;

namespace
{
const fs::path binDir = PM_BIN_DIR;
const fs::path sourceDir = PM_SOURCE_DIR;
const fs::path sharedDir = PM_SHARED_DIR;

bool haveOpenFoam()
{
    return fs::exists("/usr/bin/checkMesh");
}

std::string openFoam(const std::string& command)
{
    return "WM_PROJECT_DIR=/usr/share/openfoam " + command;
}

// A scratch copy of a tutorial (its system/ and constant/ dictionaries) or shared case.
fs::path scratchCase(const fs::path& from, const std::string& name)
{
    // Tests run in parallel processes, several on the same tutorial: one directory each.
    const fs::path to = pm::test::scratchPath("workflow_" + name);
    fs::remove_all(to);
    fs::create_directories(to);
    fs::copy(from, to, fs::copy_options::recursive);
    // Shared cases are read-only; the copy must be writable.
    for (const auto& e : fs::recursive_directory_iterator(to))
    {
        fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add);
    }
    fs::permissions(to, fs::perms::owner_all, fs::perm_options::add);
    return to;
}

// OpenFOAM's checkMesh on a case: its log and the quality figures read from it.
struct CheckMeshFigures
{
    CommandResult check;
    double maxNonOrth = -1.0, avgNonOrth = -1.0, maxSkew = -1.0;
};

CheckMeshFigures openFoamCheckMesh(const fs::path& caseDir)
{
    CheckMeshFigures c;
    c.check = run(openFoam("/usr/bin/checkMesh -case " + caseDir.string()));
    c.maxNonOrth = figure(c.check.output, "Mesh non-orthogonality Max: ([0-9.eE+-]+)");
    c.avgNonOrth =
        figure(c.check.output, "Mesh non-orthogonality Max: [0-9.eE+-]+ average: ([0-9.eE+-]+)");
    c.maxSkew = figure(c.check.output, "Max skewness = ([0-9.eE+-]+)");
    return c;
}

// Runs polyMesher on the case and asserts OpenFOAM's checkMesh says Mesh OK.
// Returns polyMesher's log.
std::string meshAndJudge(const fs::path& caseDir, const std::string& extra = "")
{
    const CommandResult mesher =
        run((binDir / "polyMesher").string() + " -case " + caseDir.string() + extra);
    EXPECT_EQ(mesher.status, 0) << mesher.output;
    if (mesher.status != 0 || !haveOpenFoam()) return mesher.output;
    const CheckMeshFigures judged = openFoamCheckMesh(caseDir);
    const CommandResult& check = judged.check;
    EXPECT_NE(check.output.find("Mesh OK."), std::string::npos) << check.output;
    const double maxNonOrth = judged.maxNonOrth;
    const double avgNonOrth = judged.avgNonOrth;
    const double maxSkew = judged.maxSkew;
    std::cout << "    " << caseDir.filename().string() << ": max / average non-orthogonality "
              << maxNonOrth << " / " << avgNonOrth << ", max skewness " << maxSkew << std::endl;
    // Issue 6's acceptance bounds; the average is what the orthogonaliser brought from
    // 8.4..11.4 down to 3..8 (with layers) on the shared cases.
    EXPECT_LT(maxNonOrth, 70.0);
    EXPECT_LT(maxSkew, 4.0);
    EXPECT_GE(avgNonOrth, 0.0) << "no average non-orthogonality in the checkMesh log";
    EXPECT_LT(avgNonOrth, 9.0);
    return mesher.output;
}

fs::path generatedTutorial(const std::string& tutorial)
{
    const fs::path c = scratchCase(sourceDir / "tutorials" / tutorial, tutorial);
    const CommandResult gen = run((binDir / "surfaceGenerate").string() + " -case " + c.string());
    EXPECT_EQ(gen.status, 0) << gen.output;
    return c;
}
} // namespace

TEST(PolyMesherWorkflow, PipeBendGivesAValidMesh)
{
    meshAndJudge(generatedTutorial("pipeBend"));
}

TEST(PolyMesherWorkflow, SphereInBoxGivesAValidMesh)
{
    meshAndJudge(generatedTutorial("sphereInBox"));
}

TEST(PolyMesherWorkflow, DirtyAssemblyGivesAValidMesh)
{
    meshAndJudge(generatedTutorial("dirtyAssembly"));
}

TEST(PolyMesherWorkflow, SameBytesWithOneAndTwoThreads)
{
    const fs::path c = generatedTutorial("machinedPart");
    const std::string mesher = (binDir / "polyMesher").string() + " -case " + c.string();
    ASSERT_EQ(run(mesher + " -threads 1").status, 0);
    const std::string one = polyMeshBytes(c);
    ASSERT_EQ(run(mesher + " -threads 2").status, 0);
    EXPECT_FALSE(one.empty());
    EXPECT_TRUE(one == polyMeshBytes(c)) << "the mesh differs between 1 and 2 threads";
}

TEST(PolyMesherWorkflow, StopAfterTemplateGeneration)
{
    const fs::path c = generatedTutorial("pipeBend");
    std::ofstream(c / "system" / "meshDict", std::ios::app)
        << "\nworkflowControls { stopAfter templateGeneration; }\n";
    const CommandResult r = run((binDir / "polyMesher").string() + " -case " + c.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("Mesh after templateGeneration"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Boundary fitting"), std::string::npos);
}

TEST(PolyMesherWorkflow, BadSettingsStopBeforeAnyOutput)
{
    const fs::path c = generatedTutorial("pipeBend");
    const fs::path meshDict = c / "system" / "meshDict";
    const std::string good = readAll(meshDict);
    const std::string mesher = (binDir / "polyMesher").string() + " -case " + c.string();
    struct BadCase
    {
        std::string dict, expect;
    };
    const BadCase cases[] = {
        {std::regex_replace(good, std::regex("maxCellSize 0.1;"), "maxCellSize -1;"),
         "maxCellSize"},
        {std::regex_replace(good, std::regex("maxCellSize 0.1;"), ""), "maxCellSize"},
        {std::regex_replace(good, std::regex("pipe.stl"), "missing.stl"), "missing.stl"},
        {good + "\nworkflowControls { stopAfter nonsense; }\n", "nonsense"},
        {good + "\nmaxCellSize 0.1\n", "meshDict"}, // missing ';' at the end
    };
    for (const BadCase& b : cases)
    {
        std::ofstream(meshDict) << b.dict;
        fs::remove_all(c / "constant" / "polyMesh");
        const CommandResult r = run(mesher);
        EXPECT_NE(r.status, 0) << r.output;
        EXPECT_NE(r.output.find(b.expect), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(c / "constant" / "polyMesh"))
            << "half-written output for " << b.expect;
    }
}

// Prism layers on the pipe walls, none on the inlet and outlet: the layer ends on them.
TEST(PolyMesherWorkflow, BoundaryLayersOnThePipeWalls)
{
    const fs::path c = generatedTutorial("pipeBend");
    std::ofstream(c / "system" / "meshDict", std::ios::app)
        << "\nboundaryLayers { nLayers 0; patchBoundaryLayers { walls { nLayers 3; "
           "thicknessRatio 1.2; } } }\n";
    const CommandResult r = run((binDir / "polyMesher").string() + " -case " + c.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const double prisms =
        figure(r.output, "3 layers on [0-9]+ boundary faces: ([0-9]+) prism cells");
    EXPECT_GT(prisms, 1000) << r.output;
    EXPECT_EQ(r.output.find("written without layers"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("not inserted"), std::string::npos) << r.output;
    if (!haveOpenFoam()) return;
    const CommandResult check = run(openFoam("/usr/bin/checkMesh -case " + c.string()));
    EXPECT_NE(check.output.find("Mesh OK."), std::string::npos) << check.output;
    // Every prism is a cell of its own (polygon prisms are polyhedra to checkMesh).
    const double fitted = figure(r.output, "Boundary fitting: ([0-9]+) cells");
    EXPECT_EQ(figure(check.output, "cells: +([0-9]+)"), fitted + prisms) << check.output;
    EXPECT_LT(figure(check.output, "Mesh non-orthogonality Max: ([0-9.eE+-]+)"), 70.0);
}

// The same through the case directory: fitBoundary's mesh, then generateBoundaryLayers.
TEST(PolyMesherWorkflow, GenerateBoundaryLayersUtility)
{
    const fs::path c = generatedTutorial("pipeBend");
    const std::string caseArg = " -case " + c.string();
    for (const char* tool : {"octreeMesh", "polyDual", "fitBoundary"})
    {
        const CommandResult r = run((binDir / tool).string() + caseArg);
        ASSERT_EQ(r.status, 0) << tool << "\n" << r.output;
    }
    const fs::path meshDict = c / "system" / "meshDict";
    const std::string good = readAll(meshDict);
    // A bad value stops before anything is written.
    std::ofstream(meshDict) << good << "\nboundaryLayers { nLayers 2; thicknessRatio 0.2; }\n";
    const std::string before = polyMeshBytes(c);
    CommandResult r = run((binDir / "generateBoundaryLayers").string() + caseArg);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("thicknessRatio"), std::string::npos) << r.output;
    EXPECT_TRUE(before == polyMeshBytes(c));

    std::ofstream(meshDict) << good << "\nboundaryLayers { nLayers 2; }\n";
    r = run((binDir / "generateBoundaryLayers").string() + caseArg);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("prism cells"), std::string::npos) << r.output;
    if (!haveOpenFoam()) return;
    const CommandResult check = run(openFoam("/usr/bin/checkMesh -case " + c.string()));
    EXPECT_NE(check.output.find("Mesh OK."), std::string::npos) << check.output;
}

// The utilities chained through the case directory (octreeMesh, polyDual, fitBoundary,
// generateBoundaryLayers, as the tutorials' Allrun scripts run them) make polyMesher's mesh
// to the last byte: the same options from meshDict, the same checks and fallbacks, and the
// dual's points summed alike whether its tets come from memory or from constant/polyMesh.
TEST(PolyMesherWorkflow, UtilityChainGivesPolyMeshersBytes)
{
    const fs::path c = generatedTutorial("pipeBend");
    std::ofstream(c / "system" / "meshDict", std::ios::app)
        << "\nboundaryLayers { nLayers 0; patchBoundaryLayers { walls { nLayers 2; } } }\n";
    const std::string caseArg = " -case " + c.string();
    const CommandResult whole = run((binDir / "polyMesher").string() + caseArg);
    ASSERT_EQ(whole.status, 0) << whole.output;
    const std::string polyMesherBytes = polyMeshBytes(c);
    fs::remove_all(c / "constant" / "polyMesh");
    for (const char* tool : {"octreeMesh", "polyDual", "fitBoundary", "generateBoundaryLayers"})
    {
        const CommandResult r = run((binDir / tool).string() + caseArg);
        ASSERT_EQ(r.status, 0) << tool << "\n" << r.output;
    }
    EXPECT_FALSE(polyMesherBytes.empty());
    EXPECT_TRUE(polyMesherBytes == polyMeshBytes(c)) << "the chain's mesh is not polyMesher's";
}

TEST(PolyMesherWorkflow, SolversRunOnThePipeBend)
{
    if (!haveOpenFoam() || !fs::exists("/usr/bin/simpleFoam"))
    {
        GTEST_SKIP() << "OpenFOAM's potentialFoam/simpleFoam not installed";
    }
    const fs::path c = generatedTutorial("pipeBend");
    meshAndJudge(c);
    fs::copy(c / "0.orig", c / "0", fs::copy_options::recursive);
    const CommandResult potential =
        run(openFoam("/usr/bin/potentialFoam -writep -case " + c.string()));
    ASSERT_EQ(potential.status, 0) << potential.output;
    EXPECT_NE(potential.output.find("End"), std::string::npos);
    // A few hundred SIMPLE iterations must run to the end and bring the residuals down.
    const CommandResult simple = run(openFoam("/usr/bin/simpleFoam -case " + c.string()));
    ASSERT_EQ(simple.status, 0) << simple.output.substr(
        simple.output.size() > 4000 ? simple.output.size() - 4000 : 0);
    EXPECT_NE(simple.output.find("End"), std::string::npos);
    std::regex residual("Solving for Ux, Initial residual = ([0-9.eE+-]+)");
    std::vector<double> ux;
    for (auto it = std::sregex_iterator(simple.output.begin(), simple.output.end(), residual);
         it != std::sregex_iterator(); ++it)
    {
        ux.push_back(std::stod((*it)[1]));
    }
    ASSERT_GT(ux.size(), 10u);
    // The issue asks that the residuals fall; measured today: Ux 0.81 -> 0.13 in 300
    // SIMPLE iterations (slow convergence on these polyhedra, see the closing note).
    EXPECT_LT(ux.back(), ux.front() / 3) << "Ux residual " << ux.front() << " -> " << ux.back();
    EXPECT_EQ(simple.output.find("nan"), std::string::npos);
}

// Every shared cfMesh case with its meshDict as given.
class SharedCase : public ::testing::TestWithParam<std::string>
{
};

TEST_P(SharedCase, MeshOK)
{
    const fs::path from = sharedDir / "cases" / GetParam();
    if (!fs::exists(from / "system" / "meshDict")) GTEST_SKIP() << from << " is absent";
    const std::string log = meshAndJudge(scratchCase(from, GetParam()));
    // Issue 6's fidelity bar: no boundary point farther from the surface than 5 % of its
    // local size (asmo had 17 until the reprojection and the capture's single-point passes).
    const std::smatch m = [&]
    {
        std::smatch found;
        std::regex_search(log, found, std::regex("; (\\d+) points above 0.05"));
        return found;
    }();
    ASSERT_FALSE(m.empty()) << "no fidelity line in the log\n" << log;
    EXPECT_EQ(std::stoi(m[1]), 0) << log.substr(log.find("fidelity:"), 400);
}

// Every shared case but the saw (942 k cells, about a minute: run by hand, see the
// closing note), including sBend's symmetryPlane patch that OpenFOAM must be able to read.
INSTANTIATE_TEST_SUITE_P(PolyMesherWorkflow, SharedCase,
                         ::testing::Values("cutCubeOctree", "elbow_90degree", "singleOrifice",
                                           "sBendOctree", "socketOctree", "asmoOctree",
                                           "multipleOrifices"));

// Two shared cases with layers, meshed as given: the average non-orthogonality and the
// layer coverage the boundary edge term of the fitting and the gentler stack thinning
// brought (session 8: elbow 7.59 -> 7.32 at 77.79 -> 77.94 % coverage, sBend 6.28 -> 6.10
// at 91.4 -> 93.7 %) and the surface orthogonaliser before the layers (session 11: elbow
// 7.43 -> 6.03 at 79.7 -> 86.5 %, sBend 6.06 -> 5.52 at 93.4 -> 93.5 %) and the layer's
// inward move spread over the interior points behind it (session 12: elbow 6.03 -> 5.63,
// sBend 5.52 -> 5.34, coverage the same) and the last orthogonality pass on the points near
// the layer (session 13: elbow 5.63 -> 4.36, socket 5.93 -> 4.38, sBend 5.34 -> 3.72, coverage
// and maxima the same). The averages' bounds sit a little above what is reached, so losing
// most of a gain fails; the coverage bounds catch a real loss of layers, not a face or two.
// A shared case meshed by polyMesher as its meshDict asks (in a scratch copy), and the
// result judged by OpenFOAM's checkMesh when polyMesher succeeded.
struct MeshedSharedCase
{
    CommandResult mesher;
    CheckMeshFigures judged;
};

MeshedSharedCase meshSharedCase(const fs::path& from, const std::string& name)
{
    const fs::path c = scratchCase(from, name);
    MeshedSharedCase m;
    m.mesher = run((binDir / "polyMesher").string() + " -case " + c.string());
    if (m.mesher.status == 0) m.judged = openFoamCheckMesh(c);
    return m;
}

// Why a shared-case test cannot run here, empty when it can: the shared cases are read by
// path and never copied into the repository, and the verdict is OpenFOAM's own checkMesh
// (.ci/run installs it, so in CI neither is missing).
std::string whyNotRunnable(const fs::path& from)
{
    if (!fs::exists(from / "system" / "meshDict")) return from.string() + " is absent";
    if (!haveOpenFoam()) return "no OpenFOAM checkMesh";
    return {};
}

struct LayeredBound
{
    const char* name;
    double maxAverage;
    double minCoverage;
};

void PrintTo(const LayeredBound& b, std::ostream* os)
{
    *os << b.name;
}

class LayeredSharedCase : public ::testing::TestWithParam<LayeredBound>
{
};

TEST_P(LayeredSharedCase, AverageNonOrthogonalityAndCoverage)
{
    const LayeredBound b = GetParam();
    const fs::path from = sharedDir / "cases" / b.name;
    if (const std::string why = whyNotRunnable(from); !why.empty()) GTEST_SKIP() << why;
    const MeshedSharedCase m = meshSharedCase(from, b.name);
    const CommandResult& r = m.mesher;
    ASSERT_EQ(r.status, 0) << r.output;
    const double layered = figure(r.output, "layers on ([0-9]+) boundary faces");
    const double dropped = figure(r.output, "; ([0-9]+) faces left without layers");
    ASSERT_GT(layered, 0) << r.output;
    const double coverage = layered / (layered + dropped);
    const CheckMeshFigures& judged = m.judged;
    EXPECT_NE(judged.check.output.find("Mesh OK."), std::string::npos) << judged.check.output;
    const double maxNonOrth = judged.maxNonOrth;
    const double avgNonOrth = judged.avgNonOrth;
    const double maxSkew = judged.maxSkew;
    std::cout << "    " << b.name << ": non-orthogonality " << maxNonOrth << " / " << avgNonOrth
              << ", skewness " << maxSkew << ", layer coverage " << coverage << std::endl;
    EXPECT_LT(avgNonOrth, b.maxAverage);
    EXPECT_GE(coverage, b.minCoverage);
    // meshQualitySettings' defaults (60, 3), which fitting and layers hold the mesh to.
    EXPECT_LE(maxNonOrth, 60.0);
    EXPECT_LE(maxSkew, 3.0 + 1e-3);
}

INSTANTIATE_TEST_SUITE_P(PolyMesherWorkflow, LayeredSharedCase,
                         ::testing::Values(LayeredBound{"elbow_90degree", 4.5, 0.86},
                                           LayeredBound{"socketOctree", 4.5, 0.88},
                                           LayeredBound{"sBendOctree", 3.85, 0.93}),
                         [](const ::testing::TestParamInfo<LayeredBound>& i)
                         { return std::string(i.param.name); });

// The shared cases whose meshDict asks for no layers: the average the fitting's last
// orthogonality polish brought (session 14: cutCube 3.57 -> 2.26, asmo 3.41 -> 2.46, maxima
// not higher), bounds a little above what is reached, so losing most of the gain fails.
struct UnlayeredBound
{
    const char* name;
    double maxAverage;
};

void PrintTo(const UnlayeredBound& b, std::ostream* os)
{
    *os << b.name;
}

class UnlayeredSharedCase : public ::testing::TestWithParam<UnlayeredBound>
{
};

TEST_P(UnlayeredSharedCase, AverageNonOrthogonality)
{
    const UnlayeredBound b = GetParam();
    const fs::path from = sharedDir / "cases" / b.name;
    if (const std::string why = whyNotRunnable(from); !why.empty()) GTEST_SKIP() << why;
    const MeshedSharedCase m = meshSharedCase(from, b.name);
    const CommandResult& r = m.mesher;
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_EQ(r.output.find("layers on"), std::string::npos) << "the case asks for layers";
    const CheckMeshFigures& judged = m.judged;
    EXPECT_NE(judged.check.output.find("Mesh OK."), std::string::npos) << judged.check.output;
    std::cout << "    " << b.name << ": non-orthogonality " << judged.maxNonOrth << " / "
              << judged.avgNonOrth << ", skewness " << judged.maxSkew << std::endl;
    EXPECT_GE(judged.avgNonOrth, 0.0) << "no average non-orthogonality in the checkMesh log";
    EXPECT_LT(judged.avgNonOrth, b.maxAverage);
    EXPECT_LE(judged.maxNonOrth, 60.0);
    EXPECT_LE(judged.maxSkew, 3.0 + 1e-3);
}

INSTANTIATE_TEST_SUITE_P(PolyMesherWorkflow, UnlayeredSharedCase,
                         ::testing::Values(UnlayeredBound{"cutCubeOctree", 2.6},
                                           UnlayeredBound{"asmoOctree", 2.8}),
                         [](const ::testing::TestParamInfo<UnlayeredBound>& i)
                         { return std::string(i.param.name); });
