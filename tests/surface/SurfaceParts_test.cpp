// The parts of an assembly and what lies inside them: an appendage stuck through a box's wall
// (both enclose fluid: their union is meshed), a body in a far-field box (solid), two bodies
// overlapping in the box, an open sheet (encloses nothing).
#include <gtest/gtest.h>

#include "surface/SurfaceParts.hpp"
#include "surface/SurfacePrimitives.hpp"
#include "surface/SurfaceSearch.hpp"

using namespace pm;

namespace
{
TriSurface appendage()
{
    TriSurface s = makeBox(Point(0, 0, 0), Point(1, 1, 1), 4, "body");
    appendSurface(s, makeBox(Point(0.7, 0.42, 0.38), Point(1.32, 0.62, 0.58), 2, "appendage"));
    return s;
}

label partAt(const SurfaceSearch& search, const SurfaceParts& parts, const Point& x)
{
    return parts.partOf(search.nearest(x).triangle);
}
} // namespace

TEST(SurfaceParts, OneBoxHasNoOverlap)
{
    const TriSurface s = makeBox(Point(0, 0, 0), Point(1, 1, 1), 3, "box");
    const SurfaceSearch search(s);
    const SurfaceParts parts(s, search);
    EXPECT_EQ(parts.nParts(), 1);
    EXPECT_TRUE(parts.closed(0));
    EXPECT_TRUE(parts.enclosesFluid(0));
    EXPECT_FALSE(parts.anyOverlap());
    // Nothing to ask with one part: beyond its wall is beyond the surface.
    EXPECT_FALSE(parts.inFluidOfOthers(Point(1.1, 0.5, 0.5), 0));
    EXPECT_FALSE(parts.buried(Point(1, 0.5, 0.5), 0));
}

TEST(SurfaceParts, AppendageThroughAWallIsMeshedAsTheUnion)
{
    const TriSurface s = appendage();
    const SurfaceSearch search(s);
    const SurfaceParts parts(s, search);
    ASSERT_EQ(parts.nParts(), 2);
    EXPECT_TRUE(parts.anyOverlap());
    // Neither part lies inside the other: both enclose fluid.
    EXPECT_TRUE(parts.enclosesFluid(0));
    EXPECT_TRUE(parts.enclosesFluid(1));
    const label body = partAt(search, parts, Point(0.5, 0.5, 0));
    const label app = partAt(search, parts, Point(1.2, 0.42, 0.5));
    EXPECT_NE(body, app);
    std::vector<label> in;
    parts.partsContaining(Point(0.85, 0.5, 0.5), in);
    EXPECT_EQ(in.size(), 2u);
    // Beyond the appendage's buried wall but inside the body: fluid.
    EXPECT_TRUE(parts.inFluidOfOthers(Point(0.85, 0.4, 0.37), app));
    // Beyond the appendage where it stands out of the body: not.
    EXPECT_FALSE(parts.inFluidOfOthers(Point(1.2, 0.4, 0.37), app));
    // The appendage's end inside the body and the body's wall inside the appendage are buried;
    // the appendage's sides outside the body and the rest of the body's wall are not.
    EXPECT_TRUE(parts.buried(Point(0.7, 0.5, 0.5), app));
    EXPECT_TRUE(parts.buried(Point(0.85, 0.42, 0.38), app));
    EXPECT_TRUE(parts.buried(Point(1, 0.5, 0.5), body));
    EXPECT_FALSE(parts.buried(Point(1.2, 0.42, 0.38), app));
    EXPECT_FALSE(parts.buried(Point(1, 0.2, 0.2), body));
}

TEST(SurfaceParts, BodiesInAFarFieldBoxAreSolid)
{
    TriSurface s = makeBox(Point(-3, -3, -3), Point(3, 3, 3), 2, "farField");
    appendSurface(s, makeBox(Point(-1, -0.5, -0.5), Point(0.3, 0.5, 0.5), 3, "a"));
    appendSurface(s, makeBox(Point(0, -0.4, -0.4), Point(1, 0.4, 0.4), 3, "b"));
    const SurfaceSearch search(s);
    const SurfaceParts parts(s, search);
    ASSERT_EQ(parts.nParts(), 3);
    const label box = partAt(search, parts, Point(3, 0, 0));
    const label a = partAt(search, parts, Point(-1, 0, 0));
    const label b = partAt(search, parts, Point(1, 0, 0));
    EXPECT_TRUE(parts.enclosesFluid(box));
    EXPECT_FALSE(parts.enclosesFluid(a));
    EXPECT_FALSE(parts.enclosesFluid(b));
    // Inside a body is never fluid, whatever is near.
    EXPECT_FALSE(parts.inFluidOfOthers(Point(-0.5, 0, 0), a));
    EXPECT_FALSE(parts.inFluidOfOthers(Point(0.15, 0, 0), b));
    // Body b's end inside body a is buried; its end in the fluid and a's walls are not.
    EXPECT_TRUE(parts.buried(Point(0, 0, 0), b));
    EXPECT_TRUE(parts.buried(Point(0.3, 0, 0), a));
    EXPECT_FALSE(parts.buried(Point(1, 0, 0), b));
    EXPECT_FALSE(parts.buried(Point(-1, 0, 0), a));
    EXPECT_FALSE(parts.buried(Point(3, 0, 0), box));
}

