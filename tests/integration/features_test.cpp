// Feature capture through the whole chain (polyMesher): on the shared cut cube
// (/work/shared/cases/cutCubeOctree/geom1.stl) and on a generated box with two
// cylindrical through-holes, every sharp edge of the surface (dihedral above 45 degrees)
// must be followed by boundary mesh edges lying on it, the boundary must stay on the
// surface (fidelity below 5 % of the local size), OpenFOAM's checkMesh must say
// "Mesh OK", and the mesh must be the same bytes with 1 and 2 threads.
#include <gtest/gtest.h>

#include "../fitting/CurveCoverage.hpp"
#include "TestScratch.hpp"

#include "IntegrationHelpers.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include "fitting/FeatureChains.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/Projection.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "surface/FeatureEdges.hpp"
#include "surface/SurfaceIO.hpp"

namespace fs = std::filesystem;
using namespace pm::itest;
using namespace pm;
using pm::test::uncoveredOnCurve;

namespace
{
const fs::path binDir = PM_BIN_DIR;
const fs::path sharedDir = PM_SHARED_DIR;

fs::path scratchDir(const std::string& name)
{
    const fs::path to = pm::test::scratchPath("features_" + name);
    fs::remove_all(to);
    fs::create_directories(to / "system");
    return to;
}

struct CurveCoverage
{
    int nConvex = 0, nConcave = 0;
    int uncoveredConvex = 0, uncoveredConcave = 0;
    int nCurved = 0, uncoveredCurved = 0; // curves that are not straight (hole rims)
    int nCurvesMissed = 0;
};

// Every sharp curve of the surface sampled on the mesh, tolerance relTol of the mean
// boundary edge length.
CurveCoverage coverage(const fs::path& caseDir, const fs::path& surfaceFile, double relTol)
{
    const PolyMesh m = readPolyMesh(caseDir / "constant" / "polyMesh");
    const MeshAddressing addr(m);
    const double meanSize = pm::test::meanBoundarySize(m, addr);
    const TriSurface s = readSurface(surfaceFile);
    FeatureEdgeOptions fo;
    fo.featureAngle = 45.0;
    fo.patchBorders = false; // the sharp edges only
    const FeatureCurves fc = featureCurves(s, findFeatureEdges(s, fo).chains);
    CurveCoverage cc;
    for (const FeatureCurve& c : fc.curves)
    {
        const int u = uncoveredOnCurve(m, addr, c, relTol * meanSize);
        (c.concave ? cc.nConcave : cc.nConvex) += 1;
        (c.concave ? cc.uncoveredConcave : cc.uncoveredConvex) += u;
        cc.nCurvesMissed += u > 0;
        if (c.length() > 1.01 * (c.points.back() - c.points.front()).norm())
        {
            ++cc.nCurved;
            cc.uncoveredCurved += u;
        }
        if (u > 0)
            std::cout << "    " << (c.concave ? "concave" : "convex") << " curve from "
                      << c.points.front().transpose() << " to " << c.points.back().transpose()
                      << ": " << u << " of 39 samples not on mesh edges\n";
    }
    return cc;
}

struct Meshed
{
    fs::path caseDir;
    std::string log;
    int status = -1;
    double fidelityMax = -1.0;
};

Meshed runPolyMesher(const fs::path& caseDir, int nThreads)
{
    Meshed r;
    r.caseDir = caseDir;
    const CommandResult c = run((binDir / "polyMesher").string() + " -case " + caseDir.string() +
                                " -threads " + std::to_string(nThreads));
    r.status = c.status;
    r.log = c.output;
    r.fidelityMax = figure(c.output, "fidelity: .*distance to the surface / local size: max "
                                     "([0-9.eE+-]+)");
    return r;
}

void expectOpenFoamMeshOk(const fs::path& caseDir)
{
    if (!fs::exists("/usr/bin/checkMesh")) return; // judged by the figures above only
    const CommandResult check =
        run("WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh -case " + caseDir.string());
    EXPECT_NE(check.output.find("Mesh OK."), std::string::npos) << check.output;
    std::cout << "    checkMesh: non-orthogonality max "
              << figure(check.output, "Mesh non-orthogonality Max: ([0-9.eE+-]+)")
              << ", skewness max " << figure(check.output, "Max skewness = ([0-9.eE+-]+)") << '\n';
}

// The cut cube meshed once with 1 and once with 2 threads (shared by the tests below).
const std::pair<Meshed, Meshed>& cutCube()
{
    static const std::pair<Meshed, Meshed> result = []
    {
        std::pair<Meshed, Meshed> r;
        const fs::path from = sharedDir / "cases" / "cutCubeOctree";
        for (int t : {1, 2})
        {
            const fs::path to = scratchDir("cutCube" + std::to_string(t));
            fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
            for (const auto& e : fs::recursive_directory_iterator(to))
                fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add);
            (t == 1 ? r.first : r.second) = runPolyMesher(to, t);
        }
        return r;
    }();
    return result;
}

