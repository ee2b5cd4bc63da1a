// Round trips of readPolyMesh/writePolyMesh (ascii, binary, compressed) on a
// hand-made hex block and on the reference meshes, plus the layout details of the
// written files.
#include <gtest/gtest.h>

#include <filesystem>

#include "MeshTestUtils.hpp"
#include "core/Error.hpp"
#include "mesh/MeshBuilders.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace fs = std::filesystem;
using namespace pm;
using pm::test::meshDifference;
using pm::test::readText;
using pm::test::scratchDir;
using pm::test::writeText;

namespace
{
// A 2x2x2 block with zones and a patch carrying extra entries.
PolyMesh decoratedBlock()
{
    PolyMesh m = makeBoxMesh(2, 2, 2, BoundBox(Point(-0.1, 0, 0.3), Point(1.0 / 3.0, 2, 1e-3)));
    m.patches[0].type = "wall";
    m.patches[0].inGroups = {"wall", "walls"};
    m.patches[1].type = "cyclic";
    m.patches[1].extraEntries = {
        {"neighbourPatch", "xMin"}, {"transform", "unknown"}, {"rotationAxis", "(0 0 1)"}};
    m.cellZones.push_back({"left", {0, 2, 4, 6}, {}});
    m.cellZones.push_back({"none", {}, {}});
    m.faceZones.push_back({"mid", {0, 3, 5}, {true, false, true}});
    m.pointZones.push_back({"corner", {0, 26}, {}});
    return m;
}
} // namespace

TEST(MakeBoxMesh, CountsAndLayout)
{
    const PolyMesh m = makeBoxMesh(2, 3, 4);
    EXPECT_EQ(m.nCells(), 24);
    EXPECT_EQ(m.nPoints(), 3 * 4 * 5);
    // Internal faces: (nx-1)ny nz + nx(ny-1)nz + nx ny(nz-1) = 12 + 16 + 18.
    EXPECT_EQ(m.nInternalFaces(), 46);
    EXPECT_EQ(m.nBoundaryFaces(), 2 * (3 * 4 + 2 * 4 + 2 * 3));
    EXPECT_NO_THROW(checkPolyMeshConsistency(m, "box"));
    // Upper-triangular: owners non-decreasing, neighbours increasing per owner.
    for (label f = 1; f < m.nInternalFaces(); ++f)
    {
        ASSERT_TRUE(m.owner[f - 1] < m.owner[f] ||
                    (m.owner[f - 1] == m.owner[f] && m.neighbour[f - 1] < m.neighbour[f]));
    }
    // Every cell closed: the face area vectors (outward) sum to zero.
    std::vector<Vector> sum(m.nCells(), Vector::Zero());
    for (label f = 0; f < m.nFaces(); ++f)
    {
        const auto v = m.face(f);
        const Vector a =
            0.5 * (m.points[v[2]] - m.points[v[0]]).cross(m.points[v[3]] - m.points[v[1]]);
        sum[m.owner[f]] += a;
        if (f < m.nInternalFaces()) sum[m.neighbour[f]] -= a;
        if (f >= m.nInternalFaces())
        {
            // Boundary normals point out of the box.
            const Point c =
                0.25 * (m.points[v[0]] + m.points[v[1]] + m.points[v[2]] + m.points[v[3]]);
            EXPECT_GT(a.dot(c - Point(0.5, 0.5, 0.5)), 0) << "face " << f;
        }
    }
    for (const Vector& s : sum) EXPECT_LT(s.norm(), 1e-12);
}

class RoundTrip : public ::testing::TestWithParam<std::tuple<bool, bool>>
{
};

TEST_P(RoundTrip, DecoratedBlockIsIdentical)
{
    const auto [binary, compress] = GetParam();
    const PolyMesh m = decoratedBlock();
    const fs::path dir = scratchDir("rt") / "constant" / "polyMesh";
    PolyMeshWriteOptions opt;
    opt.binary = binary;
    opt.compress = compress;
    opt.precision = 0; // exact
    writePolyMesh(m, dir, opt);
    for (const char* f : {"points", "faces", "owner", "neighbour", "boundary", "cellZones",
                          "faceZones", "pointZones"})
    {
        EXPECT_TRUE(fs::exists(dir / (std::string(f) + (compress ? ".gz" : "")))) << f;
    }
    const PolyMesh r = readPolyMesh(dir);
    EXPECT_EQ(meshDifference(m, r), "");
    // Nothing left beside the target.
    int entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.parent_path())) ++entries;
    EXPECT_EQ(entries, 1);
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool()),
                         [](const auto& info)
                         {
                             return std::string(std::get<0>(info.param) ? "binary" : "ascii") +
                                    (std::get<1>(info.param) ? "Gz" : "");
                         });

