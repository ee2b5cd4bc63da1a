#include "surface/SurfaceSearch.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "surface/TriangleGeometry.hpp"

namespace pm
{
namespace
{
// Fixed-size traversal stack: the tree depth is at most maxSahDepth + log2(n / leafSize)
// (see build), below 128 for any surface that fits in 32-bit labels.
constexpr int maxSahDepth = 64;
constexpr int stackSize = 128;

bool segmentOverlapsBox(const Point& a, const Vector& dir, const double* lo, const double* hi)
{
    double t0 = 0.0, t1 = 1.0;
    for (int i = 0; i < 3; ++i)
    {
        if (dir[i] == 0.0)
        {
            if (a[i] < lo[i] || a[i] > hi[i]) return false;
            continue;
        }
        const double inv = 1.0 / dir[i];
        double tn = (lo[i] - a[i]) * inv, tf = (hi[i] - a[i]) * inv;
        if (tn > tf) std::swap(tn, tf);
        t0 = std::max(t0, tn);
        t1 = std::min(t1, tf);
        if (t0 > t1 * (1.0 + 1e-12) + 1e-300) return false;
    }
    return true;
}
} // namespace

SurfaceSearch::SurfaceSearch(const TriSurface& surface) : surface_(surface)
{
    const label n = surface.nTriangles();
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), 0);
    if (n == 0) return;
    std::vector<Point> centres(n);
    std::vector<BoundBox> boxes(n);
    for (label t = 0; t < n; ++t)
    {
        const auto& f = surface.triangles[t];
        BoundBox b;
        for (label v : f) b.add(surface.points[v]);
        boxes[t] = b;
        centres[t] = b.centre();
    }
    nodes_.reserve(2 * (n / leafSize + 1));
    build(0, n, centres, boxes, 0);
    corners_.resize(n);
    for (label i = 0; i < n; ++i)
    {
        const auto& f = surface.triangles[order_[i]];
        corners_[i] = {surface.points[f[0]], surface.points[f[1]], surface.points[f[2]]};
    }
}

SurfaceSearch::~SurfaceSearch() = default;

