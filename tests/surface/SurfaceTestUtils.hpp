// Small surfaces made on the spot for the surface tests (independent of other modules'
// generators): a unit cube split into triangles, an icosphere, and paths to the
// shared third-party surfaces.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "surface/TriSurface.hpp"

namespace pm::test
{
// Axis-aligned box [lo, hi], each face split into n x n quads, two triangles each,
// normals out; one patch per side when sidePatches, else one patch "box".
inline TriSurface makeCube(const Point& lo, const Point& hi, int n = 1, bool sidePatches = false)
{
    TriSurface s;
    std::map<std::array<long, 3>, label> ids;
    auto vertex = [&](int i, int j, int k)
    {
        const std::array<long, 3> key{i, j, k};
        auto it = ids.find(key);
        if (it != ids.end()) return it->second;
        const Point p(lo[0] + (hi[0] - lo[0]) * i / n, lo[1] + (hi[1] - lo[1]) * j / n,
                      lo[2] + (hi[2] - lo[2]) * k / n);
        s.points.push_back(p);
        return ids[key] = s.nPoints() - 1;
    };
    const char* names[6] = {"xMin", "xMax", "yMin", "yMax", "zMin", "zMax"};
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side)
        {
            const label patch =
                sidePatches ? s.findOrAddPatch(names[2 * axis + side]) : s.findOrAddPatch("box");
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b)
                {
                    auto at = [&](int da, int db)
                    {
                        int c[3];
                        c[axis] = side * n;
                        c[u] = a + da;
                        c[v] = b + db;
                        return vertex(c[0], c[1], c[2]);
                    };
                    label q[4] = {at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
                    // (u, v, axis) is right-handed: counter-clockwise in (u, v) points +axis.
                    if (side == 0) std::swap(q[1], q[3]);
                    s.triangles.push_back({q[0], q[1], q[2]});
                    s.triangles.push_back({q[0], q[2], q[3]});
                    s.trianglePatch.push_back(patch);
                    s.trianglePatch.push_back(patch);
                }
        }
    return s;
}

// Icosphere: icosahedron subdivided `levels` times, projected onto the sphere.
inline TriSurface makeIcoSphere(const Point& centre, double radius, int levels)
{
    TriSurface s;
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Point> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                            {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                            {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<label, 3>> f = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (auto& q : p) q.normalize();
    for (int l = 0; l < levels; ++l)
    {
        std::map<std::pair<label, label>, label> mid;
        auto midpoint = [&](label a, label b)
        {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            p.push_back((p[a] + p[b]).normalized());
            return mid[key] = static_cast<label>(p.size()) - 1;
        };
        std::vector<std::array<label, 3>> g;
        for (const auto& q : f)
        {
            const label a = midpoint(q[0], q[1]), b = midpoint(q[1], q[2]),
                        c = midpoint(q[2], q[0]);
            g.push_back({q[0], a, c});
            g.push_back({q[1], b, a});
            g.push_back({q[2], c, b});
            g.push_back({a, b, c});
        }
        f = std::move(g);
    }
    for (auto& q : p) s.points.push_back(centre + radius * q);
    s.triangles = f;
    s.patches.push_back({"sphere", "patch"});
    s.trianglePatch.assign(f.size(), 0);
    return s;
}

inline std::filesystem::path sharedCase(const std::string& rel)
{
    return std::filesystem::path(PM_SHARED_DIR) / "cases" / rel;
}
} // namespace pm::test