TEST(SurfaceParts, AnOpenSheetEnclosesNothing)
{
    TriSurface s = makeBox(Point(0, 0, 0), Point(1, 1, 1), 2, "box");
    TriSurface sheet = makeBox(Point(0.2, 0.2, 0.2), Point(0.8, 0.8, 0.8), 2, "sheet");
    // Keep only the sheet's bottom side: an open square.
    TriSurface bottom;
    bottom.points = sheet.points;
    bottom.patches = sheet.patches;
    for (label t = 0; t < sheet.nTriangles(); ++t)
    {
        const auto& tr = sheet.triangles[t];
        if (sheet.points[tr[0]].z() < 0.21 && sheet.points[tr[1]].z() < 0.21 &&
            sheet.points[tr[2]].z() < 0.21)
        {
            bottom.triangles.push_back(tr);
            bottom.trianglePatch.push_back(sheet.trianglePatch[t]);
        }
    }
    appendSurface(s, bottom);
    const SurfaceSearch search(s);
    const SurfaceParts parts(s, search);
    ASSERT_EQ(parts.nParts(), 2);
    const label open = partAt(search, parts, Point(0.5, 0.5, 0.2));
    EXPECT_FALSE(parts.closed(open));
    std::vector<label> in;
    parts.partsContaining(Point(0.5, 0.5, 0.5), in);
    EXPECT_EQ(in, std::vector<label>{1 - open});
    // The sheet is inside the box's fluid: not buried.
    EXPECT_FALSE(parts.buried(Point(0.5, 0.5, 0.2), open));
}

TEST(SurfaceParts, PartsTouchingFaceToFaceBuryNoEdge)
{
    TriSurface s = makeBox(Point(0, 0, 0), Point(1, 1, 0.5), 4, "block");
    appendSurface(s, makeBox(Point(0.23, 0.27, 0.5), Point(0.61, 0.58, 0.9), 3, "tower"));
    const SurfaceSearch search(s);
    const SurfaceParts parts(s, search);
    ASSERT_EQ(parts.nParts(), 2);
    const label tower = partAt(search, parts, Point(0.4, 0.4, 0.9));
    // The tower's bottom edge lies on the block's top: the union's concave edge, not buried.
    EXPECT_FALSE(parts.buried(Point(0.4, 0.27, 0.5), tower));
    EXPECT_FALSE(parts.buried(Point(0.4, 0.27, 0.7), tower));
}

TEST(SurfaceParts, AHubMostlyInsideItsHousingIsSolid)
{
    // In a far-field box, a hub two thirds inside its housing: inside a fluid part (the box)
    // and a solid one, it is solid (by nesting depth alone it would enclose fluid).
    TriSurface s = makeBox(Point(-3, -3, -3), Point(3, 3, 3), 2, "farField");
    appendSurface(s, makeBox(Point(-1, -1, -1), Point(1, 1, 1), 3, "housing"));
    appendSurface(s, makeBox(Point(0.3, -0.2, -0.2), Point(1.3, 0.2, 0.2), 3, "hub"));
    const SurfaceSearch search(s);
    const SurfaceParts parts(s, search);
    ASSERT_EQ(parts.nParts(), 3);
    const label box = partAt(search, parts, Point(3, 0, 0));
    const label housing = partAt(search, parts, Point(0, 0, -1));
    const label hub = partAt(search, parts, Point(1.3, 0, 0));
    EXPECT_TRUE(parts.enclosesFluid(box));
    EXPECT_FALSE(parts.enclosesFluid(housing));
    EXPECT_FALSE(parts.enclosesFluid(hub));
    // Inside the hub where it stands out of the housing: solid.
    EXPECT_FALSE(parts.inFluidOfOthers(Point(1.2, 0, 0), hub));
    // The hub's end inside the housing is buried, its end outside is not.
    EXPECT_TRUE(parts.buried(Point(0.3, 0, 0), hub));
    EXPECT_FALSE(parts.buried(Point(1.3, 0, 0), hub));
}
