// OBJ writer/reader round trip: group names the writer emits read back as the same
// patches, relative (negative) face indices follow the OBJ rule, and out-of-range ones
// fail naming the file and the line. The first test is the fuzz_obj finding
// (corpus/fuzz_obj/regression-group-name-backslash).
#include <gtest/gtest.h>

#include <string>

#include "core/Error.hpp"
#include "surface/SurfaceIO.hpp"

using namespace pm;

namespace
{
std::string objError(const std::string& text, const std::string& name)
{
    try
    {
        parseObj(text, name);
    }
    catch (const FatalError& e)
    {
        return e.what();
    }
    ADD_FAILURE() << "no FatalError for:\n" << text;
    return "";
}

TriSurface triangleWithPatch(const std::string& name, label offset, TriSurface s)
{
    const label p = static_cast<label>(s.patches.size());
    s.patches.push_back({name, "patch"});
    for (int k = 0; k < 3; ++k)
        s.points.push_back(Point(offset + k, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0));
    const label b = s.nPoints() - 3;
    s.triangles.push_back({b, b + 1, b + 2});
    s.trianglePatch.push_back(p);
    return s;
}
} // namespace

// Found by fuzz_obj: the group name "\" (from "o \\" continued over two lines) was written
// as "g \", which continues onto the face line below it, so the face was lost.
TEST(ObjFuzzRegression, groupNameEndingInBackslashAndRelativeIndicesRoundTrip)
{
    const std::string obj = "v 1 0 0\nv 1 1 0\nv 0 1 0\ng btom\nf 1/1/1 2//2 3 4\n"
                            "o \\\\\n :\\\n05\n\\top\nv 0 0 1\nf -3 -2 -1\n# c\nvn \n 5\n";
    const TriSurface s = parseObj(obj, "fuzz.obj");
    validateSurface(s, "fuzz.obj");
    ASSERT_EQ(s.nPoints(), 4);
    ASSERT_EQ(s.nTriangles(), 3);
    ASSERT_EQ(s.nPatches(), 2);
    EXPECT_EQ(s.patches[0].name, "btom");
    EXPECT_EQ(s.patches[1].name, "\\"); // "o \" + " :" + "05": the first word is "\"
    EXPECT_EQ(s.triangles[2], (std::array<label, 3>{1, 2, 3})); // -3 -2 -1 of 4 vertices

    const std::string written = formatObj(s);
    const TriSurface back = parseObj(written, "roundtrip.obj");
    EXPECT_EQ(back.nPoints(), s.nPoints()) << written;
    ASSERT_EQ(back.nTriangles(), s.nTriangles()) << written;
    ASSERT_EQ(back.nPatches(), 2) << written;
    EXPECT_EQ(back.patches[0].name, "btom");
    EXPECT_EQ(back.patches[1].name, "_"); // a name cannot end in '\' in OBJ
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        EXPECT_EQ(back.triangles[t], s.triangles[t]) << t;
        EXPECT_EQ(back.trianglePatch[t], s.trianglePatch[t]) << t;
    }
    EXPECT_EQ(formatObj(back), written); // what is written reads back as itself
}

TEST(ObjWriter, everyPatchKeepsItsOwnGroupName)
{
    TriSurface s;
    const std::vector<std::string> names = {"ok",       "two words", "two_words", "tab\tand\nnl",
                                            "back\\\\", "",          "ok",        "a\\b"};
    for (size_t i = 0; i < names.size(); ++i)
        s = triangleWithPatch(names[i], static_cast<label>(3 * i), s);
    const std::string written = formatObj(s);
    const TriSurface back = parseObj(written, "names.obj");
    ASSERT_EQ(back.nTriangles(), s.nTriangles()) << written;
    ASSERT_EQ(back.nPatches(), s.nPatches()) << written; // no two patches merged
    // Names that read back are kept (the first "ok" wins); the others become one word.
    const std::vector<std::string> expected = {"ok",     "two_words_2", "two_words", "tab_and_nl",
                                               "back__", "patch5",      "ok_2",      "a\\b"};
    for (label p = 0; p < back.nPatches(); ++p)
        EXPECT_EQ(back.patches[p].name, expected[p]) << written;
    EXPECT_EQ(formatObj(back), written);
}

TEST(ObjReader, groupNameIsTheFirstWord)
{
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    const TriSurface s = parseObj(tri + "g a\vb c\nf 1 2 3\no\nf 1 2 3\n", "g.obj", "dflt");
    ASSERT_EQ(s.nPatches(), 2);
    EXPECT_EQ(s.patches[0].name, "a"); // vertical tab separates words like a space
    EXPECT_EQ(s.patches[1].name, "dflt");
}

TEST(ObjReader, relativeIndicesCountFromTheVerticesAbove)
{
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                            "v 0 0 1\nf -4 -1 -2\nf 1 -1 +2\n";
    const TriSurface s = parseObj(obj, "rel.obj");
    ASSERT_EQ(s.nTriangles(), 3);
    EXPECT_EQ(s.triangles[0], (std::array<label, 3>{0, 1, 2}));
    EXPECT_EQ(s.triangles[1], (std::array<label, 3>{0, 3, 2}));
    EXPECT_EQ(s.triangles[2], (std::array<label, 3>{0, 3, 1}));
}

TEST(ObjReader, relativeIndexOutOfRangeNamesFileAndLine)
{
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    std::string msg = objError(tri + "f -1 -2 -4\n", "rel.obj");
    EXPECT_NE(msg.find("rel.obj:4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("3 vertices"), std::string::npos) << msg;
    // The smallest 64-bit value: its negation overflows, so it must be rejected directly.
    msg = objError(tri + "v 1 1 1\nf 1 2 -9223372036854775808\n", "min.obj");
    EXPECT_NE(msg.find("min.obj:5"), std::string::npos) << msg;
    msg = objError(tri + "f 1 2 -99999999999999999999\n", "huge.obj");
    EXPECT_NE(msg.find("huge.obj:4"), std::string::npos) << msg;
}
