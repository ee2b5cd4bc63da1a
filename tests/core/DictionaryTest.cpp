// Dictionary: every syntax element, the matching rule, typed look-up, each error kind
// and the write/parse round trip.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include "TestScratch.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
Dictionary parse(const std::string& text)
{
    return Dictionary::parse(text, "test.dict");
}

// The FatalError a piece of code throws (fails the test if none).
FatalError fatalOf(const std::function<void()>& f)
{
    try
    {
        f();
    }
    catch (const FatalError& e)
    {
        return e;
    }
    ADD_FAILURE() << "no FatalError thrown";
    return FatalError("none");
}

FatalError parseError(const std::string& text)
{
    return fatalOf([&] { parse(text); });
}

bool contains(const std::string& text, const std::string& part)
{
    return text.find(part) != std::string::npos;
}

// A fresh directory for files of one test.
fs::path tempDir(const std::string& name)
{
    const fs::path dir = pm::test::scratchPath("core_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void writeText(const fs::path& file, const std::string& text)
{
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
}
} // namespace

TEST(Dictionary, FoamFileHeaderIsASubDictionary)
{
    const Dictionary d = parse("FoamFile\n{\n    version 2.0;\n    format ascii;\n"
                               "    class dictionary;\n    location \"system\";\n"
                               "    object meshDict;\n}\nmaxCellSize 0.2;\n");
    ASSERT_TRUE(d.isDict("FoamFile"));
    EXPECT_EQ(d.subDict("FoamFile").get<std::string>("object"), "meshDict");
    EXPECT_EQ(d.subDict("FoamFile").get<std::string>("location"), "system");
    EXPECT_DOUBLE_EQ(d.subDict("FoamFile").get<double>("version"), 2.0);
    EXPECT_EQ(d.keys(), (std::vector<std::string>{"FoamFile", "maxCellSize"}));
}

TEST(Dictionary, CommentsAreSkippedAndLinesCounted)
{
    const Dictionary d = parse("// line comment ; { (\n"
                               "/* block\n   comment } */ a 1; // trailing\n"
                               "b /* inside */ 2;\n"
                               "c 3;/**/d 4;\n");
    EXPECT_EQ(d.get<label>("a"), 1);
    EXPECT_EQ(d.lookup("a").line(), 3);
    EXPECT_EQ(d.get<label>("b"), 2);
    EXPECT_EQ(d.lookup("b").line(), 4);
    EXPECT_EQ(d.get<label>("d"), 4);
    EXPECT_EQ(d.lookup("d").line(), 5);
}

TEST(Dictionary, NestedDictionariesHaveScopedNamesAndLines)
{
    const Dictionary d = parse("outer\n{\n    inner\n    {\n        x 1;\n    }\n}\n");
    const Dictionary& inner = d.subDict("outer").subDict("inner");
    EXPECT_EQ(inner.get<label>("x"), 1);
    EXPECT_EQ(inner.name(), "test.dict::outer::inner");
    EXPECT_EQ(inner.line(), 4);
    EXPECT_EQ(inner.file(), "test.dict");
    EXPECT_EQ(d.findDict("nothing"), nullptr);
    EXPECT_NE(d.findDict("outer"), nullptr);
}

TEST(Dictionary, Numbers)
{
    const Dictionary d = parse("i 42; n -7; p +3; f 0.5; g .25; h -.5; e 1e-3; E 2.5E+2;"
                               "big 3000000000; tiny 1e-400;");
    EXPECT_EQ(d.get<label>("i"), 42);
    EXPECT_EQ(d.get<label>("n"), -7);
    EXPECT_EQ(d.get<label>("p"), 3);
    EXPECT_DOUBLE_EQ(d.get<double>("f"), 0.5);
    EXPECT_DOUBLE_EQ(d.get<double>("g"), 0.25);
    EXPECT_DOUBLE_EQ(d.get<double>("h"), -0.5);
    EXPECT_DOUBLE_EQ(d.get<double>("e"), 1e-3);
    EXPECT_DOUBLE_EQ(d.get<double>("E"), 250.0);
    EXPECT_DOUBLE_EQ(d.get<double>("i"), 42.0); // an integer is a scalar too
    EXPECT_DOUBLE_EQ(d.get<double>("big"), 3e9);
    EXPECT_DOUBLE_EQ(d.get<double>("tiny"), 0.0);
    // Too large for a label, not an integer.
    EXPECT_TRUE(contains(fatalOf([&] { d.get<label>("big"); }).message(), "expected a label"));
    EXPECT_TRUE(contains(fatalOf([&] { d.get<label>("f"); }).message(), "expected a label"));
}

TEST(Dictionary, InfinityAndNanAreNotNumbers)
{
    const Dictionary d = parse("a inf; b -inf; c nan; d 1e999; e NaN;");
    for (const char* key : {"a", "b", "c", "d", "e"})
    {
        const FatalError e = fatalOf([&] { d.get<double>(key); });
        EXPECT_TRUE(contains(e.message(), "expected a scalar")) << key << ": " << e.what();
        EXPECT_EQ(e.file(), "test.dict");
        EXPECT_EQ(e.line(), 1);
    }
    EXPECT_EQ(d.lookup("d").tokens()[0].kind, Token::Kind::word);
}

TEST(Dictionary, WordsMayHoldPunctuationOfOpenFoamWords)
{
    const Dictionary d =
        parse("a patch:inlet-1.2_x; div(phi,U) Gauss linear; laplacian((1|A(U)),p) x;"
              "w 1st; path a/b/c;");
    EXPECT_EQ(d.get<std::string>("a"), "patch:inlet-1.2_x");
    ASSERT_TRUE(d.found("div(phi,U)"));
    EXPECT_EQ(d.lookup("div(phi,U)").tokens().size(), 2u);
    EXPECT_TRUE(d.found("laplacian((1|A(U)),p)"));
    EXPECT_EQ(d.get<std::string>("w"), "1st");
    EXPECT_EQ(d.lookup("w").tokens()[0].kind, Token::Kind::word);
    EXPECT_EQ(d.get<std::string>("path"), "a/b/c");
}

TEST(Dictionary, QuotedStringsWithEscapes)
{
    const Dictionary d = parse(R"(surfaceFile "geom.stl"; s "a \"quoted\" word"; b "back\\slash";)"
                               "\nr \"a\\.b\"; m \"two\nlines\"; next 1;");
    EXPECT_EQ(d.get<std::string>("surfaceFile"), "geom.stl");
    EXPECT_EQ(d.lookup("surfaceFile").tokens()[0].kind, Token::Kind::string);
    EXPECT_EQ(d.get<std::string>("s"), "a \"quoted\" word");
    EXPECT_EQ(d.get<std::string>("b"), "back\\slash");
    EXPECT_EQ(d.get<std::string>("r"), "a\\.b");
    EXPECT_EQ(d.get<std::string>("m"), "two\nlines");
    EXPECT_EQ(d.lookup("next").line(), 3);
}

