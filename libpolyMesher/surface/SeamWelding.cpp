#include "surface/SeamWelding.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "surface/SurfaceEdges.hpp"

namespace pm
{
SeamWeldResult weldOpenSeams(TriSurface& s, const SeamWeldOptions& options)
{
    SeamWeldResult res;
    const label n = s.nPoints();
    if (n == 0 || !(options.maxGap > 0.0) || !(options.edgeFraction > 0.0)) return res;
    const SurfaceEdges edges(s);
    // Per point, the shortest open edge at it (0: on none).
    std::vector<double> shortest(n, 0.0);
    bool anyOpen = false;
    for (label e = 0; e < edges.nEdges(); ++e)
    {
        if (edges.nFaces(e) != 1) continue;
        const auto [a, b] = edges.edges[e];
        const double l = (s.points[a] - s.points[b]).norm();
        if (!(l > 0.0)) continue;
        for (label v : {a, b}) shortest[v] = shortest[v] > 0.0 ? std::min(shortest[v], l) : l;
        anyOpen = true;
        ++res.nOpenEdgesBefore;
    }
    if (!anyOpen) return res;
    auto gapAt = [&](label v)
    { return std::min(options.maxGap, options.edgeFraction * shortest[v]); };

    // Triangles of each open-edge point (CSR), to keep two corners of a triangle apart.
    std::vector<label> start(n + 1, 0);
    for (const auto& t : s.triangles)
        for (label v : t)
            if (shortest[v] > 0.0) ++start[v + 1];
    for (label v = 0; v < n; ++v) start[v + 1] += start[v];
    std::vector<label> triOf(start[n]);
    {
        std::vector<label> fill(start.begin(), start.end() - 1);
        for (label t = 0; t < s.nTriangles(); ++t)
            for (label v : s.triangles[t])
                if (shortest[v] > 0.0) triOf[fill[v]++] = t;
    }

    // Kept open-edge points in grid cells as wide as the largest gap.
    double cell = 0.0;
    for (label v = 0; v < n; ++v)
        if (shortest[v] > 0.0) cell = std::max(cell, gapAt(v));
    if (!(cell > 0.0)) return res;
    const BoundBox bb = s.bounds();
    auto cellOf = [&](double x, int d)
    { return static_cast<std::int64_t>(std::floor((x - bb.min[d]) / cell)); };
    auto key = [](std::int64_t x, std::int64_t y, std::int64_t z)
    {
        return (static_cast<std::uint64_t>(x) & 0x1fffff) |
               ((static_cast<std::uint64_t>(y) & 0x1fffff) << 21) |
               ((static_cast<std::uint64_t>(z) & 0x1fffff) << 42);
    };
    std::unordered_map<std::uint64_t, std::vector<label>> grid;

    std::vector<label> target(n);
    for (label v = 0; v < n; ++v) target[v] = v;
    for (label v = 0; v < n; ++v)
    {
        if (!(shortest[v] > 0.0)) continue;
        const Point& p = s.points[v];
        const double gap = gapAt(v);
        label best = noLabel;
        double bestDist = 0.0;
        std::int64_t lo[3], hi[3];
        for (int d = 0; d < 3; ++d)
        {
            lo[d] = cellOf(p[d] - 1.01 * gap, d);
            hi[d] = cellOf(p[d] + 1.01 * gap, d);
        }
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
            for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
                for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
                {
                    const auto it = grid.find(key(x, y, z));
                    if (it == grid.end()) continue;
                    for (label k : it->second)
                    {
                        const double d = (s.points[k] - p).norm();
                        if (d > std::min(gap, gapAt(k)) || (best != noLabel && k > best)) continue;
                        // No triangle of v may already have a corner joined to k.
                        bool shares = false;
                        for (label i = start[v]; i < start[v + 1] && !shares; ++i)
                            for (label w : s.triangles[triOf[i]])
                                shares = shares || (w != v && target[w] == k);
                        if (shares) continue;
                        best = k;
                        bestDist = d;
                    }
                }
        if (best != noLabel)
        {
            target[v] = best;
            ++res.nWelded;
            res.widestGap = std::max(res.widestGap, bestDist);
            continue;
        }
        grid[key(cellOf(p[0], 0), cellOf(p[1], 1), cellOf(p[2], 2))].push_back(v);
    }
    res.nOpenEdgesAfter = res.nOpenEdgesBefore;
    if (res.nWelded == 0) return res;

    // Renumber: the kept points in their order.
    std::vector<label> newIndex(n, noLabel);
    std::vector<Point> kept;
    kept.reserve(n - res.nWelded);
    for (label v = 0; v < n; ++v)
        if (target[v] == v)
            newIndex[v] = static_cast<label>(kept.size()), kept.push_back(s.points[v]);
    for (label v = 0; v < n; ++v) newIndex[v] = newIndex[target[v]];
    replacePoints(s, std::move(kept), newIndex);
    const SurfaceEdges after(s);
    res.nOpenEdgesAfter = 0;
    for (label e = 0; e < after.nEdges(); ++e) res.nOpenEdgesAfter += after.nFaces(e) == 1;
    return res;
}
} // namespace pm
