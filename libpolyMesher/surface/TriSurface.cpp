#include "surface/TriSurface.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace pm
{
BoundBox TriSurface::bounds() const
{
    BoundBox b;
    for (const Point& p : points) b.add(p);
    return b;
}

label TriSurface::findPatch(const std::string& name) const
{
    for (label i = 0; i < nPatches(); ++i)
        if (patches[i].name == name) return i;
    return noLabel;
}

label TriSurface::findOrAddPatch(const std::string& name)
{
    label i = findPatch(name);
    if (i != noLabel) return i;
    patches.push_back({name, "patch"});
    return nPatches() - 1;
}

std::vector<label> TriSurface::patchSizes() const
{
    std::vector<label> n(patches.size(), 0);
    for (label p : trianglePatch)
        if (p >= 0 && p < nPatches()) ++n[p];
    return n;
}

Vector TriSurface::areaNormal(label t) const
{
    const auto& f = triangles[t];
    return 0.5 * (points[f[1]] - points[f[0]]).cross(points[f[2]] - points[f[0]]);
}

Point TriSurface::centre(label t) const
{
    const auto& f = triangles[t];
    return (points[f[0]] + points[f[1]] + points[f[2]]) / 3.0;
}

label mergeCoincidentPoints(TriSurface& s, double relTol)
{
    const label n = s.nPoints();
    if (n == 0) return 0;
    const BoundBox bb = s.bounds();
    const double tol = std::max(relTol * bb.mag(), ROOTVSMALL);
    const double tolSqr = tol * tol;

    // Hash grid with cells of the tolerance: a point's partners lie in the 27 cells
    // around it. Points are visited in input order, so the result does not depend on
    // hashing or threads.
    auto cellOf = [&](const Point& p)
    {
        std::array<std::int64_t, 3> c;
        for (int d = 0; d < 3; ++d)
            c[d] = static_cast<std::int64_t>(std::floor((p[d] - bb.min[d]) / tol));
        return c;
    };
    auto key = [](std::int64_t x, std::int64_t y, std::int64_t z)
    {
        // Mix: cells can be far apart, so combine the three coordinates by hashing.
        std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull;
        h ^= static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
        h ^= static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
        return h;
    };

    std::unordered_multimap<std::uint64_t, label> grid;
    grid.reserve(static_cast<size_t>(n));
    std::vector<label> newIndex(n, noLabel);
    std::vector<Point> kept;
    kept.reserve(n);
    for (label i = 0; i < n; ++i)
    {
        const Point& p = s.points[i];
        const auto c = cellOf(p);
        label found = noLabel;
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz)
                {
                    auto range = grid.equal_range(key(c[0] + dx, c[1] + dy, c[2] + dz));
                    for (auto it = range.first; it != range.second; ++it)
                    {
                        const label k = it->second;
                        if ((kept[k] - p).squaredNorm() <= tolSqr &&
                            (found == noLabel || k < found))
                            found = k;
                    }
                }
        if (found == noLabel)
        {
            found = static_cast<label>(kept.size());
            kept.push_back(p);
            grid.emplace(key(c[0], c[1], c[2]), found);
        }
        newIndex[i] = found;
    }
    const label removed = n - static_cast<label>(kept.size());
    if (removed == 0) return 0;

    s.points = std::move(kept);
    for (auto& f : s.triangles)
        for (label& v : f) v = newIndex[v];
    for (auto& e : s.featureEdges)
        for (label& v : e) v = newIndex[v];
    for (auto& ps : s.pointSubsets)
        for (label& v : ps.items) v = newIndex[v];
    return removed;
}
} // namespace pm
