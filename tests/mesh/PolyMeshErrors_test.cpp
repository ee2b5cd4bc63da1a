// Malformed polyMesh input: each case must fail with a FatalError that names the file
// and the first bad entry. Also the legal variants OpenFOAM files come in (old
// neighbour layout, ascii faceCompactList, uniform lists, comments).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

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
// A 2x2x2 block (8 cells, 27 points, 12 internal faces + 24 boundary) written ascii.
fs::path writeBlock(const std::string& name, bool binary = false, bool compress = false)
{
    const fs::path dir = scratchDir(name) / "constant" / "polyMesh";
    PolyMeshWriteOptions opt;
    opt.binary = binary;
    opt.compress = compress;
    writePolyMesh(makeBoxMesh(2, 2, 2), dir, opt);
    return dir;
}

// Replace the first match of `pattern` in the file.
void edit(const fs::path& file, const std::string& pattern, const std::string& replacement)
{
    const std::string text = readText(file);
    const std::string edited = std::regex_replace(text, std::regex(pattern), replacement,
                                                  std::regex_constants::format_first_only);
    ASSERT_NE(text, edited) << "pattern " << pattern << " not found in " << file;
    writeText(file, edited);
}

void expectReadError(const fs::path& dir, const std::string& file, const std::string& message)
{
    try
    {
        readPolyMesh(dir);
        ADD_FAILURE() << "no error; expected " << message;
    }
    catch (const FatalError& e)
    {
        EXPECT_EQ(fs::path(e.file()).filename().string(), file) << e.what();
        EXPECT_NE(std::string(e.what()).find(message), std::string::npos)
            << "message: " << e.what() << "\nexpected to contain: " << message;
    }
}

std::string headerFor(const std::string& cls, const std::string& object,
                      const std::string& format = "ascii", const std::string& extra = "")
{
    return "FoamFile\n{\n    version 2.0;\n    format " + format + ";\n" + extra + "    class " +
           cls + ";\n    object " + object + ";\n}\n";
}
} // namespace

TEST(PolyMeshErrors, OwnerOutOfRangeOfTheNote)
{
    const fs::path dir = writeBlock("own");
    // owner: one entry per line after "(": make entry 3 huge.
    edit(dir / "owner", "\\(\\n0\\n0\\n0\\n1\\n", "(\n0\n0\n0\n99999\n");
    expectReadError(dir, "owner", "entry 3 = 99999 is out of range 0..7");
}

TEST(PolyMeshErrors, NegativeOwner)
{
    const fs::path dir = writeBlock("negown");
    edit(dir / "owner", "\\(\\n0\\n", "(\n-5\n");
    expectReadError(dir, "owner", "entry 0 = -5 is out of range 0..7");
}

TEST(PolyMeshErrors, FaceVertexOutOfRange)
{
    const fs::path dir = writeBlock("facev");
    edit(dir / "faces", "\\(\\n4\\((\\d+) (\\d+) ", "(\n4($1 1000 ");
    expectReadError(dir, "faces", "face 0, vertex 1 = 1000 is out of range 0..26");
}

TEST(PolyMeshErrors, OwnerSizeDisagreesWithFaces)
{
    const fs::path dir = writeBlock("size");
    edit(dir / "owner", "\\n36\\n\\(\\n0\\n", "\n35\n(\n");
    expectReadError(dir, "owner", "owner has 35 entries but faces has 36 faces");
}

TEST(PolyMeshErrors, NeighbourLongerThanFaces)
{
    const fs::path dir = writeBlock("nei");
    std::string text = "37\n(\n";
    for (int i = 0; i < 37; ++i) text += "1\n";
    writeText(dir / "neighbour", headerFor("labelList", "neighbour") + text + ")\n");
    expectReadError(dir, "neighbour", "neighbour has 37 entries but there are only 36 faces");
}

TEST(PolyMeshErrors, ListSizeLargerThanTheData)
{
    const fs::path dir = writeBlock("count");
    edit(dir / "neighbour", "\\n12\\n\\(", "\n13\n(");
    expectReadError(dir, "neighbour",
                    "the list of neighbour ends after 12 entries but its size says 13");
    // Or far larger than the file could hold.
    edit(dir / "neighbour", "\\n13\\n\\(", "\n2000000000\n(");
    expectReadError(dir, "neighbour", "claims 2000000000 entries");
}

