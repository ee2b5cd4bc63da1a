#include "fitting/NearestSurface.hpp"

#include <algorithm>
#include <cmath>

namespace pm
{
Point closestPointOnSegment(const Point& p, const Point& a, const Point& b)
{
    const Vector ab = b - a;
    const double l2 = ab.squaredNorm();
    if (l2 <= VSMALL) return a;
    const double t = std::clamp((p - a).dot(ab) / l2, 0.0, 1.0);
    return a + t * ab;
}

Point closestPointOnTriangle(const Point& p, const Point& a, const Point& b, const Point& c)
{
    const Vector ab = b - a;
    const Vector ac = c - a;
    const Vector ap = p - a;
    const double d1 = ab.dot(ap);
    const double d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;
    const Vector bp = p - b;
    const double d3 = ab.dot(bp);
    const double d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    {
        const double den = d1 - d3;
        return den > VSMALL ? Point(a + (d1 / den) * ab) : a;
    }
    const Vector cp = p - c;
    const double d5 = ab.dot(cp);
    const double d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    {
        const double den = d2 - d6;
        return den > VSMALL ? Point(a + (d2 / den) * ac) : a;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    {
        const double den = (d4 - d3) + (d5 - d6);
        return den > VSMALL ? Point(b + ((d4 - d3) / den) * (c - b)) : b;
    }
    const double sum = va + vb + vc;
    if (std::abs(sum) <= VSMALL)
    {
        // Degenerate triangle: nearest of its edges.
        Point best = closestPointOnSegment(p, a, b);
        for (const Point& q : {closestPointOnSegment(p, b, c), closestPointOnSegment(p, c, a)})
        {
            if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
        }
        return best;
    }
    const double v = vb / sum;
    const double w = vc / sum;
    return a + v * ab + w * ac;
}

NearestHit BruteForceNearest::nearest(const Point& p) const
{
    NearestHit hit;
    hit.distanceSqr = GREAT * GREAT;
    for (label t = 0; t < surface_.nTriangles(); ++t)
    {
        const auto& tri = surface_.triangles[t];
        const Point q = closestPointOnTriangle(p, surface_.points[tri[0]], surface_.points[tri[1]],
                                               surface_.points[tri[2]]);
        const double d2 = (q - p).squaredNorm();
        if (d2 < hit.distanceSqr)
        {
            hit.distanceSqr = d2;
            hit.point = q;
            hit.triangle = t;
            hit.patch = surface_.trianglePatch.empty() ? 0 : surface_.trianglePatch[t];
        }
    }
    return hit;
}
} // namespace pm
