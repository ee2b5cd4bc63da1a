// The generated shapes must be closed, consistently oriented outwards, and enclose the
// volume their parameters say (to the accuracy of the faceting).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "surface/SurfacePrimitives.hpp"

using namespace pm;

namespace
{
// Signed enclosed volume by the divergence theorem.
double enclosedVolume(const TriSurface& s)
{
    double v = 0;
    for (const auto& t : s.triangles)
    {
        v += s.points[t[0]].dot(s.points[t[1]].cross(s.points[t[2]])) / 6.0;
    }
    return v;
}

// Every directed edge appears once and its reverse once: closed and consistently oriented.
bool closedAndOriented(const TriSurface& s)
{
    std::map<std::pair<label, label>, int> directed;
    for (const auto& t : s.triangles)
    {
        for (int i = 0; i < 3; ++i) ++directed[{t[i], t[(i + 1) % 3]}];
    }
    for (const auto& [e, n] : directed)
    {
        if (n != 1) return false;
        auto rev = directed.find({e.second, e.first});
        if (rev == directed.end() || rev->second != 1) return false;
    }
    return true;
}
} // namespace

TEST(SurfacePrimitives, BoxIsClosedWithExactVolume)
{
    const TriSurface box = makeBox(Point(0, 0, 0), Point(1, 2, 3), 4, "walls", true);
    EXPECT_TRUE(closedAndOriented(box));
    EXPECT_NEAR(enclosedVolume(box), 6.0, 1e-12);
    EXPECT_EQ(box.patches.size(), 6u);
    EXPECT_EQ(box.nTriangles(), 6 * 4 * 4 * 2);
}

TEST(SurfacePrimitives, SphereApproachesItsVolume)
{
    const TriSurface sphere = makeSphere(Point(1, 0, 0), 2.0, 4, "sphere");
    EXPECT_TRUE(closedAndOriented(sphere));
    const double exact = 4.0 / 3.0 * pi * 8.0;
    EXPECT_NEAR(enclosedVolume(sphere) / exact, 1.0, 0.01);
    EXPECT_LT(enclosedVolume(sphere), exact); // inscribed facets
}

TEST(SurfacePrimitives, CylinderTorusAndPipeAreClosed)
{
    const TriSurface cyl = makeCylinder(Point(0, 0, 0), Point(0, 0, 2), 0.5, 48, "cyl");
    EXPECT_TRUE(closedAndOriented(cyl));
    EXPECT_NEAR(enclosedVolume(cyl) / (pi * 0.25 * 2), 1.0, 0.01);

    const TriSurface torus = makeTorus(Point(0, 0, 0), 2.0, 0.5, 64, 32, "torus");
    EXPECT_TRUE(closedAndOriented(torus));
    EXPECT_NEAR(enclosedVolume(torus) / (2 * pi * pi * 2.0 * 0.25), 1.0, 0.02);

    const TriSurface pipe = makeBentPipe(0.5, 2.0, 1.5, 90.0, 32);
    EXPECT_TRUE(closedAndOriented(pipe));
    const double straight = 2 * 2.0 * pi * 0.25;
    const double bend = pi * 0.25 * (0.5 * pi * 1.5); // Pappus
    EXPECT_NEAR(enclosedVolume(pipe) / (straight + bend), 1.0, 0.02);
    EXPECT_EQ(pipe.patches.size(), 3u);
}

TEST(SurfacePrimitives, DirtyOperationsAreDeterministic)
{
    TriSurface a = makeSphere(Point(0, 0, 0), 1.0, 3, "s");
    TriSurface b = a;
    punchHoles(a, 3, 0.1, 7);
    punchHoles(b, 3, 0.1, 7);
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_LT(a.nTriangles(), makeSphere(Point(0, 0, 0), 1.0, 3, "s").nTriangles());
    EXPECT_FALSE(closedAndOriented(a));

    TriSurface c = makeSphere(Point(0, 0, 0), 1.0, 2, "s");
    flipRandomTriangles(c, 0.1, 3);
    EXPECT_FALSE(closedAndOriented(c));
    flipAll(c);
    TriSurface d = makeSphere(Point(0, 0, 0), 1.0, 2, "s");
    appendSurface(d, makeBox(Point(2, 2, 2), Point(3, 3, 3), 1, "box"));
    EXPECT_EQ(d.patches.size(), 2u);
    EXPECT_TRUE(closedAndOriented(d));
}

TEST(SurfacePrimitives, ExtrudedLShapeHasItsArea)
{
    // L outline: 2x2 square minus the 1x1 top-right quarter, area 3, height 0.5.
    const std::vector<std::array<double, 2>> outline = {{0, 0}, {2, 0}, {2, 1},
                                                        {1, 1}, {1, 2}, {0, 2}};
    const TriSurface l = makeExtrudedPolygon(outline, 0.0, 0.5, "part");
    EXPECT_TRUE(closedAndOriented(l));
    EXPECT_NEAR(enclosedVolume(l), 1.5, 1e-12);
    std::vector<std::array<double, 2>> clockwise(outline.rbegin(), outline.rend());
    EXPECT_NEAR(enclosedVolume(makeExtrudedPolygon(clockwise, 0.0, 0.5, "part")), 1.5, 1e-12);
}
