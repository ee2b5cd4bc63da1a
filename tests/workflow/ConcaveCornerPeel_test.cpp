// concaveCornerTest: a vertex beyond two walls that meet at a concave corner is peeled;
// beyond one flat wall, or beyond a wall next to a convex edge, it keeps its cell; the
// surface's orientation (all triangles reversed) does not matter.
#include <gtest/gtest.h>

#include "surface/SurfacePrimitives.hpp"
#include "surface/SurfaceSearch.hpp"
#include "surface/TriSurface.hpp"
#include "workflow/ConcaveCornerPeel.hpp"

using namespace pm;

namespace
{
// Adds the rectangle a, b, c, d (counter-clockwise seen from its normal) as two triangles,
// reversed if flip.
void addQuad(TriSurface& s, const Point& a, const Point& b, const Point& c, const Point& d,
             bool flip = false)
{
    const label o = s.nPoints();
    s.points.insert(s.points.end(), {a, b, c, d});
    if (flip)
    {
        s.triangles.push_back({o, o + 2, o + 1});
        s.triangles.push_back({o, o + 3, o + 2});
    }
    else
    {
        s.triangles.push_back({o, o + 1, o + 2});
        s.triangles.push_back({o, o + 2, o + 3});
    }
    s.trianglePatch.push_back(0);
    s.trianglePatch.push_back(0);
}

// The solid is the quadrant x > 0, z > 0 (the mesh wraps round it: a concave edge along
// y seen from the mesh). Walls x = 0 (z in [0, 3]) and z = 0 (x in [0, 3]).
TriSurface concaveCorner(bool reversed)
{
    TriSurface s;
    s.patches.push_back({});
    addQuad(s, {0, -2, 0}, {0, -2, 3}, {0, 2, 3}, {0, 2, 0}, reversed);
    addQuad(s, {0, -2, 0}, {0, 2, 0}, {3, 2, 0}, {3, -2, 0}, reversed);
    return s;
}

// The mesh is the quadrant x < 0, z < 0 (a convex edge along y). Walls x = 0 (z in
// [-3, 0]) and z = 0 (x in [-3, 0]).
TriSurface convexEdge()
{
    TriSurface s;
    s.patches.push_back({});
    addQuad(s, {0, -2, -3}, {0, 2, -3}, {0, 2, 0}, {0, -2, 0});
    addQuad(s, {-3, -2, 0}, {0, -2, 0}, {0, 2, 0}, {-3, 2, 0});
    return s;
}
} // namespace

TEST(ConcaveCornerPeel, VertexInTheSolidsCornerIsPeeledWhateverTheOrientation)
{
    for (bool flip : {false, true})
    {
        const TriSurface s = concaveCorner(flip);
        const SurfaceSearch search(s);
        const BeyondSurface beyond = concaveCornerTest(s, search);
        const Vector out = Vector(1, 0, 1).normalized();
        EXPECT_TRUE(beyond(Point(0.4, 0, 0.5), out, 0.5)) << "flip " << flip;
        // Only just beyond the walls (less than the margin of 0.3 sizes): kept.
        EXPECT_FALSE(beyond(Point(0.1, 0, 0.1), out, 0.5)) << "flip " << flip;
        // On the mesh's side of both walls, the boundary beyond them: kept.
        EXPECT_FALSE(beyond(Point(-0.4, 0, -0.5), out, 0.5)) << "flip " << flip;
    }
}

// The outward direction edge-on to the nearest wall (axis-aligned faces and template, as on
// a machined part): the surface's overall orientation decides, so the vertex in the solid's
// corner of a closed L-shaped block is peeled whichever way its normals point (main peeled
// it for the right way out only).
TEST(ConcaveCornerPeel, EdgeOnNearestWallIsJudgedTheSameEitherWayOut)
{
    for (bool flip : {false, true})
    {
        TriSurface s =
            makeExtrudedPolygon({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0, 1, "block");
        if (flip) flipAll(s);
        const SurfaceSearch search(s);
        const BeyondSurface beyond = concaveCornerTest(s, search);
        // Beyond the concave edge at x = y = 1: nearest wall x = 1 (0.4 away), outward along y.
        EXPECT_TRUE(beyond(Point(1.4, 1.5, 0.5), Vector(0, 1, 0), 0.5)) << "flip " << flip;
        // Inside the block: kept.
        EXPECT_FALSE(beyond(Point(0.6, 1.5, 0.5), Vector(0, 1, 0), 0.5)) << "flip " << flip;
    }
}

TEST(ConcaveCornerPeel, VertexBeyondAFlatWallFarFromAnyCornerKeepsItsCell)
{
    const TriSurface s = concaveCorner(false);
    const SurfaceSearch search(s);
    const BeyondSurface beyond = concaveCornerTest(s, search);
    // Beyond the wall x = 0 by 0.4, the other wall 2.8 away: more than 3 sizes of 0.1.
    EXPECT_FALSE(beyond(Point(0.4, 0, 2.8), Vector(1, 0, 0), 0.1));
    // The same point with a size of 1: the corner is within reach.
    EXPECT_TRUE(beyond(Point(0.4, 0, 2.8), Vector(1, 0, 0), 1.0));
}

TEST(ConcaveCornerPeel, VertexBeyondAWallNextToAConvexEdgeKeepsItsCell)
{
    const TriSurface s = convexEdge();
    const SurfaceSearch search(s);
    const BeyondSurface beyond = concaveCornerTest(s, search);
    // Beyond the wall x = 0 next to the edge, on the mesh's side of the wall z = 0.
    EXPECT_FALSE(beyond(Point(0.4, 0, -0.3), Vector(1, 0, 0), 0.5));
    // In the wedge outside the edge the vertex is beyond both planes, as in a concave
    // corner, and is peeled: the corner cell of a convex edge is the one diagonally
    // inside it (MorphableCells), and the feature capture pulls the chamfer out.
    EXPECT_TRUE(beyond(Point(0.4, 0, 0.4), Vector(1, 0, 1).normalized(), 0.5));
}
