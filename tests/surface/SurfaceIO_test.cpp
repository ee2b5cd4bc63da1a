// Readers and writers: every format round-trips, patches and FMS extras survive, and
// malformed input stops with a message naming the file and the line or triangle.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "SurfaceTestUtils.hpp"
#include "TestScratch.hpp"
#include "core/Error.hpp"
#include "surface/SurfaceIO.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
fs::path tmpDir()
{
    const fs::path d = pm::test::scratchPath("surface_io");
    fs::create_directories(d);
    return d;
}

void writeText(const fs::path& p, const std::string& text)
{
    std::ofstream(p, std::ios::binary) << text;
}

// The FatalError message of reading `text` as file `name`; empty if it did not throw.
std::string readError(const std::string& name, const std::string& text)
{
    const fs::path p = tmpDir() / name;
    writeText(p, text);
    try
    {
        readSurface(p);
    }
    catch (const FatalError& e)
    {
        return e.what();
    }
    return {};
}

// Same triangles (by their corner coordinates, since STL numbers points in order of
// appearance), patches and patch names.
void expectSameSurface(const TriSurface& a, const TriSurface& b, bool patchNames = true)
{
    ASSERT_EQ(a.nPoints(), b.nPoints());
    ASSERT_EQ(a.nTriangles(), b.nTriangles());
    for (label t = 0; t < a.nTriangles(); ++t)
        for (int k = 0; k < 3; ++k)
            ASSERT_EQ(a.points[a.triangles[t][k]], b.points[b.triangles[t][k]]) << "triangle " << t;
    if (patchNames)
    {
        EXPECT_EQ(a.trianglePatch, b.trianglePatch);
        ASSERT_EQ(a.nPatches(), b.nPatches());
        for (label p = 0; p < a.nPatches(); ++p) EXPECT_EQ(a.patches[p].name, b.patches[p].name);
    }
}

const char* twoSolids = R"(solid top
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 0 0
      vertex 1 1 0
    endloop
  endfacet
endsolid top
solid side extra words
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 1 1 0
vertex 0 1 0
endloop
endfacet
endsolid side
)";
} // namespace

TEST(SurfaceIO, stlAsciiSolidsBecomePatches)
{
    const fs::path p = tmpDir() / "two.stl";
    writeText(p, twoSolids);
    const TriSurface s = readSurface(p);
    ASSERT_EQ(s.nPatches(), 2);
    EXPECT_EQ(s.patches[0].name, "top");
    EXPECT_EQ(s.patches[1].name, "side");
    EXPECT_EQ(s.nTriangles(), 2);
    EXPECT_EQ(s.nPoints(), 4); // 6 corners, 2 shared
    EXPECT_EQ(s.trianglePatch, (std::vector<label>{0, 1}));
}

TEST(SurfaceIO, roundTripEveryFormat)
{
    TriSurface cube = test::makeCube(Point(-1, 0, 0), Point(1, 2, 0.5), 2, true);
    cube.points[3] += Vector(1e-3, 1.0 / 3.0, 0); // a coordinate that needs all digits
    for (const std::string name :
         {"c.stl", "c.obj", "c.fms", "c.vtk", "c.stl.gz", "c.obj.gz", "c.fms.gz", "c.vtk.gz"})
    {
        SCOPED_TRACE(name);
        const fs::path p = tmpDir() / name;
        writeSurface(p, cube);
        const TriSurface back = readSurface(p);
        // STL writes triangles grouped by patch; the cube's are already grouped.
        expectSameSurface(cube, back);
    }
    // Binary STL: float precision, one patch named after the file.
    const fs::path pb = tmpDir() / "cubeBinary.stl";
    TriSurface plain = test::makeCube(Point(-1, 0, 0), Point(1, 2, 0.5), 2, true);
    writeSurface(pb, plain, {.binary = true});
    const TriSurface back = readSurface(pb);
    expectSameSurface(plain, back, false);
    ASSERT_EQ(back.nPatches(), 1);
    EXPECT_EQ(back.patches[0].name, "cubeBinary");
}

