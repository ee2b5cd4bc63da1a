// Octree: sizes per patch and per object, 2:1 balance by brute force, sealing of
// holes smaller than the leaves, region choice (orientation, locationInMesh),
// automatic refinement, and the same leaves for 1 and 2 threads.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "octree/Octree.hpp"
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
    EXPECT_THROW(t.build(), FatalError);
}

TEST(Octree, ExternalFlowKeepsTheRegionBetweenBodyAndFarField)
{
    Quiet q;
    TriSurface surf = makeBox(Point(-2, -2, -2), Point(2, 2, 2), 2, "farField");
    TriSurface body = makeSphere(Point(0, 0, 0), 0.7, 3, "body");
    flipAll(body); // normals out of the fluid, into the body
    appendSurface(surf, body);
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
        ASSERT_GT(c.norm(), 0.7) << "inside leaf in the body";
        ASSERT_LT(c.cwiseAbs().maxCoeff(), 2.0) << "inside leaf beyond the far field";
    }
    EXPECT_GT(nInside, 100);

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
    const auto dir = std::filesystem::temp_directory_path() / "pm_octree_edges";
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
    const auto file = std::filesystem::temp_directory_path() / "pm_octree_leaves.vtk";
    writeOctreeVTK(t.keptLeaves(), file);
    std::ifstream is(file);
    std::string line;
    std::getline(is, line);
    EXPECT_EQ(line, "# vtk DataFile Version 3.0");
    std::filesystem::remove(file);
}