TEST(Dictionary, BooleansInEveryOpenFoamSpelling)
{
    const Dictionary d =
        parse("a true; b false; c yes; d no; e on; f off; g 1; h 0; i y; j n; k maybe; l 2;");
    EXPECT_TRUE(d.get<bool>("a"));
    EXPECT_FALSE(d.get<bool>("b"));
    EXPECT_TRUE(d.get<bool>("c"));
    EXPECT_FALSE(d.get<bool>("d"));
    EXPECT_TRUE(d.get<bool>("e"));
    EXPECT_FALSE(d.get<bool>("f"));
    EXPECT_TRUE(d.get<bool>("g"));
    EXPECT_FALSE(d.get<bool>("h"));
    EXPECT_TRUE(d.get<bool>("i"));
    EXPECT_FALSE(d.get<bool>("j"));
    EXPECT_TRUE(contains(fatalOf([&] { d.get<bool>("k"); }).message(), "expected a switch"));
    EXPECT_TRUE(contains(fatalOf([&] { d.get<bool>("l"); }).message(), "found '2'"));
}

TEST(Dictionary, ListsCountedListsAndUniformLists)
{
    const Dictionary d = parse("a (1 2 3); b 3(4 5 6); c 4{0.5}; e (); z 0(); "
                               "w (inlet \"out let\" wall); l 2(7 -8);\n"
                               "multi\n(\n    1\n    2\n);");
    EXPECT_EQ(d.get<std::vector<double>>("a"), (std::vector<double>{1, 2, 3}));
    EXPECT_EQ(d.get<std::vector<double>>("b"), (std::vector<double>{4, 5, 6}));
    EXPECT_EQ(d.get<std::vector<double>>("c"), (std::vector<double>{0.5, 0.5, 0.5, 0.5}));
    EXPECT_TRUE(d.get<std::vector<double>>("e").empty());
    EXPECT_TRUE(d.get<std::vector<label>>("z").empty());
    EXPECT_EQ(d.get<std::vector<std::string>>("w"),
              (std::vector<std::string>{"inlet", "out let", "wall"}));
    EXPECT_EQ(d.get<std::vector<label>>("l"), (std::vector<label>{7, -8}));
    EXPECT_EQ(d.get<std::vector<label>>("multi"), (std::vector<label>{1, 2}));
    EXPECT_EQ(d.lookup("b").tokens()[0].text, "3");
}

TEST(Dictionary, ListErrors)
{
    const Dictionary d = parse("a 3(1 2); b (1 x 3); c 1 2 3; e 2{1 2}; f (1 2) 3;");
    EXPECT_TRUE(contains(fatalOf([&] { d.get<std::vector<double>>("a"); }).message(),
                         "list size 3 does not match its 2 items"));
    const FatalError wrongItem = fatalOf([&] { d.get<std::vector<double>>("b"); });
    EXPECT_TRUE(contains(wrongItem.message(), "item 'x'")) << wrongItem.what();
    EXPECT_TRUE(contains(fatalOf([&] { d.get<std::vector<double>>("c"); }).message(),
                         "must start with '('"));
    EXPECT_TRUE(
        contains(fatalOf([&] { d.get<std::vector<double>>("e"); }).message(), "uniform list"));
    EXPECT_TRUE(
        contains(fatalOf([&] { d.get<std::vector<double>>("f"); }).message(), "after the list"));
}

