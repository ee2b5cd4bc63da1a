// Meshes and surfaces built in memory for the fitting tests: a structured hex block
// in OpenFOAM layout, an icosphere, and a rounded box (cube surface pushed onto the
// unit ball of the 4-norm).
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <random>

#include "mesh/PolyMesh.hpp"
#include "surface/TriSurface.hpp"

namespace pm::test
{
inline PolyMesh hexBlock(int n, double lo, double hi, const std::string& patchName = "walls")
{
    PolyMesh m;
    const int np = n + 1;
    auto pid = [&](int i, int j, int k) { return label(i + np * (j + np * k)); };
    auto cid = [&](int i, int j, int k) { return label(i + n * (j + n * k)); };
    const double h = (hi - lo) / n;
    for (int k = 0; k < np; ++k)
        for (int j = 0; j < np; ++j)
            for (int i = 0; i < np; ++i) m.points.emplace_back(lo + i * h, lo + j * h, lo + k * h);
    // Faces normal to x at x-index i spanning cell (j,k), ordered so the normal is +x.
    auto fx = [&](int i, int j, int k)
    {
        return std::array<label, 4>{pid(i, j, k), pid(i, j + 1, k), pid(i, j + 1, k + 1),
                                    pid(i, j, k + 1)};
    };
    auto fy = [&](int i, int j, int k)
    {
        return std::array<label, 4>{pid(i, j, k), pid(i, j, k + 1), pid(i + 1, j, k + 1),
                                    pid(i + 1, j, k)};
    };
    auto fz = [&](int i, int j, int k)
    {
        return std::array<label, 4>{pid(i, j, k), pid(i + 1, j, k), pid(i + 1, j + 1, k),
                                    pid(i, j + 1, k)};
    };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
            {
                const label c = cid(i, j, k);
                if (i + 1 < n) m.addFace(fx(i + 1, j, k), c, cid(i + 1, j, k));
                if (j + 1 < n) m.addFace(fy(i, j + 1, k), c, cid(i, j + 1, k));
                if (k + 1 < n) m.addFace(fz(i, j, k + 1), c, cid(i, j, k + 1));
            }
    const label nI = m.nFaces();
    auto rev = [](std::array<label, 4> f) { return std::array<label, 4>{f[0], f[3], f[2], f[1]}; };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
        {
            m.addFace(rev(fx(0, j, k)), cid(0, j, k), -1);
            m.addFace(fx(n, j, k), cid(n - 1, j, k), -1);
        }
    for (int k = 0; k < n; ++k)
        for (int i = 0; i < n; ++i)
        {
            m.addFace(rev(fy(i, 0, k)), cid(i, 0, k), -1);
            m.addFace(fy(i, n, k), cid(i, n - 1, k), -1);
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
        {
            m.addFace(rev(fz(i, j, 0)), cid(i, j, 0), -1);
            m.addFace(fz(i, j, n), cid(i, j, n - 1), -1);
        }
    m.updateNCells();
    Patch p;
    p.name = patchName;
    p.type = "wall";
    p.start = nI;
    p.size = m.nFaces() - nI;
    m.patches.push_back(p);
    return m;
}

inline TriSurface icosphere(int levels, double radius, const Point& centre = Point::Zero())
{
    TriSurface s;
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Point> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                            {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                            {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<label, 3>> tri = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (auto& q : p) q.normalize();
    for (int l = 0; l < levels; ++l)
    {
        std::map<std::pair<label, label>, label> mid;
        auto midpoint = [&](label a, label b)
        {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            p.push_back((p[a] + p[b]).normalized());
            mid[key] = label(p.size() - 1);
            return label(p.size() - 1);
        };
        std::vector<std::array<label, 3>> next;
        for (auto& f : tri)
        {
            const label a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]),
                        c = midpoint(f[2], f[0]);
            next.push_back({f[0], a, c});
            next.push_back({f[1], b, a});
            next.push_back({f[2], c, b});
            next.push_back({a, b, c});
        }
        tri = next;
    }
    for (auto& q : p) s.points.push_back(centre + radius * q);
    s.triangles = tri;
    s.trianglePatch.assign(tri.size(), 0);
    s.patches.push_back({"sphere", "wall"});
    return s;
}

// A cube [-1,1]^3 surface with n x n quads per side (two triangles each), one patch per
// side (xMin xMax yMin yMax zMin zMax), optionally pushed onto |x|^4+|y|^4+|z|^4 = R^4.
inline TriSurface boxSurface(int n, double R, bool rounded)
{
    TriSurface s;
    const char* names[6] = {"xMin", "xMax", "yMin", "yMax", "zMin", "zMax"};
    std::map<std::array<long, 3>, label> index;
    auto point = [&](Point q)
    {
        std::array<long, 3> key{std::lround(q.x() * 1e6), std::lround(q.y() * 1e6),
                                std::lround(q.z() * 1e6)};
        auto it = index.find(key);
        if (it != index.end()) return it->second;
        Point r = q;
        if (rounded)
        {
            const double n4 =
                std::pow(std::pow(q.x(), 4) + std::pow(q.y(), 4) + std::pow(q.z(), 4), 0.25);
            r = q / n4;
        }
        s.points.push_back(R * r);
        index[key] = label(s.points.size() - 1);
        return label(s.points.size() - 1);
    };
    for (int side = 0; side < 6; ++side)
    {
        const int axis = side / 2;
        const double sgn = side % 2 ? 1.0 : -1.0;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        s.patches.push_back({names[side], "wall"});
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
            {
                auto at = [&](int a, int b)
                {
                    Point q;
                    q[axis] = sgn;
                    q[u] = -1.0 + 2.0 * a / n;
                    q[v] = -1.0 + 2.0 * b / n;
                    return point(q);
                };
                label a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
                if (sgn > 0)
                {
                    s.triangles.push_back({a, b, c});
                    s.triangles.push_back({a, c, d});
                }
                else
                {
                    s.triangles.push_back({a, c, b});
                    s.triangles.push_back({a, d, c});
                }
                s.trianglePatch.push_back(side);
                s.trianglePatch.push_back(side);
            }
    }
    return s;
}

// Interior points moved at random by up to amplitude (times the spacing) per axis.
inline void perturbInterior(PolyMesh& m, const std::vector<char>& isBoundary, double amplitude,
                            unsigned seed)
{
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-amplitude, amplitude);
    for (label p = 0; p < m.nPoints(); ++p)
    {
        Vector d(u(gen), u(gen), u(gen));
        if (!isBoundary[p]) m.points[p] += d;
    }
}

// The unit block of n^3 hexahedra with its interior points jittered by up to amplitude of
// the spacing (the orthogonaliser's and the worst-face step's test mesh).
inline PolyMesh jitteredBlock(int n, double amplitude, unsigned seed)
{
    PolyMesh m = hexBlock(n, 0.0, 1.0);
    std::vector<char> isBoundary(m.nPoints(), 0);
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f)
        for (label v : m.face(f)) isBoundary[v] = 1;
    perturbInterior(m, isBoundary, amplitude / n, seed);
    return m;
}
} // namespace pm::test