TEST(SurfaceIO, gzipBinaryStlAndUncompressedNameReadTheSame)
{
    // OpenFOAM ships binary STL compressed too; the reader inflates by magic bytes.
    const TriSurface cube = test::makeCube(Point(0, 0, 0), Point(1, 2, 3), 2);
    const fs::path gz = tmpDir() / "binCube.stl.gz", plain = tmpDir() / "binCube.stl";
    writeSurface(gz, cube, {.binary = true});
    writeSurface(plain, cube, {.binary = true});
    const std::string raw = readFileBytes(gz);
    EXPECT_EQ(raw, formatStlBinary(cube));
    std::ifstream in(gz, std::ios::binary);
    const int b0 = in.get(), b1 = in.get();
    EXPECT_EQ(b0, 0x1f); // really compressed on disk
    EXPECT_EQ(b1, 0x8b);
    const TriSurface a = readSurface(gz), b = readSurface(plain);
    expectSameSurface(a, b);
    ASSERT_EQ(a.nPatches(), 1);
    EXPECT_EQ(a.patches[0].name, "binCube"); // named after the file, .stl.gz stripped
    EXPECT_EQ(a.nTriangles(), cube.nTriangles());
}

TEST(SurfaceIO, binaryStlStartingWithSolid)
{
    TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1));
    std::string bytes = formatStlBinary(s);
    std::memcpy(bytes.data(), "solid binary header", 19);
    const TriSurface back = parseStl(bytes, "mem", "box");
    EXPECT_EQ(back.nTriangles(), 12);
}

TEST(SurfaceIO, binaryStlCountMismatch)
{
    TriSurface s = test::makeCube(Point(0, 0, 0), Point(1, 1, 1));
    std::string bytes = formatStlBinary(s);
    bytes.resize(bytes.size() - 10);
    const std::string msg = readError("short.stl", bytes);
    EXPECT_NE(msg.find("short.stl"), std::string::npos) << msg;
    EXPECT_NE(msg.find("12 triangles"), std::string::npos) << msg;
}

TEST(SurfaceIO, objGroupsPolygonsAndNegativeIndices)
{
    const std::string obj = "# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                            "g bottom\nf 1/1/1 2//2 3 4\n"
                            "o top\nv 0 0 1\nv 1 0 1\nv 1 1 1\nf -3 -2 -1\nvn 0 0 1\n"
                            "g bottom\nf 1 3 4\n";
    const fs::path p = tmpDir() / "g.obj";
    writeText(p, obj);
    const TriSurface s = readSurface(p);
    ASSERT_EQ(s.nPatches(), 2);
    EXPECT_EQ(s.patches[0].name, "bottom");
    EXPECT_EQ(s.patches[1].name, "top");
    ASSERT_EQ(s.nTriangles(), 4); // quad -> 2, triangle, triangle
    EXPECT_EQ(s.triangles[0], (std::array<label, 3>{0, 1, 2}));
    EXPECT_EQ(s.triangles[1], (std::array<label, 3>{0, 2, 3}));
    EXPECT_EQ(s.triangles[2], (std::array<label, 3>{4, 5, 6}));
    EXPECT_EQ(s.trianglePatch, (std::vector<label>{0, 0, 1, 0}));
}

TEST(SurfaceIO, fmsSharedFiles)
{
    const fs::path sBend = test::sharedCase("sBendOctree/sBend.fms");
    if (!fs::exists(sBend)) GTEST_SKIP() << "shared cases absent";
    const TriSurface s = readSurface(sBend);
    ASSERT_EQ(s.nPatches(), 5);
    EXPECT_EQ(s.patches[0].name, "object");
    EXPECT_EQ(s.patches[0].type, "wall");
    EXPECT_EQ(s.patches[3].name, "symm");
    EXPECT_EQ(s.patches[3].type, "symmetryPlane");
    EXPECT_EQ(s.nPoints(), 852);
    EXPECT_EQ(s.nTriangles(), 1700);
    EXPECT_EQ(s.featureEdges.size(), 160u);
    ASSERT_EQ(s.faceSubsets.size(), 1u);
    EXPECT_EQ(s.faceSubsets[0].name, "refFine");
    EXPECT_EQ(s.faceSubsets[0].items.size(), 500u);
    EXPECT_TRUE(s.pointSubsets.empty());
    EXPECT_TRUE(s.edgeSubsets.empty());

    const TriSurface socket = readSurface(test::sharedCase("socketOctree/socket.fms"));
    ASSERT_EQ(socket.faceSubsets.size(), 2u);
    EXPECT_EQ(socket.faceSubsets[0].name, "subset1");
    EXPECT_EQ(socket.faceSubsets[0].items.size(), 16u);
    EXPECT_EQ(socket.faceSubsets[1].name, "subset2");
    EXPECT_EQ(socket.faceSubsets[1].items.size(), 24u);
    EXPECT_EQ(socket.nPatches(), 38);

    // Round trip keeps everything.
    const fs::path p = tmpDir() / "sBend.fms";
    writeSurface(p, s);
    const TriSurface back = readSurface(p);
    expectSameSurface(s, back);
    EXPECT_EQ(back.featureEdges, s.featureEdges);
    EXPECT_EQ(back.faceSubsets[0].items, s.faceSubsets[0].items);
    EXPECT_EQ(back.patches[3].type, "symmetryPlane");
}

