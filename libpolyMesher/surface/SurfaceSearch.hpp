// SurfaceSearch: the geometric queries the octree and the boundary fitting ask
// millions of times (nearest point, box and segment intersection, triangles within a
// radius), answered by a bounding-volume hierarchy over the triangles. Built once;
// every query is const and safe to call from many threads at once.
#pragma once

#include <vector>

#include "surface/TriSurface.hpp"
#include "surface/TriangleGeometry.hpp"

namespace pm
{
struct NearestHit
{
    label triangle = noLabel; // noLabel if nothing within the search radius
    label patch = noLabel;
    Point point = Point::Zero();
    double distanceSqr = 0.0;
    bool hit() const { return triangle != noLabel; }
};

struct SegmentHit
{
    label triangle = noLabel;
    double t = 0.0; // position along the segment, 0..1
    Point point = Point::Zero();
};

class SurfaceSearch
{
public:
    // The surface must outlive the search.
    explicit SurfaceSearch(const TriSurface& surface);
    ~SurfaceSearch();
    SurfaceSearch(const SurfaceSearch&) = delete;
    SurfaceSearch& operator=(const SurfaceSearch&) = delete;

    const TriSurface& surface() const { return surface_; }

    // Nearest point on the surface within sqrt(maxDistanceSqr).
    NearestHit nearest(const Point& p, double maxDistanceSqr = GREAT * GREAT) const;
    // Nearest point among triangles of one patch only (patch >= 0).
    NearestHit nearestOnPatch(const Point& p, label patch,
                              double maxDistanceSqr = GREAT * GREAT) const;

    // Does any triangle intersect the closed box? (exact separating-axis test)
    bool intersectsBox(const BoundBox& box) const;
    // Every triangle intersecting the box (appended to out, sorted ascending).
    void trianglesInBox(const BoundBox& box, std::vector<label>& out) const;
    // Every triangle whose bounding box overlaps the box (appended, in leaf order): the
    // broad phase of a test that is exact anyway (the self-intersection test), without the
    // separating-axis test and the sort of trianglesInBox.
    void trianglesNearBox(const BoundBox& box, std::vector<label>& out) const;
    // Is there a triangle within radius of p for which test(triangle) holds? The test runs
    // before the distance, so a cheap one spares most exact distances (a cell's radius holds
    // thousands of triangles of a finely tessellated surface).
    template <class Test> bool anyWithinRadius(const Point& p, double radius, Test&& test) const;
    // Triangles within radius of p (appended, sorted ascending).
    void trianglesWithinRadius(const Point& p, double radius, std::vector<label>& out) const;

    // First intersection along a -> b, and all of them (sorted by t).
    SegmentHit firstIntersection(const Point& a, const Point& b) const;
    void allIntersections(const Point& a, const Point& b, std::vector<SegmentHit>& out) const;

    // Bounding box of all triangles (empty box for an empty surface).
    BoundBox bounds() const;
    label nNodes() const { return static_cast<label>(nodes_.size()); }

    // Brute-force versions of the queries (every triangle), the oracle for the tests
    // and the baseline of bench/surfaceSearch.
    NearestHit nearestBruteForce(const Point& p, double maxDistanceSqr = GREAT * GREAT) const;
    void trianglesInBoxBruteForce(const BoundBox& box, std::vector<label>& out) const;

    // Leaf size of the hierarchy: at most this many triangles per leaf.
    static constexpr int leafSize = 4;

    // The nodes: a box, then either a leaf (first triangle in order_, count > 0) or
    // an inner node (count == 0, children at index+1 and at `second`). Public so the
    // layout is documented; not for use outside SurfaceSearch.
    struct Node
    {
        double lo[3], hi[3];
        label first; // leaf: first position in order_; inner: index of second child
        label count; // leaf: number of triangles; 0 for an inner node
    };

private:
    // Triangle corners stored in leaf order, so a leaf's triangles are contiguous.
    struct Corners
    {
        Point a, b, c;
    };
    template <class Visit> void visitBox(const BoundBox& box, Visit&& visit) const;
    // visit(i, radius squared) for the triangles at positions i of the leaves within radius of
    // p; true from visit stops the walk (and is returned).
    template <class Visit> bool visitRadius(const Point& p, double radius, Visit&& visit) const;
    NearestHit nearestImpl(const Point& p, double maxDistanceSqr, label patch) const;
    label build(label first, label last, std::vector<Point>& centres, std::vector<BoundBox>& boxes,
                int depth);

    const TriSurface& surface_;
    std::vector<Node> nodes_;
    std::vector<label> order_;     // triangle indices in leaf order
    std::vector<Corners> corners_; // corners of order_[i]
};

template <class Visit>
bool SurfaceSearch::visitRadius(const Point& p, double radius, Visit&& visit) const
{
    if (nodes_.empty() || !(radius >= 0.0)) return false;
    const double r2 = radius * radius;
    label stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0)
    {
        const label ni = stack[--top];
        const Node& node = nodes_[ni];
        if (tri::boxDistanceSqr(p, node.lo, node.hi) > r2) continue;
        if (node.count > 0)
        {
            for (label i = node.first; i < node.first + node.count; ++i)
                if (visit(i, r2)) return true;
            continue;
        }
        stack[top++] = node.first;
        stack[top++] = ni + 1;
    }
    return false;
}

template <class Test>
bool SurfaceSearch::anyWithinRadius(const Point& p, double radius, Test&& test) const
{
    return visitRadius(p, radius,
                       [&](label i, double r2)
                       {
                           if (!test(order_[i])) return false;
                           const Corners& c = corners_[i];
                           return (tri::nearestOnTriangle(p, c.a, c.b, c.c) - p).squaredNorm() <=
                                  r2;
                       });
}
} // namespace pm
