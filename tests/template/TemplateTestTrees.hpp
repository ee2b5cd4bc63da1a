// Octrees for the template tests, made without the octree module: uniform blocks,
// random refinement made 2:1 vertex balanced by a brute-force balancer, kept subsets;
// and oracles that check a template against the leaves on an integer grid.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <tuple>
#include <vector>

#include "octree/OctreeLeaves.hpp"
#include "template/TetTemplate.hpp"

namespace pm::test
{
struct TestLeaf
{
    int level;
    std::uint32_t i, j, k;
    bool kept = true;
};

// Leaf box in units of the level-D grid.
inline std::array<std::int64_t, 6> leafBox(const TestLeaf& l, int D)
{
    const int s = D - l.level;
    return {std::int64_t(l.i) << s,     std::int64_t(l.j) << s,     std::int64_t(l.k) << s,
            std::int64_t(l.i + 1) << s, std::int64_t(l.j + 1) << s, std::int64_t(l.k + 1) << s};
}

inline bool touches(const TestLeaf& a, const TestLeaf& b, int D)
{
    const auto x = leafBox(a, D), y = leafBox(b, D);
    for (int d = 0; d < 3; ++d)
    {
        if (x[d] > y[3 + d] || y[d] > x[3 + d])
        {
            return false;
        }
    }
    return true;
}

inline std::vector<TestLeaf> refine(const TestLeaf& l)
{
    std::vector<TestLeaf> c;
    for (int o = 0; o < 8; ++o)
    {
        c.push_back({l.level + 1, 2 * l.i + (o & 1), 2 * l.j + ((o >> 1) & 1),
                     2 * l.k + ((o >> 2) & 1), l.kept});
    }
    return c;
}

// Refine until no two touching leaves differ by more than one level (all pairs).
inline void balance(std::vector<TestLeaf>& leaves, int D)
{
    for (;;)
    {
        std::vector<char> split(leaves.size(), 0);
        bool any = false;
        for (std::size_t a = 0; a < leaves.size(); ++a)
        {
            for (std::size_t b = 0; b < leaves.size(); ++b)
            {
                if (leaves[b].level > leaves[a].level + 1 && touches(leaves[a], leaves[b], D))
                {
                    split[a] = 1;
                    any = true;
                    break;
                }
            }
        }
        if (!any)
        {
            return;
        }
        std::vector<TestLeaf> next;
        for (std::size_t a = 0; a < leaves.size(); ++a)
        {
            if (split[a])
            {
                for (const auto& c : refine(leaves[a]))
                {
                    next.push_back(c);
                }
            }
            else
            {
                next.push_back(leaves[a]);
            }
        }
        leaves.swap(next);
    }
}

inline bool isBalanced(const std::vector<TestLeaf>& leaves, int D)
{
    for (const auto& a : leaves)
    {
        for (const auto& b : leaves)
        {
            if (std::abs(a.level - b.level) > 1 && touches(a, b, D))
            {
                return false;
            }
        }
    }
    return true;
}

inline std::uint64_t testMorton(const TestLeaf& l, int D)
{
    const auto b = leafBox(l, D);
    std::uint64_t m = 0;
    for (int bit = 0; bit < 21; ++bit)
    {
        for (int d = 0; d < 3; ++d)
        {
            m |= std::uint64_t((b[d] >> bit) & 1) << (3 * bit + d);
        }
    }
    return m;
}

// The kept leaves as OctreeLeaves, in Morton order; D is the grid level for sorting.
inline OctreeLeaves toOctreeLeaves(std::vector<TestLeaf> leaves, int D, double rootSize = 1.0,
                                   Point origin = Point::Zero())
{
    std::vector<std::pair<std::uint64_t, std::size_t>> order(leaves.size());
    for (std::size_t k = 0; k < leaves.size(); ++k)
    {
        order[k] = {testMorton(leaves[k], D), k};
    }
    std::sort(order.begin(), order.end());
    std::vector<TestLeaf> sorted(leaves.size());
    for (std::size_t k = 0; k < leaves.size(); ++k)
    {
        sorted[k] = leaves[order[k].second];
    }
    leaves.swap(sorted);
    OctreeLeaves out;
    out.origin = origin;
    out.rootSize = rootSize;
    for (const auto& l : leaves)
    {
        if (!l.kept)
        {
            continue;
        }
        out.leaves.push_back({std::uint8_t(l.level), l.i, l.j, l.k});
        out.status.push_back(LeafStatus::inside);
        out.maxLevel = std::max<std::uint8_t>(out.maxLevel, std::uint8_t(l.level));
    }
    return out;
}

inline std::vector<TestLeaf> uniformBlock(int level, int nx, int ny, int nz)
{
    std::vector<TestLeaf> leaves;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                leaves.push_back({level, std::uint32_t(i), std::uint32_t(j), std::uint32_t(k)});
    return leaves;
}

// Random refinement of the root's children down to maxLevel, balanced; each leaf then
// kept with probability keepFraction.
inline std::vector<TestLeaf> randomTree(std::mt19937& rng, int startLevel, int maxLevel,
                                        double refineProbability, double keepFraction)
{
    const int n = 1 << startLevel;
    std::vector<TestLeaf> leaves = uniformBlock(startLevel, n, n, n);
    std::uniform_real_distribution<double> uni(0, 1);
    for (int level = startLevel; level < maxLevel; ++level)
    {
        std::vector<TestLeaf> next;
        for (const auto& l : leaves)
        {
            if (l.level == level && uni(rng) < refineProbability)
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
        leaves.swap(next);
    }
    balance(leaves, maxLevel);
    for (auto& l : leaves)
    {
        l.kept = uni(rng) < keepFraction;
    }
    return leaves;
}

// Checks a template against its leaves with exact integer arithmetic on the grid of
// half finest-leaf sizes. Returns the number of boundary triangles.
struct TemplateCheck
{
    std::int64_t nBoundaryTriangles = 0;
    std::int64_t nInteriorTriangles = 0;
    int eulerCharacteristic = 0; // of the boundary surface, when manifold
    bool boundaryManifold = false;
};

inline TemplateCheck checkTemplate(const OctreeLeaves& leaves, const TetTemplate& tt)
{
    TemplateCheck result;
    int D = 0;
    for (const auto& l : leaves.leaves)
    {
        D = std::max<int>(D, l.level);
    }
    const std::int64_t N = std::int64_t(1) << D; // finest cells per axis
    const double h2 = leaves.rootSize / double(2 * N);
    using I3 = std::array<std::int64_t, 3>;

    // Points on the half-grid, unique, all used.
    std::vector<I3> q(tt.points.size());
    std::set<I3> unique;
    for (std::size_t p = 0; p < tt.points.size(); ++p)
    {
        for (int d = 0; d < 3; ++d)
        {
            const double x = (tt.points[p][d] - leaves.origin[d]) / h2;
            q[p][d] = std::llround(x);
            EXPECT_NEAR(x, double(q[p][d]), 1e-6) << "point " << p << " off the grid";
        }
        EXPECT_TRUE(unique.insert(q[p]).second) << "duplicate point " << p;
    }
    std::vector<char> used(tt.points.size(), 0);

    // Occupancy of the finest cells by kept leaves.
    std::vector<char> occ(std::size_t(N * N * N), 0);
    std::int64_t leafVolume6 = 0;
    for (const auto& l : leaves.leaves)
    {
        const int s = D - l.level;
        const std::int64_t w = std::int64_t(1) << s;
        for (std::int64_t z = 0; z < w; ++z)
            for (std::int64_t y = 0; y < w; ++y)
                for (std::int64_t x = 0; x < w; ++x)
                {
                    occ[((std::int64_t(l.k) * w + z) * N + std::int64_t(l.j) * w + y) * N +
                        std::int64_t(l.i) * w + x] = 1;
                }
        leafVolume6 += 6 * (2 * w) * (2 * w) * (2 * w);
    }
    auto occupied = [&](double x, double y, double z) // in half-grid units
    {
        const std::int64_t i = std::int64_t(std::floor(x / 2)), j = std::int64_t(std::floor(y / 2)),
                           k = std::int64_t(std::floor(z / 2));
        if (i < 0 || j < 0 || k < 0 || i >= N || j >= N || k >= N)
        {
            return false;
        }
        return occ[(k * N + j) * N + i] != 0;
    };

    // Positive volume, exactly; total volume equal to the leaves'.
    std::int64_t volume6 = 0;
    for (std::size_t t = 0; t < tt.tets.size(); ++t)
    {
        const auto& tet = tt.tets[t];
        for (int k = 0; k < 4; ++k)
        {
            used[tet[k]] = 1;
        }
        const I3 &a = q[tet[0]], &b = q[tet[1]], &c = q[tet[2]], &d = q[tet[3]];
        const std::int64_t b0 = b[0] - a[0], b1 = b[1] - a[1], b2 = b[2] - a[2];
        const std::int64_t c0 = c[0] - a[0], c1 = c[1] - a[1], c2 = c[2] - a[2];
        const std::int64_t d0 = d[0] - a[0], d1 = d[1] - a[1], d2 = d[2] - a[2];
        const std::int64_t det =
            b0 * (c1 * d2 - c2 * d1) - b1 * (c0 * d2 - c2 * d0) + b2 * (c0 * d1 - c1 * d0);
        EXPECT_GT(det, 0) << "tet " << t << " not positive";
        volume6 += det;
    }
    EXPECT_EQ(volume6, leafVolume6) << "tet volume differs from the kept leaves' volume";
    for (std::size_t p = 0; p < used.size(); ++p)
    {
        EXPECT_TRUE(used[p]) << "point " << p << " used by no tet";
    }

    // Triangles: each in one or two tets; two tets see it with opposite orientation.
    static constexpr int face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    std::map<std::array<label, 3>, std::vector<std::array<label, 3>>> triangles;
    for (const auto& tet : tt.tets)
    {
        for (const auto& f : face)
        {
            std::array<label, 3> o{tet[f[0]], tet[f[1]], tet[f[2]]};
            std::array<label, 3> s = o;
            std::sort(s.begin(), s.end());
            triangles[s].push_back(o);
        }
    }
    auto sameCyclic = [](const std::array<label, 3>& x, const std::array<label, 3>& y)
    {
        for (int r = 0; r < 3; ++r)
        {
            if (x[0] == y[r] && x[1] == y[(r + 1) % 3] && x[2] == y[(r + 2) % 3])
            {
                return true;
            }
        }
        return false;
    };
    // The template's own list of boundary triangles, rotated to start at the smallest
    // vertex (orientation kept); must equal the triangles found in one tet.
    auto rotated = [](std::array<label, 3> t)
    {
        while (t[0] > t[1] || t[0] > t[2])
        {
            t = {t[1], t[2], t[0]};
        }
        return t;
    };
    std::set<std::array<label, 3>> listed, found;
    for (const auto& t : tt.boundaryTriangles)
    {
        EXPECT_TRUE(listed.insert(rotated(t)).second) << "boundary triangle listed twice";
    }
    std::int64_t boundaryArea2 = 0;
    std::map<std::pair<label, label>, int> directedEdges;
    std::set<std::pair<label, label>> boundaryEdges;
    std::set<label> boundaryPoints;
    for (const auto& [key, uses] : triangles)
    {
        if (uses.size() == 2)
        {
            ++result.nInteriorTriangles;
            EXPECT_FALSE(sameCyclic(uses[0], uses[1])) << "two tets on one side of a triangle";
            continue;
        }
        if (uses.size() != 1)
        {
            ADD_FAILURE() << "triangle in " << uses.size() << " tets";
            return result;
        }
        ++result.nBoundaryTriangles;
        const auto& o = uses[0];
        found.insert(rotated(o));
        const I3 &a = q[o[0]], &b = q[o[1]], &c = q[o[2]];
        const I3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const I3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        // Boundary triangles lie in leaf faces: axis-aligned.
        int axis = -1, nonZero = 0;
        for (int d = 0; d < 3; ++d)
        {
            if (n[d] != 0)
            {
                axis = d;
                ++nonZero;
            }
        }
        if (nonZero != 1)
        {
            ADD_FAILURE() << "boundary triangle not in a leaf face";
            return result;
        }
        boundaryArea2 += std::abs(n[axis]);
        // Inside just behind it, outside just in front of it (outward normal).
        double p[3];
        for (int d = 0; d < 3; ++d)
        {
            p[d] = 0.31 * a[d] + 0.33 * b[d] + 0.36 * c[d];
        }
        const double sgn = n[axis] > 0 ? 1 : -1;
        double in[3] = {p[0], p[1], p[2]}, out[3] = {p[0], p[1], p[2]};
        in[axis] -= 0.5 * sgn;
        out[axis] += 0.5 * sgn;
        EXPECT_TRUE(occupied(in[0], in[1], in[2])) << "boundary triangle not facing out";
        EXPECT_FALSE(occupied(out[0], out[1], out[2]))
            << "triangle with kept leaves on both sides in only one tet (hanging vertex): (" << a[0]
            << ' ' << a[1] << ' ' << a[2] << ") (" << b[0] << ' ' << b[1] << ' ' << b[2] << ") ("
            << c[0] << ' ' << c[1] << ' ' << c[2] << ") in half finest units, D=" << D
            << [&]
        {
            std::ostringstream os;
            for (const auto& l : leaves.leaves)
            {
                const double w = 2.0 * double(std::int64_t(1) << (D - l.level));
                const double lo[3] = {l.i * w, l.j * w, l.k * w};
                bool touch = true;
                for (int d = 0; d < 3; ++d)
                {
                    touch = touch && p[d] >= lo[d] - w / 2 && p[d] <= lo[d] + 1.5 * w;
                }
                if (touch)
                {
                    os << "\n  near leaf level " << int(l.level) << " at " << lo[0] << ' ' << lo[1]
                       << ' ' << lo[2];
                }
            }
            return os.str();
        }();
        for (int k = 0; k < 3; ++k)
        {
            ++directedEdges[{o[k], o[(k + 1) % 3]}];
            boundaryEdges.insert(std::minmax(o[k], o[(k + 1) % 3]));
            boundaryPoints.insert(o[k]);
        }
    }
    EXPECT_TRUE(listed == found) << "TetTemplate::boundaryTriangles (" << listed.size()
                                 << ") differ from the triangles in one tet (" << found.size()
                                 << ")";
    // Boundary area equals the area of the finest cell faces between kept and not kept.
    std::int64_t exposed = 0;
    for (std::int64_t k = 0; k < N; ++k)
        for (std::int64_t j = 0; j < N; ++j)
            for (std::int64_t i = 0; i < N; ++i)
            {
                if (!occ[(k * N + j) * N + i])
                {
                    continue;
                }
                const std::int64_t nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                                               {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
                for (const auto& c : nb)
                {
                    const bool o = c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < N && c[1] < N &&
                                   c[2] < N && occ[(c[2] * N + c[1]) * N + c[0]];
                    exposed += !o;
                }
            }
    EXPECT_EQ(boundaryArea2, 8 * exposed) << "boundary area differs from the kept leaves'";
    // Closed and consistently oriented: each directed edge matched by its reverse.
    bool manifold = true;
    for (const auto& [e, count] : directedEdges)
    {
        const auto it = directedEdges.find({e.second, e.first});
        EXPECT_TRUE(it != directedEdges.end() && it->second == count)
            << "boundary not closed at edge " << e.first << '-' << e.second;
        manifold = manifold && count == 1;
    }
    result.boundaryManifold = manifold;
    result.eulerCharacteristic =
        int(boundaryPoints.size()) - int(boundaryEdges.size()) + int(result.nBoundaryTriangles);
    return result;
}
} // namespace pm::test
