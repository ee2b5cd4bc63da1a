// Oracle: OpenFOAM's own reader. foamDictionary -expand (includes and $variables
// resolved, duplicates merged) must give the dictionary we read from the same file,
// entry by entry and token by token (numbers compared by value, since OpenFOAM
// rewrites 2.0 as 2). Where we knowingly go further than OpenFOAM v1912 the input
// avoids it: "key $dict;" is a copy of the dictionary for us (OpenFOAM keeps the raw
// tokens), $a.b also finds a in enclosing scopes, and $../a is accepted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "TestScratch.hpp"
#include "core/Dictionary.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
bool haveFoamDictionary()
{
    return fs::exists("/usr/bin/foamDictionary") && fs::is_directory("/usr/share/openfoam");
}

::testing::AssertionResult sameTokens(const Entry& a, const Entry& b)
{
    const auto& x = a.tokens();
    const auto& y = b.tokens();
    bool same = x.size() == y.size();
    for (std::size_t i = 0; same && i < x.size(); ++i)
    {
        if (x[i].kind == Token::Kind::number && y[i].kind == Token::Kind::number)
            same = std::abs(x[i].number - y[i].number) <= 1e-12 * std::abs(x[i].number);
        else
            same = x[i].kind == y[i].kind && x[i].text == y[i].text;
    }
    if (same) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "'" << a.keyword() << "' (" << a.file() << ":" << a.line() << "): ours '"
           << a.valueText() << "', OpenFOAM's '" << b.valueText() << "'";
}

::testing::AssertionResult sameDictionary(const Dictionary& ours, const Dictionary& theirs)
{
    if (ours.keys() != theirs.keys())
    {
        std::string a, b;
        for (const auto& k : ours.keys()) a += " " + k;
        for (const auto& k : theirs.keys()) b += " " + k;
        return ::testing::AssertionFailure()
               << "keys of " << ours.name() << ":" << a << " | OpenFOAM:" << b;
    }
    for (std::size_t i = 0; i < ours.size(); ++i)
    {
        const Entry& a = ours.entries()[i];
        const Entry& b = theirs.entries()[i];
        if (a.isPattern() != b.isPattern() || a.isDict() != b.isDict())
            return ::testing::AssertionFailure() << "kind of entry '" << a.keyword() << "'";
        const auto result = a.isDict() ? sameDictionary(a.dict(), b.dict()) : sameTokens(a, b);
        if (!result) return result;
    }
    return ::testing::AssertionSuccess();
}

// OpenFOAM's expansion of a file, read back by us.
Dictionary expandedByOpenFoam(const fs::path& file, const fs::path& work)
{
    const fs::path out = work / "expanded";
    const std::string command = "WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/foamDictionary "
                                "-expand '" +
                                file.string() + "' > '" + out.string() + "' 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return Dictionary::readFile(out);
}

fs::path workDir()
{
    const fs::path dir = pm::test::scratchPath("core_foamDictionary");
    fs::create_directories(dir);
    return dir;
}
} // namespace

TEST(OpenFoamDictionary, SyntaxElementsReadAsOpenFoamReadsThem)
{
    if (!haveFoamDictionary()) GTEST_SKIP() << "OpenFOAM's foamDictionary is not installed";
    const fs::path dir = workDir();
    std::ofstream(dir / "included") << "fromInclude 7;\nincDict { a 1; }\n";
    std::ofstream(dir / "testDict")
        << R"(FoamFile { version 2.0; format ascii; class dictionary; object testDict; }
/* block
   comment */
surfaceFile "geom.stl";   // a string
maxCellSize 0.2;
n -3; e 1.5e-3; w patch:inlet-1.2_x;
"orifice0[3-6].*" { cellSize 0.3; }
"orifice.*" { cellSize 0.1; }
a 1; b { x 1; y 2; } a 4; b { y 5; z 6; }
s 0.5;
c { x 7; inner { w $..x; q $s; t $:b.z; } }
l (1 $s);
counted 3(1 2 3);
uniform 4{0};
vectors ((0 0 0) (1 2 3));
sets ( line { $b; n 1; } );
merged { $b; z 9; }
#include "included"
after $fromInclude;
div(phi,U) Gauss linear;
dims [0 1 -1 0 0 0 0];
#inputMode merge
gone 1;
#remove gone
esc "a \"b\" c";
)";
    const Dictionary ours = Dictionary::readFile(dir / "testDict");
    const Dictionary theirs = expandedByOpenFoam(dir / "testDict", dir);
    EXPECT_TRUE(sameDictionary(ours, theirs)) << ours.write();
    fs::remove_all(dir);
}

TEST(OpenFoamDictionary, SharedMeshDictsReadAsOpenFoamReadsThem)
{
    if (!haveFoamDictionary()) GTEST_SKIP() << "OpenFOAM's foamDictionary is not installed";
    const fs::path cases = fs::path(PM_SHARED_DIR) / "cases";
    if (!fs::is_directory(cases)) GTEST_SKIP() << "no " << cases;
    const fs::path dir = workDir();
    int compared = 0;
    for (const auto& entry : fs::directory_iterator(cases))
    {
        const fs::path file = entry.path() / "system" / "meshDict";
        if (!fs::exists(file)) continue;
        SCOPED_TRACE(file.string());
        EXPECT_TRUE(sameDictionary(Dictionary::readFile(file), expandedByOpenFoam(file, dir)));
        ++compared;
    }
    EXPECT_GE(compared, 8);
    fs::remove_all(dir);
}

TEST(OpenFoamDictionary, OpenFoamReadsWhatWeWrite)
{
    if (!haveFoamDictionary()) GTEST_SKIP() << "OpenFOAM's foamDictionary is not installed";
    const fs::path dir = workDir();
    const Dictionary d = Dictionary::parse(
        "FoamFile { version 2.0; format ascii; class dictionary; object x; }\n"
        "\"p.*\" { a 1; } s \"q \\\"u\\\" \\\\ b\"; l 2((0 0 0)(1 1 1)); u 3{1.5};"
        " div(phi,U) Gauss linear; k (a { b 1; });",
        "x");
    d.writeFile(dir / "written");
    EXPECT_TRUE(sameDictionary(d, expandedByOpenFoam(dir / "written", dir)));
    fs::remove_all(dir);
}
