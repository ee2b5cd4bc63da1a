// Octree: sizes per patch and per object, 2:1 balance by brute force, sealing of
// holes smaller than the leaves, region choice (orientation, locationInMesh),
// automatic refinement, and the same leaves for 1 and 2 threads.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <regex>
#include <set>

#include "TestScratch.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "octree/Octree.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfacePrimitives.hpp"

using namespace pm;

namespace
{
OctreeSettings basicSettings(double maxCellSize)
{
    OctreeSettings s;
    s.maxCellSize = maxCellSize;
    s.surfaceFile = "memory";
    return s;
}

struct Quiet
{
    Quiet() { setInfoQuiet(std::getenv("PM_VERBOSE") == nullptr); }
    ~Quiet() { setInfoQuiet(false); }
};

// The n-th place (0: the first) a leak message names: "leaks at about (x y z)" then
// ", at (x y z)"; NaN if there is none.
Point leakPlace(const std::string& text, int n)
{
    static const std::regex place(
        R"((?:leaks at about|, at) \(\s*([-0-9.eE+]+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\))");
    auto it = std::sregex_iterator(text.begin(), text.end(), place);
    for (int i = 0; i < n && it != std::sregex_iterator(); ++i) ++it;
    if (it == std::sregex_iterator()) return Point::Constant(std::nan(""));
    return Point(std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]));
}

// Every kept leaf; brute force over pairs: leaves sharing at least a vertex (closed
// boxes touching) differ by at most one level.
int worstLevelJump(const OctreeLeaves& l)
{
    int worst = 0;
    std::vector<BoundBox> boxes;
    for (const auto& c : l.leaves) boxes.push_back(l.leafBox(c));
    const double tol = 1e-9 * l.rootSize;
    for (std::size_t a = 0; a < boxes.size(); ++a)
        for (std::size_t b = a + 1; b < boxes.size(); ++b)
        {
            if (boxes[a].inflated(tol).overlaps(boxes[b]))
                worst = std::max(worst, std::abs(int(l.leaves[a].level) - int(l.leaves[b].level)));
        }
    return worst;
}
// Point-location oracle for larger trees: just outside each corner, edge and face of
// every kept leaf, the kept leaf found there is at most one level apart.
int worstLevelJumpByProbing(const Octree& t)
{
    int worst = 0;
    const BoundBox root(t.origin(), t.origin() + Point::Constant(t.rootSize()));
    for (label a = 0; a < t.nLeaves(); ++a)
    {
        if (!t.isKept(a)) continue;
        const BoundBox b = t.leafBox(a);
        const double eps = 1e-6 * t.leafSize(t.maxLevel());
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                    if (!dx && !dy && !dz) continue;
                    const int d[3] = {dx, dy, dz};
                    Point p;
                    for (int k = 0; k < 3; ++k)
                        p[k] = d[k] < 0 ? b.min[k] - eps
                                        : (d[k] > 0 ? b.max[k] + eps : 0.5 * (b.min[k] + b.max[k]));
                    if (!root.contains(p)) continue;
                    const label n = t.findLeaf(p);
                    if (!t.isKept(n)) continue;
                    worst = std::max(worst,
                                     std::abs(int(t.coords()[a].level) - int(t.coords()[n].level)));
                }
    }
    return worst;
}
// The inside leaves of surf's octree (cell size 0.5, 0.2 at the surface): their number, or -1
// if one lies within radius r of a body centre, -2 if one lies beyond the far field [-2, 2]^3.
label insideLeavesOutsideBodies(const TriSurface& surf, const std::vector<Point>& centres, double r)
{
    OctreeSettings s = basicSettings(0.5);
    s.boundaryCellSize = 0.2;
    Octree t(surf, s);
    t.build();
    const OctreeLeaves kept = t.keptLeaves();
    label nInside = 0;
    for (label a = 0; a < kept.size(); ++a)
    {
        if (kept.status[a] != LeafStatus::inside) continue;
        ++nInside;
        const Point c = kept.leafBox(kept.leaves[a]).centre();
        for (const Point& b : centres)
            if ((c - b).norm() <= r) return -1;
        if (c.cwiseAbs().maxCoeff() >= 2.0) return -2;
    }
    return nInside;
}
} // namespace

TEST(Octree, LevelForCellSizeFollowsCfMesh)
{
    EXPECT_EQ(levelForCellSize(1.0, 1.0, 3), 3);
    EXPECT_EQ(levelForCellSize(0.5, 1.0, 3), 4);
    EXPECT_EQ(levelForCellSize(0.4, 1.0, 3), 5); // 0.25 is the first size <= 0.4
    EXPECT_EQ(levelForCellSize(2.0, 1.0, 3), 3);
}

TEST(Octree, RootBoxIsMaxCellSizeTimesPowerOfTwo)
{
    Quiet q;
    const TriSurface box = makeBox(Point(0, 0, 0), Point(1, 2, 3), 2, "walls");
    Octree t(box, basicSettings(0.3));
    // size = 3 + 0.15 = 3.15; 0.3 * 2^4 = 4.8 is the first power that exceeds it.
    EXPECT_EQ(t.globalLevel(), 4);
    EXPECT_DOUBLE_EQ(t.rootSize(), 0.3 * 16);
    // Centred on the surface box up to a shift below 0.001 maxCellSize.
    EXPECT_LT((t.origin() + Point::Constant(0.5 * t.rootSize()) - Point(0.5, 1, 1.5)).norm(),
              1e-3 * 0.3 * std::sqrt(3.0));
    EXPECT_DOUBLE_EQ(t.leafSize(t.globalLevel()), 0.3);
}