bool haveCutCube()
{
    return fs::exists(sharedDir / "cases" / "cutCubeOctree" / "geom1.stl");
}

// A box [-2,2] x [-1,1] x [-0.5,0.5] with two vertical cylindrical through-holes of
// radius r at x = -1 and x = 1, as ASCII STL with outward normals. Each unit cell
// [-1,1]^2 (shifted) is triangulated between its square and its circle along rays at
// nAround angles (a multiple of 8, so the square's corners are on rays).
std::string boxWithHolesStl(double r, int nAround)
{
    std::ostringstream out;
    out.precision(12);
    out << "solid boxWithHoles\n";
    auto tri = [&](const Point& a, const Point& b, const Point& c)
    {
        const Vector n = (b - a).cross(c - a).normalized();
        out << "facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n outer loop\n";
        for (const Point* p : {&a, &b, &c})
            out << "  vertex " << p->x() << ' ' << p->y() << ' ' << p->z() << '\n';
        out << " endloop\nendfacet\n";
    };
    // Outward for the solid between the square and the circle: the top (z = h) faces +z.
    auto quad = [&](const Point& a, const Point& b, const Point& c, const Point& d)
    {
        tri(a, b, c);
        tri(a, c, d);
    };
    const double h = 0.5;
    const int nRadial = 3;
    for (double cx : {-1.0, 1.0})
    {
        for (int i = 0; i < nAround; ++i)
        {
            auto squareAt = [&](int k)
            {
                const double t = 2.0 * M_PI * k / nAround;
                const double c = std::cos(t), s = std::sin(t);
                const double m = std::max(std::abs(c), std::abs(s));
                return std::array<double, 2>{cx + c / m, s / m};
            };
            auto circleAt = [&](int k)
            {
                const double t = 2.0 * M_PI * k / nAround;
                return std::array<double, 2>{cx + r * std::cos(t), r * std::sin(t)};
            };
            auto ring = [&](int k, int j) // j = 0 on the circle .. nRadial on the square
            {
                const auto a = circleAt(k), b = squareAt(k);
                const double w = double(j) / nRadial;
                return std::array<double, 2>{a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])};
            };
            auto at = [](const std::array<double, 2>& p, double z) { return Point(p[0], p[1], z); };
            for (int j = 0; j < nRadial; ++j)
            {
                // Counter-clockwise seen from +z: circle k, circle k+1 outward.
                quad(at(ring(i, j), h), at(ring(i, j + 1), h), at(ring(i + 1, j + 1), h),
                     at(ring(i + 1, j), h));
                quad(at(ring(i, j), -h), at(ring(i + 1, j), -h), at(ring(i + 1, j + 1), -h),
                     at(ring(i, j + 1), -h));
            }
            // The hole's wall faces the hole's axis.
            quad(at(circleAt(i), -h), at(circleAt(i), h), at(circleAt(i + 1), h),
                 at(circleAt(i + 1), -h));
            // The outer sides, except the shared side x = 0 between the two cells.
            const auto s0 = squareAt(i), s1 = squareAt(i + 1);
            const bool shared = std::abs(s0[0]) < 1e-12 && std::abs(s1[0]) < 1e-12;
            if (!shared) quad(at(s0, -h), at(s1, -h), at(s1, h), at(s0, h));
        }
    }
    out << "endsolid boxWithHoles\n";
    return out.str();
}
} // namespace