TEST(WritePolyMesh, AsciiPrecisionRoundsAndHeadersAreOpenFoams)
{
    PolyMesh m = makeBoxMesh(1, 1, 1, BoundBox(Point(0, 0, 0), Point(1.0 / 3.0, 1, 1)));
    const fs::path dir = scratchDir("prec") / "constant" / "polyMesh";
    PolyMeshWriteOptions opt;
    opt.binary = false;
    opt.precision = 6;
    writePolyMesh(m, dir, opt);
    const std::string points = readText(dir / "points");
    EXPECT_NE(points.find("(0.333333 0 0)"), std::string::npos) << points;
    EXPECT_NE(points.find("class       vectorField;"), std::string::npos);
    EXPECT_NE(points.find("location    \"constant/polyMesh\";"), std::string::npos);
    const std::string owner = readText(dir / "owner");
    EXPECT_NE(owner.find("note        \"nPoints:8  nCells:1  nFaces:6  nInternalFaces:0\";"),
              std::string::npos)
        << owner;
    EXPECT_NE(owner.find("class       labelList;"), std::string::npos);
    EXPECT_NE(readText(dir / "faces").find("class       faceList;"), std::string::npos);
    EXPECT_NE(readText(dir / "boundary").find("class       polyBoundaryMesh;"), std::string::npos);
    const PolyMesh r = readPolyMesh(dir);
    EXPECT_EQ(meshDifference(m, r, 1e-6), "");
    EXPECT_NE(meshDifference(m, r, 0), ""); // 1/3 was rounded

    // Default ascii precision (12 digits) is within 1e-12.
    opt.precision = PolyMeshWriteOptions{}.precision;
    writePolyMesh(m, dir, opt);
    EXPECT_EQ(meshDifference(m, readPolyMesh(dir), 1e-11), "");
}

TEST(WritePolyMesh, BinaryHeaderAndCompactFaces)
{
    const PolyMesh m = makeBoxMesh(1, 1, 2);
    const fs::path dir = scratchDir("bin") / "polyMesh";
    writePolyMesh(m, dir);
    const std::string faces = readText(dir / "faces");
    EXPECT_NE(faces.find("format      binary;"), std::string::npos);
    EXPECT_NE(faces.find("arch        \"LSB;label=32;scalar=64\";"), std::string::npos);
    EXPECT_NE(faces.find("class       faceCompactList;"), std::string::npos);
    // Offsets list (nFaces+1 = 12 entries) then vertices (44).
    EXPECT_NE(faces.find("\n12\n("), std::string::npos);
    EXPECT_NE(faces.find("\n44\n("), std::string::npos);
    const auto h = polyMeshIO::parseHeader(readText(dir / "neighbour"), "neighbour");
    EXPECT_TRUE(h.binary);
    EXPECT_EQ(h.className, "labelList");
    EXPECT_EQ(h.note, "nPoints:12  nCells:2  nFaces:11  nInternalFaces:1");
}

TEST(WritePolyMesh, ReplacesTargetAndRemovesStaleFiles)
{
    const fs::path dir = scratchDir("stale") / "constant" / "polyMesh";
    writePolyMesh(decoratedBlock(), dir);
    writeText(dir / "cellLevel", "stale");
    ASSERT_TRUE(fs::exists(dir / "cellZones"));
    const PolyMesh plain = makeBoxMesh(3, 1, 1);
    PolyMeshWriteOptions opt;
    opt.compress = true;
    writePolyMesh(plain, dir, opt);
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    EXPECT_EQ(names, (std::set<std::string>{"boundary.gz", "faces.gz", "neighbour.gz", "owner.gz",
                                            "points.gz"}));
    EXPECT_EQ(meshDifference(plain, readPolyMesh(dir)), "");
}

TEST(WritePolyMesh, InconsistentMeshWritesNothing)
{
    const fs::path dir = scratchDir("bad") / "constant" / "polyMesh";
    const PolyMesh good = makeBoxMesh(2, 1, 1);
    writePolyMesh(good, dir);
    PolyMesh bad = good;
    bad.faceVertices[5] = 1000;
    try
    {
        writePolyMesh(bad, dir);
        FAIL() << "no error";
    }
    catch (const FatalError& e)
    {
        EXPECT_NE(std::string(e.what()).find("vertex 1 = 1000 is out of range 0..11"),
                  std::string::npos)
            << e.what();
    }
    // The old mesh is still there, unchanged, and no temporary is left.
    EXPECT_EQ(meshDifference(good, readPolyMesh(dir)), "");
    int entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.parent_path())) ++entries;
    EXPECT_EQ(entries, 1);
}

