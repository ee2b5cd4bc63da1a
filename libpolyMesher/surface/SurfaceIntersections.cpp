#include "surface/SurfaceIntersections.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "surface/SurfaceDiagnostics.hpp"
#include "surface/SurfaceEdges.hpp"
#include "surface/TriangleGeometry.hpp"

namespace pm
{
namespace
{
// The key of grid cell (i, j, k) of a spatial hash: 21 bits per index (the grid wraps
// beyond 2 million cells a side, which only makes some cells share a list).
std::uint64_t gridKey(long i, long j, long k)
{
    return (static_cast<std::uint64_t>(i & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(j & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(k & 0x1fffff);
}

// Drops the curves every point of which lies within tol of an earlier curve kept: a part
// duplicated in place (a dirty export's copy of a body) crosses a third part along the same
// line twice, and two chains on one line would pull mesh points onto each other.
void dropCoincidentCurves(std::vector<IntersectionCurve>& curves, double tol)
{
    double total = 0.0;
    std::size_t n = 0;
    for (const IntersectionCurve& c : curves)
        for (std::size_t i = 1; i < c.points.size(); ++i, ++n)
            total += (c.points[i] - c.points[i - 1]).norm();
    if (n == 0) return;
    // Grid cells about two segments wide; a segment is listed in every cell its box meets.
    const double h = std::max(2.0 * total / static_cast<double>(n), 10.0 * tol);
    auto cellOf = [h](double x) { return static_cast<long>(std::floor(x / h)); };
    std::vector<IntersectionCurve> kept;
    // (kept curve, segment) per cell.
    std::unordered_map<std::uint64_t, std::vector<std::pair<std::size_t, std::size_t>>> grid;
    auto near = [&](const Point& p)
    {
        const long ci = cellOf(p.x()), cj = cellOf(p.y()), ck = cellOf(p.z());
        for (long i = ci - 1; i <= ci + 1; ++i)
            for (long j = cj - 1; j <= cj + 1; ++j)
                for (long k = ck - 1; k <= ck + 1; ++k)
                {
                    const auto it = grid.find(gridKey(i, j, k));
                    if (it == grid.end()) continue;
                    for (const auto& [c, g] : it->second)
                    {
                        const Point& a = kept[c].points[g];
                        const Point& b = kept[c].points[g + 1];
                        if ((tri::nearestOnSegment(p, a, b) - p).norm() <= tol) return true;
                    }
                }
        return false;
    };
    for (IntersectionCurve& c : curves)
    {
        if (std::all_of(c.points.begin(), c.points.end(), near)) continue;
        const std::size_t ci = kept.size();
        kept.push_back(std::move(c));
        const IntersectionCurve& k = kept.back();
        for (std::size_t g = 0; g + 1 < k.points.size(); ++g)
        {
            const Point& a = k.points[g];
            const Point& b = k.points[g + 1];
            for (long i = cellOf(std::min(a.x(), b.x())); i <= cellOf(std::max(a.x(), b.x())); ++i)
                for (long j = cellOf(std::min(a.y(), b.y())); j <= cellOf(std::max(a.y(), b.y()));
                     ++j)
                    for (long m = cellOf(std::min(a.z(), b.z()));
                         m <= cellOf(std::max(a.z(), b.z())); ++m)
                        grid[gridKey(i, j, m)].emplace_back(ci, g);
        }
    }
    curves.swap(kept);
}

// Joins open curves end to end where exactly two of them end at one point (after the
// coincident ones are dropped, the junctions they made are plain points of the others).
void joinCurvesAtPlainPoints(std::vector<IntersectionCurve>& curves)
{
    auto less = [](const Point& a, const Point& b)
    { return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]); };
    bool joined = true;
    while (joined)
    {
        joined = false;
        std::map<Point, std::vector<std::size_t>, decltype(less)> ends(less);
        for (std::size_t c = 0; c < curves.size(); ++c)
        {
            if (curves[c].closed || curves[c].points.empty()) continue;
            ends[curves[c].points.front()].push_back(c);
            ends[curves[c].points.back()].push_back(c);
        }
        for (const auto& [p, at] : ends)
        {
            if (at.size() != 2 || at[0] == at[1]) continue;
            IntersectionCurve& a = curves[at[0]];
            IntersectionCurve& b = curves[at[1]];
            // a ... p, then p ... b's other end.
            if (a.points.front() == p)
            {
                std::reverse(a.points.begin(), a.points.end());
                std::reverse(a.segmentTriangles.begin(), a.segmentTriangles.end());
            }
            if (b.points.back() == p)
            {
                std::reverse(b.points.begin(), b.points.end());
                std::reverse(b.segmentTriangles.begin(), b.segmentTriangles.end());
            }
            a.points.insert(a.points.end(), b.points.begin() + 1, b.points.end());
            a.segmentTriangles.insert(a.segmentTriangles.end(), b.segmentTriangles.begin(),
                                      b.segmentTriangles.end());
            a.closed = a.points.front() == a.points.back();
            curves.erase(curves.begin() + at[1]);
            joined = true;
            break; // the end table is stale
        }
    }
    for (IntersectionCurve& c : curves)
        c.closed = c.points.size() > 3 && c.points.front() == c.points.back();
}

// Where triangle a crosses the plane of triangle b: up to two points (a vertex on the plane,
// or a side whose ends lie on either side of it). d: the signed distances of a's points,
// zero within tol.
int crossingOfPlane(const Point* const* a, const double* d, Point* out)
{
    int n = 0;
    for (int k = 0; k < 3; ++k)
    {
        const int l = (k + 1) % 3;
        if (d[k] == 0.0)
        {
            if (n < 3) out[n++] = *a[k];
        }
        else if ((d[k] > 0.0 && d[l] < 0.0) || (d[k] < 0.0 && d[l] > 0.0))
        {
            if (n < 3) out[n++] = *a[k] + (d[k] / (d[k] - d[l])) * (*a[l] - *a[k]);
        }
    }
    return n;
}

// The segment along which triangles a and b cross (the overlap, along their planes' line,
// of each one's crossing of the other's plane); false for coplanar or touching triangles.
bool crossingSegment(const Point* const* a, const Point* const* b, double tol, Point& from,
                     Point& to)
{
    const Vector na = (*a[1] - *a[0]).cross(*a[2] - *a[0]);
    const Vector nb = (*b[1] - *b[0]).cross(*b[2] - *b[0]);
    if (na.norm() <= 0.0 || nb.norm() <= 0.0) return false;
    const Vector ua = na.normalized(), ub = nb.normalized();
    double da[3], db[3];
    for (int k = 0; k < 3; ++k)
    {
        da[k] = (*a[k] - *b[0]).dot(ub);
        db[k] = (*b[k] - *a[0]).dot(ua);
        if (std::abs(da[k]) <= tol) da[k] = 0.0;
        if (std::abs(db[k]) <= tol) db[k] = 0.0;
    }
    Point pa[3], pb[3];
    if (crossingOfPlane(a, da, pa) != 2 || crossingOfPlane(b, db, pb) != 2) return false;
    const Vector line = ua.cross(ub);
    if (line.norm() <= 1e-12) return false; // parallel planes
    auto along = [&](const Point& p) { return p.dot(line); };
    const Point* loA = &pa[0];
    const Point* hiA = &pa[1];
    if (along(*loA) > along(*hiA)) std::swap(loA, hiA);
    const Point* loB = &pb[0];
    const Point* hiB = &pb[1];
    if (along(*loB) > along(*hiB)) std::swap(loB, hiB);
    const Point* lo = along(*loA) > along(*loB) ? loA : loB;
    const Point* hi = along(*hiA) < along(*hiB) ? hiA : hiB;
    if (along(*hi) - along(*lo) <= tol * line.norm()) return false;
    from = *lo;
    to = *hi;
    return true;
}
} // namespace

SurfaceIntersections surfaceIntersections(const TriSurface& s, const SurfaceSearch* search)
{
    SurfaceIntersections out;
    const std::vector<std::array<label, 2>> pairs = selfIntersectingPairs(s, search);
    out.nCrossingPairs = static_cast<label>(pairs.size());
    if (pairs.empty()) return out;
    const double scale = s.bounds().mag();
    // Ends of segments closer than this are one crossing point: the two segments that meet
    // there come from different triangle pairs, and CAD surfaces cross along their grids'
    // edges and through their points, where the ends come out of different sums.
    const double mergeTol = 1e-9 * scale;

    struct Segment
    {
        Point from, to;
        std::array<label, 2> triangles;
    };
    std::vector<Segment> segments;
    for (const auto& [i, j] : pairs)
    {
        const auto& fi = s.triangles[i];
        const auto& fj = s.triangles[j];
        const Point* A[3] = {&s.points[fi[0]], &s.points[fi[1]], &s.points[fi[2]]};
        const Point* B[3] = {&s.points[fj[0]], &s.points[fj[1]], &s.points[fj[2]]};
        const double l =
            std::max({(*A[1] - *A[0]).norm(), (*A[2] - *A[1]).norm(), (*A[0] - *A[2]).norm(),
                      (*B[1] - *B[0]).norm(), (*B[2] - *B[1]).norm(), (*B[0] - *B[2]).norm()});
        Point p, q;
        if (!crossingSegment(A, B, 1e-10 * l, p, q)) continue;
        segments.push_back({p, q, {i, j}});
    }
    out.nSegments = static_cast<label>(segments.size());
    if (segments.empty()) return out;

    // Number the crossing points (ends within mergeTol are one, the first one's position),
    // then walk the segments between points where other than two of them meet (ends and
    // junctions), then round what is left (closed loops).
    const double cell = 4.0 * mergeTol;
    auto cellOf = [cell](double x) { return static_cast<long>(std::floor(x / cell)); };
    std::unordered_map<std::uint64_t, std::vector<label>> nodesInCell;
    std::vector<Point> nodePoint;
    auto nodeOf = [&](const Point& p)
    {
        const long ci = cellOf(p.x()), cj = cellOf(p.y()), ck = cellOf(p.z());
        for (long i = ci - 1; i <= ci + 1; ++i)
            for (long j = cj - 1; j <= cj + 1; ++j)
                for (long k = ck - 1; k <= ck + 1; ++k)
                {
                    const auto it = nodesInCell.find(gridKey(i, j, k));
                    if (it == nodesInCell.end()) continue;
                    for (label n : it->second)
                        if ((nodePoint[n] - p).norm() <= mergeTol) return n;
                }
        nodePoint.push_back(p);
        const label n = static_cast<label>(nodePoint.size()) - 1;
        nodesInCell[gridKey(ci, cj, ck)].push_back(n);
        return n;
    };
    const label nSeg = static_cast<label>(segments.size());
    std::vector<std::array<label, 2>> segNodes(nSeg);
    for (label g = 0; g < nSeg; ++g)
        segNodes[g] = {nodeOf(segments[g].from), nodeOf(segments[g].to)};
    const label nNodes = static_cast<label>(nodePoint.size());
    // Left out: segments shorter than the merge tolerance, and repeats of a segment (a
    // crossing along a side of one triangle comes from both triangles of that side).
    std::vector<char> skip(nSeg, 0);
    {
        std::vector<std::tuple<label, label, label>> ends(nSeg);
        for (label g = 0; g < nSeg; ++g)
        {
            const auto [lo, hi] = std::minmax(segNodes[g][0], segNodes[g][1]);
            ends[g] = {lo, hi, g};
            skip[g] = lo == hi;
        }
        std::sort(ends.begin(), ends.end());
        for (label k = 1; k < nSeg; ++k)
            if (std::get<0>(ends[k]) == std::get<0>(ends[k - 1]) &&
                std::get<1>(ends[k]) == std::get<1>(ends[k - 1]))
                skip[std::get<2>(ends[k])] = 1;
    }
    std::vector<label> degree(nNodes + 1, 0);
    for (label g = 0; g < nSeg; ++g)
    {
        if (skip[g]) continue;
        ++degree[segNodes[g][0] + 1];
        ++degree[segNodes[g][1] + 1];
    }
    std::vector<label> start(degree);
    for (label n = 0; n < nNodes; ++n) start[n + 1] += start[n];
    std::vector<label> fill(start.begin(), start.end() - 1), nodeSegs(2 * nSeg);
    for (label g = 0; g < nSeg; ++g)
        if (!skip[g])
            for (label n : segNodes[g]) nodeSegs[fill[n]++] = g;
    auto nSegsAt = [&](label n) { return start[n + 1] - start[n]; };

    std::vector<char> used(nSeg, 0);
    auto walk = [&](label from, label g)
    {
        IntersectionCurve c;
        c.points.push_back(nodePoint[from]);
        label at = from;
        while (true)
        {
            used[g] = 1;
            c.segmentTriangles.push_back(segments[g].triangles);
            at = segNodes[g][0] == at ? segNodes[g][1] : segNodes[g][0];
            c.points.push_back(nodePoint[at]);
            if (at == from || nSegsAt(at) != 2) break;
            const label a = nodeSegs[start[at]], b = nodeSegs[start[at] + 1];
            g = a == g ? b : a;
            if (used[g]) break;
        }
        c.closed = at == from;
        out.curves.push_back(std::move(c));
    };
    for (label n = 0; n < nNodes; ++n)
    {
        if (nSegsAt(n) == 2) continue;
        for (label k = start[n]; k < start[n + 1]; ++k)
            if (!used[nodeSegs[k]]) walk(n, nodeSegs[k]);
    }
    for (label g = 0; g < nSeg; ++g)
        if (!used[g] && !skip[g]) walk(segNodes[g][0], g);
    dropCoincidentCurves(out.curves, 1e-8 * scale);
    joinCurvesAtPlainPoints(out.curves);
    return out;
}
} // namespace pm