TEST(SurfaceIO, vtkLegacyAndNewPolygonLayout)
{
    const std::string v51 =
        "# vtk DataFile Version 5.1\nquad\nASCII\nDATASET POLYDATA\n"
        "POINTS 4 float\n0 0 0 1 0 0 1 1 0 0 1 0\n"
        "POLYGONS 2 4\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n0 1 2 3\n";
    const TriSurface s = parseVtk(v51, "mem");
    EXPECT_EQ(s.nTriangles(), 2);
    const std::string legacy =
        "# vtk DataFile Version 2.0\nquad\nASCII\nDATASET POLYDATA\n"
        "POINTS 4 float\n0 0 0 1 0 0 1 1 0 0 1 0\nPOLYGONS 2 8\n3 0 1 2\n3 0 2 3\n"
        "CELL_DATA 2\nSCALARS region int 1\nLOOKUP_TABLE default\n0 1\n";
    const TriSurface l = parseVtk(legacy, "mem");
    EXPECT_EQ(l.nTriangles(), 2);
    EXPECT_EQ(l.nPatches(), 2);
}

TEST(SurfaceIO, mergeToleranceIsRelative)
{
    TriSurface s;
    s.points = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {1e-9, 0, 0}, {0, 100, 1e-3}};
    s.triangles = {{0, 1, 2}, {3, 1, 4}};
    s.trianglePatch = {0, 0};
    s.patches = {{"p", "patch"}};
    EXPECT_EQ(mergeCoincidentPoints(s, 1e-9), 1); // 1e-9 apart in a 141-long box: merged
    EXPECT_EQ(s.nPoints(), 4);
    EXPECT_EQ(s.triangles[1], (std::array<label, 3>{0, 1, 3}));
}