TEST(WritePolyMesh, TrailingSlashAndRelativeTarget)
{
    const fs::path base = scratchDir("slash");
    const PolyMesh m = makeBoxMesh(1, 1, 1);
    writePolyMesh(m, base / "a" / "polyMesh" / "");
    EXPECT_TRUE(fs::exists(base / "a" / "polyMesh" / "points"));
    EXPECT_EQ(meshDifference(m, readPolyMesh(base / "a" / "polyMesh")), "");
}

TEST(CheckPolyMeshConsistency, NamesTheFirstProblem)
{
    const PolyMesh good = makeBoxMesh(2, 2, 1);
    auto message = [](const PolyMesh& m)
    {
        try
        {
            checkPolyMeshConsistency(m, "test");
        }
        catch (const FatalError& e)
        {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(message(good), "");
    {
        PolyMesh m = good;
        std::swap(m.owner[0], m.neighbour[0]);
        EXPECT_NE(message(m).find("internal face 0: owner 1 is not lower than neighbour 0"),
                  std::string::npos)
            << message(m);
    }
    {
        PolyMesh m = good;
        m.patches[2].start += 1;
        EXPECT_NE(message(m).find("patch 'yMin' starts at face"), std::string::npos) << message(m);
    }
    {
        PolyMesh m = good;
        m.patches.back().size -= 1;
        EXPECT_NE(message(m).find("belong to no patch"), std::string::npos) << message(m);
    }
    {
        PolyMesh m = good;
        m.owner[7] = 4;
        EXPECT_NE(message(m).find("owner): entry 7 = 4 is out of range 0..3"), std::string::npos)
            << message(m);
    }
    {
        PolyMesh m = good;
        m.neighbour.push_back(1);
        EXPECT_NE(message(m), "");
    }
    {
        PolyMesh m = good;
        // Make face 0 a 2-vertex face (drop two vertices, shift offsets).
        m.faceVertices.erase(m.faceVertices.begin() + 2, m.faceVertices.begin() + 4);
        for (std::size_t i = 1; i < m.faceOffsets.size(); ++i) m.faceOffsets[i] -= 2;
        EXPECT_NE(message(m).find("face 0 has 2 vertices"), std::string::npos) << message(m);
    }
    {
        PolyMesh m = good;
        m.cellZones.push_back({"z", {0, 4}, {}});
        EXPECT_NE(message(m).find("zone 'z': entry 1 = 4 is out of range 0..3"), std::string::npos)
            << message(m);
    }
    {
        PolyMesh m = good;
        m.setNCells(0);
        EXPECT_NE(message(m).find("updateNCells"), std::string::npos) << message(m);
    }
}

// Every reference mesh: read (ascii), write binary, read again: equal; and the
// counts agree with the note OpenFOAM wrote in owner's header.
TEST(ReferenceMeshes, AsciiToBinaryToAscii)
{
    const fs::path root = fs::path(PM_SHARED_DIR) / "checkmesh";
    if (!fs::is_directory(root)) GTEST_SKIP() << root << " is absent";
    int n = 0;
    for (const auto& c : fs::directory_iterator(root))
    {
        const fs::path dir = c.path() / "constant" / "polyMesh";
        if (!fs::is_directory(dir)) continue;
        SCOPED_TRACE(dir.string());
        const PolyMesh m = readPolyMesh(dir);
        const std::string note = polyMeshIO::parseHeader(readText(dir / "owner"), "owner").note;
        const std::string expected = "nPoints:" + std::to_string(m.nPoints()) +
                                     "  nCells:" + std::to_string(m.nCells()) +
                                     "  nFaces:" + std::to_string(m.nFaces()) +
                                     "  nInternalFaces:" + std::to_string(m.nInternalFaces());
        EXPECT_EQ(note, expected);
        const fs::path out = scratchDir(c.path().filename().string()) / "constant" / "polyMesh";
        writePolyMesh(m, out); // binary
        const PolyMesh b = readPolyMesh(out);
        EXPECT_EQ(meshDifference(m, b), "");
        PolyMeshWriteOptions ascii;
        ascii.binary = false;
        ascii.precision = 0;
        ascii.compress = true;
        writePolyMesh(b, out, ascii);
        EXPECT_EQ(meshDifference(m, readPolyMesh(out)), "");
        ++n;
    }
    EXPECT_GE(n, 5);
}
