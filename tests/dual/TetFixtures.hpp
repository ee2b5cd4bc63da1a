// Test fixtures: tetrahedral meshes built in memory (a Kuhn/Freudenthal block of cubes
// split into 6 tets each, and a BCC lattice of cube centres and corners), and their
// OpenFOAM polyMesh form (one cell per tet, upper-triangular faces, patches by side).
#pragma once

#include <algorithm>
#include <array>
#include <functional>
#include <map>
#include <random>
#include <vector>

#include "dual/PolyDual.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm::test
{
struct Tets
{
    std::vector<Point> points;
    std::vector<std::array<label, 4>> tets;
};

inline double tetOrient(const Tets& m, const std::array<label, 4>& t)
{
    const auto& p = m.points;
    return (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).dot(p[t[3]] - p[t[0]]);
}

inline void orientPositive(Tets& m)
{
    for (auto& t : m.tets)
    {
        if (tetOrient(m, t) < 0) std::swap(t[1], t[2]);
    }
}

// nx*ny*nz unit cubes of size h, each split into 6 tets around its main diagonal;
// interior points jittered by up to jitter*h (deterministic).
inline Tets kuhnBlock(int nx, int ny, int nz, double h = 1.0, double jitter = 0.0,
                      unsigned seed = 7)
{
    Tets m;
    auto id = [&](int i, int j, int k) { return label(i + (nx + 1) * (j + (ny + 1) * k)); };
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
            {
                Point p(i * h, j * h, k * h);
                const double dx = u(rng), dy = u(rng), dz = u(rng);
                if (i > 0 && i < nx) p.x() += dx;
                if (j > 0 && j < ny) p.y() += dy;
                if (k > 0 && k < nz) p.z() += dz;
                m.points.push_back(p);
            }
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                for (const auto& p : perms)
                {
                    int c[3] = {i, j, k};
                    std::array<label, 4> t;
                    t[0] = id(c[0], c[1], c[2]);
                    for (int s = 0; s < 3; ++s)
                    {
                        ++c[p[s]];
                        t[s + 1] = id(c[0], c[1], c[2]);
                    }
                    m.tets.push_back(t);
                }
    orientPositive(m);
    return m;
}

// BCC lattice over n^3 cubes of size h: cube corners and cube centres; 4 tets per
// internal cube face (the two centres and one edge of the face); each boundary cube
// face closes with 2 tets (its centre and the face split along a diagonal).
inline Tets bccBlock(int n, double h = 1.0)
{
    Tets m;
    auto corner = [&](int i, int j, int k) { return label(i + (n + 1) * (j + (n + 1) * k)); };
    const label nCorners = (n + 1) * (n + 1) * (n + 1);
    auto centre = [&](int i, int j, int k) { return label(nCorners + i + n * (j + n * k)); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) m.points.emplace_back(i * h, j * h, k * h);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                m.points.emplace_back((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (int axis = 0; axis < 3; ++axis)
                    for (int side = 0; side < 2; ++side)
                    {
                        // The face of cube (i,j,k) on `side` of `axis`: its 4 corners in a loop.
                        int c[3] = {i, j, k};
                        int q[4][3];
                        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
                        const int loop[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
                        for (int s = 0; s < 4; ++s)
                        {
                            q[s][axis] = c[axis] + side;
                            q[s][a1] = c[a1] + loop[s][0];
                            q[s][a2] = c[a2] + loop[s][1];
                        }
                        label qv[4];
                        for (int s = 0; s < 4; ++s) qv[s] = corner(q[s][0], q[s][1], q[s][2]);
                        int nb[3] = {i, j, k};
                        nb[axis] += side ? 1 : -1;
                        const bool inside = nb[axis] >= 0 && nb[axis] < n;
                        const label me = centre(i, j, k);
                        if (inside)
                        {
                            if (side == 0) continue; // made once, from the lower cube
                            const label other = centre(nb[0], nb[1], nb[2]);
                            for (int s = 0; s < 4; ++s)
                                m.tets.push_back({me, other, qv[s], qv[(s + 1) % 4]});
                        }
                        else
                        {
                            m.tets.push_back({me, qv[0], qv[1], qv[2]});
                            m.tets.push_back({me, qv[0], qv[2], qv[3]});
                        }
                    }
    orientPositive(m);
    return m;
}

// OpenFOAM layout: one cell per tet, internal faces by (owner, neighbour), boundary
// faces grouped by patchOf(face centre) (default: one patch "walls").
inline PolyMesh toTetPolyMesh(const Tets& m, std::function<label(const Point&)> patchOf = nullptr,
                              std::vector<std::string> patchNames = {"walls"})
{
    constexpr int outward[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    std::map<std::array<label, 3>, std::vector<std::pair<label, int>>> faces;
    for (label t = 0; t < static_cast<label>(m.tets.size()); ++t)
        for (int k = 0; k < 4; ++k)
        {
            std::array<label, 3> s = {m.tets[t][outward[k][0]], m.tets[t][outward[k][1]],
                                      m.tets[t][outward[k][2]]};
            std::sort(s.begin(), s.end());
            faces[s].push_back({t, k});
        }
    struct F
    {
        label patch, own, nei;
        std::array<label, 3> v;
    };
    std::vector<F> internal, boundary;
    for (const auto& [key, users] : faces)
    {
        const auto [t, k] = users[0];
        const auto& tv = m.tets[t];
        std::array<label, 3> v = {tv[outward[k][0]], tv[outward[k][1]], tv[outward[k][2]]};
        if (users.size() == 2)
        {
            internal.push_back({0, std::min(t, users[1].first), std::max(t, users[1].first), v});
            if (users[1].first < t) std::swap(internal.back().v[1], internal.back().v[2]);
        }
        else
        {
            const Point c = (m.points[v[0]] + m.points[v[1]] + m.points[v[2]]) / 3.0;
            boundary.push_back({patchOf ? patchOf(c) : 0, t, -1, v});
        }
    }
    std::sort(internal.begin(), internal.end(),
              [](const F& a, const F& b)
              { return a.own != b.own ? a.own < b.own : a.nei < b.nei; });
    std::stable_sort(boundary.begin(), boundary.end(),
                     [](const F& a, const F& b)
                     { return a.patch != b.patch ? a.patch < b.patch : a.own < b.own; });
    PolyMesh mesh;
    mesh.points = m.points;
    for (const auto& f : internal) mesh.addFace(f.v, f.own, f.nei);
    for (const auto& f : boundary) mesh.addFace(f.v, f.own, -1);
    label start = mesh.nInternalFaces();
    for (label p = 0; p < static_cast<label>(patchNames.size()); ++p)
    {
        Patch patch;
        patch.name = patchNames[p];
        patch.type = "wall";
        patch.start = start;
        patch.size = static_cast<label>(std::count_if(boundary.begin(), boundary.end(),
                                                      [p](const F& f) { return f.patch == p; }));
        start += patch.size;
        mesh.patches.push_back(patch);
    }
    mesh.setNCells(static_cast<label>(m.tets.size()));
    return mesh;
}

// Patch by the side of the unit-spaced box [0,L]^3 a boundary point lies on.
inline std::function<label(const Point&)> sidePatches(double L)
{
    return [L](const Point& c)
    {
        const double eps = 1e-9 * L;
        if (c.x() < eps) return label(0);
        if (c.x() > L - eps) return label(1);
        if (c.y() < eps) return label(2);
        if (c.y() > L - eps) return label(3);
        if (c.z() < eps) return label(4);
        return label(5);
    };
}
inline std::vector<std::string> sidePatchNames()
{
    return {"xMin", "xMax", "yMin", "yMax", "zMin", "zMax"};
}
} // namespace pm::test