label SurfaceSearch::build(label first, label last, std::vector<Point>& centres,
                           std::vector<BoundBox>& boxes, int depth)
{
    const label index = static_cast<label>(nodes_.size());
    nodes_.push_back({});
    BoundBox box, centreBox;
    for (label i = first; i < last; ++i)
    {
        box.add(boxes[order_[i]]);
        centreBox.add(centres[order_[i]]);
    }
    for (int d = 0; d < 3; ++d)
    {
        nodes_[index].lo[d] = box.min[d];
        nodes_[index].hi[d] = box.max[d];
    }
    if (last - first <= leafSize)
    {
        nodes_[index].first = first;
        nodes_[index].count = last - first;
        return index;
    }
    // Binned surface-area heuristic over the centres: the split that minimises
    // (area x count) of the two children; ties keep the lower axis and bin, so the tree
    // is the same on every run. A median split along the longest extent is the fallback
    // when all centres fall in one bin.
    const Vector span = centreBox.span();
    constexpr int nBins = 16;
    auto area = [](const BoundBox& b)
    {
        if (b.empty()) return 0.0;
        const Vector d = b.span();
        return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
    };
    int bestAxis = -1, bestBin = -1;
    double bestCost = std::numeric_limits<double>::max();
    // Below maxSahDepth levels only median splits, so the depth (and the traversal
    // stack) stays below maxSahDepth + log2(n).
    for (int axis = 0; axis < 3 && depth < maxSahDepth; ++axis)
    {
        if (!(span[axis] > 0.0)) continue;
        const double scale = nBins / span[axis];
        BoundBox binBox[nBins];
        label binCount[nBins] = {};
        for (label i = first; i < last; ++i)
        {
            const label t = order_[i];
            const int b = std::min(
                nBins - 1, static_cast<int>((centres[t][axis] - centreBox.min[axis]) * scale));
            binBox[b].add(boxes[t]);
            ++binCount[b];
        }
        // Sweep from the right, then from the left.
        double rightArea[nBins];
        label rightCount[nBins];
        BoundBox acc;
        label n = 0;
        for (int b = nBins - 1; b > 0; --b)
        {
            acc.add(binBox[b]);
            n += binCount[b];
            rightArea[b] = area(acc);
            rightCount[b] = n;
        }
        acc = BoundBox();
        n = 0;
        for (int b = 0; b < nBins - 1; ++b)
        {
            acc.add(binBox[b]);
            n += binCount[b];
            if (n == 0 || rightCount[b + 1] == 0) continue;
            const double cost = area(acc) * n + rightArea[b + 1] * rightCount[b + 1];
            if (cost < bestCost)
            {
                bestCost = cost;
                bestAxis = axis;
                bestBin = b;
            }
        }
    }
    label mid;
    if (bestAxis >= 0)
    {
        const double scale = nBins / span[bestAxis];
        auto left = [&](label t)
        {
            return std::min(nBins - 1,
                            static_cast<int>((centres[t][bestAxis] - centreBox.min[bestAxis]) *
                                             scale)) <= bestBin;
        };
        // Stable, so the order inside each side is the input order.
        mid = static_cast<label>(
            std::stable_partition(order_.begin() + first, order_.begin() + last, left) -
            order_.begin());
    }
    else
    {
        int axis = 0;
        if (span[1] > span[axis]) axis = 1;
        if (span[2] > span[axis]) axis = 2;
        mid = first + (last - first) / 2;
        std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + last,
                         [&](label x, label y)
                         {
                             const double cx = centres[x][axis], cy = centres[y][axis];
                             return cx < cy || (cx == cy && x < y);
                         });
    }
    build(first, mid, centres, boxes, depth + 1);
    const label second = build(mid, last, centres, boxes, depth + 1);
    nodes_[index].first = second;
    nodes_[index].count = 0;
    return index;
}

BoundBox SurfaceSearch::bounds() const
{
    if (nodes_.empty()) return {};
    const Node& r = nodes_[0];
    return {Point(r.lo[0], r.lo[1], r.lo[2]), Point(r.hi[0], r.hi[1], r.hi[2])};
}

NearestHit SurfaceSearch::nearestImpl(const Point& p, double maxDistanceSqr, label patch) const
{
    NearestHit hit;
    if (nodes_.empty()) return hit;
    double best = maxDistanceSqr;
    label bestPos = noLabel;
    Point bestPoint = Point::Zero();

    struct Item
    {
        label node;
        double d2;
    };
    Item stack[stackSize];
    int top = 0;
    // Depth first, nearer child first. The nearer child is visited at once instead of
    // being pushed and popped straight away (the same order as a plain stack, so the
    // same answers; 30 % fewer CPU-seconds per query in bench/surfaceSearch).
    label ni = 0;
    double nd2 = tri::boxDistanceSqr(p, nodes_[0].lo, nodes_[0].hi);
    for (;;)
    {
        if (nd2 <= best)
        {
            const Node& node = nodes_[ni];
            if (node.count == 0)
            {
                const label l = ni + 1, r = node.first;
                const double dl = tri::boxDistanceSqr(p, nodes_[l].lo, nodes_[l].hi);
                const double dr = tri::boxDistanceSqr(p, nodes_[r].lo, nodes_[r].hi);
                if (dl <= dr)
                {
                    if (dr <= best) stack[top++] = {r, dr};
                    ni = l;
                    nd2 = dl;
                }
                else
                {
                    if (dl <= best) stack[top++] = {l, dl};
                    ni = r;
                    nd2 = dr;
                }
                continue;
            }
            for (label i = node.first; i < node.first + node.count; ++i)
            {
                if (patch != noLabel && surface_.trianglePatch[order_[i]] != patch) continue;
                const Corners& c = corners_[i];
                const Point q = tri::nearestOnTriangle(p, c.a, c.b, c.c);
                const double d2 = (q - p).squaredNorm();
                // Equal distances: the lower triangle index wins, independent of the tree.
                if (d2 < best ||
                    (d2 == best && bestPos != noLabel && order_[i] < order_[bestPos]) ||
                    (d2 == best && bestPos == noLabel))
                {
                    best = d2;
                    bestPos = i;
                    bestPoint = q;
                }
            }
        }
        if (top == 0) break;
        const Item it = stack[--top];
        ni = it.node;
        nd2 = it.d2;
    }
    if (bestPos != noLabel)
    {
        hit.triangle = order_[bestPos];
        hit.patch = surface_.trianglePatch.empty() ? noLabel : surface_.trianglePatch[hit.triangle];
        hit.point = bestPoint;
        hit.distanceSqr = best;
    }
    return hit;
}