TEST(Dictionary, Vectors)
{
    const Dictionary d = parse("origin (0 -1.5 2e1); bad (1 2); pts ((0 0 0) (1 2 3)); "
                               "n 2((0 0 1)(0 1 0)); w (a b c);");
    const auto origin = d.get<std::array<double, 3>>("origin");
    EXPECT_DOUBLE_EQ(origin[0], 0.0);
    EXPECT_DOUBLE_EQ(origin[1], -1.5);
    EXPECT_DOUBLE_EQ(origin[2], 20.0);
    const auto pts = d.get<std::vector<std::array<double, 3>>>("pts");
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_DOUBLE_EQ(pts[1][2], 3.0);
    EXPECT_EQ((d.get<std::vector<std::array<double, 3>>>("n").size()), 2u);
    EXPECT_TRUE(contains(fatalOf([&] { d.get<std::array<double, 3>>("bad"); }).message(),
                         "expected a vector"));
    EXPECT_TRUE(
        contains(fatalOf([&] { d.get<std::array<double, 3>>("w"); }).message(), "found '(a b c)'"));
}

TEST(Dictionary, ListsMayHoldDictionariesAndSemicolons)
{
    // blockMeshDict's boundary list: word { ...; } items inside ( ).
    const Dictionary d = parse("boundary\n(\n    inlet\n    {\n        type patch;\n"
                               "        faces ((0 1 2 3));\n    }\n);\nafter 1;");
    EXPECT_EQ(d.get<label>("after"), 1);
    const auto& tokens = d.lookup("boundary").tokens();
    EXPECT_EQ(tokens.front().text, "(");
    EXPECT_EQ(tokens.back().text, ")");
}

TEST(Dictionary, VariablesPlainParentAndScoped)
{
    const Dictionary d = parse("size 0.5;\n"
                               "vec (1 2 3);\n"
                               "defaults { nLayers 3; ratio 1.2; }\n"
                               "a { cellSize $size; v $vec; inner { x $../cellSize; y $size; } }\n"
                               "b { $defaults; ratio 1.5; }\n"
                               "c $defaults;\n"
                               "d $a.inner.x;\n"
                               "e { f $:a.cellSize; g ${size}; h $/a/inner/x; }\n"
                               "l (0 $size 1);\n");
    EXPECT_DOUBLE_EQ(d.subDict("a").get<double>("cellSize"), 0.5);
    EXPECT_DOUBLE_EQ((d.subDict("a").get<std::array<double, 3>>("v")[2]), 3.0);
    EXPECT_DOUBLE_EQ(d.subDict("a").subDict("inner").get<double>("x"), 0.5);
    EXPECT_DOUBLE_EQ(d.subDict("a").subDict("inner").get<double>("y"), 0.5);
    EXPECT_EQ(d.subDict("b").get<label>("nLayers"), 3);
    EXPECT_DOUBLE_EQ(d.subDict("b").get<double>("ratio"), 1.5);
    EXPECT_EQ(d.subDict("c").get<label>("nLayers"), 3);
    EXPECT_DOUBLE_EQ(d.get<double>("d"), 0.5);
    EXPECT_DOUBLE_EQ(d.subDict("e").get<double>("f"), 0.5);
    EXPECT_DOUBLE_EQ(d.subDict("e").get<double>("g"), 0.5);
    EXPECT_DOUBLE_EQ(d.subDict("e").get<double>("h"), 0.5);
    EXPECT_EQ(d.get<std::vector<double>>("l"), (std::vector<double>{0, 0.5, 1}));
    // The substituted token carries the line of the $reference.
    EXPECT_EQ(d.subDict("a").lookup("cellSize").tokens()[0].line, 4);
}

TEST(Dictionary, VariableErrors)
{
    const FatalError undefined = parseError("a 1;\nb $nothing;\n");
    EXPECT_EQ(undefined.line(), 2);
    EXPECT_TRUE(contains(undefined.message(), "undefined variable '$nothing'"));
    // A variable is only visible after its definition.
    EXPECT_TRUE(contains(parseError("b $a; a 1;").message(), "undefined variable"));
    EXPECT_TRUE(contains(parseError("a 1; $a;").message(), "must name a dictionary"));
    EXPECT_TRUE(contains(parseError("a (1 #eval{ 1+2 });").message(), "not supported"));
    EXPECT_TRUE(contains(parseError("a 1; b $..a;").message(), "undefined"));
    // At a keyword's place OpenFOAM skips an undefined variable; we warn and skip.
    testing::internal::CaptureStderr();
    const Dictionary d = parse("a { $nothing; x 1; }");
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(d.subDict("a").keys(), std::vector<std::string>{"x"});
    EXPECT_TRUE(contains(err, "undefined variable '$nothing'")) << err;
}