TEST(Octree, KeptLeavesMeetPatchSizesAndMaxCellSize)
{
    Quiet q;
    const TriSurface box = makeBox(Point(0, 0, 0), Point(1, 1, 1), 4, "", true);
    OctreeSettings s = basicSettings(0.2);
    s.boundaryCellSize = 0.1;
    PatchRefinement r;
    r.pattern = "x.*"; // xMin and xMax
    r.size.cellSize = 0.03;
    s.localRefinement.push_back(r);
    Octree t(box, s);
    t.build();
    std::vector<double> requested(box.patches.size(), 0.1);
    for (std::size_t p = 0; p < box.patches.size(); ++p)
        if (box.patches[p].name[0] == 'x') requested[p] = 0.03;
    label nKept = 0;
    for (label a = 0; a < t.nLeaves(); ++a)
    {
        if (!t.isKept(a)) continue;
        ++nKept;
        const double h = t.leafSize(t.coords()[a].level);
        EXPECT_LE(h, 0.2 * (1 + 1e-12));
        for (label tri : t.wallTriangles(a))
        {
            ASSERT_LE(h, requested[box.trianglePatch[tri]] * (1 + 1e-12))
                << "leaf " << a << " touching patch " << box.patches[box.trianglePatch[tri]].name;
        }
    }
    EXPECT_GT(nKept, 0);
    // Kept leaves cover the cube: their volume is at least the cube's.
    const OctreeLeaves kept = t.keptLeaves();
    double vol = 0;
    for (const auto& c : kept.leaves) vol += std::pow(kept.leafSize(c.level), 3);
    EXPECT_GE(vol, 1.0 - 1e-9);
    EXPECT_LE(vol, std::pow(1.0 + 2 * 0.1, 3));
}

TEST(Octree, LeavesTileTheRootInMortonOrder)
{
    Quiet q;
    const TriSurface sphere = makeSphere(Point(0.1, 0.2, 0.3), 1.0, 3, "s");
    OctreeSettings s = basicSettings(0.5);
    s.boundaryCellSize = 0.1;
    Octree t(sphere, s);
    t.build();
    double vol = 0;
    for (label a = 0; a < t.nLeaves(); ++a) vol += std::pow(t.leafSize(t.coords()[a].level), 3);
    EXPECT_NEAR(vol, std::pow(t.rootSize(), 3), 1e-9 * std::pow(t.rootSize(), 3));
    for (label a = 1; a < t.nLeaves(); ++a) ASSERT_LT(t.keys()[a - 1], t.keys()[a]);
    // findLeaf is consistent with the boxes.
    for (label a = 0; a < t.nLeaves(); a += 7) EXPECT_EQ(t.findLeaf(t.leafBox(a).centre()), a);
}

TEST(Octree, TwoToOneBalanceAcrossVerticesBruteForce)
{
    Quiet q;
    // A coarse sphere with one very fine object: big level jumps unless balanced.
    const TriSurface sphere = makeSphere(Point(0, 0, 0), 1.0, 2, "s");
    OctreeSettings s = basicSettings(0.3);
    ObjectRefinement o;
    o.name = "spot";
    o.type = ObjectRefinement::Type::sphere;
    o.centre = Point(0.3, 0.2, 0.1);
    o.radius = 0.01;
    o.size.cellSize = 0.02;
    s.objects.push_back(o);
    Octree t(sphere, s);
    t.build();
    const OctreeLeaves kept = t.keptLeaves();
    ASSERT_LT(kept.size(), 6000) << "tree too big for the brute-force check";
    EXPECT_GT(kept.maxLevel, t.globalLevel() + 3);
    EXPECT_LE(worstLevelJump(kept), 1);
    EXPECT_LE(worstLevelJumpByProbing(t), 1);
    // Brute force: a wall leaf is kept exactly when it shares a vertex with a kept
    // leaf that does not touch the surface.
    std::vector<label> inside;
    for (label a = 0; a < t.nLeaves(); ++a)
        if (t.isKept(a) && !t.isWall(a)) inside.push_back(a);
    const double tol = 1e-9 * t.rootSize();
    for (label a = 0; a < t.nLeaves(); ++a)
    {
        if (!t.isWall(a)) continue;
        bool touches = false;
        const BoundBox ba = t.leafBox(a).inflated(tol);
        for (label b : inside) touches = touches || ba.overlaps(t.leafBox(b));
        ASSERT_EQ(touches, t.isKept(a)) << "wall leaf " << a;
    }
    // The object got its size.
    const label leaf = t.findLeaf(o.centre);
    EXPECT_LE(t.leafSize(t.coords()[leaf].level), 0.02 * (1 + 1e-12));
}

TEST(Octree, HolesSmallerThanTheLeavesAreSealed)
{
    Quiet q;
    const double R = 1.0, h = 0.1;
    TriSurface sphere = makeSphere(Point(0, 0, 0), R, 5, "s"); // edges ~0.06 R
    // Holes 0.4 h across (radius 0.2 h).
    punchHoles(sphere, 12, 0.2 * h, 7);
    OctreeSettings s = basicSettings(0.4);
    s.boundaryCellSize = h;
    Octree t(sphere, s);
    ASSERT_NO_THROW(t.build());
    const OctreeLeaves kept = t.keptLeaves();
    label nInside = 0;
    for (label a = 0; a < kept.size(); ++a)
    {
        const BoundBox b = kept.leafBox(kept.leaves[a]);
        const double diag = b.mag();
        // No kept leaf lies entirely outside the sphere.
        ASSERT_LT(b.centre().norm(), R + 0.5 * diag + 1e-9);
        if (kept.status[a] == LeafStatus::inside)
        {
            ++nInside;
            ASSERT_LT(b.centre().norm(), R);
        }
    }
    EXPECT_GT(nInside, 100);
}

