// octreeMesh on every shared case, its meshDict as given: it must finish, and
// OpenFOAM's own checkMesh must say "Mesh OK." on the tetrahedral template it writes.
// The cases are read-only, so each runs in a temporary copy (surface files linked).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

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
    const fs::path dst = fs::temp_directory_path() / ("pm_octreeMesh_" + src.filename().string() +
                                                      "_" + std::to_string(::getpid()));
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
    EXPECT_NE(log.find("tetrahedra"), std::string::npos) << log;
    const int rcCheck =
        run("env WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh -case " + dir.string(),
            dir / "log.checkMesh");
    const std::string check = slurp(dir / "log.checkMesh");
    EXPECT_EQ(rcCheck, 0) << check;
    EXPECT_NE(check.find("Mesh OK."), std::string::npos) << check;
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
    const fs::path dir =
        fs::temp_directory_path() / ("pm_octreeMesh_bad_" + std::to_string(::getpid()));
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
