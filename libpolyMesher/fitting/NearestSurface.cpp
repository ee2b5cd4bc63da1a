#include "fitting/NearestSurface.hpp"

#include "surface/TriangleGeometry.hpp"

#include <algorithm>
#include <cmath>

namespace pm
{
// The geometry lives in surface/TriangleGeometry.hpp (the BVH uses the same); these
// names stay for the fitting code and its tests.
Point closestPointOnSegment(const Point& p, const Point& a, const Point& b)
{
    return tri::nearestOnSegment(p, a, b);
}

Point closestPointOnTriangle(const Point& p, const Point& a, const Point& b, const Point& c)
{
    return tri::nearestOnTriangle(p, a, b, c);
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
