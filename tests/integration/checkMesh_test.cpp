// Our checkMesh against OpenFOAM v1912's: (1) the acceptance run of
// ../shared/checkmesh/compare.py over the ten reference meshes; (2) meshes made here
// by OpenFOAM's own tools (blockMesh of the cavity tutorial, polyDualMesh of a 3-D
// version), checked by both checkMeshes and compared figure by figure with
// compare.py's tolerances.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "TestScratch.hpp"

namespace fs = std::filesystem;

namespace
{
const fs::path sharedCheckMesh = fs::path(PM_SHARED_DIR) / "checkmesh";
const fs::path ourCheckMesh = fs::path(PM_BIN_DIR) / "checkMesh";
const fs::path tutorials = "/usr/share/doc/openfoam-examples/examples";
const std::string foamEnv = "env WM_PROJECT_DIR=/usr/share/openfoam ";

struct RunResult
{
    int status = -1;
    std::string output;
};

RunResult run(const std::string& cmd)
{
    RunResult r;
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

bool havePython()
{
    return run("python3 -c 'import json'").status == 0;
}

bool haveOpenFOAM()
{
    return fs::exists("/usr/bin/checkMesh") && fs::exists("/usr/bin/blockMesh") &&
           fs::exists(tutorials / "incompressible/icoFoam/cavity/cavity");
}

std::string quote(const fs::path& p)
{
    // Appended, not "'" + s + "'": GCC 12 warns falsely (-Wrestrict) on that form.
    std::string q(1, '\'');
    q.append(p.string());
    q.push_back('\'');
    return q;
}

void writeFile(const fs::path& p, const std::string& text)
{
    std::ofstream(p) << text;
}

std::string readFile(const fs::path& p)
{
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// A scratch copy of the cavity tutorial with writePrecision 12 (so both logs carry
// 12 digits), optionally made 3-D with walls instead of empty front and back.
fs::path makeCavity(const std::string& name, bool threeD)
{
    const fs::path dir = pm::test::scratchPath("checkMesh_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy(tutorials / "incompressible/icoFoam/cavity/cavity/system", dir / "system",
             fs::copy_options::recursive);
    fs::permissions(dir / "system", fs::perms::owner_all, fs::perm_options::add);
    for (const auto& e : fs::directory_iterator(dir / "system"))
        fs::permissions(e.path(), fs::perms::owner_read | fs::perms::owner_write,
                        fs::perm_options::add);
    std::string cd = readFile(dir / "system/controlDict");
    cd = std::regex_replace(cd, std::regex("writePrecision\\s+\\d+;"), "writePrecision 12;");
    writeFile(dir / "system/controlDict", cd);
    if (threeD)
    {
        std::string bm = readFile(dir / "system/blockMeshDict");
        bm = std::regex_replace(bm, std::regex("\\(20 20 1\\)"), "(7 6 5)");
        bm = std::regex_replace(bm, std::regex("type\\s+empty;"), "type wall;");
        writeFile(dir / "system/blockMeshDict", bm);
    }
    return dir;
}

// Runs both checkMeshes with opts on dir and compares the parsed logs with
// compare.py's tolerances; returns the list of mismatches (empty when they agree).
std::string compareWithOpenFOAM(const fs::path& dir, const std::string& opts)
{
    const fs::path refLog = dir / ("ref" + std::to_string(opts.size()) + ".log");
    const fs::path ourLog = dir / ("our" + std::to_string(opts.size()) + ".log");
    run(foamEnv + "/usr/bin/checkMesh " + opts + " -case " + quote(dir) + " > " + quote(refLog));
    run(quote(ourCheckMesh) + " " + opts + " -case " + quote(dir) + " > " + quote(ourLog));
    const fs::path script = dir / "compare_logs.py";
    writeFile(script, "import sys\n"
                      "sys.path.insert(0, sys.argv[1])\n"
                      "import parse_checkmesh, compare\n"
                      "ref = parse_checkmesh.parse_file(sys.argv[2])\n"
                      "cand = parse_checkmesh.parse_file(sys.argv[3])\n"
                      "class A: rtol = 1e-6; atol_deg = 1e-3; print_digits = 0\n"
                      "n, bad = compare.compare_records(ref, cand, A(), True)\n"
                      "assert ref['nCells'], 'reference log has no mesh'\n"
                      "for k, r, c in bad: print(k, 'ref', r, 'got', c)\n"
                      "print('compared', n, 'fields')\n"
                      "sys.exit(1 if bad else 0)\n");
    const RunResult r = run("python3 " + quote(script) + " " + quote(sharedCheckMesh) + " " +
                            quote(refLog) + " " + quote(ourLog));
    return r.status == 0 ? std::string() : r.output;
}
} // namespace

TEST(CheckMeshIntegration, ReferenceMeshesAllPass)
{
    if (!havePython()) GTEST_SKIP() << "python3 not found";
    if (!fs::exists(sharedCheckMesh / "compare.py"))
        GTEST_SKIP() << "reference meshes not found in " << sharedCheckMesh;
    ASSERT_TRUE(fs::exists(ourCheckMesh)) << ourCheckMesh;
    const RunResult r =
        run("python3 " + quote(sharedCheckMesh / "compare.py") + " " + quote(sharedCheckMesh) +
            " --cmd '" + ourCheckMesh.string() + " {opts} -case {case}'");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("10 passed, 0 failed"), std::string::npos) << r.output;
}

TEST(CheckMeshIntegration, BlockMeshCavityAgreesWithOpenFOAM)
{
    if (!havePython()) GTEST_SKIP() << "python3 not found";
    if (!haveOpenFOAM()) GTEST_SKIP() << "OpenFOAM (checkMesh, blockMesh, tutorials) not found";
    if (!fs::exists(sharedCheckMesh / "parse_checkmesh.py"))
        GTEST_SKIP() << "parse_checkmesh.py not found in " << sharedCheckMesh;
    const fs::path dir = makeCavity("cavity", false);
    const RunResult bm = run(foamEnv + "blockMesh -case " + quote(dir));
    ASSERT_EQ(bm.status, 0) << bm.output;
    EXPECT_EQ(compareWithOpenFOAM(dir, ""), "");
    EXPECT_EQ(compareWithOpenFOAM(dir, "-allGeometry -allTopology"), "");
    fs::remove_all(dir);
}

TEST(CheckMeshIntegration, PolyDualMeshAgreesWithOpenFOAM)
{
    if (!havePython()) GTEST_SKIP() << "python3 not found";
    if (!haveOpenFOAM() || !fs::exists("/usr/bin/polyDualMesh"))
        GTEST_SKIP() << "OpenFOAM (checkMesh, blockMesh, polyDualMesh) not found";
    if (!fs::exists(sharedCheckMesh / "parse_checkmesh.py"))
        GTEST_SKIP() << "parse_checkmesh.py not found in " << sharedCheckMesh;
    const fs::path dir = makeCavity("dual", true);
    const RunResult bm = run(foamEnv + "blockMesh -case " + quote(dir));
    ASSERT_EQ(bm.status, 0) << bm.output;
    const RunResult pd = run(foamEnv + "polyDualMesh 60 -overwrite -case " + quote(dir));
    ASSERT_EQ(pd.status, 0) << pd.output;
    EXPECT_EQ(compareWithOpenFOAM(dir, ""), "");
    EXPECT_EQ(compareWithOpenFOAM(dir, "-allGeometry -allTopology"), "");
    // The dual is made of polyhedra: make sure the comparison saw some.
    const std::string log =
        readFile(dir / ("our" + std::to_string(std::string("").size()) + ".log"));
    EXPECT_NE(log.find("Breakdown of polyhedra by number of faces"), std::string::npos) << log;
    fs::remove_all(dir);
}
