// The tet template on octrees made here (uniform, one refined leaf, random balanced
// trees with kept subsets): counts known on paper, exact positivity, conformity, volume
// and boundary area against the leaves, every local template case enumerated, the same
// output for 1 and 2 threads, and bad input rejected.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "TemplateTestTrees.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"

using namespace pm;
using namespace pm::test;

namespace
{
TetTemplate build(const OctreeLeaves& leaves)
{
    setInfoQuiet(true);
    TetTemplate t = buildTetTemplate(leaves);
    setInfoQuiet(false);
    return t;
}

// The local case of each face of each kept leaf, found by brute force from the leaves:
// (kind, face, pattern): kind 0 = same-size neighbour (upper faces only, where the
// octahedron is made), 1 = fan (no kept neighbour or finer ones), 2 = coarser
// neighbour; pattern = which of the 4 face edges carry a midpoint vertex, or for kind 2
// which corner is the coarse face centre.
using Case = std::tuple<int, int, int>;

std::set<Case> localCases(const OctreeLeaves& leaves)
{
    int D = 0;
    for (const auto& l : leaves.leaves)
    {
        D = std::max<int>(D, l.level);
    }
    const std::int64_t N = std::int64_t(1) << D;
    std::vector<int> level(std::size_t(N * N * N), -1);
    std::set<std::array<std::int64_t, 3>> corners; // in half finest units
    for (const auto& l : leaves.leaves)
    {
        const std::int64_t w = std::int64_t(1) << (D - l.level);
        for (std::int64_t z = 0; z < w; ++z)
            for (std::int64_t y = 0; y < w; ++y)
                for (std::int64_t x = 0; x < w; ++x)
                    level[((l.k * w + z) * N + l.j * w + y) * N + l.i * w + x] = l.level;
        for (int c = 0; c < 8; ++c)
        {
            corners.insert({2 * w * (l.i + (c & 1)), 2 * w * (l.j + ((c >> 1) & 1)),
                            2 * w * (l.k + ((c >> 2) & 1))});
        }
    }
    std::set<Case> cases;
    for (const auto& l : leaves.leaves)
    {
        const std::int64_t w = std::int64_t(1) << (D - l.level);
        const std::int64_t X[3] = {l.i * w, l.j * w, l.k * w};
        const std::uint32_t ijk[3] = {l.i, l.j, l.k};
        for (int f = 0; f < 6; ++f)
        {
            const int a = f / 2, s = f & 1, u = (a + 1) % 3, v = (a + 2) % 3;
            std::int64_t c[3] = {X[0], X[1], X[2]};
            c[a] = s ? X[a] + w : X[a] - 1;
            int across = -1;
            if (c[a] >= 0 && c[a] < N)
            {
                across = level[(c[2] * N + c[1]) * N + c[0]];
            }
            int kind = 1;
            if (across == l.level)
            {
                kind = 0;
            }
            else if (across >= 0 && across < l.level)
            {
                kind = 2;
            }
            if (kind == 0 && !s)
            {
                continue;
            }
            int pattern = 0;
            if (kind == 2)
            {
                pattern = (ijk[u] & 1) + 2 * (ijk[v] & 1);
            }
            else
            {
                for (int e = 0; e < 4; ++e)
                {
                    std::array<std::int64_t, 3> m;
                    m[a] = 2 * (X[a] + s * w);
                    if (e < 2) // along u at v = e
                    {
                        m[u] = 2 * X[u] + w;
                        m[v] = 2 * (X[v] + e * w);
                    }
                    else // along v at u = e - 2
                    {
                        m[v] = 2 * X[v] + w;
                        m[u] = 2 * (X[u] + (e - 2) * w);
                    }
                    pattern |= int(corners.count(m) > 0) << e;
                }
            }
            cases.insert({kind, f, pattern});
        }
    }
    return cases;
}

bool sameTemplate(const TetTemplate& a, const TetTemplate& b)
{
    return a.points == b.points && a.tets == b.tets && a.tetLeaf == b.tetLeaf &&
           a.boundaryTriangles == b.boundaryTriangles;
}
} // namespace

