// polyMesh I/O against OpenFOAM itself (skipped when it is not installed): what we
// write (binary, ascii, compressed, with zones) passes OpenFOAM's checkMesh, and what
// OpenFOAM's blockMesh writes (ascii, binary, compressed) we read identically.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <unistd.h>

#include "TestScratch.hpp"
#include "core/Error.hpp"
#include "mesh/MeshBuilders.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace fs = std::filesystem;
using namespace pm;

namespace
{
const fs::path openFoamCheckMesh = "/usr/bin/checkMesh";
const fs::path openFoamBlockMesh = "/usr/bin/blockMesh";
const fs::path cavityTutorial =
    "/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/cavity/cavity";

fs::path scratch(const std::string& name)
{
    const fs::path dir = pm::test::scratchPath("meshIO") / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::string readText(const fs::path& file)
{
    std::ifstream is(file, std::ios::binary);
    std::stringstream ss;
    ss << is.rdbuf();
    return ss.str();
}

void writeText(const fs::path& file, const std::string& text)
{
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << text;
}

// The minimal system/ files OpenFOAM's tools need to open a case.
void writeSystemFiles(const fs::path& caseDir, const std::string& writeFormat = "ascii",
                      bool compress = false)
{
    const std::string header = "FoamFile { version 2.0; format ascii; class dictionary; object ";
    writeText(caseDir / "system" / "controlDict",
              header +
                  "controlDict; }\napplication none;\nstartFrom startTime;\nstartTime 0;\n"
                  "stopAt endTime;\nendTime 1;\ndeltaT 1;\nwriteControl timeStep;\n"
                  "writeInterval 1;\nwriteFormat " +
                  writeFormat + ";\nwritePrecision 17;\nwriteCompression " +
                  (compress ? "on" : "off") +
                  ";\ntimeFormat general;\ntimePrecision 6;\nrunTimeModifiable false;\n");
    writeText(caseDir / "system" / "fvSchemes",
              header + "fvSchemes; }\nddtSchemes { default steadyState; }\n"
                       "gradSchemes { default Gauss linear; }\ndivSchemes { default none; }\n"
                       "laplacianSchemes { default Gauss linear corrected; }\n"
                       "interpolationSchemes { default linear; }\n"
                       "snGradSchemes { default corrected; }\n");
    writeText(caseDir / "system" / "fvSolution", header + "fvSolution; }\n");
}

// Runs an OpenFOAM tool on a case; returns its exit status, log in `log`.
int runOpenFoam(const fs::path& tool, const fs::path& caseDir, const std::string& args,
                std::string& log)
{
    const fs::path logFile = caseDir / ("log." + tool.filename().string());
    const std::string cmd = "env WM_PROJECT_DIR=/usr/share/openfoam " + tool.string() + " -case " +
                            caseDir.string() + " " + args + " > " + logFile.string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    log = readText(logFile);
    return rc;
}

PolyMesh boxWithZones()
{
    PolyMesh m = makeBoxMesh(4, 3, 2, BoundBox(Point(0, 0, 0), Point(0.4, 0.3, 0.1)));
    m.patches[0].type = "wall";
    m.patches[0].inGroups = {"wall"};
    m.patches[1].type = "wall";
    m.patches[1].inGroups = {"wall", "hot"};
    m.patches[4].type = "symmetryPlane";
    m.patches[4].inGroups = {"symmetryPlane"};
    m.patches[5].extraEntries = {{"physicalType", "outlet"}};
    m.cellZones.push_back({"firstRow", {0, 1, 2, 3}, {}});
    m.faceZones.push_back({"inner", {0, 1, 2}, {false, true, false}});
    m.pointZones.push_back({"origin", {0}, {}});
    return m;
}

bool sameMesh(const PolyMesh& a, const PolyMesh& b, double tol, std::string& why)
{
    if (a.points.size() != b.points.size()) return why = "points", false;
    for (std::size_t i = 0; i < a.points.size(); ++i)
        if ((a.points[i] - b.points[i]).cwiseAbs().maxCoeff() > tol)
            return why = "point " + std::to_string(i), false;
    if (a.faceOffsets != b.faceOffsets || a.faceVertices != b.faceVertices)
        return why = "faces", false;
    if (a.owner != b.owner || a.neighbour != b.neighbour) return why = "owner/neighbour", false;
    if (a.patches.size() != b.patches.size()) return why = "patches", false;
    for (std::size_t p = 0; p < a.patches.size(); ++p)
    {
        if (a.patches[p].name != b.patches[p].name || a.patches[p].type != b.patches[p].type ||
            a.patches[p].start != b.patches[p].start || a.patches[p].size != b.patches[p].size)
            return why = "patch " + a.patches[p].name, false;
    }
    return true;
}
} // namespace

TEST(MeshIOOpenFoam, OurMeshesPassOpenFoamsCheckMesh)
{
    if (!fs::exists(openFoamCheckMesh)) GTEST_SKIP() << openFoamCheckMesh << " is absent";
    const PolyMesh mesh = boxWithZones();
    struct Variant
    {
        const char* name;
        bool binary, compress;
    };
    for (const Variant v : {Variant{"binary", true, false}, Variant{"ascii", false, false},
                            Variant{"binaryGz", true, true}, Variant{"asciiGz", false, true}})
    {
        SCOPED_TRACE(v.name);
        const fs::path caseDir = scratch(std::string("ours_") + v.name);
        writeSystemFiles(caseDir);
        PolyMeshWriteOptions opt;
        opt.binary = v.binary;
        opt.compress = v.compress;
        writePolyMesh(mesh, caseDir / "constant" / "polyMesh", opt);
        std::string log;
        EXPECT_EQ(runOpenFoam(openFoamCheckMesh, caseDir, "", log), 0) << log;
        EXPECT_NE(log.find("\nMesh OK."), std::string::npos) << log;
        EXPECT_NE(log.find("cells:            24"), std::string::npos) << log;
        // checkMesh saw our zones, with their contents.
        EXPECT_NE(log.find("cell zones:       1"), std::string::npos) << log;
        EXPECT_NE(log.find("face zones:       1"), std::string::npos) << log;
        EXPECT_NE(log.find("point zones:      1"), std::string::npos) << log;
        EXPECT_TRUE(std::regex_search(log, std::regex("inner +3 +7 +ok"))) << log;
        EXPECT_TRUE(std::regex_search(log, std::regex("firstRow +4 +20 +0.002"))) << log;
    }
}

// Every reference mesh, rewritten by us in binary, gets the same verdict from
// OpenFOAM's checkMesh as the original did.
TEST(MeshIOOpenFoam, ReferenceMeshesRewrittenInBinaryKeepTheirVerdict)
{
    if (!fs::exists(openFoamCheckMesh)) GTEST_SKIP() << openFoamCheckMesh << " is absent";
    const fs::path root = fs::path(PM_SHARED_DIR) / "checkmesh";
    if (!fs::is_directory(root)) GTEST_SKIP() << root << " is absent";
    int n = 0;
    for (const auto& c : fs::directory_iterator(root))
    {
        const fs::path refLog = c.path() / "checkMesh.log";
        if (!fs::exists(c.path() / "constant" / "polyMesh") || !fs::exists(refLog)) continue;
        SCOPED_TRACE(c.path().string());
        const std::string ref = readText(refLog);
        std::smatch verdict;
        ASSERT_TRUE(
            std::regex_search(ref, verdict, std::regex("(Mesh OK\\.|Failed \\d+ mesh checks\\.)")));
        const fs::path caseDir = scratch("ref_" + c.path().filename().string());
        writeSystemFiles(caseDir);
        writePolyMesh(readPolyMesh(c.path() / "constant" / "polyMesh"),
                      caseDir / "constant" / "polyMesh");
        std::string log;
        runOpenFoam(openFoamCheckMesh, caseDir, "", log);
        EXPECT_NE(log.find(verdict.str()), std::string::npos)
            << "expected " << verdict.str() << "\n"
            << log;
        ++n;
    }
    EXPECT_GE(n, 5);
}

TEST(MeshIOOpenFoam, WeReadWhatBlockMeshWrites)
{
    if (!fs::exists(openFoamBlockMesh) || !fs::is_directory(cavityTutorial))
        GTEST_SKIP() << "OpenFOAM's blockMesh or the cavity tutorial is absent";
    struct Variant
    {
        const char* name;
        const char* format;
        bool compress;
    };
    std::vector<PolyMesh> meshes;
    for (const Variant v : {Variant{"ascii", "ascii", false}, Variant{"binary", "binary", false},
                            Variant{"binaryGz", "binary", true}, Variant{"asciiGz", "ascii", true}})
    {
        SCOPED_TRACE(v.name);
        const fs::path caseDir = scratch(std::string("blockMesh_") + v.name);
        writeSystemFiles(caseDir, v.format, v.compress);
        fs::copy(cavityTutorial / "system" / "blockMeshDict", caseDir / "system" / "blockMeshDict");
        std::string log;
        ASSERT_EQ(runOpenFoam(openFoamBlockMesh, caseDir, "", log), 0) << log;
        const fs::path dir = caseDir / "constant" / "polyMesh";
        if (v.compress && std::string(v.format) == "binary")
        {
            // OpenFOAM v1912 declines to compress binary output ("inefficient"), but
            // reads binary .gz files (and other versions write them): gzip them here.
            ASSERT_EQ(std::system(("gzip -f " + (dir / "*").string()).c_str()), 0);
        }
        ASSERT_TRUE(fs::exists(dir / (v.compress ? "faces.gz" : "faces")));
        const std::string head =
            polyMeshIO::readFileContent(dir / (v.compress ? "owner.gz" : "owner"));
        EXPECT_EQ(polyMeshIO::parseHeader(head, "owner").binary, std::string(v.format) == "binary");
        meshes.push_back(readPolyMesh(dir));
        const PolyMesh& m = meshes.back();
        EXPECT_EQ(m.nCells(), 400);
        EXPECT_EQ(m.nPoints(), 882);
        EXPECT_EQ(m.nFaces(), 1640);
        EXPECT_EQ(m.nInternalFaces(), 760);
        ASSERT_EQ(m.patches.size(), 3u);
        EXPECT_EQ(m.patches[0].name, "movingWall");
        EXPECT_EQ(m.patches[0].type, "wall");
        EXPECT_EQ(m.patches[2].type, "empty");
        EXPECT_NO_THROW(checkPolyMeshConsistency(m, dir.string()));
    }
    std::string why;
    for (std::size_t i = 1; i < meshes.size(); ++i)
        EXPECT_TRUE(sameMesh(meshes[0], meshes[i], 1e-15, why)) << i << ": " << why;

    // And back: our binary rewrite of blockMesh's mesh passes OpenFOAM's checkMesh.
    if (fs::exists(openFoamCheckMesh))
    {
        const fs::path caseDir = scratch("blockMesh_rewritten");
        writeSystemFiles(caseDir);
        writePolyMesh(meshes[1], caseDir / "constant" / "polyMesh");
        std::string log;
        EXPECT_EQ(runOpenFoam(openFoamCheckMesh, caseDir, "", log), 0) << log;
        EXPECT_NE(log.find("\nMesh OK."), std::string::npos) << log;
    }
}
