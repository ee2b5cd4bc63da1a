// A symmetryPlane patch stays one while it is planar to round-off (OpenFOAM's own test)
// and becomes type symmetry, with its worst face named, when it is not.
#include <gtest/gtest.h>

#include "mesh/MeshBuilders.hpp"
#include "mesh/SymmetryPlanes.hpp"

using namespace pm;

TEST(SymmetryPlanes, PlanarPatchKeepsItsType)
{
    PolyMesh m = makeBoxMesh(3, 3, 3);
    m.patches[0].type = "symmetryPlane";
    EXPECT_TRUE(demoteNonPlanarSymmetryPlanes(m).empty());
    EXPECT_EQ(m.patches[0].type, "symmetryPlane");
}

TEST(SymmetryPlanes, BentPatchBecomesSymmetry)
{
    PolyMesh m = makeBoxMesh(3, 3, 3);
    m.patches[0].type = "symmetryPlane"; // xMin
    m.patches[0].inGroups = {"symmetryPlane"};
    m.patches[2].type = "symmetryPlane"; // yMin, left planar
    // Push one interior point of the xMin side out of its plane.
    const Patch& xMin = m.patches[0];
    label moved = -1;
    for (label f = xMin.start; f < xMin.start + xMin.size && moved < 0; ++f)
    {
        for (label v : m.face(f))
        {
            const Point& p = m.points[v];
            if (p.y() > 0.1 && p.y() < 0.9 && p.z() > 0.1 && p.z() < 0.9) moved = v;
        }
    }
    ASSERT_GE(moved, 0);
    m.points[moved].x() -= 0.05;
    const auto changed = demoteNonPlanarSymmetryPlanes(m);
    ASSERT_EQ(changed.size(), 1u);
    EXPECT_EQ(changed[0].name, "xMin");
    EXPECT_GE(changed[0].worstFace, xMin.start);
    EXPECT_LT(changed[0].worstFace, xMin.start + xMin.size);
    EXPECT_GT(changed[0].deviation, 0.01);
    EXPECT_EQ(m.patches[0].type, "symmetry");
    EXPECT_EQ(m.patches[0].inGroups, std::vector<std::string>{"symmetry"});
    EXPECT_EQ(m.patches[2].type, "symmetryPlane");
}