TEST(FeatureCaptureWorkflow, CutCubeIsValidOnTheSurfaceAndThreadIndependent)
{
    if (!haveCutCube()) GTEST_SKIP() << "no " << (sharedDir / "cases" / "cutCubeOctree");
    const auto& [one, two] = cutCube();
    ASSERT_EQ(one.status, 0) << one.log;
    ASSERT_EQ(two.status, 0) << two.log;
    EXPECT_EQ(polyMeshBytes(one.caseDir), polyMeshBytes(two.caseDir))
        << "the mesh differs between 1 and 2 threads";
    EXPECT_GE(one.fidelityMax, 0.0) << "no fidelity line in the log";
    std::cout << "    cut cube fidelity max " << one.fidelityMax << '\n';
    // Issue 6's bar (before the chains were followed it was 0.21, with 96 points above
    // 0.05 along the concave edges).
    EXPECT_LT(one.fidelityMax, 0.05);
    expectOpenFoamMeshOk(one.caseDir);
}

// What is met today: all 21 curves have chains, the 8 box corners and the node (0 0 0) are mesh
// points, and at most 3 of the 702 samples along the convex curves are off mesh edges (0
// measured; 10 before the boundary faces that wrap round a convex curve were split along the
// chain, 18 before the reflex nodes were opened, 34 before the points still held back moved
// one at a time at the end of the capture, 61 before the chain points slid along their curves).
// The gaps were next to the node (0 0 1), next to the box corner (-1 -1 1) and on two curves of
// the box's x = 1 face, each where the chain went round a face that wraps round the edge.
TEST(FeatureCaptureWorkflow, CutCubeConvexEdgesAreMostlyFollowedByMeshEdges)
{
    if (!haveCutCube()) GTEST_SKIP() << "no " << (sharedDir / "cases" / "cutCubeOctree");
    const Meshed& one = cutCube().first;
    ASSERT_EQ(one.status, 0) << one.log;
    EXPECT_NE(one.log.find("14 nodes and 21 curves found on the mesh"), std::string::npos)
        << one.log;
    const CurveCoverage cc =
        coverage(one.caseDir, sharedDir / "cases" / "cutCubeOctree" / "geom1.stl", 1e-3);
    EXPECT_EQ(cc.nConvex, 18);
    EXPECT_EQ(cc.nConcave, 3);
    EXPECT_LE(cc.uncoveredConvex, 3);
    // Of the three nodes where a concave curve meets convex ones, (1 0 0) and (0 -1 0).
    EXPECT_NE(one.log.find("3 nodes where a region is reflex had one face of it, 2 of them given "
                           "a second"),
              std::string::npos)
        << one.log;
    std::cout << "    cut cube: " << cc.nConvex << " convex curves, " << cc.nConcave
              << " concave; uncovered samples " << cc.uncoveredConvex << " convex, "
              << cc.uncoveredConcave << " concave (of 39 per curve)\n";
}

// The concave edges: with the template's cells in the solid's corner peeled
// (workflow/ConcaveCornerPeel) and the reflex nodes at their far ends opened, at most one
// in twenty of their samples is off mesh edges (0 of 117 missed since the chain points out of
// order along a concave curve are merged; 3 before, on the curve from (0 0 0) to (1 0 0);
// 4 before the faces wrapped round convex curves were split, 11 before the reflex nodes were
// opened, 20 before the held-back points moved one at a time, 91 before that peel, and 28 with
// the small-face turn priced along concave curves too).
TEST(FeatureCaptureWorkflow, CutCubeConcaveEdgesAreMostlyFollowedByMeshEdges)
{
    if (!haveCutCube()) GTEST_SKIP() << "no " << (sharedDir / "cases" / "cutCubeOctree");
    const Meshed& one = cutCube().first;
    ASSERT_EQ(one.status, 0) << one.log;
    const CurveCoverage cc =
        coverage(one.caseDir, sharedDir / "cases" / "cutCubeOctree" / "geom1.stl", 1e-3);
    EXPECT_EQ(cc.nConcave, 3);
    EXPECT_LE(cc.uncoveredConcave, 0.05 * 39 * cc.nConcave);
}

// Issue 6's bar: every sharp edge of the cut cube followed by mesh edges, its 18 convex and
// 3 concave curves, every one of their samples. Met since the two chain points at (0 0 0) that
// zigzagged across the concave curve to (1 0 0) are merged (mergeCrowdedConcavePoints): the
// corner cell round their edge spanned more than half a turn round the curve and turned inside
// out when both reached it, so SafeMove held them 0.001 off it (3 samples missed).
TEST(FeatureCaptureWorkflow, CutCubeEveryEdgeIsFollowedByMeshEdges)
{
    if (!haveCutCube()) GTEST_SKIP() << "no " << (sharedDir / "cases" / "cutCubeOctree");
    const Meshed& one = cutCube().first;
    ASSERT_EQ(one.status, 0) << one.log;
    const CurveCoverage cc =
        coverage(one.caseDir, sharedDir / "cases" / "cutCubeOctree" / "geom1.stl", 1e-3);
    EXPECT_EQ(cc.nConvex, 18);
    EXPECT_EQ(cc.nConcave, 3);
    EXPECT_EQ(cc.uncoveredConvex, 0);
    EXPECT_EQ(cc.uncoveredConcave, 0);
    EXPECT_NE(one.log.find("1 pairs of chain points out of order along a concave curve merged"),
              std::string::npos)
        << one.log;
}