TEST(Octree, LargeHoleLeaksAndIsReported)
{
    Quiet q;
    TriSurface box = makeBox(Point(0, 0, 0), Point(1, 1, 1), 1, "", true);
    // Remove the whole xMax side: the inside connects to the root box.
    TriSurface open;
    open.points = box.points;
    open.patches = box.patches;
    for (label f = 0; f < box.nTriangles(); ++f)
    {
        if (box.patches[box.trianglePatch[f]].name == "xMax") continue;
        open.triangles.push_back(box.triangles[f]);
        open.trianglePatch.push_back(box.trianglePatch[f]);
    }
    Octree t(open, basicSettings(0.1));
    try
    {
        t.build();
        ADD_FAILURE() << "an open box was meshed";
    }
    catch (const FatalError& e)
    {
        // The missing side is the leak: the message names a place on it.
        const Point at = leakPlace(e.what(), 0);
        EXPECT_NEAR(at.x(), 1.0, 0.1) << e.what();
        for (int d : {1, 2})
        {
            EXPECT_GT(at[d], 0.0) << e.what();
            EXPECT_LT(at[d], 1.0) << e.what();
        }
    }
}

// Two holes in the top of a closed box, 0.3 and 0.2 wide, with leaves of 0.1: the refusal
// names both, the larger first; with locationInMesh the same places are in the warning.
TEST(Octree, HolesAreNamedLargestFirst)
{
    Quiet q;
    const TriSurface box = makeBox(Point(0, 0, 0), Point(1, 1, 1), 10, "walls");
    auto inSquare = [](const Point& c, double x0, double y0, double w)
    { return c.z() > 0.999 && c.x() > x0 && c.x() < x0 + w && c.y() > y0 && c.y() < y0 + w; };
    TriSurface holed;
    holed.points = box.points;
    holed.patches = box.patches;
    for (label f = 0; f < box.nTriangles(); ++f)
    {
        const auto& tr = box.triangles[f];
        const Point c = (box.points[tr[0]] + box.points[tr[1]] + box.points[tr[2]]) / 3.0;
        if (inSquare(c, 0.1, 0.1, 0.3) || inSquare(c, 0.6, 0.6, 0.2)) continue;
        holed.triangles.push_back(tr);
        holed.trianglePatch.push_back(box.trianglePatch[f]);
    }
    auto expectPlaces = [](const std::string& text)
    {
        const Point large = leakPlace(text, 0), small = leakPlace(text, 1);
        EXPECT_LT((large - Point(0.25, 0.25, 1.0)).norm(), 0.1) << text;
        EXPECT_LT((small - Point(0.7, 0.7, 1.0)).norm(), 0.1) << text;
    };
    {
        Octree t(holed, basicSettings(0.1));
        try
        {
            t.build();
            ADD_FAILURE() << "a box with holes was meshed";
        }
        catch (const FatalError& e)
        {
            expectPlaces(e.what());
        }
    }
    OctreeSettings s = basicSettings(0.1);
    s.locationInMesh = Point(0.55, 0.45, 0.45);
    testing::internal::CaptureStderr();
    Octree t(holed, s);
    t.build();
    const std::string warned = testing::internal::GetCapturedStderr();
    EXPECT_NE(warned.find("the region of locationInMesh reaches the octree root box"),
              std::string::npos)
        << warned;
    expectPlaces(warned);
}

TEST(Octree, ExternalFlowKeepsTheRegionBetweenBodyAndFarField)
{
    Quiet q;
    TriSurface surf = makeBox(Point(-2, -2, -2), Point(2, 2, 2), 2, "farField");
    TriSurface body = makeSphere(Point(0, 0, 0), 0.7, 3, "body");
    flipAll(body); // normals out of the fluid, into the body
    appendSurface(surf, body);
    // -1: an inside leaf in the body, -2: one beyond the far field.
    EXPECT_GT(insideLeavesOutsideBodies(surf, {Point(0, 0, 0)}, 0.7), 100);
    OctreeSettings s = basicSettings(0.5);
    s.boundaryCellSize = 0.2;

    // locationInMesh picks the body's inside instead.
    s.locationInMesh = Point(0.05, 0.02, 0.01);
    Octree t2(surf, s);
    t2.build();
    const OctreeLeaves k2 = t2.keptLeaves();
    label n2 = 0;
    for (label a = 0; a < k2.size(); ++a)
    {
        if (k2.status[a] != LeafStatus::inside) continue;
        ++n2;
        ASSERT_LT(k2.leafBox(k2.leaves[a]).centre().norm(), 0.7);
    }
    EXPECT_GT(n2, 0);
}

