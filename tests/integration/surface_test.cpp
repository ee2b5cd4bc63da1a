// Surface diagnostics and feature edges against OpenFOAM's own tools on the shared
// surfaces: /usr/bin/surfaceCheck (triangles, vertices, regions and their sizes,
// illegal triangles, open and non-manifold edges, unconnected parts, zones of
// consistent normal) and /usr/bin/surfaceFeatureExtract (feature edges at an included
// angle), and surfaceFeatureConvert reading the .eMesh our surfaceFeatureEdges writes.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "TestScratch.hpp"
#include "surface/FeatureEdges.hpp"
#include "surface/SurfaceDiagnostics.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfacePrimitives.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
const char* openFoamEnv = "env WM_PROJECT_DIR=/usr/share/openfoam ";

bool haveOpenFoam(const char* tool)
{
    return fs::exists(std::string("/usr/bin/") + tool);
}

fs::path casesDir()
{
    return fs::path(PM_SHARED_DIR) / "cases";
}

// Every STL in the shared cases (OpenFOAM reads STL, not FMS).
std::vector<fs::path> sharedStls()
{
    std::vector<fs::path> out;
    if (!fs::exists(casesDir())) return out;
    for (const auto& e : fs::recursive_directory_iterator(casesDir()))
        if (e.is_regular_file() && e.path().extension() == ".stl") out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

fs::path scratch(const std::string& name)
{
    const fs::path d = pm::test::scratchPath("surface_it") / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Runs a shell command, returns its stdout+stderr; the exit status in *status.
std::string run(const std::string& cmd, int* status = nullptr)
{
    std::string out;
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return out;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
    const int rc = ::pclose(p);
    if (status) *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    return out;
}

long long grabNumber(const std::string& text, const std::string& pattern, long long deflt = -1)
{
    std::smatch m;
    if (std::regex_search(text, m, std::regex(pattern))) return std::stoll(m[1]);
    return deflt;
}

void writeControlDict(const fs::path& caseDir)
{
    fs::create_directories(caseDir / "system");
    std::ofstream(caseDir / "system" / "controlDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n"
           "application none; startFrom startTime; startTime 0; stopAt endTime; endTime 1;\n"
           "deltaT 1; writeControl timeStep; writeInterval 1;\n";
}
} // namespace

TEST(SurfaceIntegration, diagnosticsAgreeWithOpenFoamSurfaceCheck)
{
    if (!haveOpenFoam("surfaceCheck")) GTEST_SKIP() << "OpenFOAM's surfaceCheck is not installed";
    const auto files = sharedStls();
    if (files.empty()) GTEST_SKIP() << "shared cases absent";
    for (const fs::path& file : files)
    {
        SCOPED_TRACE(file.string());
        const fs::path dir = scratch("check");
        int status = 0;
        const std::string log = run("cd " + dir.string() + " && " + openFoamEnv +
                                        "/usr/bin/surfaceCheck -outputThreshold 0 " + file.string(),
                                    &status);
        ASSERT_EQ(status, 0) << log;
        const TriSurface s = readSurface(file);
        SurfaceDiagnosticsOptions o;
        o.selfIntersections = false;
        const SurfaceDiagnostics d = diagnoseSurface(s, o);

        EXPECT_EQ(d.nTriangles, grabNumber(log, R"(Triangles\s*:\s*(\d+))"));
        EXPECT_EQ(static_cast<long long>(d.patchNames.size()),
                  grabNumber(log, R"(in (\d+) region)"));
        EXPECT_EQ(d.nPoints, grabNumber(log, R"(Vertices\s*:\s*(\d+))"));
        for (size_t p = 0; p < d.patchNames.size(); ++p)
            EXPECT_EQ(d.patchSizes[p], grabNumber(log, "\n" + d.patchNames[p] + R"(\t(\d+))"))
                << d.patchNames[p];
        EXPECT_EQ(d.illegalTriangles, grabNumber(log, R"(Surface has (\d+) illegal triangles)", 0));
        EXPECT_EQ(d.openEdges, grabNumber(log, R"(connected to one face\s*:\s*(\d+))", 0));
        EXPECT_EQ(d.nonManifoldEdges, grabNumber(log, R"(connected to >2 faces\s*:\s*(\d+))", 0));
        EXPECT_EQ(d.connectedParts, grabNumber(log, R"(Number of unconnected parts\s*:\s*(\d+))"));
        EXPECT_EQ(
            d.consistentZones,
            grabNumber(log,
                       R"(Number of zones \(connected area with consistent normal\)\s*:\s*(\d+))"));
        std::printf(
            "    %s: %d triangles, %d points, %zu patches, %d illegal, %d open, %d non-manifold, "
            "%d parts, %d zones\n",
            file.filename().string().c_str(), d.nTriangles, d.nPoints, d.patchNames.size(),
            d.illegalTriangles, d.openEdges, d.nonManifoldEdges, d.connectedParts,
            d.consistentZones);
    }
}

TEST(SurfaceIntegration, defectCountsAgreeWithOpenFoamOnDirtiedSurface)
{
    // The shared surfaces are clean; this copy of one gets holes, flipped triangles, a
    // duplicate, a collapsed triangle and a detached second copy, so every figure counts.
    if (!haveOpenFoam("surfaceCheck")) GTEST_SKIP() << "OpenFOAM's surfaceCheck is not installed";
    const fs::path file = casesDir() / "sawOctree" / "sav1.stl";
    if (!fs::exists(file)) GTEST_SKIP() << "shared cases absent";
    TriSurface s = readSurface(file);
    TriSurface dirty;
    dirty.points = s.points;
    dirty.patches = s.patches;
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        if (t % 997 == 5) continue; // holes
        auto f = s.triangles[t];
        if (t % 1201 == 7) std::swap(f[1], f[2]); // flipped
        dirty.triangles.push_back(f);
        dirty.trianglePatch.push_back(s.trianglePatch[t]);
    }
    dirty.triangles.push_back(dirty.triangles[100]); // duplicate
    dirty.trianglePatch.push_back(dirty.trianglePatch[100]);
    const auto f0 = dirty.triangles[200];
    dirty.triangles.push_back({f0[0], f0[0], f0[1]}); // collapsed
    dirty.trianglePatch.push_back(dirty.trianglePatch[200]);
    const label off = dirty.nPoints();
    for (label i = 0; i < 3; ++i)
        dirty.points.push_back(s.points[s.triangles[0][i]] + Vector(100, 0, 0));
    dirty.triangles.push_back({off, off + 1, off + 2}); // detached part
    dirty.trianglePatch.push_back(0);

    const fs::path dir = scratch("dirty");
    const fs::path stl = dir / "dirty.stl";
    writeSurface(stl, dirty);
    int status = 0;
    const std::string log = run("cd " + dir.string() + " && " + openFoamEnv +
                                    "/usr/bin/surfaceCheck -outputThreshold 0 " + stl.string(),
                                &status);
    ASSERT_EQ(status, 0) << log;
    SurfaceDiagnosticsOptions o;
    o.selfIntersections = false;
    const SurfaceDiagnostics d = diagnoseSurface(readSurface(stl), o);
    EXPECT_EQ(d.nTriangles, grabNumber(log, R"(Triangles\s*:\s*(\d+))"));
    EXPECT_EQ(d.nPoints, grabNumber(log, R"(Vertices\s*:\s*(\d+))"));
    EXPECT_EQ(d.illegalTriangles, grabNumber(log, R"(Surface has (\d+) illegal triangles)", 0));
    // OpenFOAM counts the collapsed side (a, a) of a collapsed triangle as an open edge.
    EXPECT_EQ(d.openEdges + d.collapsedSides,
              grabNumber(log, R"(connected to one face\s*:\s*(\d+))", 0));
    EXPECT_EQ(d.collapsedSides, 1);
    EXPECT_EQ(d.nonManifoldEdges, grabNumber(log, R"(connected to >2 faces\s*:\s*(\d+))", 0));
    EXPECT_EQ(d.connectedParts, grabNumber(log, R"(Number of unconnected parts\s*:\s*(\d+))"));
    EXPECT_EQ(d.consistentZones,
              grabNumber(
                  log, R"(Number of zones \(connected area with consistent normal\)\s*:\s*(\d+))"));
    EXPECT_GT(d.openEdges, 0);
    EXPECT_GT(d.orientationDisagreements, 0);
    std::printf("    dirty sav1: %d illegal, %d open, %d non-manifold, %d parts, %d zones, %d "
                "disagreeing edges\n",
                d.illegalTriangles, d.openEdges, d.nonManifoldEdges, d.connectedParts,
                d.consistentZones, d.orientationDisagreements);
}

TEST(SurfaceIntegration, featureEdgeCountsAgreeWithSurfaceFeatureExtract)
{
    if (!haveOpenFoam("surfaceFeatureExtract"))
        GTEST_SKIP() << "OpenFOAM's surfaceFeatureExtract is not installed";
    const auto files = sharedStls();
    if (files.empty()) GTEST_SKIP() << "shared cases absent";
    for (const double includedAngle : {135.0, 150.0})
        for (const fs::path& file : files)
        {
            SCOPED_TRACE(file.string() + " includedAngle " + std::to_string(includedAngle));
            const fs::path dir = scratch("extract");
            writeControlDict(dir);
            fs::create_directories(dir / "constant" / "triSurface");
            fs::copy_file(file, dir / "constant" / "triSurface" / file.filename());
            std::ofstream(dir / "system" / "surfaceFeatureExtractDict")
                << "FoamFile { version 2.0; format ascii; class dictionary; object "
                   "surfaceFeatureExtractDict; }\n"
                << file.filename().string()
                << " { extractionMethod extractFromSurface; includedAngle " << includedAngle
                << "; }\n";
            int status = 0;
            const std::string log =
                run("cd " + dir.string() + " && " + openFoamEnv + "/usr/bin/surfaceFeatureExtract",
                    &status);
            ASSERT_EQ(status, 0) << log;
            const size_t initial = log.find("Initial Feature set");
            ASSERT_NE(initial, std::string::npos) << log;
            const long long theirs = grabNumber(log.substr(initial), R"(edges\s*:\s*(\d+))");

            const TriSurface s = readSurface(file);
            const FeatureEdges f =
                findFeatureEdges(s, FeatureEdgeOptions::fromIncludedAngle(includedAngle));
            EXPECT_EQ(f.nEdges(), theirs);
            std::printf(
                "    %s includedAngle %g: feature edges ours %d, surfaceFeatureExtract %lld\n",
                file.filename().string().c_str(), includedAngle, f.nEdges(), theirs);
        }
}

namespace
{
// Lines and vertices of an OBJ file.
std::pair<long long, long long> objCounts(const fs::path& file)
{
    std::ifstream obj(file);
    std::string line;
    long long nLines = 0, nVerts = 0;
    while (std::getline(obj, line))
    {
        nLines += line.rfind("l ", 0) == 0;
        nVerts += line.rfind("v ", 0) == 0;
    }
    return {nLines, nVerts};
}
} // namespace

TEST(SurfaceIntegration, openFoamReadsOurEdgeMesh)
{
    if (!haveOpenFoam("surfaceFeatureConvert"))
        GTEST_SKIP() << "OpenFOAM's surfaceFeatureConvert is not installed";
    const auto files = sharedStls();
    if (files.empty()) GTEST_SKIP() << "shared cases absent";
    for (const fs::path& file : {files.front(), files.back()})
    {
        SCOPED_TRACE(file.string());
        const TriSurface s = readSurface(file);
        const FeatureEdges f = findFeatureEdges(s);
        const fs::path dir = scratch("eMesh");
        writeControlDict(dir);
        writeFileAtomically(dir / "features.eMesh", formatEdgeMesh(s, f, "features.eMesh"));
        int status = 0;
        const std::string log = run("cd " + dir.string() + " && " + openFoamEnv +
                                        "/usr/bin/surfaceFeatureConvert features.eMesh edges.obj",
                                    &status);
        ASSERT_EQ(status, 0) << log;
        const auto [nLines, nVerts] = objCounts(dir / "edges.obj");
        EXPECT_EQ(nLines, f.nEdges());
        std::set<label> used;
        for (const auto& e : f.edges) used.insert(e.begin(), e.end());
        EXPECT_EQ(nVerts, static_cast<long long>(used.size()));
    }
}

TEST(SurfaceIntegration, surfaceFeatureConvertReadsOurEdgeMesh)
{
    if (!haveOpenFoam("surfaceFeatureConvert"))
        GTEST_SKIP() << "OpenFOAM's surfaceFeatureConvert is not installed";
    const fs::path tool = fs::path(PM_BIN_DIR) / "surfaceFeatureEdges";
    ASSERT_TRUE(fs::exists(tool)) << tool << " not built";
    const fs::path file = casesDir() / "cutCubeOctree" / "geom1.stl";
    if (!fs::exists(file)) GTEST_SKIP() << "shared cases absent";

    const fs::path dir = scratch("convert");
    writeControlDict(dir);
    fs::create_directories(dir / "constant" / "triSurface");
    std::ofstream(dir / "system" / "meshDict")
        << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
        << "surfaceFile \"" << file.string() << "\";\nmaxCellSize 0.1;\n";
    int status = 0;
    std::string log = run("cd " + dir.string() + " && " + tool.string() + " -check", &status);
    ASSERT_EQ(status, 0) << log;
    EXPECT_NE(log.find("feature edges : 30"), std::string::npos) << log;
    ASSERT_TRUE(fs::exists(dir / "constant" / "triSurface" / "geom1.eMesh"));
    ASSERT_TRUE(fs::exists(dir / "constant" / "triSurface" / "geom1_features.vtk"));

    log = run("cd " + dir.string() + " && " + openFoamEnv +
                  "/usr/bin/surfaceFeatureConvert constant/triSurface/geom1.eMesh edges.obj",
              &status);
    ASSERT_EQ(status, 0) << log;
    const auto [nLines, nVerts] = objCounts(dir / "edges.obj");
    EXPECT_EQ(nLines, 30);
    EXPECT_EQ(nVerts, 23); // the points on the cut cube's 30 feature edges
}

TEST(SurfaceIntegration, fmsThroughStlKeepsDiagnostics)
{
    if (!haveOpenFoam("surfaceCheck")) GTEST_SKIP() << "OpenFOAM's surfaceCheck is not installed";
    for (const char* rel : {"sBendOctree/sBend.fms", "socketOctree/socket.fms"})
    {
        const fs::path file = casesDir() / rel;
        if (!fs::exists(file)) GTEST_SKIP() << "shared cases absent";
        SCOPED_TRACE(rel);
        const TriSurface s = readSurface(file);
        const fs::path dir = scratch("fms");
        const fs::path stl = dir / (surfaceStem(file) + ".stl");
        writeSurface(stl, s);
        int status = 0;
        const std::string log = run("cd " + dir.string() + " && " + openFoamEnv +
                                        "/usr/bin/surfaceCheck -outputThreshold 0 " + stl.string(),
                                    &status);
        ASSERT_EQ(status, 0) << log;
        SurfaceDiagnosticsOptions o;
        o.selfIntersections = false;
        const SurfaceDiagnostics d = diagnoseSurface(s, o);
        EXPECT_EQ(d.nTriangles, grabNumber(log, R"(Triangles\s*:\s*(\d+))"));
        EXPECT_EQ(d.nPoints, grabNumber(log, R"(Vertices\s*:\s*(\d+))"));
        EXPECT_EQ(d.openEdges, grabNumber(log, R"(connected to one face\s*:\s*(\d+))", 0));
        EXPECT_EQ(d.connectedParts, grabNumber(log, R"(Number of unconnected parts\s*:\s*(\d+))"));
    }
}

TEST(SurfaceIntegration, compressedTutorialSurfacesAgreeWithOpenFoam)
{
    // OpenFOAM distributes tutorial geometry gzip-compressed, in VTK, STL and OBJ.
    if (!haveOpenFoam("surfaceCheck")) GTEST_SKIP() << "OpenFOAM's surfaceCheck is not installed";
    const fs::path tut = "/usr/share/doc/openfoam-examples/examples/incompressible";
    const std::vector<fs::path> files = {
        tut / "overPimpleDyMFoam/cylinder/cylinderMesh/constant/triSurface/cylinder.vtk.gz",
        tut / "pimpleFoam/RAS/rotatingFanInRoom/constant/triSurface/fan.stl.gz",
        tut / "pimpleFoam/RAS/wingMotion/wingMotion_snappyHexMesh/constant/triSurface/"
              "wing_5degrees.obj.gz",
        tut / "pimpleFoam/RAS/propeller/constant/triSurface/propellerStem1.obj.gz"};
    int tested = 0;
    for (const fs::path& file : files)
    {
        if (!fs::exists(file)) continue;
        SCOPED_TRACE(file.string());
        const fs::path dir = scratch("gz");
        int status = 0;
        const std::string log = run("cd " + dir.string() + " && " + openFoamEnv +
                                        "/usr/bin/surfaceCheck -outputThreshold 0 " + file.string(),
                                    &status);
        ASSERT_EQ(status, 0) << log;
        const TriSurface s = readSurface(file);
        SurfaceDiagnosticsOptions o;
        o.selfIntersections = false;
        const SurfaceDiagnostics d = diagnoseSurface(s, o);
        EXPECT_EQ(d.nTriangles, grabNumber(log, R"(Triangles\s*:\s*(\d+))"));
        EXPECT_EQ(d.nPoints, grabNumber(log, R"(Vertices\s*:\s*(\d+))"));
        EXPECT_EQ(d.openEdges + d.collapsedSides,
                  grabNumber(log, R"(connected to one face\s*:\s*(\d+))", 0));
        EXPECT_EQ(d.nonManifoldEdges, grabNumber(log, R"(connected to >2 faces\s*:\s*(\d+))", 0));
        EXPECT_EQ(d.connectedParts, grabNumber(log, R"(Number of unconnected parts\s*:\s*(\d+))"));
        std::printf("    %s: %d triangles, %d points, %zu patches, %d open, %d parts\n",
                    file.filename().string().c_str(), d.nTriangles, d.nPoints, d.patchNames.size(),
                    d.openEdges, d.connectedParts);
        ++tested;
    }
    if (tested == 0) GTEST_SKIP() << "OpenFOAM tutorials absent";
}

// Issue 3: the feature angle comes from -angle, else featureAngle in system/meshDict,
// else 45 degrees; the utility prints feature edges, chains and corners, and they are
// the library's at that angle.
TEST(SurfaceIntegration, surfaceFeatureEdgesTakesTheAngleFromOptionThenMeshDict)
{
    const fs::path tool = fs::path(PM_BIN_DIR) / "surfaceFeatureEdges";
    ASSERT_TRUE(fs::exists(tool)) << tool << " not built";
    const fs::path file = casesDir() / "elbow_90degree" / "elbow_90degree.stl";
    if (!fs::exists(file)) GTEST_SKIP() << "shared cases absent";
    const TriSurface s = readSurface(file);
    auto expected = [&](double angle)
    {
        FeatureEdgeOptions o;
        o.featureAngle = angle;
        return findFeatureEdges(s, o);
    };
    auto runWith = [&](const std::string& dictExtra, const std::string& options)
    {
        const fs::path dir = scratch("angle");
        fs::create_directories(dir / "system");
        std::ofstream(dir / "system" / "meshDict")
            << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
            << "surfaceFile \"" << file.string() << "\";\nmaxCellSize 5;\n"
            << dictExtra;
        int status = 0;
        const std::string log =
            run("cd " + dir.string() + " && " + tool.string() + options, &status);
        EXPECT_EQ(status, 0) << log;
        EXPECT_TRUE(fs::exists(dir / "constant" / "triSurface" / "elbow_90degree.eMesh"));
        return log;
    };
    auto expectCounts = [&](const std::string& log, const FeatureEdges& f)
    {
        EXPECT_EQ(grabNumber(log, R"(feature edges : (\d+))"), f.nEdges()) << log;
        EXPECT_EQ(grabNumber(log, R"(chains        : (\d+))"), (long long)f.chains.size()) << log;
        EXPECT_EQ(grabNumber(log, R"(corners       : (\d+))"), (long long)f.corners.size()) << log;
    };
    const FeatureEdges f10 = expected(10), f45 = expected(45), f60 = expected(60);
    // Otherwise the test could not tell the angles apart.
    ASSERT_NE(f10.nEdges(), f45.nEdges());
    ASSERT_NE(f10.nEdges(), f60.nEdges());
    std::string log = runWith("", "");
    EXPECT_NE(log.find("Feature angle 45 deg (includedAngle 135)"), std::string::npos) << log;
    expectCounts(log, f45);
    log = runWith("featureAngle 10;\n", "");
    EXPECT_NE(log.find("Feature angle 10 deg (includedAngle 170)"), std::string::npos) << log;
    expectCounts(log, f10);
    log = runWith("featureAngle 10;\n", " -angle 60");
    EXPECT_NE(log.find("Feature angle 60 deg (includedAngle 120)"), std::string::npos) << log;
    expectCounts(log, f60);
    std::printf("    elbow_90degree feature edges at 10/45/60 degrees: %d / %d / %d\n",
                f10.nEdges(), f45.nEdges(), f60.nEdges());
}

// Issue 3: the surfaceCheck utility and surfaceFeatureEdges -check print the same
// report, and its figures are OpenFOAM surfaceCheck's on the same file.
TEST(SurfaceIntegration, surfaceCheckUtilityReportAgreesWithOpenFoam)
{
    if (!haveOpenFoam("surfaceCheck")) GTEST_SKIP() << "OpenFOAM's surfaceCheck is not installed";
    const fs::path ours = fs::path(PM_BIN_DIR) / "surfaceCheck";
    const fs::path features = fs::path(PM_BIN_DIR) / "surfaceFeatureEdges";
    ASSERT_TRUE(fs::exists(ours) && fs::exists(features)) << "utilities not built";
    const auto files = sharedStls();
    if (files.empty()) GTEST_SKIP() << "shared cases absent";
    for (const fs::path& file : {files.front(), files.back()})
    {
        SCOPED_TRACE(file.string());
        const fs::path dir = scratch("checkUtility");
        int status = 0;
        const std::string theirs =
            run("cd " + dir.string() + " && " + openFoamEnv +
                    "/usr/bin/surfaceCheck -outputThreshold 0 " + file.string(),
                &status);
        ASSERT_EQ(status, 0) << theirs;
        const std::string log = run(ours.string() + " " + file.string(), &status);
        ASSERT_EQ(status, 0) << log;
        EXPECT_EQ(grabNumber(log, R"(Triangles\s*:\s*(\d+) in)"),
                  grabNumber(theirs, R"(Triangles\s*:\s*(\d+))"));
        EXPECT_EQ(grabNumber(log, R"(Points\s*:\s*(\d+))"),
                  grabNumber(theirs, R"(Vertices\s*:\s*(\d+))"));
        EXPECT_EQ(grabNumber(log, R"(in (\d+) patch)"), grabNumber(theirs, R"(in (\d+) region)"));
        EXPECT_EQ(grabNumber(log, R"(open edges \(one triangle\)\s*:\s*(\d+))"),
                  grabNumber(theirs, R"(connected to one face\s*:\s*(\d+))", 0));
        EXPECT_EQ(grabNumber(log, R"(non-manifold edges \(> 2 triangles\)\s*:\s*(\d+))"),
                  grabNumber(theirs, R"(connected to >2 faces\s*:\s*(\d+))", 0));
        EXPECT_EQ(grabNumber(log, R"(connected parts\s*:\s*(\d+))"),
                  grabNumber(theirs, R"(Number of unconnected parts\s*:\s*(\d+))"));
        EXPECT_EQ(grabNumber(log, R"(illegal \(OpenFOAM's definition\)\s*:\s*(\d+))"),
                  grabNumber(theirs, R"(Surface has (\d+) illegal triangles)", 0));
        EXPECT_GE(grabNumber(log, R"(self-intersecting pairs\s*:\s*(\d+))"), 0) << log;
        // The bounding box, corner by corner (both print the points' own coordinates).
        auto box = [](const std::string& text, const std::string& label)
        {
            std::smatch m;
            const std::string num = R"(([-+0-9.eE]+))";
            const std::regex re(label + R"(\s*:\s*\()" + num + " " + num + " " + num +
                                R"(\)\s*\()" + num + " " + num + " " + num + R"(\))");
            std::vector<double> v;
            if (std::regex_search(text, m, re))
                for (int k = 1; k <= 6; ++k) v.push_back(std::stod(m[k]));
            return v;
        };
        const std::vector<double> ourBox = box(log, "Bounding box"),
                                  theirBox = box(theirs, "Bounding Box");
        ASSERT_EQ(ourBox.size(), 6u) << log;
        ASSERT_EQ(theirBox.size(), 6u) << theirs;
        for (int k = 0; k < 6; ++k)
            EXPECT_NEAR(ourBox[k], theirBox[k], 1e-5 * (std::abs(theirBox[k]) + 1e-3)) << k;

        // surfaceFeatureEdges -check: the same report, from "Statistics:" to the verdict.
        fs::create_directories(dir / "system");
        std::ofstream(dir / "system" / "meshDict")
            << "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
            << "surfaceFile \"" << file.string() << "\";\nmaxCellSize 1;\n";
        const std::string withCheck =
            run("cd " + dir.string() + " && " + features.string() + " -check", &status);
        ASSERT_EQ(status, 0) << withCheck;
        auto report = [](const std::string& text)
        {
            const size_t a = text.find("Statistics:");
            const size_t b = text.find("Surface is ", a);
            if (a == std::string::npos || b == std::string::npos) return std::string();
            return text.substr(a, text.find('\n', b) - a);
        };
        EXPECT_FALSE(report(log).empty()) << log;
        EXPECT_EQ(report(log), report(withCheck));
    }
}

// Issue 3: malformed input stops the utilities with a message naming the file and the
// line or triangle, and a non-zero exit status.
TEST(SurfaceIntegration, malformedSurfaceStopsTheUtilitiesNamingFileAndPlace)
{
    const fs::path tool = fs::path(PM_BIN_DIR) / "surfaceCheck";
    ASSERT_TRUE(fs::exists(tool)) << tool << " not built";
    const fs::path dir = scratch("malformed");
    TriSurface cube;
    cube.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    cube.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    cube.trianglePatch = {0, 0, 0, 0};
    cube.patches = {{"tet", "patch"}};
    std::string binary = formatStlBinary(cube);
    struct Bad
    {
        std::string file, bytes;
        std::vector<std::string> expected;
    };
    const std::vector<Bad> cases = {
        {"empty.stl", "", {"empty.stl", "empty file"}},
        {"short.stl", binary.substr(0, binary.size() - 7), {"short.stl", "4 triangles"}},
        {"nan.obj",
         "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n",
         {"From file: " + (dir / "nan.obj").string(), "line 3", "not finite"}},
        {"missing.obj",
         "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n",
         {"From file: " + (dir / "missing.obj").string(), "line 5"}},
        {"counts.fms",
         "1(p patch)\n3((0 0 0)(1 0 0)(0 1 0))\n2\n(\n((0 1 2) 0)\n)\n0()0()0()0()\n",
         {"From file: " + (dir / "counts.fms").string(), "line 6", "declared 2"}},
        {"gz.stl.gz", "\x1f\x8b not really gzip", {"gz.stl.gz"}},
    };
    for (const Bad& c : cases)
    {
        SCOPED_TRACE(c.file);
        std::ofstream(dir / c.file, std::ios::binary) << c.bytes;
        int status = 0;
        const std::string log = run(tool.string() + " " + (dir / c.file).string(), &status);
        EXPECT_NE(status, 0) << log;
        EXPECT_NE(log.find("FATAL ERROR"), std::string::npos) << log;
        for (const std::string& e : c.expected)
            EXPECT_NE(log.find(e), std::string::npos) << e << " in\n" << log;
    }
}

// An assembly: a box with an appendage stuck through its wall, and the same inside a far-field
// box. surfaceCheck tells the closed parts (which enclose fluid, which are nested solid) and
// how many triangles lie buried inside another part.
TEST(SurfaceIntegration, surfaceCheckReportsAnAssemblysBuriedTriangles)
{
    const fs::path dir = scratch("assembly");
    TriSurface s = makeBox(Point(0, 0, 0), Point(1, 1, 1), 4, "body");
    appendSurface(s, makeBox(Point(0.7, 0.42, 0.38), Point(1.32, 0.62, 0.58), 2, "appendage"));
    writeSurface(dir / "union.stl", s);
    TriSurface external = makeBox(Point(-3, -3, -3), Point(3, 3, 3), 2, "farField");
    appendSurface(external, s);
    writeSurface(dir / "external.stl", external);
    const fs::path tool = fs::path(PM_BIN_DIR) / "surfaceCheck";
    int status = -1;
    std::string log = run(tool.string() + " " + (dir / "union.stl").string(), &status);
    EXPECT_EQ(status, 0) << log;
    EXPECT_NE(log.find("closed parts                       : 2 (2 enclose fluid, 0 nested solid)"),
              std::string::npos)
        << log;
    // The appendage's end and the four sides' halves inside the body, the body's wall
    // inside the appendage: by their centroids.
    const long buried = grabNumber(log, R"(triangles buried in other parts\s*:\s*(\d+))");
    EXPECT_GT(buried, 8);
    EXPECT_LT(buried, 40);
    log = run(tool.string() + " " + (dir / "external.stl").string(), &status);
    EXPECT_EQ(status, 0) << log;
    EXPECT_NE(log.find("closed parts                       : 3 (1 enclose fluid, 2 nested solid)"),
              std::string::npos)
        << log;
    EXPECT_EQ(grabNumber(log, R"(triangles buried in other parts\s*:\s*(\d+))"), buried);
}