NearestHit SurfaceSearch::nearest(const Point& p, double maxDistanceSqr) const
{
    return nearestImpl(p, maxDistanceSqr, noLabel);
}

NearestHit SurfaceSearch::nearestOnPatch(const Point& p, label patch, double maxDistanceSqr) const
{
    return nearestImpl(p, maxDistanceSqr, patch);
}

NearestHit SurfaceSearch::nearestBruteForce(const Point& p, double maxDistanceSqr) const
{
    NearestHit hit;
    double best = maxDistanceSqr;
    for (label t = 0; t < surface_.nTriangles(); ++t)
    {
        const auto& f = surface_.triangles[t];
        const Point q = tri::nearestOnTriangle(p, surface_.points[f[0]], surface_.points[f[1]],
                                               surface_.points[f[2]]);
        const double d2 = (q - p).squaredNorm();
        if (d2 < best || (d2 == best && hit.triangle == noLabel))
        {
            best = d2;
            hit.triangle = t;
            hit.point = q;
        }
    }
    if (hit.hit())
    {
        hit.distanceSqr = best;
        hit.patch = surface_.trianglePatch.empty() ? noLabel : surface_.trianglePatch[hit.triangle];
    }
    return hit;
}

template <class Visit> void SurfaceSearch::visitBox(const BoundBox& box, Visit&& visit) const
{
    if (nodes_.empty() || box.empty()) return;
    label stack[stackSize];
    int top = 0;
    stack[top++] = 0;
    while (top > 0)
    {
        const Node& node = nodes_[stack[--top]];
        bool overlap = true;
        for (int d = 0; d < 3; ++d)
            if (node.lo[d] > box.max[d] || node.hi[d] < box.min[d]) overlap = false;
        if (!overlap) continue;
        if (node.count > 0)
        {
            for (label i = node.first; i < node.first + node.count; ++i)
                if (visit(i)) return;
            continue;
        }
        stack[top++] = node.first;
        stack[top++] = static_cast<label>(&node - nodes_.data()) + 1;
    }
}

bool SurfaceSearch::intersectsBox(const BoundBox& box) const
{
    const Point c = box.centre();
    const Vector h = 0.5 * box.span();
    bool found = false;
    visitBox(box,
             [&](label i)
             {
                 const Corners& t = corners_[i];
                 found = tri::triangleOverlapsBox(t.a, t.b, t.c, c, h);
                 return found;
             });
    return found;
}

void SurfaceSearch::trianglesInBox(const BoundBox& box, std::vector<label>& out) const
{
    const Point c = box.centre();
    const Vector h = 0.5 * box.span();
    const size_t start = out.size();
    visitBox(box,
             [&](label i)
             {
                 const Corners& t = corners_[i];
                 if (tri::triangleOverlapsBox(t.a, t.b, t.c, c, h)) out.push_back(order_[i]);
                 return false;
             });
    std::sort(out.begin() + start, out.end());
}