// A body written as CAD writes it (normals out of the body) in a far-field box whose normals
// point out of the domain: the body's inside faces as the domain's does, but it borders the
// region just inside the far field, which is kept, so it is taken as solid; the far field's
// few coarse leaves outvote the body's many fine ones by area. The same with two such bodies
// overlapping (their common part is inside both).
TEST(Octree, BodiesFacingEitherWayInAFarFieldAreNotMeshed)
{
    Quiet q;
    const double r = 0.7;
    const TriSurface box = makeBox(Point(-2, -2, -2), Point(2, 2, 2), 2, "farField");
    {
        TriSurface surf = box;
        appendSurface(surf, makeSphere(Point(0, 0, 0), r, 3, "body"));
        EXPECT_GT(insideLeavesOutsideBodies(surf, {Point(0, 0, 0)}, r), 100);
    }
    {
        TriSurface surf = box;
        const std::vector<Point> centres{Point(-0.35, 0, 0), Point(0.35, 0, 0)};
        appendSurface(surf, makeSphere(centres[0], r, 3, "bodyA"));
        appendSurface(surf, makeSphere(centres[1], r, 3, "bodyB"));
        EXPECT_GT(insideLeavesOutsideBodies(surf, centres, r), 100);
    }
}

// Every normal into the fluid (an inside-out far-field box round a body facing out of itself):
// by the orientation only the body's inside is the domain. That is kept, but with a warning
// naming the dropped far field, as it is what an inside-out export gives, not what was meant.
TEST(Octree, InsideOutFarFieldIsWarnedAbout)
{
    Quiet q;
    TriSurface surf = makeBox(Point(-2, -2, -2), Point(2, 2, 2), 2, "farField");
    flipAll(surf);
    appendSurface(surf, makeSphere(Point(0, 0, 0), 0.7, 3, "body"));
    OctreeSettings s = basicSettings(0.5);
    s.boundaryCellSize = 0.2;
    const auto before = warningCount();
    Octree t(surf, s);
    t.build();
    EXPECT_EQ(warningCount() - before, 1);
    // The orientation's choice stands: every inside leaf is in the body.
    const OctreeLeaves kept = t.keptLeaves();
    label nInside = 0;
    for (label a = 0; a < kept.size(); ++a)
    {
        if (kept.status[a] != LeafStatus::inside) continue;
        ++nInside;
        EXPECT_LT(kept.leafBox(kept.leaves[a]).centre().norm(), 0.7);
    }
    EXPECT_GT(nInside, 10);
    // The same surface the right way out gives no warning.
    TriSurface good = makeBox(Point(-2, -2, -2), Point(2, 2, 2), 2, "farField");
    TriSurface body = makeSphere(Point(0, 0, 0), 0.7, 3, "body");
    flipAll(body);
    appendSurface(good, body);
    const auto before2 = warningCount();
    Octree t2(good, s);
    t2.build();
    EXPECT_EQ(warningCount() - before2, 0);
}

TEST(Octree, SameLeavesWithOneAndTwoThreads)
{
    Quiet q;
    TriSurface sphere = makeSphere(Point(0, 0, 0), 1.0, 4, "s");
    punchHoles(sphere, 3, 0.01, 3);
    OctreeSettings s = basicSettings(0.3);
    s.boundaryCellSize = 0.08;
    s.minCellSize = 0.02;
    s.automatic.curvature = s.automatic.proximity = true;
    s.automatic.minCellSize = 0.02;
    ObjectRefinement o;
    o.name = "cyl";
    o.type = ObjectRefinement::Type::cone;
    o.p0 = Point(-1, 0, 0);
    o.p1 = Point(1, 0, 0);
    o.radius0 = o.radius1 = 0.2;
    o.size.cellSize = 0.04;
    s.objects.push_back(o);
    auto run = [&](int threads)
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
        Octree t(sphere, s);
        t.build();
        return t.keptLeaves();
    };
    const OctreeLeaves a = run(1), b = run(2);
    ASSERT_EQ(a.size(), b.size());
    for (label i = 0; i < a.size(); ++i)
    {
        ASSERT_EQ(a.leaves[i].level, b.leaves[i].level);
        ASSERT_EQ(a.leaves[i].i, b.leaves[i].i);
        ASSERT_EQ(a.leaves[i].j, b.leaves[i].j);
        ASSERT_EQ(a.leaves[i].k, b.leaves[i].k);
        ASSERT_EQ(a.status[i], b.status[i]);
    }
}

TEST(Octree, ObjectsRefineWhereTheyAre)
{
    Quiet q;
    const TriSurface box = makeBox(Point(-1, -1, -1), Point(1, 1, 1), 2, "walls");
    OctreeSettings s = basicSettings(0.5);
    auto add = [&](ObjectRefinement o) { s.objects.push_back(o); };
    ObjectRefinement b;
    b.name = "box";
    b.type = ObjectRefinement::Type::box;
    b.centre = Point(-0.5, -0.5, -0.5);
    b.lengths = Vector(0.3, 0.3, 0.3);
    b.size.cellSize = 0.07;
    add(b);
    ObjectRefinement l;
    l.name = "line";
    l.type = ObjectRefinement::Type::line;
    l.p0 = Point(0.5, -0.8, 0.5);
    l.p1 = Point(0.5, 0.8, 0.5);
    l.size.additionalLevels = 3;
    add(l);
    ObjectRefinement hc;
    hc.name = "ring";
    hc.type = ObjectRefinement::Type::hollowCone;
    hc.p0 = Point(0, 0, 0.3);
    hc.p1 = Point(0, 0, 0.5);
    hc.radius0Inner = hc.radius1Inner = 0.3;
    hc.radius0 = hc.radius1 = 0.4;
    hc.size.cellSize = 0.07;
    add(hc);
    Octree t(box, s);
    t.build();
    const double fine = t.leafSize(t.globalLevel() + 3);
    // Sample points inside each object.
    for (const Point& p : {Point(-0.5, -0.5, -0.5), Point(-0.6, -0.4, -0.55)})
        EXPECT_LE(t.leafSize(t.coords()[t.findLeaf(p)].level), 0.07);
    for (double y = -0.7; y < 0.7; y += 0.1)
        EXPECT_LE(t.leafSize(t.coords()[t.findLeaf(Point(0.5, y, 0.5))].level), fine * 1.000001);
    EXPECT_LE(t.leafSize(t.coords()[t.findLeaf(Point(0.35, 0, 0.4))].level), 0.07);
    EXPECT_LE(worstLevelJumpByProbing(t), 1);
    // The hollow part stays coarse (its distance from the ring exceeds a leaf).
    EXPECT_GT(t.leafSize(t.coords()[t.findLeaf(Point(0.0, 0.0, 0.4))].level), 0.07);
}

