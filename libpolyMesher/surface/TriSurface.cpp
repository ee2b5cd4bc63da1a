#include "surface/TriSurface.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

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

    // Each point joins the lowest-numbered kept point within tol, else is kept itself: points
    // in input order, so the result does not depend on hashing or threads. The kept points
    // are found through a grid of cells four tolerances wide, hashed into a flat table with a
    // list of its kept points per cell: a point's partners lie in the cells its tolerance box
    // overlaps, one to eight of them (a multimap probed in 27 cells was half the time of
    // reading a 5-million-triangle surface).
    const double width = 4.0 * tol;
    auto cellOf = [&](double x, int d)
    { return static_cast<std::int64_t>(std::floor((x - bb.min[d]) / width)); };
    auto key = [](std::int64_t x, std::int64_t y, std::int64_t z)
    {
        std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull;
        h ^= static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
        h ^= static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
        return h;
    };
    // Open addressing on the cells' keys; head: the last kept point put in the cell, next:
    // the one before it in the same cell. Keys that collide share a list (the distance test
    // sorts them out).
    std::size_t capacity = 1u << 12, nCells = 0;
    std::vector<std::uint64_t> slotKey(capacity);
    std::vector<label> slotHead(capacity, noLabel);
    auto slotOf = [&](std::uint64_t k)
    {
        std::size_t i = (k ^ (k >> 29)) & (capacity - 1);
        while (slotHead[i] != noLabel && slotKey[i] != k) i = (i + 1) & (capacity - 1);
        return i;
    };
    auto grow = [&]()
    {
        std::vector<std::uint64_t> oldKey(2 * capacity);
        std::vector<label> oldHead(2 * capacity, noLabel);
        oldKey.swap(slotKey);
        oldHead.swap(slotHead);
        capacity *= 2;
        for (std::size_t j = 0; j < oldHead.size(); ++j)
        {
            if (oldHead[j] == noLabel) continue;
            const std::size_t i = slotOf(oldKey[j]);
            slotKey[i] = oldKey[j];
            slotHead[i] = oldHead[j];
        }
    };
    std::vector<label> newIndex(n, noLabel);
    std::vector<Point> kept;
    std::vector<label> next;
    for (label i = 0; i < n; ++i)
    {
        const Point& p = s.points[i];
        // A hair beyond tol, so rounding in the cell index cannot drop a partner.
        std::int64_t lo[3], hi[3];
        for (int d = 0; d < 3; ++d)
        {
            lo[d] = cellOf(p[d] - 1.01 * tol, d);
            hi[d] = cellOf(p[d] + 1.01 * tol, d);
        }
        label found = noLabel;
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
            for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
                for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
                {
                    const std::size_t slot = slotOf(key(x, y, z));
                    for (label k = slotHead[slot]; k != noLabel; k = next[k])
                    {
                        if ((kept[k] - p).squaredNorm() <= tolSqr &&
                            (found == noLabel || k < found))
                            found = k;
                    }
                }
        if (found == noLabel)
        {
            found = static_cast<label>(kept.size());
            kept.push_back(p);
            const std::uint64_t k = key(cellOf(p[0], 0), cellOf(p[1], 1), cellOf(p[2], 2));
            std::size_t slot = slotOf(k);
            if (slotHead[slot] == noLabel && 2 * (nCells + 1) > capacity)
            {
                grow();
                slot = slotOf(k);
            }
            nCells += slotHead[slot] == noLabel;
            slotKey[slot] = k;
            next.push_back(slotHead[slot]);
            slotHead[slot] = found;
        }
        newIndex[i] = found;
    }
    const label removed = n - static_cast<label>(kept.size());
    if (removed == 0) return 0;

    replacePoints(s, std::move(kept), newIndex);
    return removed;
}

void replacePoints(TriSurface& s, std::vector<Point> points, const std::vector<label>& newIndex)
{
    s.points = std::move(points);
    for (auto& f : s.triangles)
        for (label& v : f) v = newIndex[v];
    for (auto& e : s.featureEdges)
        for (label& v : e) v = newIndex[v];
    for (auto& ps : s.pointSubsets)
        for (label& v : ps.items) v = newIndex[v];
}
} // namespace pm
