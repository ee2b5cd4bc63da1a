// NearestSurface: the one question the fitting asks of the geometry (nearest point on
// the surface, with its triangle and patch). An interface, so the fitting runs on the
// BVH of SurfaceSearch in production and on a brute-force scan in small tests.
#pragma once

#include <memory>

#include "surface/SurfaceSearch.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
class NearestSurface
{
public:
    virtual ~NearestSurface() = default;
    virtual const TriSurface& surface() const = 0;
    // Must be safe to call from many threads at once.
    virtual NearestHit nearest(const Point& p) const = 0;
    // The search structure behind it, if it has one (other queries of the surface reuse it
    // instead of building their own: a second one of a large surface doubled its memory).
    virtual const SurfaceSearch* search() const { return nullptr; }
};

// Closest point to p on triangle (a, b, c), by its Voronoi regions.
Point closestPointOnTriangle(const Point& p, const Point& a, const Point& b, const Point& c);
// Closest point to p on segment (a, b).
Point closestPointOnSegment(const Point& p, const Point& a, const Point& b);

// Scans every triangle: the oracle for tests and for very small surfaces.
class BruteForceNearest : public NearestSurface
{
public:
    explicit BruteForceNearest(const TriSurface& surface) : surface_(surface) {}
    const TriSurface& surface() const override { return surface_; }
    NearestHit nearest(const Point& p) const override;

private:
    const TriSurface& surface_;
};

// Over SurfaceSearch (the BVH of the surface module).
class SearchNearest : public NearestSurface
{
public:
    explicit SearchNearest(const SurfaceSearch& search) : search_(search) {}
    const TriSurface& surface() const override { return search_.surface(); }
    NearestHit nearest(const Point& p) const override;
    const SurfaceSearch* search() const override { return &search_; }

private:
    const SurfaceSearch& search_;
};
} // namespace pm