void SurfaceSearch::trianglesNearBox(const BoundBox& box, std::vector<label>& out) const
{
    visitBox(box,
             [&](label i)
             {
                 const Corners& t = corners_[i];
                 for (int d = 0; d < 3; ++d)
                 {
                     if (std::min({t.a[d], t.b[d], t.c[d]}) > box.max[d] ||
                         std::max({t.a[d], t.b[d], t.c[d]}) < box.min[d])
                         return false;
                 }
                 out.push_back(order_[i]);
                 return false;
             });
}

void SurfaceSearch::trianglesInBoxBruteForce(const BoundBox& box, std::vector<label>& out) const
{
    if (box.empty()) return;
    const Point c = box.centre();
    const Vector h = 0.5 * box.span();
    for (label t = 0; t < surface_.nTriangles(); ++t)
    {
        const auto& f = surface_.triangles[t];
        if (tri::triangleOverlapsBox(surface_.points[f[0]], surface_.points[f[1]],
                                     surface_.points[f[2]], c, h))
            out.push_back(t);
    }
}

void SurfaceSearch::trianglesWithinRadius(const Point& p, double radius,
                                          std::vector<label>& out) const
{
    const size_t start = out.size();
    visitRadius(p, radius,
                [&](label i, double r2)
                {
                    const Corners& c = corners_[i];
                    if ((tri::nearestOnTriangle(p, c.a, c.b, c.c) - p).squaredNorm() <= r2)
                        out.push_back(order_[i]);
                    return false;
                });
    std::sort(out.begin() + start, out.end());
}

void SurfaceSearch::allIntersections(const Point& a, const Point& b,
                                     std::vector<SegmentHit>& out) const
{
    if (nodes_.empty()) return;
    const Vector dir = b - a;
    const size_t start = out.size();
    label stack[stackSize];
    int top = 0;
    stack[top++] = 0;
    while (top > 0)
    {
        const label ni = stack[--top];
        const Node& node = nodes_[ni];
        if (!segmentOverlapsBox(a, dir, node.lo, node.hi)) continue;
        if (node.count > 0)
        {
            for (label i = node.first; i < node.first + node.count; ++i)
            {
                const Corners& c = corners_[i];
                double t = 0.0;
                if (tri::segmentHitsTriangle(a, b, c.a, c.b, c.c, t))
                {
                    t = std::clamp(t, 0.0, 1.0);
                    out.push_back({order_[i], t, a + t * dir});
                }
            }
            continue;
        }
        stack[top++] = node.first;
        stack[top++] = ni + 1;
    }
    std::sort(out.begin() + start, out.end(),
              [](const SegmentHit& x, const SegmentHit& y)
              { return x.t < y.t || (x.t == y.t && x.triangle < y.triangle); });
}

SegmentHit SurfaceSearch::firstIntersection(const Point& a, const Point& b) const
{
    // As allIntersections, but the segment is shortened to the best hit so far, so
    // nodes beyond it are skipped; ties in t go to the lower triangle index.
    SegmentHit best;
    if (nodes_.empty()) return best;
    const Vector dir = b - a;
    double bestT = 2.0;
    label stack[stackSize];
    int top = 0;
    stack[top++] = 0;
    while (top > 0)
    {
        const label ni = stack[--top];
        const Node& node = nodes_[ni];
        if (!segmentOverlapsBox(a, std::min(bestT, 1.0) * dir, node.lo, node.hi)) continue;
        if (node.count > 0)
        {
            for (label i = node.first; i < node.first + node.count; ++i)
            {
                const Corners& c = corners_[i];
                double t = 0.0;
                if (tri::segmentHitsTriangle(a, b, c.a, c.b, c.c, t))
                {
                    t = std::clamp(t, 0.0, 1.0);
                    if (t < bestT || (t == bestT && order_[i] < best.triangle))
                    {
                        bestT = t;
                        best = {order_[i], t, a + t * dir};
                    }
                }
            }
            continue;
        }
        stack[top++] = node.first;
        stack[top++] = ni + 1;
    }
    return best;
}
} // namespace pm