TEST(Octree, RefinementThicknessGrowsTheRefinedBand)
{
    Quiet q;
    const TriSurface box = makeBox(Point(0, 0, 0), Point(1, 1, 1), 2, "", true);
    OctreeSettings s = basicSettings(0.25);
    PatchRefinement r;
    r.pattern = "zMin";
    r.size.cellSize = 0.03;
    r.size.thickness = 0.2;
    s.localRefinement.push_back(r);
    Octree t(box, s);
    t.build();
    for (double z = 0.02; z < 0.19; z += 0.03)
        EXPECT_LE(t.leafSize(t.coords()[t.findLeaf(Point(0.5, 0.5, z))].level), 0.03)
            << "z = " << z;
    EXPECT_GT(t.leafSize(t.coords()[t.findLeaf(Point(0.5, 0.5, 0.6))].level), 0.03);
}

TEST(Octree, CurvatureRefinementFollowsTheRadius)
{
    Quiet q;
    // A small and a large sphere: curvature refinement makes the small one finer.
    TriSurface surf = makeSphere(Point(0, 0, 0), 0.2, 4, "small");
    appendSurface(surf, makeSphere(Point(2, 0, 0), 1.0, 4, "large"));
    OctreeSettings s = basicSettings(0.4);
    s.minCellSize = 0.01;
    s.automatic.curvature = true;
    s.automatic.minCellSize = 0.01;
    s.automatic.cellsPerRadius = 2;
    Octree t(surf, s);
    t.build();
    double smallMax = 0, largeMax = 0;
    for (label a = 0; a < t.nLeaves(); ++a)
    {
        if (!t.isKept(a) || !t.isWall(a)) continue;
        const double h = t.leafSize(t.coords()[a].level);
        const Point c = t.leafBox(a).centre();
        ((c - Point(0, 0, 0)).norm() < 0.5 ? smallMax : largeMax) =
            std::max((c.norm() < 0.5 ? smallMax : largeMax), h);
    }
    EXPECT_LE(smallMax, 0.2 / 2 * 1.0001);
    EXPECT_LE(largeMax, 1.0 / 2 * 1.0001);
    EXPECT_LT(smallMax, largeMax);
    EXPECT_LE(worstLevelJumpByProbing(t), 1);
}

TEST(Octree, ProximityRefinementOpensAThinGap)
{
    Quiet q;
    // A thin channel 0.04 high: leaves of 0.2 touch both walls, nothing is inside.
    const TriSurface slab = makeBox(Point(0, 0, 0), Point(1, 1, 0.04), 4, "walls");
    OctreeSettings s = basicSettings(0.2);
    {
        Octree t(slab, s);
        EXPECT_THROW(t.build(), FatalError);
    }
    s.minCellSize = 0.005;
    s.automatic.proximity = true;
    s.automatic.minCellSize = 0.005;
    s.automatic.cellsAcrossGap = 3;
    Octree t(slab, s);
    t.build();
    const OctreeLeaves kept = t.keptLeaves();
    label nInside = 0;
    for (label a = 0; a < kept.size(); ++a)
    {
        if (kept.status[a] == LeafStatus::inside)
        {
            ++nInside;
            const Point c = kept.leafBox(kept.leaves[a]).centre();
            ASSERT_GT(c.z(), 0.0);
            ASSERT_LT(c.z(), 0.04);
        }
    }
    EXPECT_GT(nInside, 100);
    // Leaves at the walls are at most gap / 3 (rounded down to a level): 0.0125.
    for (label a = 0; a < t.nLeaves(); ++a)
    {
        if (t.isKept(a) && t.isWall(a))
        {
            ASSERT_LE(t.leafSize(t.coords()[a].level), 0.04 / 3);
        }
    }
    EXPECT_LE(worstLevelJumpByProbing(t), 1);
}