TEST(TetTemplate, SingleLeafIsSixFans)
{
    const OctreeLeaves leaves = toOctreeLeaves(uniformBlock(0, 1, 1, 1), 0, 2.0);
    const TetTemplate t = build(leaves);
    EXPECT_EQ(t.nTets(), 24);   // 6 faces x 4 fan tets
    EXPECT_EQ(t.nPoints(), 15); // 8 corners, centre, 6 face centres
    EXPECT_EQ(t.nBoundaryTets, 24);
    const TemplateCheck c = checkTemplate(leaves, t);
    EXPECT_EQ(c.nBoundaryTriangles, 24);
    EXPECT_TRUE(c.boundaryManifold);
    EXPECT_EQ(c.eulerCharacteristic, 2);
    const TetTemplateQuality q = tetTemplateQuality(t);
    EXPECT_NEAR(q.totalVolume, 8.0, 1e-12);
    EXPECT_EQ(q.nNonPositive, 0);
}

TEST(TetTemplate, UniformBlockIsBcc)
{
    // 3 x 3 x 3 leaves: 54 shared faces with 4 BCC tets each, 54 boundary faces with 4
    // fan tets each.
    const OctreeLeaves leaves = toOctreeLeaves(uniformBlock(2, 3, 3, 3), 2);
    const TetTemplate t = build(leaves);
    EXPECT_EQ(t.nBccTets, 54 * 4);
    EXPECT_EQ(t.nBoundaryTets, 54 * 4);
    EXPECT_EQ(t.nTransitionTets, 0);
    EXPECT_EQ(t.nPoints(), 64 + 27 + 54);
    const TemplateCheck c = checkTemplate(leaves, t);
    EXPECT_TRUE(c.boundaryManifold);
    EXPECT_EQ(c.eulerCharacteristic, 2);
    // BCC tets have dihedral angles of 60 and 90 degrees; the half-BCC fans 45 to 90.
    const TetTemplateQuality q = tetTemplateQuality(t);
    EXPECT_NEAR(q.minDihedral, 45.0, 1e-9);
    EXPECT_NEAR(q.maxDihedral, 90.0, 1e-9);
    for (std::size_t k = 0; k < t.tets.size(); ++k)
    {
        if (t.tetLeaf[k] < 0 || t.tetLeaf[k] >= leaves.size())
        {
            ADD_FAILURE() << "tetLeaf out of range";
            break;
        }
    }
}

TEST(TetTemplate, BccTetsJoinTwoLeafCentres)
{
    // Two leaves side by side: the shared face gives 4 tets, each with both centres.
    const OctreeLeaves leaves = toOctreeLeaves(uniformBlock(1, 2, 1, 1), 1);
    const TetTemplate t = build(leaves);
    EXPECT_EQ(t.nBccTets, 4);
    const Point c0(0.25, 0.25, 0.25), c1(0.75, 0.25, 0.25);
    int withBoth = 0;
    for (const auto& tet : t.tets)
    {
        int n = 0;
        for (const label p : tet)
        {
            n += (t.points[p] - c0).norm() < 1e-12 || (t.points[p] - c1).norm() < 1e-12;
        }
        withBoth += n == 2;
    }
    EXPECT_EQ(withBoth, 4);
    checkTemplate(leaves, t);
}

TEST(TetTemplate, OneRefinedLeaf)
{
    // Root split in 8, one child split again: 7 coarse + 8 fine leaves.
    std::vector<TestLeaf> leaves = uniformBlock(1, 2, 2, 2);
    const auto children = refine(leaves[0]);
    leaves.erase(leaves.begin());
    leaves.insert(leaves.end(), children.begin(), children.end());
    ASSERT_TRUE(isBalanced(leaves, 2));
    const OctreeLeaves o = toOctreeLeaves(leaves, 2, 1.0, Point(-1, 2, 3));
    const TetTemplate t = build(o);
    EXPECT_GT(t.nTransitionTets, 0);
    const TemplateCheck c = checkTemplate(o, t);
    EXPECT_TRUE(c.boundaryManifold);
    EXPECT_EQ(c.eulerCharacteristic, 2);
    const TetTemplateQuality q = tetTemplateQuality(t);
    EXPECT_EQ(q.nNonPositive, 0);
    EXPECT_NEAR(q.totalVolume, 1.0, 1e-12);
    EXPECT_GT(q.minDihedral, 30.0);
}

