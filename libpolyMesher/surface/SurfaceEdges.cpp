#include "surface/SurfaceEdges.hpp"

#include <algorithm>
#include <tuple>

#include <tbb/parallel_sort.h>

namespace pm
{
SurfaceEdges::SurfaceEdges(const TriSurface& s)
{
    struct Side
    {
        label a, b, tri;
        int k;
    };
    std::vector<Side> sides;
    sides.reserve(3 * static_cast<size_t>(s.nTriangles()));
    triangleEdges.assign(s.nTriangles(), {noLabel, noLabel, noLabel});
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        const auto& f = s.triangles[t];
        for (int k = 0; k < 3; ++k)
        {
            const label p = f[k], q = f[(k + 1) % 3];
            if (p == q) continue;
            sides.push_back({std::min(p, q), std::max(p, q), t, k});
        }
    }
    // In parallel: the sides are distinct, so the order is that of a serial sort.
    tbb::parallel_sort(sides.begin(), sides.end(),
                       [](const Side& x, const Side& y)
                       { return std::tie(x.a, x.b, x.tri, x.k) < std::tie(y.a, y.b, y.tri, y.k); });
    edgeFaceStart.push_back(0);
    for (size_t i = 0; i < sides.size();)
    {
        size_t j = i;
        const label e = static_cast<label>(edges.size());
        edges.push_back({sides[i].a, sides[i].b});
        while (j < sides.size() && sides[j].a == sides[i].a && sides[j].b == sides[i].b)
        {
            triangleEdges[sides[j].tri][sides[j].k] = e;
            // A triangle appears once per edge even if it repeats it (a collapsed one).
            if (edgeFaces.size() == static_cast<size_t>(edgeFaceStart.back()) ||
                edgeFaces.back() != sides[j].tri)
                edgeFaces.push_back(sides[j].tri);
            ++j;
        }
        edgeFaceStart.push_back(static_cast<label>(edgeFaces.size()));
        i = j;
    }
}

label SurfaceEdges::find(label a, label b) const
{
    const std::array<label, 2> key{std::min(a, b), std::max(a, b)};
    auto it = std::lower_bound(edges.begin(), edges.end(), key);
    if (it == edges.end() || *it != key) return noLabel;
    return static_cast<label>(it - edges.begin());
}

int SurfaceEdges::direction(const TriSurface& s, label t, const std::array<label, 2>& e)
{
    const auto& f = s.triangles[t];
    for (int k = 0; k < 3; ++k)
    {
        const label p = f[k], q = f[(k + 1) % 3];
        if (p == e[0] && q == e[1]) return 1;
        if (p == e[1] && q == e[0]) return -1;
    }
    return 0;
}
} // namespace pm