TEST(Octree, EdgeMeshRefinementAndReader)
{
    Quiet q;
    const auto dir = pm::test::scratchPath("octree_edges");
    std::filesystem::create_directories(dir);
    const auto file = dir / "line.eMesh";
    {
        std::ofstream os(file);
        os << "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class featureEdgeMesh;\n}\n"
              "// two points\n2\n(\n(0.2 0.2 0.5)\n(0.8 0.8 0.5)\n)\n\n1\n(\n(0 1)\n)\n";
    }
    const EdgeMesh em = readEdgeMesh(file);
    ASSERT_EQ(em.points.size(), 2u);
    ASSERT_EQ(em.edges.size(), 1u);

    const TriSurface box = makeBox(Point(0, 0, 0), Point(1, 1, 1), 2, "walls");
    OctreeSettings s = basicSettings(0.25);
    FileRefinement r;
    r.name = "line";
    r.file = file;
    r.size.cellSize = 0.03;
    s.edgeRefinement.push_back(r);
    Octree t(box, s, loadRefinementGeometry(s));
    t.build();
    for (double u = 0.05; u < 0.95; u += 0.1)
    {
        const Point p = em.points[0] + u * (em.points[1] - em.points[0]);
        EXPECT_LE(t.leafSize(t.coords()[t.findLeaf(p)].level), 0.03);
    }

    std::ofstream(dir / "bad.eMesh") << "2\n(\n(0 0 0)\n(1 1 1)\n)\n1\n(\n(0 5)\n)\n";
    EXPECT_THROW(readEdgeMesh(dir / "bad.eMesh"), FatalError);
    std::filesystem::remove_all(dir);
}

TEST(Octree, VTKOfTheLeaves)
{
    Quiet q;
    const TriSurface box = makeBox(Point(0, 0, 0), Point(1, 1, 1), 1, "walls");
    Octree t(box, basicSettings(0.5));
    t.build();
    const auto file = pm::test::scratchPath("octree_leaves.vtk");
    writeOctreeVTK(t.keptLeaves(), file);
    std::ifstream is(file);
    std::string line;
    std::getline(is, line);
    EXPECT_EQ(line, "# vtk DataFile Version 3.0");
    std::filesystem::remove(file);
}

namespace
{
// A unit box whose sides are 50 x 50 quads (0.02 apart), with the quads whose centre
// lies in any of the given boxes removed: exact square holes, slots, holes across an
// edge and on a corner.
TriSurface boxWithHoles(const std::vector<BoundBox>& holes)
{
    const TriSurface full = makeBox(Point(0, 0, 0), Point(1, 1, 1), 50, "walls");
    TriSurface s;
    s.points = full.points;
    s.patches = full.patches;
    for (label t = 0; t < full.nTriangles(); ++t)
    {
        // The centre of the quad a triangle belongs to: the midpoint of its longest side.
        const auto& f = full.triangles[t];
        Point quadCentre = Point::Zero();
        double longest = -1;
        for (int k = 0; k < 3; ++k)
        {
            const Point& a = full.points[f[k]];
            const Point& b = full.points[f[(k + 1) % 3]];
            if ((b - a).norm() > longest)
            {
                longest = (b - a).norm();
                quadCentre = 0.5 * (a + b);
            }
        }
        bool inHole = false;
        for (const BoundBox& h : holes) inHole = inHole || h.contains(quadCentre);
        if (inHole) continue;
        s.triangles.push_back(f);
        s.trianglePatch.push_back(full.trianglePatch[t]);
    }
    return s;
}

// Per hole (connected set of open edges): the extent of its rim points along x, y, z.
std::vector<Vector> holeExtents(const TriSurface& s)
{
    std::map<std::pair<label, label>, int> count;
    for (const auto& f : s.triangles)
        for (int k = 0; k < 3; ++k) ++count[std::minmax(f[k], f[(k + 1) % 3])];
    std::map<label, label> parent;
    std::function<label(label)> find = [&](label a)
    { return parent[a] == a ? a : parent[a] = find(parent[a]); };
    for (const auto& [e, n] : count)
    {
        if (n != 1) continue;
        parent.try_emplace(e.first, e.first);
        parent.try_emplace(e.second, e.second);
        parent[find(e.first)] = find(e.second);
    }
    std::map<label, BoundBox> boxes;
    for (const auto& [p, unused] : parent) boxes[find(p)].add(s.points[p]);
    std::vector<Vector> out;
    for (const auto& [root, b] : boxes) out.push_back(b.span());
    return out;
}
} // namespace