TEST(PolyMeshErrors, NonNumericToken)
{
    const fs::path dir = writeBlock("nonnum");
    edit(dir / "points", "\\(0\\.5 0 0\\)", "(0.5 abc 0)");
    expectReadError(dir, "points", "found 'abc'");
    // The message gives the line: the header is 13 lines, blank, count, '(', then the points.
    try
    {
        readPolyMesh(dir);
    }
    catch (const FatalError& e)
    {
        EXPECT_GT(e.line(), 14);
        const std::string lines = readText(dir / "points");
        int line = 1;
        for (std::size_t i = 0; i < lines.find("abc"); ++i) line += lines[i] == '\n';
        EXPECT_EQ(e.line(), line);
    }
    const fs::path dir2 = writeBlock("nonnum2");
    edit(dir2 / "faces", "4\\(1 ", "4(1x ");
    expectReadError(dir2, "faces", "found '1x'");
    const fs::path dir3 = writeBlock("nonnum3");
    edit(dir3 / "owner", "\\(\\n0\\n", "(\n1.5\n");
    expectReadError(dir3, "owner", "(an integer), found '1.5'");
}

TEST(PolyMeshErrors, TruncatedBinary)
{
    for (const char* file : {"points", "faces", "owner", "neighbour"})
    {
        SCOPED_TRACE(file);
        const fs::path dir = writeBlock(std::string("trunc") + file, true);
        const std::string text = readText(dir / file);
        // Cut inside the raw data of the (last) list.
        const std::size_t open = text.rfind("\n(");
        writeText(dir / file, text.substr(0, open + 2 + 10));
        expectReadError(dir, file, "truncated binary data");
    }
}

TEST(PolyMeshErrors, BinaryDataOfTheWrongSize)
{
    const fs::path dir = writeBlock("wrongsize", true);
    // Claim fewer points than the raw data hold: ')' is not where it should be.
    edit(dir / "points", "\\n27\\n\\(", "\n26\n(");
    expectReadError(dir, "points", "is not followed by ')'");
}

TEST(PolyMeshErrors, TruncatedAndCorruptGzip)
{
    const fs::path dir = writeBlock("gz", true, true);
    const std::string text = readText(dir / "faces.gz");
    writeText(dir / "faces.gz", text.substr(0, text.size() / 2));
    expectReadError(dir, "faces.gz", "truncated gzip data");
    std::string corrupt = text;
    for (std::size_t i = 20; i < 40 && i < corrupt.size(); ++i) corrupt[i] = char(0xff);
    writeText(dir / "faces.gz", corrupt);
    expectReadError(dir, "faces.gz", "gzip");
}

TEST(PolyMeshErrors, MissingFile)
{
    const fs::path dir = writeBlock("missing");
    fs::remove(dir / "neighbour");
    expectReadError(dir, "neighbour", "missing polyMesh file: neither neighbour nor neighbour.gz");
    EXPECT_THROW(readPolyMesh(dir.parent_path() / "nothing"), FatalError);
}

TEST(PolyMeshErrors, UnsupportedLabelSize)
{
    const fs::path dir = writeBlock("label64", true);
    edit(dir / "owner", "label=32", "label=64");
    expectReadError(dir, "owner", "label size 64");
    const fs::path dir2 = writeBlock("msb", true);
    edit(dir2 / "points", "LSB", "MSB");
    expectReadError(dir2, "points", "big-endian");
}

TEST(PolyMeshErrors, BoundaryProblems)
{
    {
        const fs::path dir = writeBlock("bnd1");
        edit(dir / "boundary", "nFaces +4;", "");
        expectReadError(dir, "boundary", "patch 'xMin' has no nFaces entry");
    }
    {
        const fs::path dir = writeBlock("bnd2");
        edit(dir / "boundary", "\\n6\\n\\(", "\n7\n(");
        expectReadError(dir, "boundary", "says 7 entries but has 6");
    }
    {
        const fs::path dir = writeBlock("bnd3");
        edit(dir / "boundary", "startFace +32;", "startFace 34;");
        expectReadError(dir, "boundary",
                        "patch 'zMax': faces 34..37 are outside the face range 0..35");
    }
    {
        const fs::path dir = writeBlock("bnd4");
        edit(dir / "boundary", "startFace +32;", "startFace 32");
        expectReadError(dir, "boundary", "expected ';'");
    }
}

TEST(PolyMeshErrors, TrailingGarbage)
{
    const fs::path dir = writeBlock("trail");
    writeText(dir / "owner", readText(dir / "owner") + "\n 17\n");
    expectReadError(dir, "owner", "unexpected '17'");
}

TEST(PolyMeshVariants, OldNeighbourLayoutWithMinusOnes)
{
    const fs::path dir = writeBlock("old");
    const PolyMesh ref = readPolyMesh(dir);
    std::string text = "36\n(\n";
    for (label f = 0; f < 36; ++f) text += std::to_string(f < 12 ? ref.neighbour[f] : -1) + "\n";
    writeText(dir / "neighbour", headerFor("labelList", "neighbour") + text + ")\n");
    EXPECT_EQ(meshDifference(ref, readPolyMesh(dir)), "");
    // A cell index after the first -1 is an error.
    text = "36\n(\n";
    for (label f = 0; f < 36; ++f) text += std::to_string(f < 12 || f == 30 ? 1 : -1) + "\n";
    writeText(dir / "neighbour", headerFor("labelList", "neighbour") + text + ")\n");
    expectReadError(dir, "neighbour", "entry 30 = 1 follows the boundary marker -1 at entry 12");
}

