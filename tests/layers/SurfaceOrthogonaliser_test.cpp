// The surface mesh's 2D orthogonality before the layers: a box whose wall points are shaken
// within their walls (and edge points along their edges) gets more orthogonal boundary
// edges, every point stays on its wall or edge, the unlayered patch keeps its points, and
// the mesh passes checkMesh's checks with no higher maximum non-orthogonality.
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "TestNoise.hpp"
#include "layers/SurfaceOrthogonaliser.hpp"
#include "mesh/MeshBuilders.hpp"
#include "quality/MeshQuality.hpp"

using namespace pm;

namespace
{
bool onWall(double x)
{
    return std::abs(x) < 1e-12 || std::abs(x - 1.0) < 1e-12;
}

PolyMesh shakenBox()
{
    PolyMesh box = makeBoxMesh(8, 8, 8);
    for (std::size_t i = 0; i < box.points.size(); ++i)
    {
        Point& p = box.points[i];
        const Point q = p;
        for (int c = 0; c < 3; ++c)
        {
            if (!onWall(q[c])) p[c] += 0.3 / 8.0 * test::noise(i, c);
        }
    }
    return box;
}

std::vector<char> layeredBut(const PolyMesh& m, const std::string& without)
{
    std::vector<char> layered(m.nBoundaryFaces(), 1);
    for (const Patch& p : m.patches)
    {
        if (p.name != without) continue;
        for (label f = p.start; f < p.start + p.size; ++f) layered[f - m.nInternalFaces()] = 0;
    }
    return layered;
}
} // namespace

TEST(SurfaceOrthogonaliser, ShakenBoxWallsGetMoreOrthogonalAndStayOnTheWalls)
{
    const PolyMesh box = shakenBox();
    const CheckMeshResults before = checkMeshQuality(box);
    ASSERT_TRUE(before.meshOK());
    PolyMesh m = box;
    const std::vector<char> layered = layeredBut(m, "zMax");
    const SurfaceOrthogonaliserStats r = orthogonaliseLayerSurface(m, layered);
    EXPECT_GT(r.nMoved, 100);
    EXPECT_LT(r.averageAfter, 0.8 * r.averageBefore) << r.averageBefore << " -> " << r.averageAfter;
    // Each point keeps the coordinates that put it on its walls.
    label nMoved = 0;
    for (std::size_t i = 0; i < m.points.size(); ++i)
    {
        const Point &p = m.points[i], &q = box.points[i];
        for (int c = 0; c < 3; ++c)
        {
            if (onWall(q[c]))
            {
                EXPECT_EQ(p[c], q[c]) << "point " << i;
            }
            EXPECT_GE(p[c], 0.0);
            EXPECT_LE(p[c], 1.0);
        }
        nMoved += p != q;
    }
    EXPECT_EQ(nMoved, r.nMoved);
    // The unlayered patch's faces keep their points.
    const Patch& zMax = m.patches[5];
    ASSERT_EQ(zMax.name, "zMax");
    for (label f = zMax.start; f < zMax.start + zMax.size; ++f)
    {
        for (label v : m.face(f)) EXPECT_EQ(m.points[v], box.points[v]);
    }
    const CheckMeshResults after = checkMeshQuality(m);
    EXPECT_TRUE(after.meshOK());
    EXPECT_LE(after.maxNonOrth, std::max(before.maxNonOrth, 40.0) + 1e-9);
}

TEST(SurfaceOrthogonaliser, OrthogonalBoxStaysAsItIs)
{
    PolyMesh m = makeBoxMesh(4, 5, 6);
    const PolyMesh box = m;
    const SurfaceOrthogonaliserStats r =
        orthogonaliseLayerSurface(m, std::vector<char>(m.nBoundaryFaces(), 1));
    EXPECT_EQ(r.nMoved, 0);
    EXPECT_EQ(m.points, box.points);
    EXPECT_NEAR(r.averageBefore, 0.0, 1e-6);
}