// Issue 4: "a closed surface with holes up to 0.4 times the local cell size still gives
// one sealed region with no cells outside". Square holes exactly 0.4 h wide (h = the
// leaf size at the holes, boundaryCellSize) at every offset against the leaf grid that
// the 0.02 surface spacing allows, a 0.4 h x 4 h slot, a hole across an edge and one on
// a corner; with and without automatic refinement (minCellSize).
TEST(Octree, HolesOfFourTenthsOfTheLocalCellSizeStaySealed)
{
    Quiet q;
    const double h = 0.1, w = 0.4 * h;
    std::vector<BoundBox> holes;
    // xMax side: 0.4 h squares whose lower corner is at 0, 0.02, ..., 0.08 past a multiple of h.
    for (int k = 0; k < 5; ++k)
    {
        const double y = 0.1 + 0.18 * k, z = 0.1 + 0.02 * k + 0.1 * (k % 3);
        holes.push_back({Point(0.99, y, z), Point(1.01, y + w, z + w)});
    }
    // yMin side: a slot 0.4 h wide and 4 h long.
    holes.push_back({Point(0.3, -0.01, 0.2), Point(0.3 + w, 0.01, 0.6)});
    // Across the edge x = 0, z = 1 (one quad on each side) and on the corner (0, 1, 0).
    holes.push_back({Point(-0.01, 0.5, 0.98), Point(0.02, 0.5 + w, 1.01)});
    holes.push_back({Point(-0.01, 0.98, -0.01), Point(0.02, 1.01, 0.02)});
    const TriSurface s = boxWithHoles(holes);
    const auto extents = holeExtents(s);
    ASSERT_EQ(extents.size(), holes.size());
    for (const Vector& e : extents)
    {
        // Each hole is at most 0.4 h wide (its second-largest extent: the slot is
        // long), the squares and the slot exactly that.
        const Vector sorted = [&]
        {
            Vector v = e;
            std::sort(v.data(), v.data() + 3);
            return v;
        }();
        ASSERT_LE(sorted[1], w + 1e-12) << e.transpose();
        ASSERT_GE(sorted[1], 0.5 * w - 1e-12) << e.transpose();
    }

    for (const bool automatic : {false, true})
    {
        SCOPED_TRACE(automatic ? "automatic refinement" : "boundaryCellSize only");
        OctreeSettings st = basicSettings(0.2);
        st.boundaryCellSize = h;
        if (automatic)
        {
            st.minCellSize = h / 4;
            st.automatic.curvature = st.automatic.proximity = true;
            st.automatic.minCellSize = h / 4;
        }
        Octree t(s, st);
        ASSERT_NO_THROW(t.build()) << "a hole leaked";
        // The local cell size at the holes is h: every leaf touching a rim triangle is h.
        std::set<label> rim;
        {
            std::map<std::pair<label, label>, std::vector<label>> edgeTris;
            for (label f = 0; f < s.nTriangles(); ++f)
                for (int k = 0; k < 3; ++k)
                    edgeTris[std::minmax(s.triangles[f][k], s.triangles[f][(k + 1) % 3])].push_back(
                        f);
            for (const auto& [e, tris] : edgeTris)
                if (tris.size() == 1) rim.insert(tris[0]);
        }
        label rimLeaves = 0;
        for (label a = 0; a < t.nLeaves(); ++a)
        {
            if (!t.isWall(a)) continue;
            for (label tri : t.wallTriangles(a))
                if (rim.count(tri))
                {
                    ++rimLeaves;
                    ASSERT_NEAR(t.leafSize(t.coords()[a].level), h, 1e-12) << "leaf " << a;
                    break;
                }
        }
        EXPECT_GT(rimLeaves, 8);
        // One sealed region: every inside leaf is inside the box, no kept leaf lies
        // wholly outside it, and the inside leaves are face-connected.
        const OctreeLeaves kept = t.keptLeaves();
        const BoundBox unit(Point(0, 0, 0), Point(1, 1, 1));
        std::vector<BoundBox> inside;
        for (label a = 0; a < kept.size(); ++a)
        {
            const BoundBox b = kept.leafBox(kept.leaves[a]);
            ASSERT_TRUE(b.inflated(-1e-9).overlaps(unit)) << "kept leaf outside the box";
            if (kept.status[a] != LeafStatus::inside) continue;
            ASSERT_TRUE(unit.contains(b.min) && unit.contains(b.max))
                << "inside leaf leaves the box";
            inside.push_back(b);
        }
        ASSERT_GT(inside.size(), 50u);
        std::vector<int> seen(inside.size(), 0);
        std::vector<std::size_t> stack{0};
        seen[0] = 1;
        std::size_t reached = 1;
        const double tol = 1e-9;
        while (!stack.empty())
        {
            const std::size_t a = stack.back();
            stack.pop_back();
            for (std::size_t b = 0; b < inside.size(); ++b)
            {
                if (seen[b]) continue;
                // Sharing a face: overlapping in two directions, touching in the third.
                const BoundBox& p = inside[a];
                const BoundBox& r = inside[b];
                int overlapping = 0, touching = 0;
                for (int d = 0; d < 3; ++d)
                {
                    const double lo = std::max(p.min[d], r.min[d]),
                                 hi = std::min(p.max[d], r.max[d]);
                    overlapping += hi > lo + tol;
                    touching += std::abs(hi - lo) <= tol;
                }
                if (overlapping == 2 && touching == 1)
                {
                    seen[b] = 1;
                    ++reached;
                    stack.push_back(b);
                }
            }
        }
        EXPECT_EQ(reached, inside.size()) << "the inside is not one region";
        // The kept region covers the box.
        double vol = 0;
        for (const auto& c : kept.leaves) vol += std::pow(kept.leafSize(c.level), 3);
        EXPECT_GE(vol, 1.0 - 1e-9);
    }
}