TEST(SurfaceIO, malformedInputNamesFileAndLine)
{
    // Empty file.
    EXPECT_NE(readError("empty.stl", "").find("empty file"), std::string::npos);
    EXPECT_NE(readError("empty.obj", "").find("empty.obj"), std::string::npos);
    // NaN and infinite coordinates.
    std::string nanStl = twoSolids;
    nanStl.replace(nanStl.find("vertex 1 0 0"), 12, "vertex nan 0 0");
    std::string msg = readError("nan.stl", nanStl);
    EXPECT_NE(msg.find("nan.stl:5"), std::string::npos) << msg;
    msg = readError("inf.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_NE(msg.find("inf.obj:2"), std::string::npos) << msg;
    // Binary STL with a NaN names the triangle.
    TriSurface cube = test::makeCube(Point(0, 0, 0), Point(1, 1, 1));
    std::string bin = formatStlBinary(cube);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bin.data() + 84 + 50 * 5 + 12, &nan, 4);
    msg = readError("nan_bin.stl", bin);
    EXPECT_NE(msg.find("triangle 5"), std::string::npos) << msg;
    // OBJ face with a missing vertex.
    msg = readError("missing.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n");
    EXPECT_NE(msg.find("missing.obj:5"), std::string::npos) << msg;
    msg = readError("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    EXPECT_NE(msg.find("zero.obj:4"), std::string::npos) << msg;
    // FMS with inconsistent counts.
    msg = readError("short.fms",
                    "1(p patch)\n3((0 0 0)(1 0 0)(0 1 0))\n2\n(\n((0 1 2) 0)\n)\n0()0()0()0()\n");
    EXPECT_NE(msg.find("short.fms:6"), std::string::npos) << msg;
    EXPECT_NE(msg.find("declared 2"), std::string::npos) << msg;
    msg = readError("long.fms", "1(p patch)\n2((0 0 0)(1 0 0)(0 1 0))\n1(((0 1 2) 0))\n");
    EXPECT_NE(msg.find("long.fms:2"), std::string::npos) << msg;
    msg = readError("patch.fms", "1(p patch)\n3((0 0 0)(1 0 0)(0 1 0))\n1(((0 1 2) 3))\n");
    EXPECT_NE(msg.find("patch 3"), std::string::npos) << msg;
    // STL facet with four vertices, unknown keyword.
    std::string quad = twoSolids;
    quad.insert(quad.find("    endloop"), "      vertex 2 2 2\n");
    msg = readError("quad.stl", quad);
    EXPECT_NE(msg.find("quad.stl:7"), std::string::npos) << msg;
    // Unknown extension.
    EXPECT_NE(readError("x.ply", "ply").find("unknown surface format"), std::string::npos);
}

namespace
{
// A closed, finely tessellated surface (a sphere of nLat x nLon quads split in two),
// with coordinates that print with many digits: large enough that a file of it spans
// several of the reader's blocks.
TriSurface fineSphere(int nLat, int nLon)
{
    TriSurface s;
    s.patches.push_back({"ball", "wall"});
    auto point = [&](int i, int j)
    {
        const double th = 3.141592653589793 * i / nLat, ph = 2 * 3.141592653589793 * j / nLon;
        return Point(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    };
    for (int i = 0; i < nLat; ++i)
        for (int j = 0; j < nLon; ++j)
        {
            const label a = s.nPoints();
            s.points.push_back(point(i, j));
            s.points.push_back(point(i + 1, j));
            s.points.push_back(point(i + 1, j + 1));
            s.points.push_back(point(i, j + 1));
            s.triangles.push_back({a, a + 1, a + 2});
            s.triangles.push_back({a, a + 2, a + 3});
            s.trianglePatch.push_back(0);
            s.trianglePatch.push_back(0);
        }
    return s;
}

// What readSurface did before it streamed files: the whole file parsed in memory, then
// the tolerance merge.
TriSurface readInMemory(const fs::path& file)
{
    TriSurface s = parseStl(readFileBytes(file), file.string(), surfaceStem(file));
    mergeCoincidentPoints(s, SurfaceReadOptions{}.mergeTolerance);
    return s;
}
} // namespace

// readSurface reads a plain STL file a block at a time and joins repeated points as it
// reads: the same surface (points in the same order) as parsing it whole and merging, for
// ascii files of several blocks and binary files of several record blocks.
TEST(SurfaceIO, streamedStlFilesReadAsParsedWhole)
{
    // 67600 triangles: over one block of binary records (65536), 16 MB of ascii.
    const TriSurface ball = fineSphere(130, 260);
    for (const char* name : {"ball.stl", "ball.stlb"})
    {
        const fs::path f = tmpDir() / name;
        writeSurface(f, ball);
        const TriSurface streamed = readSurface(f);
        const TriSurface whole = readInMemory(f);
        expectSameSurface(streamed, whole);
        EXPECT_EQ(streamed.points, whole.points) << name;
        EXPECT_EQ(streamed.triangles, whole.triangles) << name;
        // Each ring of the sphere's points once and the two poles (the repeats are equal
        // bits, the seam at 2 pi is joined by the tolerance).
        EXPECT_EQ(streamed.nPoints(), 129 * 260 + 2) << name;
    }
    const fs::path big = tmpDir() / "ball.stl";
    EXPECT_GT(fs::file_size(big), std::uintmax_t(3) << 22); // more than three blocks
}

// The merge joins each point to the lowest-numbered kept point within the tolerance, and a
// point within the tolerance of a joined point only is kept (no chains).
TEST(SurfaceIO, mergeJoinsTheFirstKeptPointWithinTolerance)
{
    TriSurface s;
    s.patches.push_back({"p", "patch"});
    const double tol = 1e-9 * std::sqrt(3.0) * 100.0; // 1e-9 of the box diagonal below
    s.points = {Point(0, 0, 0),           Point(0.8 * tol, 0, 0), Point(1.6 * tol, 0, 0),
                Point(0.8 * tol, 0, 0.3 * tol), Point(100, 100, 100), Point(0, 0.9 * tol, 0)};
    s.triangles = {{0, 1, 2}, {3, 4, 5}};
    s.trianglePatch = {0, 0};
    EXPECT_EQ(mergeCoincidentPoints(s, 1e-9), 3);
    // Kept: 0, the one 1.6 tol away (only 0.8 tol from the joined second point), the far one.
    ASSERT_EQ(s.nPoints(), 3);
    EXPECT_EQ(s.points[1], Point(1.6 * tol, 0, 0));
    // (0.8 tol, 0, 0.3 tol) is within tol of both kept points 0 and 1: it joins 0, the first.
    EXPECT_EQ(s.triangles[0], (std::array<label, 3>{0, 0, 1}));
    EXPECT_EQ(s.triangles[1], (std::array<label, 3>{0, 2, 0}));
}