TEST(Dictionary, VariableExpansionIsBounded)
{
    // Each level copies the previous one ten times: 10^8 tokens if unbounded.
    std::string text = "a0 (1 1 1 1 1 1 1 1 1 1);\n";
    for (int i = 1; i <= 8; ++i)
    {
        text += 'a';
        text += std::to_string(i);
        text += " (";
        for (int k = 0; k < 10; ++k)
        {
            text += " $a";
            text += std::to_string(i - 1);
        }
        text += ");\n";
    }
    DictionaryParseOptions options;
    options.maxCopiedTokens = 20000;
    EXPECT_TRUE(
        contains(fatalOf([&] { Dictionary::parse(text, "x", options); }).message(), "expansion"));
    // Below the bound, expansion works.
    text.resize(text.find("a5"));
    EXPECT_NO_THROW(Dictionary::parse(text, "x")); // 10^5 tokens are fine
}

TEST(Dictionary, RegexKeysFollowOpenFoamMatchingRule)
{
    const Dictionary d = parse("\"orifice0[3-6].*\" { cellSize 0.3; }\n"
                               "\"orifice.*\" { cellSize 0.1; }\n"
                               "orifice05 { cellSize 0.05; }\n"
                               "\"tubes.*\" 0.4;\n"
                               "\"tubes1.*\" 0.5;\n");
    // Exact key wins over every pattern.
    EXPECT_DOUBLE_EQ(d.subDict("orifice05").get<double>("cellSize"), 0.05);
    // Then patterns, the last one written first.
    EXPECT_DOUBLE_EQ(d.subDict("orifice04").get<double>("cellSize"), 0.1);
    EXPECT_DOUBLE_EQ(d.subDict("orifice99").get<double>("cellSize"), 0.1);
    EXPECT_DOUBLE_EQ(d.get<double>("tubes1a"), 0.5);
    EXPECT_DOUBLE_EQ(d.get<double>("tubes2"), 0.4);
    EXPECT_FALSE(d.found("xorifice04"));           // whole-key match only
    EXPECT_TRUE(d.find("orifice.*")->isPattern()); // a pattern key is found by its text
    EXPECT_FALSE(d.find("orifice05")->isPattern());
}

TEST(Dictionary, PatternOnlyDictionaryMatchesItsOwnOrder)
{
    const Dictionary d = parse("\"a.*\" 1; \"ab.*\" 2; \".*\" 3;");
    EXPECT_EQ(d.get<label>("abc"), 3); // the last pattern matches everything
    const Dictionary e = parse("\".*\" 3; \"a.*\" 1; \"ab.*\" 2;");
    EXPECT_EQ(e.get<label>("abc"), 2);
    EXPECT_EQ(e.get<label>("axe"), 1);
    EXPECT_EQ(e.get<label>("zzz"), 3);
}

TEST(Dictionary, InvalidRegexKeyIsFatal)
{
    const FatalError e = parseError("a 1;\n\"patch[0-\" 1;\n");
    EXPECT_EQ(e.line(), 2);
    EXPECT_TRUE(contains(e.message(), "invalid regular expression")) << e.what();
    EXPECT_TRUE(contains(parseError("\"a{1000}{1000}\" 1;").message(), "too large"));
    EXPECT_TRUE(contains(
        parseError("\"" + std::string(40, '(') + "a" + std::string(40, ')') + "\" 1;").message(),
        "nested"));
}

TEST(Dictionary, LaterDuplicateKeyOverridesAndDictionariesMerge)
{
    const Dictionary d = parse("a 1; b { x 1; y 2; } c 3; a 4; b { y 5; z 6; }");
    EXPECT_EQ(d.get<label>("a"), 4);
    EXPECT_EQ(d.keys(), (std::vector<std::string>{"a", "b", "c"})); // replaced in place
    EXPECT_EQ(d.subDict("b").get<label>("x"), 1);
    EXPECT_EQ(d.subDict("b").get<label>("y"), 5);
    EXPECT_EQ(d.subDict("b").get<label>("z"), 6);
    // A primitive replaced by a dictionary and back.
    const Dictionary e = parse("a 1; a { x 2; } b { x 1; } b 3;");
    EXPECT_TRUE(e.isDict("a"));
    EXPECT_EQ(e.get<label>("b"), 3);
}