namespace
{
// The box with holes meshed once (shared by the tests below).
const Meshed& boxWithHoles()
{
    static const Meshed result = []
    {
        const fs::path c = scratchDir("boxWithHoles");
        std::ofstream(c / "holes.stl") << boxWithHolesStl(0.4, 32);
        std::ofstream(c / "system" / "meshDict")
            << "FoamFile\n{\n    version 2.0;\n    format ascii;\n"
               "    class dictionary;\n    object meshDict;\n}\n"
               "surfaceFile \"holes.stl\";\nmaxCellSize 0.1;\n";
        return runPolyMesher(c, 2);
    }();
    return result;
}
} // namespace

TEST(FeatureCaptureWorkflow, BoxWithHolesSurfaceHasTheExpectedCurves)
{
    const fs::path c = scratchDir("boxWithHolesSurface");
    std::ofstream(c / "holes.stl") << boxWithHolesStl(0.4, 32);
    const TriSurface s = readSurface(c / "holes.stl");
    FeatureEdgeOptions fo;
    fo.patchBorders = false;
    const FeatureCurves fc = featureCurves(s, findFeatureEdges(s, fo).chains);
    // 12 box edges between 8 corners; 4 rims (top and bottom of 2 holes), 3 pieces each.
    EXPECT_EQ(fc.curves.size(), 12u + 4u * 3u);
    EXPECT_EQ(fc.nodes.size(), 8u + 4u * 3u);
    EXPECT_EQ(fc.nConcave, 0);
}

TEST(FeatureCaptureWorkflow, BoxWithHolesRimsAreFollowedAndTheBoxEdgesMostly)
{
    const Meshed& m = boxWithHoles();
    ASSERT_EQ(m.status, 0) << m.log;
    EXPECT_GE(m.fidelityMax, 0.0) << "no fidelity line in the log";
    EXPECT_LT(m.fidelityMax, 0.05);
    const CurveCoverage cc = coverage(m.caseDir, m.caseDir / "holes.stl", 1e-3);
    EXPECT_EQ(cc.nCurved, 12);
    EXPECT_EQ(cc.uncoveredCurved, 0);
    EXPECT_LT(cc.uncoveredConvex - cc.uncoveredCurved, 0.1 * 39 * 12);
    std::cout << "    box with holes: uncovered samples " << cc.uncoveredCurved << " on the rims, "
              << cc.uncoveredConvex - cc.uncoveredCurved << " on the box edges (of 39 per curve)\n";
    expectOpenFoamMeshOk(m.caseDir);
}

// Issue 6's bar on the box with holes: every box edge and rim followed, every corner
// a mesh point (the box edges' last cells next to the corners were missed until the
// chain points slid along their curves before each step's quality bound).
TEST(FeatureCaptureWorkflow, BoxWithHolesEveryEdgeIsFollowedByMeshEdges)
{
    const Meshed& m = boxWithHoles();
    ASSERT_EQ(m.status, 0) << m.log;
    const CurveCoverage cc = coverage(m.caseDir, m.caseDir / "holes.stl", 1e-3);
    EXPECT_EQ(cc.nConvex, 24);
    EXPECT_EQ(cc.uncoveredConvex, 0);
    EXPECT_NE(m.log.find("20 nodes and 24 curves found on the mesh"), std::string::npos) << m.log;
    EXPECT_NE(m.log.find(", 0 gave up"), std::string::npos) << m.log;
}

