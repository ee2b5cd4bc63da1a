#include <gtest/gtest.h>

#include <regex>

#include "TestMeshes.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/PatchAssignment.hpp"

using namespace pm;

namespace
{
// Appends the plate z = 0, x in [x0, x1], |y| <= halfY (two triangles) as patch "baffle".
label addBaffle(TriSurface& s, double x0, double x1, double halfY)
{
    const label p0 = static_cast<label>(s.points.size());
    for (const Point& q : {Point(x0, -halfY, 0.0), Point(x1, -halfY, 0.0), Point(x1, halfY, 0.0),
                           Point(x0, halfY, 0.0)})
        s.points.push_back(q);
    const label plate = static_cast<label>(s.patches.size());
    s.patches.push_back({"baffle", "wall"});
    s.triangles.push_back({p0, p0 + 1, p0 + 2});
    s.triangles.push_back({p0, p0 + 2, p0 + 3});
    s.trianglePatch.push_back(plate);
    s.trianglePatch.push_back(plate);
    return plate;
}

// Boundary faces of each patch, with their outward normal direction.
void expectSidesMatch(const PolyMesh& m)
{
    const char* names[6] = {"xMin", "xMax", "yMin", "yMax", "zMin", "zMax"};
    for (const Patch& p : m.patches)
    {
        int side = -1;
        for (int s = 0; s < 6; ++s)
            if (p.name == names[s]) side = s;
        ASSERT_GE(side, 0) << p.name;
        for (label f = p.start; f < p.start + p.size; ++f)
        {
            Point cf;
            Vector sf;
            faceCentreAndArea(m.points, m.face(f), cf, sf);
            EXPECT_GT(sf[side / 2] * (side % 2 ? 1 : -1), 0.0) << p.name << " face " << f;
        }
    }
}
} // namespace

TEST(PatchAssignment, BoxSidesFromNearestTriangle)
{
    PolyMesh m = test::hexBlock(4, -1.0, 1.0);
    const label nFaces = m.nFaces();
    const TriSurface box = test::boxSurface(3, 1.0, false);
    BruteForceNearest nearest(box);
    assignPatchesFromSurface(m, nearest);
    ASSERT_EQ(m.patches.size(), 6u);
    EXPECT_EQ(m.nFaces(), nFaces);
    label start = m.nInternalFaces();
    for (const Patch& p : m.patches)
    {
        EXPECT_EQ(p.start, start);
        EXPECT_EQ(p.size, 16);
        EXPECT_EQ(p.type, "wall");
        start += p.size;
    }
    expectSidesMatch(m);
}

TEST(PatchAssignment, EmptyPatchesDropped)
{
    PolyMesh m = test::hexBlock(2, -1.0, 1.0);
    TriSurface box = test::boxSurface(2, 1.0, false);
    box.patches.push_back({"unused", "patch"});
    BruteForceNearest nearest(box);
    // A patch without triangles is no news; one whose triangles no face came to is.
    EXPECT_TRUE(assignPatchesFromSurface(m, nearest).empty());
    EXPECT_EQ(m.patches.size(), 6u);
}

// A zero-thickness plate inside the block: its triangles are nearest to no boundary face,
// so its patch is dropped, and the caller is told which and why.
TEST(PatchAssignment, PatchesThatGotNoFaceAreReported)
{
    PolyMesh m = test::hexBlock(4, -1.0, 1.0);
    TriSurface box = test::boxSurface(3, 1.0, false);
    const label plate = addBaffle(box, -0.2, 0.2, 0.2);
    BruteForceNearest nearest(box);
    const std::vector<label> unused = assignPatchesFromSurface(m, nearest);
    ASSERT_EQ(unused, std::vector<label>{plate});
    EXPECT_EQ(m.patches.size(), 6u);
    const std::string message = unusedPatchesMessage(box, unused);
    EXPECT_NE(message.find("baffle (2 triangles)"), std::string::npos) << message;
    EXPECT_NE(message.find("zero-thickness"), std::string::npos) << message;
}

// A baffle that gets a few faces (where it meets the wall) but not its area is reported with
// the fraction covered; a patch covered in full is not.
TEST(PatchAssignment, SparselyCoveredPatchesAreReported)
{
    // The box's walls 0.05 beyond the block's faces; a large plate through the middle, its
    // edge 0.01 from the block's xMax side: the row of that side's faces at z = 0 (and only
    // those) is nearer to the plate than to the wall.
    PolyMesh m = test::hexBlock(7, -1.0, 1.0);
    TriSurface box = test::boxSurface(3, 1.05, false);
    const label plate = addBaffle(box, -0.9, 0.99, 0.9);
    BruteForceNearest nearest(box);
    std::vector<SparsePatch> sparse;
    const std::vector<label> unused = assignPatchesFromSurface(m, nearest, &sparse);
    EXPECT_TRUE(unused.empty());
    ASSERT_EQ(sparse.size(), 1u);
    EXPECT_EQ(sparse[0].patch, plate);
    EXPECT_GT(sparse[0].covered, 0.0);
    EXPECT_LT(sparse[0].covered, 0.25);
    const std::string message = sparsePatchesMessage(box, sparse);
    EXPECT_NE(message.find("baffle ("), std::string::npos) << message;
    EXPECT_NE(message.find("zero-thickness"), std::string::npos) << message;
}

TEST(PatchAssignment, RenameWithRegexAndDefaults)
{
    PolyMesh m = test::hexBlock(3, -1.0, 1.0);
    const TriSurface box = test::boxSurface(3, 1.0, false);
    BruteForceNearest nearest(box);
    assignPatchesFromSurface(m, nearest);
    // x sides -> "inletOutlet" (merged, type patch), yMin keeps its name as symmetryPlane,
    // the rest -> defaultName "walls" of defaultType "wall".
    auto match = [](const std::string& name) -> std::optional<PatchRename>
    {
        if (std::regex_match(name, std::regex("x.*"))) return PatchRename{"inletOutlet", "patch"};
        if (name == "yMin") return PatchRename{std::nullopt, "symmetryPlane"};
        return std::nullopt;
    };
    renameBoundary(m, match, std::string("walls"), std::string("wall"));
    ASSERT_EQ(m.patches.size(), 3u);
    EXPECT_EQ(m.patches[0].name, "inletOutlet");
    EXPECT_EQ(m.patches[0].type, "patch");
    EXPECT_EQ(m.patches[0].size, 18);
    EXPECT_EQ(m.patches[1].name, "yMin");
    EXPECT_EQ(m.patches[1].type, "symmetryPlane");
    EXPECT_EQ(m.patches[1].size, 9);
    EXPECT_EQ(m.patches[2].name, "walls");
    EXPECT_EQ(m.patches[2].size, 27);
    EXPECT_EQ(m.patches[2].start + m.patches[2].size, m.nFaces());
    // Every x face is in inletOutlet.
    for (label f = m.patches[0].start; f < m.patches[0].start + m.patches[0].size; ++f)
    {
        Point cf;
        Vector sf;
        faceCentreAndArea(m.points, m.face(f), cf, sf);
        EXPECT_NEAR(std::abs(cf.x()), 1.0, 1e-12);
    }
}