TEST(Dictionary, DirectivesInputModeRemoveAndVerbatim)
{
    const char* project = std::getenv("WM_PROJECT_DIR");
    const std::string saved = project ? project : "";
    ::unsetenv("WM_PROJECT_DIR"); // #includeEtc has nowhere to look: warned and skipped
    testing::internal::CaptureStderr();
    const Dictionary d = parse("#inputMode merge\na 1; b 2; c 3;\n#remove b\n#remove (c)\n"
                               "#includeEtc \"caseDicts/setConstraintTypes\"\n"
                               "code #{ int x = 1; } #};\nafter 1;");
    const std::string err = testing::internal::GetCapturedStderr();
    if (project) ::setenv("WM_PROJECT_DIR", saved.c_str(), 1);
    EXPECT_TRUE(contains(err, "#includeEtc")) << err;
    EXPECT_EQ(d.keys(), (std::vector<std::string>{"a", "code", "after"}));
    EXPECT_EQ(d.lookup("code").tokens()[0].kind, Token::Kind::verbatim);
    EXPECT_EQ(d.lookup("code").tokens()[0].text, " int x = 1; } ");
    EXPECT_TRUE(contains(parseError("#calc \"1+2\"").message(), "not supported"));
    EXPECT_TRUE(contains(parseError("#frobnicate x").message(), "unknown directive"));
}

TEST(Dictionary, IncludeIsRelativeToTheIncludingFile)
{
    const fs::path dir = tempDir("include");
    writeText(dir / "system" / "meshDict",
              "FoamFile { object meshDict; }\nmaxCellSize 1;\n#include \"sub/extra\"\n"
              "after $fromInclude;\n");
    writeText(dir / "system" / "sub" / "extra",
              "FoamFile { object extra; }\nfromInclude 7;\n#include \"deeper\"\n");
    writeText(dir / "system" / "sub" / "deeper", "deep { x 2; }\n");
    const Dictionary d = Dictionary::readFile(dir / "system" / "meshDict");
    EXPECT_EQ(d.get<label>("fromInclude"), 7);
    EXPECT_EQ(d.get<label>("after"), 7);
    EXPECT_EQ(d.subDict("deep").get<label>("x"), 2);
    EXPECT_EQ(d.subDict("FoamFile").get<std::string>("object"), "meshDict"); // not replaced
    EXPECT_EQ(d.lookup("fromInclude").file(), (dir / "system" / "sub" / "extra").string());
    EXPECT_EQ(d.lookup("fromInclude").line(), 2);
    fs::remove_all(dir);
}

TEST(Dictionary, IncludeErrors)
{
    const fs::path dir = tempDir("includeErrors");
    writeText(dir / "loop", "a 1;\n#include \"loop\"\n");
    const FatalError loop = fatalOf([&] { Dictionary::readFile(dir / "loop"); });
    EXPECT_TRUE(contains(loop.message(), "nested more than")) << loop.what();
    EXPECT_EQ(loop.line(), 2);

    writeText(dir / "missing", "a 1;\n\n#include \"nowhere\"\n");
    const FatalError missing = fatalOf([&] { Dictionary::readFile(dir / "missing"); });
    EXPECT_EQ(missing.file(), (dir / "missing").string());
    EXPECT_EQ(missing.line(), 3);
    EXPECT_TRUE(contains(missing.message(), "nowhere"));

    writeText(dir / "optional", "#includeIfPresent \"nowhere\"\na 1;\n");
    EXPECT_EQ(Dictionary::readFile(dir / "optional").get<label>("a"), 1);

    writeText(dir / "other", "b 2;\n");
    writeText(dir / "main", "#include \"other\"\n");
    DictionaryParseOptions noIncludes;
    noIncludes.allowIncludes = false;
    EXPECT_TRUE(contains(fatalOf([&] { Dictionary::readFile(dir / "main", noIncludes); }).message(),
                         "not allowed"));
    DictionaryParseOptions rooted;
    rooted.includeRoot = dir / "sub";
    EXPECT_TRUE(contains(fatalOf([&] { Dictionary::readFile(dir / "main", rooted); }).message(),
                         "outside"));
    rooted.includeRoot = dir;
    EXPECT_EQ(Dictionary::readFile(dir / "main", rooted).get<label>("b"), 2);

    const FatalError noFile = fatalOf([&] { Dictionary::readFile(dir / "absent"); });
    EXPECT_TRUE(contains(noFile.message(), "absent"));
    fs::remove_all(dir);
}

TEST(Dictionary, SyntaxErrorsNameFileAndLine)
{
    struct Case
    {
        std::string text;
        int line;
        std::string message;
    };
    const std::vector<Case> cases = {
        {"a 1;\nb \"open string;\n", 2, "unterminated string"},
        {"a 1;\n/* open comment\n\n", 2, "unterminated comment"},
        {"a 1;\nsub\n{\n  x 1;\n", 3, "unterminated dictionary"},
        {"a 1;\nb 2\n", 2, "missing ';'"},
        {"s {\n a 1\n}\n", 3, "missing ';'"},
        {"a 1;\n}\n", 2, "unexpected '}'"},
        {"a (1 2;\n", 1, "unterminated list"},
        {"a (1 2];\n", 1, "mismatched ']'"},
        {"a 1 2);\n", 1, "unexpected ')'"},
        {"a 1;\n(1 2);\n", 2, "expected a keyword"},
        {"a 1;\n3 4;\n", 2, "expected a keyword"},
        {"a 1;\nb\n", 2, "missing value"},
        {"x #{ never closed", 1, "unterminated verbatim"},
        {"#include", 1, "expected a file name"},
    };
    for (const Case& c : cases)
    {
        const FatalError e = parseError(c.text);
        EXPECT_EQ(e.file(), "test.dict") << c.text;
        EXPECT_EQ(e.line(), c.line) << c.text << " -> " << e.what();
        EXPECT_TRUE(contains(e.message(), c.message)) << c.text << " -> " << e.what();
    }
}