TEST(PolyMeshVariants, AsciiFaceCompactListAndUniformLists)
{
    // One hexahedron: owner is all zeros, which OpenFOAM writes as "6{0}".
    const fs::path dir = scratchDir("compact") / "polyMesh";
    const PolyMesh ref = makeBoxMesh(1, 1, 1);
    PolyMeshWriteOptions opt;
    opt.binary = false;
    opt.precision = 0;
    writePolyMesh(ref, dir, opt);
    writeText(dir / "owner", headerFor("labelList", "owner") + "6{0}\n");
    std::string offsets = "7(0 4 8 12 16 20 24)", verts = "24(";
    for (label k = 0; k < 24; ++k)
    {
        if (k) verts += ' ';
        verts += std::to_string(ref.faceVertices[k]);
    }
    verts += ")";
    writeText(dir / "faces", headerFor("faceCompactList", "faces") + offsets + "\n" + verts + "\n");
    EXPECT_EQ(meshDifference(ref, readPolyMesh(dir)), "");
    // Without a class the layout is recognised from the data.
    writeText(dir / "faces", "/* no header */\n" + offsets + "\n" + verts + "\n");
    EXPECT_EQ(meshDifference(ref, readPolyMesh(dir)), "");
    std::string faceList = "6\n(\n";
    for (label f = 0; f < 6; ++f)
    {
        faceList += "4(";
        for (label v : ref.face(f)) faceList += std::to_string(v) + " ";
        faceList += ")\n";
    }
    writeText(dir / "faces", "// comment\n" + faceList + ")\n");
    EXPECT_EQ(meshDifference(ref, readPolyMesh(dir)), "");
    // Uncounted lists and comments between entries.
    writeText(dir / "neighbour", headerFor("labelList", "neighbour") + "( /* none */ )\n");
    EXPECT_EQ(meshDifference(ref, readPolyMesh(dir)), "");
}

TEST(PolyMeshVariants, ZonesWithUniformFlipMapAndInGroupsListWord)
{
    const fs::path dir = writeBlock("zones");
    writeText(dir / "faceZones",
              headerFor("regIOobject", "faceZones") +
                  "1\n(\nfz\n{\n    type faceZone;\nfaceLabels List<label> 3(0 1 2);\n"
                  "flipMap List<bool> 3{1};\n}\n)\n");
    writeText(dir / "cellZones",
              headerFor("regIOobject", "cellZones") +
                  "1\n(\ncz\n{\n    type cellZone;\n    meshSubset yes;\ncellLabels List<label> "
                  "2(7 0);\n}\n)\n");
    edit(dir / "boundary", "type +patch;",
         "type wall;\n        inGroups List<word> 2(wall other);\n        physicalType wallish;");
    const PolyMesh m = readPolyMesh(dir);
    ASSERT_EQ(m.faceZones.size(), 1u);
    EXPECT_EQ(m.faceZones[0].items, (std::vector<label>{0, 1, 2}));
    EXPECT_EQ(m.faceZones[0].flipMap, (std::vector<bool>{true, true, true}));
    ASSERT_EQ(m.cellZones.size(), 1u);
    EXPECT_EQ(m.cellZones[0].items, (std::vector<label>{7, 0}));
    EXPECT_EQ(m.patches[0].type, "wall");
    EXPECT_EQ(m.patches[0].inGroups, (std::vector<std::string>{"wall", "other"}));
    ASSERT_EQ(m.patches[0].extraEntries.size(), 1u);
    EXPECT_EQ(m.patches[0].extraEntries[0].second, "wallish");
    // A zone index out of range names the zone file.
    writeText(dir / "cellZones", headerFor("regIOobject", "cellZones") +
                                     "1\n(\ncz\n{\ncellLabels List<label> 2(7 8);\n}\n)\n");
    expectReadError(dir, "cellZones", "zone 'cz': entry 1 = 8 is out of range 0..7");
}

