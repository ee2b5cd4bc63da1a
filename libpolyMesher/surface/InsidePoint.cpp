#include "surface/InsidePoint.hpp"

#include <vector>

namespace pm
{
bool isInsideByParity(const SurfaceSearch& search, const Point& p)
{
    const BoundBox box = search.bounds();
    const double reach = 2.0 * box.mag() + (p - box.centre()).norm();
    // Slightly skewed directions so that rays rarely run along edges or faces of
    // axis-aligned geometry.
    const Vector directions[3] = {Vector(1, 0.0123, 0.0071).normalized(),
                                  Vector(0.0093, 1, 0.0157).normalized(),
                                  Vector(0.0111, 0.0067, 1).normalized()};
    int votes = 0;
    std::vector<SegmentHit> hits;
    for (const Vector& d : directions)
    {
        hits.clear();
        search.allIntersections(p, p + reach * d, hits);
        if (hits.size() % 2 == 1) ++votes;
    }
    return votes >= 2;
}

std::optional<Point> deepInsidePoint(const SurfaceSearch& search, int n)
{
    const BoundBox box = search.bounds();
    if (box.empty() || n < 1) return std::nullopt;
    std::optional<Point> best;
    double bestDistSqr = -1;
    for (int i = 0; i < n; ++i)
    {
        for (int j = 0; j < n; ++j)
        {
            for (int k = 0; k < n; ++k)
            {
                const Vector t((i + 0.5) / n, (j + 0.5) / n, (k + 0.5) / n);
                const Point p = box.min + box.span().cwiseProduct(t);
                const NearestHit near = search.nearest(p);
                if (!near.hit() || near.distanceSqr <= bestDistSqr) continue;
                if (!isInsideByParity(search, p)) continue;
                best = p;
                bestDistSqr = near.distanceSqr;
            }
        }
    }
    return best;
}
} // namespace pm