TEST(Dictionary, DeepNestingIsAnErrorNotACrash)
{
    std::string deep;
    for (int i = 0; i < 10000; ++i) deep += "a{";
    EXPECT_TRUE(contains(parseError(deep).message(), "nested more than"));
    // Deep brackets in a value are counted without recursion.
    const std::string list = "a " + std::string(100000, '(') + std::string(100000, ')') + ";";
    EXPECT_EQ(parse(list).lookup("a").tokens().size(), 200000u);
}

TEST(Dictionary, MissingKeyNamesKeywordScopeAndFile)
{
    const Dictionary d = parse("a 1;\nlocalRefinement\n{\n    inlet { cellSize 1; }\n}\n");
    const FatalError top = fatalOf([&] { d.get<double>("maxCellSize"); });
    EXPECT_TRUE(
        contains(top.message(), "keyword 'maxCellSize' is missing in dictionary 'test.dict'"))
        << top.what();
    EXPECT_EQ(top.file(), "test.dict");
    const FatalError sub =
        fatalOf([&] { d.subDict("localRefinement").subDict("inlet").get<double>("size"); });
    EXPECT_TRUE(contains(sub.message(), "'size' is missing in dictionary "
                                        "'test.dict::localRefinement::inlet'"))
        << sub.what();
    EXPECT_EQ(sub.line(), 4);
    EXPECT_TRUE(contains(sub.what(), "test.dict:4"));
    const FatalError notDict = fatalOf([&] { d.subDict("a"); });
    EXPECT_TRUE(contains(notDict.message(), "not a dictionary"));
    EXPECT_EQ(notDict.line(), 1);
}

TEST(Dictionary, WrongTypeNamesFileLineKeywordExpectedAndFound)
{
    const Dictionary d = parse("a 1;\nmaxCellSize large;\nsub { x 1; }\n"
                               "nLayers 3\nthicknessRatio 1.2;\n");
    const FatalError e = fatalOf([&] { d.get<double>("maxCellSize"); });
    EXPECT_EQ(e.file(), "test.dict");
    EXPECT_EQ(e.line(), 2);
    EXPECT_TRUE(contains(e.message(), "'maxCellSize'"));
    EXPECT_TRUE(contains(e.message(), "expected a scalar"));
    EXPECT_TRUE(contains(e.message(), "found 'large'"));
    EXPECT_TRUE(contains(fatalOf([&] { d.get<double>("sub"); }).message(), "found a dictionary"));
    // A forgotten ';' shows as a value running into the next line.
    const FatalError semicolon = fatalOf([&] { d.get<label>("nLayers"); });
    EXPECT_TRUE(contains(semicolon.message(), "missing ';' at the end of line 4"))
        << semicolon.what();
}

TEST(Dictionary, GetOrDefaultAndOptional)
{
    const Dictionary d = parse("a 2; w word;");
    EXPECT_EQ(d.getOrDefault<label>("a", 5), 2);
    EXPECT_EQ(d.getOrDefault<label>("b", 5), 5);
    EXPECT_EQ(d.getOrDefault<std::string>("c", "x"), "x");
    EXPECT_FALSE(d.getOptional<double>("c").has_value());
    EXPECT_DOUBLE_EQ(*d.getOptional<double>("a"), 2.0);
    // Present but of the wrong type is still an error, never the default.
    EXPECT_THROW(d.getOrDefault<double>("w", 1.0), FatalError);
}

TEST(Dictionary, EmptyValueAndStraySemicolons)
{
    const Dictionary d = parse(";; a; b 1;;");
    EXPECT_TRUE(d.found("a"));
    EXPECT_TRUE(d.lookup("a").tokens().empty());
    EXPECT_TRUE(contains(fatalOf([&] { d.get<double>("a"); }).message(), "found no value"));
    EXPECT_EQ(d.get<label>("b"), 1);
}

TEST(Dictionary, BuildAndWrite)
{
    Dictionary d;
    Dictionary& header = d.addDict("FoamFile");
    header.add("version", 2.0);
    header.add("format", "ascii");
    header.add("object", "controlDict");
    d.add("deltaT", 0.001);
    d.add("endTime", label(10));
    d.add("origin", std::array<double, 3>{0.1, 0, -2});
    d.add("list", "(a b \"c d\")");
    d.add("endTime", label(20)); // replaces in place
    EXPECT_EQ(d.get<label>("endTime"), 20);
    EXPECT_EQ(d.keys(),
              (std::vector<std::string>{"FoamFile", "deltaT", "endTime", "origin", "list"}));
    const std::string text = d.write();
    EXPECT_TRUE(contains(text, "FoamFile\n{\n    version         2;\n")) << text;
    EXPECT_TRUE(contains(text, "deltaT          0.001;\n")) << text;
    EXPECT_TRUE(contains(text, "origin          (0.1 0 -2);\n")) << text;
    EXPECT_TRUE(contains(text, "list            (a b \"c d\");\n")) << text;
    EXPECT_THROW(d.add("bad", "(1 2"), FatalError);
    EXPECT_TRUE(d.remove("list"));
    EXPECT_FALSE(d.remove("list"));
}