namespace
{
// Calls tri(a, b, c) for each triangle of the axis-aligned box between lo and hi, each side
// n x n quads, corners counter-clockwise seen from outside.
template <class Tri>
void forEachBoxTriangle(std::array<double, 3> lo, std::array<double, 3> hi, int n, Tri tri)
{
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side)
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j)
                {
                    // (u, v) in the side's plane, w = side.
                    auto at = [&](int a, int b)
                    {
                        std::array<double, 3> p{};
                        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                        p[axis] = side ? hi[axis] : lo[axis];
                        p[u] = lo[u] + (hi[u] - lo[u]) * a / n;
                        p[v] = lo[v] + (hi[v] - lo[v]) * b / n;
                        return p;
                    };
                    const auto p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1),
                               p01 = at(i, j + 1);
                    if (side == 1)
                    {
                        tri(p00, p10, p11);
                        tri(p00, p11, p01);
                    }
                    else
                    {
                        tri(p00, p11, p10);
                        tri(p00, p01, p11);
                    }
                }
}

// The box between lo and hi as an ASCII STL solid named name.
std::string blockStl(const std::string& name, std::array<double, 3> lo, std::array<double, 3> hi,
                     int n)
{
    std::ostringstream out;
    out.precision(12);
    out << "solid " << name << '\n';
    forEachBoxTriangle(lo, hi, n,
                       [&](const auto&... corners)
                       {
                           out << "  facet normal 0 0 0\n    outer loop\n";
                           for (const auto& p : {corners...})
                               out << "      vertex " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
                           out << "    endloop\n  endfacet\n";
                       });
    out << "endsolid " << name << '\n';
    return out.str();
}

// A unit box turned by degrees about the vertical axis through its centre and moved by
// offset (off the octree's planes), each side n x n quads, as an ASCII STL; with jitter > 0
// every triangle has its own three corners, each moved by up to jitter per coordinate (a CAD
// export that writes its faces apart: no vertex is shared, every edge is open).
std::string boxStl(int n, double jitter, double offset = 0.0123, double degrees = 0.0)
{
    const double turn = degrees * M_PI / 180.0, c = std::cos(turn), s = std::sin(turn);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-jitter, jitter);
    std::ostringstream out;
    out.precision(12);
    out << "solid box\n";
    auto corner = [&](std::array<double, 3> p)
    {
        const double x = p[0] - 0.5, y = p[1] - 0.5;
        p[0] = 0.5 + c * x - s * y;
        p[1] = 0.5 + s * x + c * y;
        for (double& x : p) x += offset + (jitter > 0.0 ? u(rng) : 0.0);
        out << "      vertex " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    };
    auto tri = [&](const std::array<double, 3>& a, const std::array<double, 3>& b,
                   const std::array<double, 3>& c)
    {
        out << "  facet normal 0 0 0\n    outer loop\n";
        corner(a);
        corner(b);
        corner(c);
        out << "    endloop\n  endfacet\n";
    };
    forEachBoxTriangle({0, 0, 0}, {1, 1, 1}, n, tri);
    out << "endsolid box\n";
    return out.str();
}
} // namespace

// A box exported face by face (no shared vertex, corners a rounding apart): the seams are
// welded before meshing, so it is meshed as the same box exported whole is: the same twelve
// curves and eight nodes, and about as many samples of its edges on mesh edges (without the
// welding: 151 curves, 256 nodes, 226 points given up).
TEST(FeatureCaptureWorkflow, UnweldedBoxIsWeldedAndMeshedAsTheWholeOne)
{
    auto mesh = [](const std::string& name, double jitter)
    {
        const fs::path c = scratchDir(name);
        std::ofstream(c / "box.stl") << boxStl(5, jitter);
        std::ofstream(c / "system" / "meshDict")
            << "FoamFile\n{\n    version 2.0;\n    format ascii;\n"
               "    class dictionary;\n    object meshDict;\n}\n"
               "surfaceFile \"box.stl\";\nmaxCellSize 0.1;\n";
        return runPolyMesher(c, 2);
    };
    const Meshed whole = mesh("wholeBox", 0.0), apart = mesh("unweldedBox", 1e-6);
    ASSERT_EQ(whole.status, 0) << whole.log;
    ASSERT_EQ(apart.status, 0) << apart.log;
    EXPECT_NE(apart.log.find("open edges 900 -> 0"), std::string::npos) << apart.log;
    for (const Meshed* m : {&whole, &apart})
        EXPECT_NE(m->log.find("feature chains: 12 curves (0 concave), 8 nodes; 8 nodes and 12 "
                              "curves found on the mesh"),
                  std::string::npos)
            << m->log;
    EXPECT_LT(apart.fidelityMax, 0.05);
    const fs::path judge = whole.caseDir / "box.stl";
    const CurveCoverage cw = coverage(whole.caseDir, judge, 1e-3);
    const CurveCoverage ca = coverage(apart.caseDir, judge, 1e-3);
    EXPECT_EQ(ca.nConvex, 12);
    EXPECT_LE(ca.uncoveredConvex, cw.uncoveredConvex + 39);
    std::cout << "    box: uncovered samples " << cw.uncoveredConvex << " whole, "
              << ca.uncoveredConvex << " welded (of 39 per curve)\n";
    expectOpenFoamMeshOk(apart.caseDir);
}

