// readMeshQualityLimits: OpenFOAM's defaults without the dictionary, the values when
// given, and a fatal error naming the file and line for a value out of range.
#include <gtest/gtest.h>

#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "quality/MeshQualityLimits.hpp"

using namespace pm;

TEST(MeshQualityLimits, DefaultsWithoutTheDictionary)
{
    const MeshQualityLimits l =
        readMeshQualityLimits(Dictionary::parse("maxCellSize 1;", "meshDict"));
    EXPECT_EQ(l.maxNonOrthogonality, 60.0);
    EXPECT_EQ(l.maxSkewness, 3.0);
}

TEST(MeshQualityLimits, ValuesRead)
{
    const MeshQualityLimits l = readMeshQualityLimits(Dictionary::parse(
        "meshQualitySettings { maxNonOrthogonality 58; maxSkewness 2.5; }", "meshDict"));
    EXPECT_EQ(l.maxNonOrthogonality, 58.0);
    EXPECT_EQ(l.maxSkewness, 2.5);
}

TEST(MeshQualityLimits, OutOfRangeNamesFileAndLine)
{
    const Dictionary d = Dictionary::parse(
        "maxCellSize 1;\nmeshQualitySettings\n{\n    maxNonOrthogonality 95;\n}\n", "meshDict");
    try
    {
        readMeshQualityLimits(d);
        FAIL() << "no error for maxNonOrthogonality 95";
    }
    catch (const FatalError& e)
    {
        const std::string what = e.what();
        EXPECT_NE(what.find("meshDict:4"), std::string::npos) << what;
        EXPECT_NE(what.find("maxNonOrthogonality"), std::string::npos) << what;
    }
    EXPECT_THROW(readMeshQualityLimits(
                     Dictionary::parse("meshQualitySettings { maxSkewness 0; }", "meshDict")),
                 FatalError);
}