TEST(Dictionary, WriteThenParseRoundTrips)
{
    const std::string text =
        "FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }\n"
        "surfaceFile \"geom.stl\"; maxCellSize 0.2; n -3; e 1e-05;\n"
        "localRefinement { \"orifice0[3-6].*\" { cellSize 0.3; } tubes { cellSize 0.4; } }\n"
        "objectRefinements { box1 { type box; centre (0 0 0); lengthX 1; } }\n"
        "list 3(1 2 3); uniform 5{0}; nested ((0 0 0) (1 1 1)); words (a \"b c\" d);\n"
        "div(phi,U) Gauss linearUpwind grad(U); empty; dims [0 1 -1 0 0 0 0];\n"
        "boundary ( inlet { type patch; faces ((0 1 2 3)); } ) ;\n"
        "str \"with \\\"quotes\\\" and \\\\ backslash\"; code #{ x; #};\n"
        "commas (1, 2, 3); \"pattern key\" 1; key(with)paren 2;\n";
    const Dictionary d = parse(text);
    const std::string written = d.write();
    const Dictionary again = Dictionary::parse(written, "written");
    EXPECT_TRUE(d == again) << written;
    EXPECT_EQ(again.write(), written);
    EXPECT_EQ(again.get<std::string>("str"), "with \"quotes\" and \\ backslash");
    EXPECT_TRUE(again.find("orifice04") == nullptr);
    EXPECT_TRUE(again.subDict("localRefinement").found("orifice04"));
}

TEST(Dictionary, WriteFileIsCompleteAndReadable)
{
    const fs::path dir = tempDir("writeFile");
    Dictionary d = parse("FoamFile { object x; } a 1; s { b (1 2); }");
    d.writeFile(dir / "system" / "x");
    const Dictionary back = Dictionary::readFile(dir / "system" / "x");
    EXPECT_TRUE(d == back);
    // Nothing left behind but the file itself.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir / "system"), fs::directory_iterator()), 1);
    fs::remove_all(dir);
}

TEST(Dictionary, WarnUnknownKeys)
{
    const Dictionary d = parse("FoamFile { object meshDict; }\nmaxCellSize 1;\nfancyOption 2;\n");
    testing::internal::CaptureStderr();
    EXPECT_EQ(d.warnUnknownKeys({"maxCellSize", "minCellSize"}), 1);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_TRUE(contains(err, "test.dict:3")) << err;
    EXPECT_TRUE(contains(err, "fancyOption")) << err;
}

TEST(Dictionary, CopiesAreIndependent)
{
    Dictionary a = parse("s { x 1; } \"p.*\" 2;");
    Dictionary b = a;
    b.addDict("s").add("x", label(5));
    EXPECT_EQ(a.subDict("s").get<label>("x"), 1);
    EXPECT_EQ(b.subDict("s").get<label>("x"), 5);
    EXPECT_EQ(b.get<label>("pq"), 2); // the copied pattern still matches
    Dictionary c = std::move(b);
    EXPECT_EQ(c.get<label>("pq"), 2);
}

TEST(Dictionary, ByteOrderMarkAndCrLfLineEnds)
{
    const Dictionary d = parse("\xEF\xBB\xBF"
                               "FoamFile\r\n{\r\n    object x;\r\n}\r\na 1;\r\n");
    EXPECT_EQ(d.keys(), (std::vector<std::string>{"FoamFile", "a"}));
    EXPECT_EQ(d.lookup("a").line(), 5);
}

TEST(Dictionary, DictionaryVariableInsideAList)
{
    // As in OpenFOAM's sampling dictionaries: sets ( line { $setConfig; start ...; } ).
    const Dictionary d = parse("setConfig { type uniform; axis distance; }\n"
                               "sets ( line { $setConfig; nPoints 10; } );\n");
    const std::string value = d.lookup("sets").valueText();
    EXPECT_EQ(value, "(line { type uniform; axis distance;; nPoints 10; })");
    // Budget accounting covers inserted dictionaries too.
    DictionaryParseOptions options;
    options.maxCopiedTokens = 5;
    EXPECT_THROW(Dictionary::parse("s { a 1; b 2; } l ($s $s);", "x", options), FatalError);
}

// Found by fuzz_dictionary: a lone '$' keyword was written quoted and read back as a
// regex key, so parse(write(d)) differed from d.
TEST(DictionaryFuzzRegression, LoneDollarKeywordRoundTrips)
{
    const Dictionary d = parse("/* c */$ // x\n\xa3inputMode merge \"include \xbb\" c \"*\";\n");
    ASSERT_TRUE(d.found("$"));
    EXPECT_FALSE(d.find("$")->isPattern());
    const Dictionary again = Dictionary::parse(d.write(), "written");
    EXPECT_TRUE(d == again) << d.write();
}