// A tower standing on a block, face to face (a CAD assembly of two touching solids, meshed
// inside their union): the tower's bottom edges are convex for the tower alone, as its own
// triangles say, but concave for the union. Faces wrapped round them are not split there
// (each split cell would be reflex: the quality guard moved a point back off the surface,
// 0.18 of the local size; on the machined part with a block on it 22 points), the detours
// are left and counted.
TEST(FeatureCaptureWorkflow, TowerOnABlockIsNotSplitAlongTheirContact)
{
    const fs::path c = scratchDir("towerOnBlock");
    std::ofstream(c / "parts.stl") << blockStl("block", {0, 0, 0}, {1, 1, 0.5}, 4)
                                   << blockStl("tower", {0.23, 0.27, 0.5}, {0.61, 0.58, 0.9}, 3);
    std::ofstream(c / "system" / "meshDict") << "FoamFile\n{\n    version 2.0;\n    format ascii;\n"
                                                "    class dictionary;\n    object meshDict;\n}\n"
                                                "surfaceFile \"parts.stl\";\nmaxCellSize 0.1;\n";
    const Meshed m = runPolyMesher(c, 2);
    ASSERT_EQ(m.status, 0) << m.log;
    EXPECT_NE(m.log.find("24 curves (0 concave), 16 nodes"), std::string::npos) << m.log;
    EXPECT_NE(m.log.find("chain detours round a face along concave curves left"), std::string::npos)
        << m.log;
    EXPECT_LT(m.fidelityMax, 0.05) << m.log;
    expectOpenFoamMeshOk(m.caseDir);
}

// Issue 6 on a box whose edges lie off the octree's planes (moved, and turned about the
// vertical): boundary faces of the dual then wrap round its edges, two of their corners near
// the edge with no face edge between them, and the chain went round such a face; snapping
// its points folded the face (on the moved box 9 points gave up and 27 of 468 samples were
// off mesh edges). Those faces are split along their chords: every edge followed, nothing
// gives up, the same bytes with one and two threads.
TEST(FeatureCaptureWorkflow, BoxOffTheOctreePlanesHasEveryEdgeFollowed)
{
    for (const double degrees : {0.0, 17.0})
    {
        const std::string name = "offPlaneBox" + std::to_string(int(degrees));
        auto mesh = [&](const std::string& tag, int nThreads)
        {
            const fs::path c = scratchDir(name + tag);
            std::ofstream(c / "box.stl") << boxStl(5, 0.0, 0.0123, degrees);
            std::ofstream(c / "system" / "meshDict")
                << "FoamFile\n{\n    version 2.0;\n    format ascii;\n"
                   "    class dictionary;\n    object meshDict;\n}\n"
                   "surfaceFile \"box.stl\";\nmaxCellSize 0.1;\n";
            return runPolyMesher(c, nThreads);
        };
        const Meshed m = mesh("", 2), serial = mesh("serial", 1);
        ASSERT_EQ(m.status, 0) << m.log;
        ASSERT_EQ(serial.status, 0) << serial.log;
        EXPECT_NE(m.log.find("8 nodes and 12 curves found on the mesh"), std::string::npos)
            << m.log;
        EXPECT_NE(m.log.find(", 0 gave up"), std::string::npos) << m.log;
        EXPECT_NE(m.log.find("boundary faces wrapped round a convex curve split"),
                  std::string::npos)
            << m.log;
        EXPECT_LT(m.fidelityMax, 0.05);
        const CurveCoverage cc = coverage(m.caseDir, m.caseDir / "box.stl", 1e-3);
        EXPECT_EQ(cc.nConvex, 12);
        EXPECT_EQ(cc.uncoveredConvex, 0) << degrees << " degrees";
        EXPECT_EQ(polyMeshBytes(m.caseDir), polyMeshBytes(serial.caseDir));
        expectOpenFoamMeshOk(m.caseDir);
    }
}