// Every local case the templates use (octahedra and fans with each of the 16
// edge-midpoint patterns on each face, fine faces against a coarse one with each of the
// 4 diagonals): each appears in the random trees below, and every tree is checked
// (exact positive volume, conformity, volume, boundary). A case's shape depends only on
// the case, so this covers every tetrahedron the template can make.
TEST(TetTemplate, EveryLocalCaseOnRandomBalancedTrees)
{
    std::mt19937 rng(12345);
    std::set<Case> seen;
    double minDihedral = 180, maxDihedral = 0;
    int trees = 0;
    const double keep[] = {1.0, 0.9, 0.6};
    for (; trees < 60; ++trees)
    {
        const double refineP = 0.15 + 0.1 * (trees % 4);
        const std::vector<TestLeaf> tree = randomTree(rng, 1, 4, refineP, keep[trees % 3]);
        ASSERT_TRUE(isBalanced(tree, 4));
        const OctreeLeaves leaves = toOctreeLeaves(tree, 4);
        if (leaves.size() == 0)
        {
            continue;
        }
        const TetTemplate t = build(leaves);
        const TemplateCheck c = checkTemplate(leaves, t);
        if (keep[trees % 3] == 1.0)
        {
            EXPECT_TRUE(c.boundaryManifold);
            EXPECT_EQ(c.eulerCharacteristic, 2);
        }
        const TetTemplateQuality q = tetTemplateQuality(t);
        EXPECT_EQ(q.nNonPositive, 0);
        minDihedral = std::min(minDihedral, q.minDihedral);
        maxDihedral = std::max(maxDihedral, q.maxDihedral);
        const auto cases = localCases(leaves);
        seen.insert(cases.begin(), cases.end());
        if (HasFailure())
        {
            FAIL() << "tree " << trees << " failed";
        }
    }
    int expected = 0;
    for (int f = 0; f < 6; ++f)
    {
        for (int p = 0; p < 16; ++p)
        {
            expected += f % 2 == 1; // octahedra on upper faces
            ++expected;             // fans
            EXPECT_TRUE(seen.count({1, f, p})) << "fan case face " << f << " pattern " << p;
            if (f % 2 == 1)
            {
                EXPECT_TRUE(seen.count({0, f, p})) << "octahedron face " << f << " pattern " << p;
            }
        }
        for (int p = 0; p < 4; ++p)
        {
            ++expected;
            EXPECT_TRUE(seen.count({2, f, p})) << "coarse case face " << f << " corner " << p;
        }
    }
    EXPECT_EQ(int(seen.size()), expected);
    std::cout << "    " << trees << " random trees, " << seen.size() << " local cases, dihedral "
              << minDihedral << " .. " << maxDihedral << " degrees\n";
}

TEST(TetTemplate, GradedCascadeFromOneDeepLeaf)
{
    // Refine the leaf at the root's min corner down to level 6, balance: levels 1 to 6
    // in shells around it, every transition nested in the next.
    std::vector<TestLeaf> leaves = uniformBlock(1, 2, 2, 2);
    for (int level = 1; level < 6; ++level)
    {
        const std::uint32_t c = 0;
        for (std::size_t k = 0; k < leaves.size(); ++k)
        {
            if (leaves[k].level == level && leaves[k].i == c && leaves[k].j == c &&
                leaves[k].k == c)
            {
                const auto children = refine(leaves[k]);
                leaves.erase(leaves.begin() + k);
                leaves.insert(leaves.end(), children.begin(), children.end());
                break;
            }
        }
    }
    balance(leaves, 6);
    ASSERT_TRUE(isBalanced(leaves, 6));
    std::set<int> levels;
    for (const auto& l : leaves)
    {
        levels.insert(l.level);
    }
    EXPECT_EQ(levels.size(), 6u);
    const OctreeLeaves o = toOctreeLeaves(leaves, 6, 3.0, Point(10, 0, -5));
    const TetTemplate t = build(o);
    const TemplateCheck c = checkTemplate(o, t);
    EXPECT_TRUE(c.boundaryManifold);
    EXPECT_EQ(c.eulerCharacteristic, 2);
    const TetTemplateQuality q = tetTemplateQuality(t);
    EXPECT_NEAR(q.totalVolume, 27.0, 1e-9);
    EXPECT_GE(q.minDihedral, 45.0 - 1e-9);
    EXPECT_LE(q.maxDihedral, 120.0 + 1e-9);
}

