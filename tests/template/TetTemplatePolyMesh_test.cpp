// toPolyMesh: OpenFOAM's layout (upper-triangular internal faces, owner-to-neighbour
// normals, outward boundary normals, closed cells, one patch), OpenFOAM's checkMesh on
// the written mesh, and speed and memory on a few million tetrahedra (PM_TEMPLATE_BENCH=1).
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "TemplateTestTrees.hpp"
#include "TestScratch.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshIO.hpp"

using namespace pm;
using namespace pm::test;
namespace fs = std::filesystem;

namespace
{
Point cellCentre(const TetTemplate& t, label c)
{
    Point s = Point::Zero();
    for (const label p : t.tets[c])
    {
        s += t.points[p];
    }
    return s / 4.0;
}

Vector faceArea(const PolyMesh& m, label f)
{
    const auto v = m.face(f);
    return 0.5 * (m.points[v[1]] - m.points[v[0]]).cross(m.points[v[2]] - m.points[v[0]]);
}

void checkLayout(const TetTemplate& t, const PolyMesh& m)
{
    ASSERT_EQ(m.nCells(), t.nTets());
    ASSERT_EQ(m.patches.size(), 1u);
    EXPECT_EQ(m.patches[0].start, m.nInternalFaces());
    EXPECT_EQ(m.patches[0].size, m.nBoundaryFaces());
    EXPECT_EQ(2 * m.nInternalFaces() + m.nBoundaryFaces(), 4 * t.nTets());
    EXPECT_NO_THROW(checkPolyMeshConsistency(m, "tet template"));
    std::vector<Vector> closure(t.tets.size(), Vector::Zero());
    std::vector<int> nFaces(t.tets.size(), 0);
    for (label f = 0; f < m.nFaces(); ++f)
    {
        ASSERT_EQ(m.faceSize(f), 3);
        const label o = m.owner[f];
        const Vector a = faceArea(m, f);
        const auto v = m.face(f);
        const Point fc = (m.points[v[0]] + m.points[v[1]] + m.points[v[2]]) / 3.0;
        closure[o] += a;
        ++nFaces[o];
        if (f < m.nInternalFaces())
        {
            const label n = m.neighbour[f];
            ASSERT_LT(o, n);
            if (f > 0)
            {
                // Upper-triangular: by owner, then by neighbour.
                const bool ordered =
                    m.owner[f - 1] < o || (m.owner[f - 1] == o && m.neighbour[f - 1] < n);
                ASSERT_TRUE(ordered) << "face " << f << " out of upper-triangular order";
            }
            EXPECT_GT(a.dot(cellCentre(t, n) - cellCentre(t, o)), 0) << "face " << f;
            closure[n] -= a;
            ++nFaces[n];
        }
        else
        {
            EXPECT_GT(a.dot(fc - cellCentre(t, o)), 0) << "boundary face " << f << " points in";
        }
    }
    for (std::size_t c = 0; c < t.tets.size(); ++c)
    {
        EXPECT_EQ(nFaces[c], 4);
        EXPECT_LT(closure[c].norm(), 1e-12) << "cell " << c << " not closed";
    }
}

OctreeLeaves randomLeaves(unsigned seed, double keep)
{
    std::mt19937 rng(seed);
    return toOctreeLeaves(randomTree(rng, 1, 4, 0.35, keep), 4, 2.0, Point(-1, -1, -1));
}

void writeText(const fs::path& p, const std::string& text)
{
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
}

std::string foamHeader(const std::string& cls, const std::string& object)
{
    return "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class " + cls +
           ";\n    location \"system\";\n    object " + object + ";\n}\n";
}

// A case directory OpenFOAM's tools accept, with the mesh in constant/polyMesh.
void writeCase(const fs::path& dir, const PolyMesh& mesh)
{
    writeText(dir / "system/controlDict",
              foamHeader("dictionary", "controlDict") +
                  "application checkMesh;\nstartFrom startTime;\nstartTime 0;\nstopAt "
                  "endTime;\nendTime 1;\ndeltaT 1;\nwriteControl timeStep;\nwriteInterval "
                  "1;\n");
    writeText(dir / "system/fvSchemes",
              foamHeader("dictionary", "fvSchemes") +
                  "ddtSchemes { default steadyState; }\ngradSchemes { default Gauss linear; "
                  "}\ndivSchemes { default none; }\nlaplacianSchemes { default Gauss linear "
                  "corrected; }\ninterpolationSchemes { default linear; }\nsnGradSchemes { "
                  "default corrected; }\n");
    writeText(dir / "system/fvSolution", foamHeader("dictionary", "fvSolution"));
    writePolyMesh(mesh, dir / "constant/polyMesh");
}

// OpenFOAM's checkMesh output on a case, or empty if it is not installed.
std::string runFoamCheckMesh(const fs::path& dir)
{
    const fs::path log = dir / "checkMesh.log";
    const std::string cmd = "cd '" + dir.string() +
                            "' && WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh > '" +
                            log.string() + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    return "exit " + std::to_string(rc) + "\n" + ss.str();
}

fs::path tmpCase(const std::string& name)
{
    const fs::path d = pm::test::scratchPath("template_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}
} // namespace

TEST(TetTemplatePolyMesh, LayoutOnUniformAndRefined)
{
    setInfoQuiet(true);
    for (const double keep : {1.0, 0.8})
    {
        const OctreeLeaves leaves = randomLeaves(5, keep);
        const TetTemplate t = buildTetTemplate(leaves);
        const PolyMesh m = toPolyMesh(t, "walls");
        EXPECT_EQ(m.patches[0].name, "walls");
        checkLayout(t, m);
        EXPECT_EQ(m.nBoundaryFaces(), checkTemplate(leaves, t).nBoundaryTriangles);
        EXPECT_EQ(m.nBoundaryFaces(), t.nBoundaryTriangles());
    }
    const OctreeLeaves block = toOctreeLeaves(uniformBlock(2, 3, 2, 2), 2);
    const TetTemplate t = buildTetTemplate(block);
    checkLayout(t, toPolyMesh(t));
    setInfoQuiet(false);
}

TEST(TetTemplatePolyMesh, RejectsTriangleInThreeTets)
{
    TetTemplate t;
    t.points = {Point(0, 0, 0), Point(1, 0, 0),  Point(0, 1, 0),
                Point(0, 0, 1), Point(0, 0, -1), Point(1, 1, 1)};
    t.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}};
    setInfoQuiet(true);
    EXPECT_THROW(toPolyMesh(t), FatalError);
    setInfoQuiet(false);
}