TEST(PolyMeshParse, InMemoryApi)
{
    const std::string pts = headerFor("vectorField", "points") + "2((0 1 2) (3e-3 -4 +5))";
    const auto p = polyMeshIO::parsePoints(pts, "mem");
    ASSERT_EQ(p.size(), 2u);
    EXPECT_EQ(p[1], Point(3e-3, -4, 5));
    EXPECT_THROW(polyMeshIO::parsePoints("2((0 1 2))", "mem"), FatalError);
    EXPECT_THROW(polyMeshIO::parsePoints("1((0 1))", "mem"), FatalError);
    EXPECT_THROW(polyMeshIO::parseLabelList("3(1 2 3", "mem"), FatalError);
    EXPECT_THROW(polyMeshIO::parseLabelList("3(1 2 99999999999)", "mem"), FatalError);
    EXPECT_THROW(polyMeshIO::parseLabelList("FoamFile { format bogus; } 1(1)", "mem"), FatalError);
    EXPECT_THROW(polyMeshIO::parseLabelList("/* unterminated", "mem"), FatalError);
    EXPECT_EQ(polyMeshIO::parseLabelList("0()", "mem").size(), 0u);
    // Binary list: raw little-endian int32.
    std::string bin =
        headerFor("labelList", "owner", "binary", "    arch \"LSB;label=32;scalar=64\";\n") +
        "2\n(";
    const label raw[2] = {7, -3};
    bin.append(reinterpret_cast<const char*>(raw), sizeof raw);
    bin += ")";
    EXPECT_EQ(polyMeshIO::parseLabelList(bin, "mem"), (std::vector<label>{7, -3}));
    // Binary points with 32-bit scalars.
    std::string bin32 =
        headerFor("vectorField", "points", "binary", "    arch \"LSB;label=32;scalar=32\";\n") +
        "1\n(";
    const float f[3] = {1.5f, -2.0f, 0.25f};
    bin32.append(reinterpret_cast<const char*>(f), sizeof f);
    bin32 += ")";
    EXPECT_EQ(polyMeshIO::parsePoints(bin32, "mem")[0], Point(1.5, -2, 0.25));
}

namespace
{
// The fuzzer's dispatch (tests/fuzz/fuzz_polyMesh.cpp): first byte = file kind.
void parseAsFuzzerDoes(const std::string& bytes)
{
    if (bytes.empty()) return;
    const int kind = static_cast<unsigned char>(bytes[0]) % 8;
    std::string content = bytes.substr(1);
    if (kind == 7) content = polyMeshIO::maybeGunzip(content, "fuzz.gz");
    std::vector<label> offsets, vertices;
    switch (kind)
    {
    case 0:
        polyMeshIO::parsePoints(content, "points");
        break;
    case 1:
    case 7:
        polyMeshIO::parseFaces(content, "faces", offsets, vertices);
        break;
    case 2:
        polyMeshIO::parseLabelList(content, "owner");
        break;
    case 3:
        polyMeshIO::parseBoundary(content, "boundary");
        break;
    case 4:
        polyMeshIO::parseZones(content, "cellZones", "cell");
        break;
    case 5:
        polyMeshIO::parseZones(content, "faceZones", "face");
        break;
    default:
        polyMeshIO::parseHeader(content, "header");
        break;
    }
}
} // namespace

// Every fuzzer seed parses; each one cut short, or with a byte flipped, either parses
// or fails with a FatalError (never another exception).
TEST(FuzzCorpus, SeedsAndTheirMutantsParseOrFailCleanly)
{
    const fs::path dir = fs::path(PM_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "fuzz_polyMesh";
    ASSERT_TRUE(fs::is_directory(dir));
    int seeds = 0;
    for (const auto& e : fs::directory_iterator(dir))
    {
        SCOPED_TRACE(e.path().string());
        const std::string bytes = readText(e.path());
        EXPECT_NO_THROW(parseAsFuzzerDoes(bytes));
        for (std::size_t cut = 1; cut < bytes.size(); cut += 7)
        {
            try
            {
                parseAsFuzzerDoes(bytes.substr(0, cut));
            }
            catch (const FatalError&)
            {
            }
            std::string flipped = bytes;
            flipped[cut] = static_cast<char>(flipped[cut] ^ 0x5a);
            try
            {
                parseAsFuzzerDoes(flipped);
            }
            catch (const FatalError&)
            {
            }
        }
        ++seeds;
    }
    EXPECT_GE(seeds, 10);
}

// Inputs that would allocate or loop without bound if sizes were trusted.
TEST(FuzzCorpus, HostileSizes)
{
    for (const std::string& bad :
         {std::string("\x02") + "2000000000{7}", std::string("\x00", 1) + "1000000000{(0 0 0)}",
          std::string("\x02") + "FoamFile{format binary;}\n2000000000\n(",
          std::string("\x01") + "FoamFile{format binary;}\n3\n(\x01\x00",
          std::string("\x07\x1f\x8b"), std::string("\x01") + "3(4(0 1 2 3) 3{1} 2147483647(",
          std::string("\x03") + "1(a{b (;}}",
          std::string("\x05") + "1(z{faceLabels List<label> 2(0 1); flipMap List<bool> 3(1 0 1);})",
          std::string("\x02") + "/*", std::string("\x02") + "3(1 2 3)garbage"})
    {
        SCOPED_TRACE(bad.substr(1));
        EXPECT_THROW(parseAsFuzzerDoes(bad), FatalError);
    }
}