TEST(TetTemplate, UnsortedInputGivesValidTemplate)
{
    std::mt19937 rng(7);
    std::vector<TestLeaf> tree = randomTree(rng, 1, 3, 0.4, 1.0);
    OctreeLeaves leaves = toOctreeLeaves(tree, 3);
    std::vector<std::size_t> perm(leaves.leaves.size());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    OctreeLeaves shuffled = leaves;
    for (std::size_t k = 0; k < perm.size(); ++k)
    {
        shuffled.leaves[k] = leaves.leaves[perm[k]];
    }
    const TetTemplate a = build(leaves), b = build(shuffled);
    EXPECT_EQ(a.nTets(), b.nTets());
    EXPECT_EQ(a.points, b.points); // points are numbered by position, not by leaf
    checkTemplate(shuffled, b);
}

TEST(TetTemplate, SameResultWithOneAndTwoThreads)
{
    std::mt19937 rng(99);
    // Big enough for many parallel chunks: 16^3 leaves refined at random.
    std::vector<TestLeaf> tree = uniformBlock(4, 16, 16, 16);
    std::vector<TestLeaf> next;
    std::uniform_real_distribution<double> uni(0, 1);
    for (const auto& l : tree)
    {
        if (uni(rng) < 0.3)
        {
            for (const auto& c : refine(l))
            {
                next.push_back(c);
            }
        }
        else
        {
            next.push_back(l);
        }
    }
    for (auto& l : next)
    {
        l.kept = uni(rng) < 0.95;
    }
    const OctreeLeaves leaves = toOctreeLeaves(next, 5);
    TetTemplate one, two;
    PolyMesh meshOne, meshTwo;
    setInfoQuiet(true);
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = buildTetTemplate(leaves);
        meshOne = toPolyMesh(one);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = buildTetTemplate(leaves);
        meshTwo = toPolyMesh(two);
    }
    setInfoQuiet(false);
    EXPECT_TRUE(sameTemplate(one, two));
    EXPECT_EQ(meshOne.faceVertices, meshTwo.faceVertices);
    EXPECT_EQ(meshOne.owner, meshTwo.owner);
    EXPECT_EQ(meshOne.neighbour, meshTwo.neighbour);
    EXPECT_GT(one.nTets(), 40000);
}

TEST(TetTemplate, RejectsBadLeaves)
{
    // Unbalanced: a level-3 leaf touching a level-1 leaf.
    std::vector<TestLeaf> leaves = uniformBlock(1, 2, 2, 2);
    auto c = refine(leaves[0]);
    leaves.erase(leaves.begin());
    auto cc = refine(c[7]); // the child at the root centre
    c.erase(c.begin() + 7);
    leaves.insert(leaves.end(), c.begin(), c.end());
    leaves.insert(leaves.end(), cc.begin(), cc.end());
    ASSERT_FALSE(isBalanced(leaves, 3));
    EXPECT_THROW(build(toOctreeLeaves(leaves, 3)), FatalError);

    // Kept leaves two levels apart that touch along an edge only (their face
    // neighbours not kept): the finer leaf's corner would hang on the coarser's edge.
    {
        std::vector<TestLeaf> edgeOnly = {{1, 1, 1, 0}, {3, 3, 3, 0}};
        EXPECT_THROW(build(toOctreeLeaves(edgeOnly, 3)), FatalError);
        std::vector<TestLeaf> apart = {{1, 1, 1, 0}, {3, 2, 3, 0}}; // not touching: fine
        EXPECT_NO_THROW(build(toOctreeLeaves(apart, 3)));
    }

    // Overlapping leaves.
    OctreeLeaves overlap = toOctreeLeaves(uniformBlock(1, 2, 1, 1), 1);
    overlap.leaves.push_back({2, 0, 0, 0});
    overlap.status.push_back(LeafStatus::inside);
    EXPECT_THROW(build(overlap), FatalError);

    // Outside the root box.
    OctreeLeaves outside = toOctreeLeaves(uniformBlock(1, 1, 1, 1), 1);
    outside.leaves[0].i = 2;
    EXPECT_THROW(build(outside), FatalError);

    // Too deep.
    OctreeLeaves deep;
    deep.leaves.push_back({25, 0, 0, 0});
    deep.status.push_back(LeafStatus::inside);
    EXPECT_THROW(build(deep), FatalError);

    // Empty: empty template.
    EXPECT_EQ(build(OctreeLeaves{}).nTets(), 0);
}