TEST(TetTemplatePolyMesh, OpenFoamCheckMeshSaysMeshOk)
{
    if (!fs::exists("/usr/bin/checkMesh"))
    {
        GTEST_SKIP() << "OpenFOAM's /usr/bin/checkMesh is not installed";
    }
    // The whole cube with random refinement (a manifold boundary), and a random kept
    // subset (a boundary with edges and points shared by several parts).
    for (const double keep : {1.0, 0.8})
    {
        setInfoQuiet(true);
        const OctreeLeaves leaves = randomLeaves(11, keep);
        const TetTemplate t = buildTetTemplate(leaves);
        const PolyMesh mesh = toPolyMesh(t);
        setInfoQuiet(false);
        const fs::path dir = tmpCase("checkMesh");
        writeCase(dir, mesh);
        const std::string out = runFoamCheckMesh(dir);
        EXPECT_NE(out.find("Mesh OK"), std::string::npos) << "keep " << keep << '\n' << out;
        EXPECT_NE(out.find("cells:            " + std::to_string(t.nTets())), std::string::npos)
            << out;
        fs::remove_all(dir);
    }
}

// Figures for the report: PM_TEMPLATE_BENCH=1 [PM_TEMPLATE_BENCH_THREADS=1]
// [PM_TEMPLATE_BENCH_LEVEL=6] test_template --gtest_filter=*Bench*
TEST(TetTemplatePolyMesh, Bench)
{
    if (!std::getenv("PM_TEMPLATE_BENCH"))
    {
        GTEST_SKIP() << "set PM_TEMPLATE_BENCH=1 to run";
    }
    const int base = std::getenv("PM_TEMPLATE_BENCH_LEVEL")
                         ? std::atoi(std::getenv("PM_TEMPLATE_BENCH_LEVEL"))
                         : 6;
    // Level-base leaves in a ball, the inner ball one level finer (two levels: balanced).
    const int n = 1 << base;
    std::vector<TestLeaf> tree;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
            {
                const Point c = (Point(i, j, k) + Point::Constant(0.5)) / n - Point::Constant(0.5);
                if (c.norm() > 0.48)
                {
                    continue;
                }
                const TestLeaf l{base, std::uint32_t(i), std::uint32_t(j), std::uint32_t(k)};
                if (c.norm() < 0.3)
                {
                    for (const auto& ch : refine(l))
                    {
                        tree.push_back(ch);
                    }
                }
                else
                {
                    tree.push_back(l);
                }
            }
    const OctreeLeaves leaves = toOctreeLeaves(tree, base + 1);
    // One thread count per process, so the peak memory growth is this run's.
    const int threads = std::getenv("PM_TEMPLATE_BENCH_THREADS")
                            ? std::atoi(std::getenv("PM_TEMPLATE_BENCH_THREADS"))
                            : 2;
    {
        tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
        const std::int64_t before = peakMemoryBytes();
        auto cpu = [] { return double(std::clock()) / CLOCKS_PER_SEC; };
        double c0 = cpu();
        Timer timer;
        TetTemplate t = buildTetTemplate(leaves);
        const double tBuild = timer.seconds();
        const double cBuild = cpu() - c0;
        const std::int64_t afterBuild = peakMemoryBytes();
        timer.reset();
        const TetTemplateQuality q = tetTemplateQuality(t);
        const double tQuality = timer.seconds();
        timer.reset();
        c0 = cpu();
        const PolyMesh m = toPolyMesh(t);
        const double tMesh = timer.seconds();
        const double cMesh = cpu() - c0;
        const std::int64_t afterMesh = peakMemoryBytes();
        printTetTemplateQuality(t, q, std::cout);
        std::cout << "BENCH threads " << threads << " leaves " << leaves.size() << " tets "
                  << t.nTets() << " points " << t.nPoints() << "\n  build " << tBuild << " s ("
                  << t.nTets() / tBuild / 1e6 << " M tets/s; cpu " << cBuild << " s), peak growth "
                  << double(afterBuild - before) / t.nTets() << " B/tet\n  quality " << tQuality
                  << " s\n  toPolyMesh " << tMesh << " s (" << t.nTets() / tMesh / 1e6
                  << " M tets/s; cpu " << cMesh << " s), peak growth "
                  << double(afterMesh - before) / t.nTets() << " B/tet (faces " << m.nFaces()
                  << ")\n  peak memory " << formatBytes(peakMemoryBytes()) << '\n';
    }
}