// objectRefinements of the types the other tests do not size (sphere, cone, cylinder)
// and surfaceMeshRefinement (leaves touching the other surface get its cellSize).
TEST(Octree, SphereConeCylinderAndRefinementSurfaceGetTheirSizes)
{
    Quiet q;
    const TriSurface box = makeBox(Point(-1, -1, -1), Point(1, 1, 1), 2, "walls");
    OctreeSettings s = basicSettings(0.5);
    ObjectRefinement sp;
    sp.name = "ball";
    sp.type = ObjectRefinement::Type::sphere;
    sp.centre = Point(-0.5, -0.5, -0.5);
    sp.radius = 0.2;
    sp.size.cellSize = 0.07;
    s.objects.push_back(sp);
    ObjectRefinement cone;
    cone.name = "cone";
    cone.type = ObjectRefinement::Type::cone;
    cone.p0 = Point(0.5, -0.8, -0.5);
    cone.p1 = Point(0.5, 0.8, -0.5);
    cone.radius0 = 0.25;
    cone.radius1 = 0.02;
    cone.size.cellSize = 0.07;
    s.objects.push_back(cone);
    ObjectRefinement cyl = cone;
    cyl.name = "cylinder";
    cyl.p0 = Point(-0.8, 0.5, 0.5);
    cyl.p1 = Point(0.8, 0.5, 0.5);
    cyl.radius0 = cyl.radius1 = 0.1;
    cyl.size = {};
    cyl.size.additionalLevels = 2;
    s.objects.push_back(cyl);
    FileRefinement fr;
    fr.name = "inner";
    fr.file = "memory";
    fr.size.cellSize = 0.035;
    s.surfaceRefinement.push_back(fr);
    RefinementGeometry extra;
    extra.surfaces.push_back(makeSphere(Point(0.4, -0.3, 0.45), 0.15, 3, "inner"));
    Octree t(box, s, extra);
    t.build();
    auto sizeAt = [&](const Point& p) { return t.leafSize(t.coords()[t.findLeaf(p)].level); };
    for (const Point& p :
         {Point(-0.5, -0.5, -0.5), Point(-0.35, -0.6, -0.45), Point(-0.5, -0.5, -0.69)})
        EXPECT_LE(sizeAt(p), 0.07) << p.transpose();
    // Along the cone's axis and near its wide end's rim; the narrow end is thin.
    for (double y = -0.75; y < 0.75; y += 0.1) EXPECT_LE(sizeAt(Point(0.5, y, -0.5)), 0.07) << y;
    EXPECT_LE(sizeAt(Point(0.5, -0.75, -0.5 + 0.22)), 0.07);
    const double twoLevels = t.leafSize(t.globalLevel() + 2);
    for (double x = -0.75; x < 0.75; x += 0.1)
        EXPECT_LE(sizeAt(Point(x, 0.5, 0.5)), twoLevels * (1 + 1e-12)) << x;
    for (const Point& p : extra.surfaces[0].points) EXPECT_LE(sizeAt(p), 0.035) << p.transpose();
    // Far from every source the leaves stay at maxCellSize.
    EXPECT_GT(sizeAt(Point(-0.5, 0.5, -0.5)), 0.07);
    EXPECT_GT(sizeAt(Point(0.4, -0.3, 0.45)), 0.035); // inside the refinement surface, untouched
    EXPECT_LE(worstLevelJumpByProbing(t), 1);
}

// Issue 4: "every kept leaf touching patch P is no larger than P's requested size", on
// the shared cases with their meshDicts as given. The requested size of a triangle is
// worked out here from the settings alone: maxCellSize, boundaryCellSize, and every
// localRefinement entry whose name matches the triangle's patch or one of its face
// subsets (cellSize, or maxCellSize / 2^additionalRefinementLevels).
TEST(Octree, SharedCasesKeptLeavesMeetEveryRequestedPatchSize)
{
    Quiet q;
    const std::filesystem::path cases = std::filesystem::path(PM_SHARED_DIR) / "cases";
    if (!std::filesystem::exists(cases)) GTEST_SKIP() << "shared cases absent";
    auto matches = [](const std::string& pattern, const std::string& name)
    {
        if (pattern == name) return true;
        try
        {
            return std::regex_match(name, std::regex(pattern));
        }
        catch (const std::regex_error&)
        {
            return false;
        }
    };
    int nCases = 0;
    for (const char* name : {"cutCubeOctree", "socketOctree", "sBendOctree", "elbow_90degree",
                             "singleOrifice", "multipleOrifices", "asmoOctree", "sawOctree"})
    {
        SCOPED_TRACE(name);
        const std::filesystem::path dir = cases / name;
        if (!std::filesystem::exists(dir / "system" / "meshDict")) continue;
        const OctreeSettings s =
            readOctreeSettings(Dictionary::readFile(dir / "system" / "meshDict"), dir, false);
        const TriSurface surface = readSurface(s.surfaceFile);
        std::vector<double> requested(surface.nTriangles(), s.maxCellSize);
        if (s.boundaryCellSize)
            for (double& r : requested) r = std::min(r, *s.boundaryCellSize);
        for (const PatchRefinement& r : s.localRefinement)
        {
            const double size = r.size.additionalLevels >= 0
                                    ? s.maxCellSize / std::pow(2.0, r.size.additionalLevels)
                                    : r.size.cellSize;
            for (label t = 0; t < surface.nTriangles(); ++t)
                if (matches(r.pattern, surface.patches[surface.trianglePatch[t]].name))
                    requested[t] = std::min(requested[t], size);
            for (const SurfaceSubset& sub : surface.faceSubsets)
                if (matches(r.pattern, sub.name))
                    for (label t : sub.items) requested[t] = std::min(requested[t], size);
        }
        Octree t(surface, s, loadRefinementGeometry(s));
        t.build();
        label checked = 0;
        double finest = s.maxCellSize;
        for (label a = 0; a < t.nLeaves(); ++a)
        {
            if (!t.isKept(a) || !t.isWall(a)) continue;
            const double h = t.leafSize(t.coords()[a].level);
            for (label tri : t.wallTriangles(a))
            {
                ++checked;
                finest = std::min(finest, requested[tri]);
                ASSERT_LE(h, requested[tri] * (1 + 1e-12))
                    << "leaf " << a << " touching patch "
                    << surface.patches[surface.trianglePatch[tri]].name;
            }
        }
        EXPECT_GT(checked, 0);
        std::cout << "    " << name << ": " << checked << " (leaf, triangle) pairs, finest request "
                  << finest << "\n";
        ++nCases;
    }
    if (nCases == 0) GTEST_SKIP() << "shared cases absent";
}
