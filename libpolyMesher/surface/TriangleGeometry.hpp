// TriangleGeometry: the per-triangle tests behind SurfaceSearch and the diagnostics:
// nearest point on a triangle (degenerate triangles included), exact triangle/box
// overlap by separating axes, segment/triangle intersection and a triangle/triangle
// crossing test for self-intersections. Header-only so the BVH loops can inline them.
#pragma once

#include <algorithm>
#include <cmath>

#include "geometry/Vector.hpp"

namespace pm
{
namespace tri
{
// Nearest point to p on the segment a-b (a point if a == b).
inline Point nearestOnSegment(const Point& p, const Point& a, const Point& b)
{
    const Vector ab = b - a;
    const double len2 = ab.squaredNorm();
    if (len2 <= 0.0) return a;
    const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
    return a + t * ab;
}

// Nearest point to p on triangle abc, by the Voronoi regions of its vertices, edges and
// face. A triangle too flat for the barycentric division (area tiny against its edge
// lengths) is treated as its three edges, so collapsed triangles give a finite answer.
inline Point nearestOnTriangle(const Point& p, const Point& a, const Point& b, const Point& c)
{
    const Vector ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;

    const Vector bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return b;

    const Vector cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return c;

    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    {
        const double den = d1 - d3;
        return den > 0.0 ? Point(a + (d1 / den) * ab) : a;
    }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    {
        const double den = d2 - d6;
        return den > 0.0 ? Point(a + (d2 / den) * ac) : a;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    {
        const double den = (d4 - d3) + (d5 - d6);
        return den > 0.0 ? Point(b + ((d4 - d3) / den) * (c - b)) : b;
    }
    const double sum = va + vb + vc;
    const double scale = ab.squaredNorm() * ac.squaredNorm();
    if (!(sum > 1e-14 * scale))
    {
        // (Nearly) degenerate: the nearest of the three edges.
        const Point q0 = nearestOnSegment(p, a, b);
        const Point q1 = nearestOnSegment(p, b, c);
        const Point q2 = nearestOnSegment(p, c, a);
        const double e0 = (q0 - p).squaredNorm(), e1 = (q1 - p).squaredNorm(),
                     e2 = (q2 - p).squaredNorm();
        if (e0 <= e1 && e0 <= e2) return q0;
        return e1 <= e2 ? q1 : q2;
    }
    const double v = vb / sum, w = vc / sum;
    return a + v * ab + w * ac;
}

// Squared distance from p to the box (0 inside).
inline double boxDistanceSqr(const Point& p, const double* lo, const double* hi)
{
    double d2 = 0.0;
    for (int i = 0; i < 3; ++i)
    {
        const double e = p[i] < lo[i] ? lo[i] - p[i] : (p[i] > hi[i] ? p[i] - hi[i] : 0.0);
        d2 += e * e;
    }
    return d2;
}

// Does triangle abc intersect the closed box (centre, halfSize)? Separating-axis test
// over the 13 candidate axes (3 box normals, the triangle normal, 9 edge crosses);
// touching counts as intersecting. Works for collapsed triangles: the edge crosses
// then cover the segment's axes.
inline bool triangleOverlapsBox(const Point& a, const Point& b, const Point& c, const Point& centre,
                                const Vector& half)
{
    const Vector v0 = a - centre, v1 = b - centre, v2 = c - centre;
    // Box normals.
    for (int i = 0; i < 3; ++i)
    {
        const double mn = std::min({v0[i], v1[i], v2[i]});
        const double mx = std::max({v0[i], v1[i], v2[i]});
        if (mn > half[i] || mx < -half[i]) return false;
    }
    const Vector e[3] = {v1 - v0, v2 - v1, v0 - v2};
    // Edge crosses: axis = unit_i x e_j.
    for (int j = 0; j < 3; ++j)
    {
        for (int i = 0; i < 3; ++i)
        {
            Vector axis = Vector::Zero();
            const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
            axis[i1] = -e[j][i2];
            axis[i2] = e[j][i1];
            const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
            const double r = half[i1] * std::abs(axis[i1]) + half[i2] * std::abs(axis[i2]);
            const double mn = std::min({p0, p1, p2}), mx = std::max({p0, p1, p2});
            if (mn > r || mx < -r) return false;
        }
    }
    // Triangle normal. For a collapsed triangle it is round-off noise and the edge
    // axes above already decide, so it is skipped.
    const Vector n = e[0].cross(e[1]);
    if (n.squaredNorm() <= 1e-24 * e[0].squaredNorm() * e[1].squaredNorm()) return true;
    const double d = n.dot(v0);
    const double r = half[0] * std::abs(n[0]) + half[1] * std::abs(n[1]) + half[2] * std::abs(n[2]);
    return std::abs(d) <= r;
}

// Segment p-q against triangle abc (Moller-Trumbore, both sides). Returns true with the
// segment parameter t in [0,1] when they cross; a segment in the triangle's plane gives
// no hit.
inline bool segmentHitsTriangle(const Point& p, const Point& q, const Point& a, const Point& b,
                                const Point& c, double& t)
{
    const Vector dir = q - p;
    const Vector e1 = b - a, e2 = c - a;
    const Vector h = dir.cross(e2);
    const double det = e1.dot(h);
    const double scale = dir.norm() * e1.norm() * e2.norm();
    if (!(std::abs(det) > 1e-14 * scale)) return false;
    const double inv = 1.0 / det;
    const Vector s = p - a;
    const double u = inv * s.dot(h);
    const double tol = 1e-12;
    if (u < -tol || u > 1.0 + tol) return false;
    const Vector qv = s.cross(e1);
    const double v = inv * dir.dot(qv);
    if (v < -tol || u + v > 1.0 + tol) return false;
    t = inv * e2.dot(qv);
    return t >= -tol && t <= 1.0 + tol;
}

// Signed volume (times 6) of tetrahedron abcd.
inline double orient3d(const Point& a, const Point& b, const Point& c, const Point& d)
{
    return (b - a).cross(c - a).dot(d - a);
}

// Does the segment p-q cross the interior of triangle abc properly (strictly: no
// touching, no coplanar overlap)? Sign tests with a tolerance relative to the sizes.
inline bool segmentCrossesTriangleStrict(const Point& p, const Point& q, const Point& a,
                                         const Point& b, const Point& c, double tol)
{
    const double sp = orient3d(a, b, c, p), sq = orient3d(a, b, c, q);
    if (!((sp > tol && sq < -tol) || (sp < -tol && sq > tol))) return false;
    const double s1 = orient3d(p, q, a, b), s2 = orient3d(p, q, b, c), s3 = orient3d(p, q, c, a);
    return (s1 > tol && s2 > tol && s3 > tol) || (s1 < -tol && s2 < -tol && s3 < -tol);
}
} // namespace tri
} // namespace pm