TEST(Dictionary, IncludeEtcReadsFromWmProjectDir)
{
    const fs::path dir = tempDir("etc");
    writeText(dir / "etc" / "caseDicts" / "defaults", "fromEtc 3;\n");
    const char* project = std::getenv("WM_PROJECT_DIR");
    const std::string saved = project ? project : "";
    ::setenv("WM_PROJECT_DIR", dir.string().c_str(), 1);
    const Dictionary d = parse("#includeEtc \"caseDicts/defaults\"\nb $fromEtc;\n");
    if (project)
        ::setenv("WM_PROJECT_DIR", saved.c_str(), 1);
    else
        ::unsetenv("WM_PROJECT_DIR");
    EXPECT_EQ(d.get<label>("b"), 3);
    fs::remove_all(dir);
}

// Found by fuzz_dictionary: a byte-order mark inside the text (not at its start) is part
// of a word, and a keyword holding one must round-trip unquoted.
TEST(DictionaryFuzzRegression, ByteOrderMarkInsideAKeyword)
{
    const Dictionary d = parse("x 1;\n\xEF\xBB\xBFkey 2;\n");
    ASSERT_TRUE(d.found("\xEF\xBB\xBFkey"));
    EXPECT_FALSE(d.find("\xEF\xBB\xBFkey")->isPattern());
    EXPECT_TRUE(d == Dictionary::parse(d.write(), "written")) << d.write();
}

// Found by fuzz_dictionary (corpus/fuzz_dictionary/regression-bom-keyword-at-start): a
// keyword beginning with U+FEFF that comes first was written at byte 0, and re-reading
// dropped its first three bytes as a byte-order mark.
TEST(DictionaryFuzzRegression, FirstKeywordBeginningWithByteOrderMarkRoundTrips)
{
    const std::string key = "\xEF\xBB\xBF/esent";
    const Dictionary d = parse("/* comment */ " + key + " \"missing\" romC;\np 2;\n");
    ASSERT_TRUE(d.found(key));
    EXPECT_FALSE(d.find(key)->isPattern());
    EXPECT_FALSE(d.found("/esent"));
    const std::string written = d.write();
    EXPECT_NE(written.compare(0, 3, "\xEF\xBB\xBF"), 0) << written;
    const Dictionary again = Dictionary::parse(written, "written");
    EXPECT_TRUE(again.found(key)) << written;
    EXPECT_FALSE(again.found("/esent")) << written;
    EXPECT_TRUE(d == again) << written;
    EXPECT_EQ(again.write(), written);
    // A sub-dictionary first is the same case; a real byte-order mark is still dropped.
    const Dictionary sub = parse(key + " { a 1; }\n");
    EXPECT_TRUE(sub == Dictionary::parse(sub.write(), "written")) << sub.write();
    EXPECT_TRUE(Dictionary::parse("\xEF\xBB\xBF" + written, "bom") == d);
}

// Found by fuzz_dictionary (corpus/fuzz_dictionary/regression-dict-variable-mid-value): a
// dictionary variable among other tokens of a value put its entries' ';' into the value,
// which then ended the entry early when the written text was read again.
TEST(DictionaryFuzzRegression, DictionaryVariableInTheMiddleOfAValue)
{
    static const char text[] = "size 0.5;\ndefaults { n 3; r 1.2; }\n"
                               "\x1f\0\0\0 b { $defaults; r 1.5; }\x08"
                               "c $defaults; d 1;\n";
    const std::string found(text, sizeof(text) - 1); // the NUL bytes are part of the input
    const FatalError e = parseError(found);
    EXPECT_TRUE(contains(e.what(), "test.dict:3")) << e.what();
    EXPECT_TRUE(contains(e.what(), "'$defaults'")) << e.what();
    EXPECT_TRUE(contains(e.what(), "names a dictionary")) << e.what();
    const FatalError after = parseError("d { a 1; }\nx 1 $d;\n");
    EXPECT_TRUE(contains(after.what(), "test.dict:2")) << after.what();
    EXPECT_TRUE(contains(after.what(), "entry 'x'")) << after.what();
    EXPECT_TRUE(contains(parseError("d { a 1; }\nx $d 2;\n").what(), "names a dictionary"));
    // Still allowed: the whole value, and inside brackets (where the ';' stay enclosed).
    const Dictionary d = parse("d { a 1; }\nx $d;\ny (1 { $d; });\nz { $d; b 2; }\n");
    EXPECT_EQ(d.subDict("x").get<label>("a"), 1);
    EXPECT_TRUE(contains(d.lookup("y").valueText(), "a 1;")) << d.lookup("y").valueText();
    EXPECT_TRUE(d == Dictionary::parse(d.write(), "written")) << d.write();
}
