// SurfaceIntersections: the curves along which a surface crosses itself: parts of an
// assembly that overlap, a body that pokes through the far-field box, a folded CAD export.
// The mesh boundary has a crease there that is no edge of the triangulation, so the feature
// edges do not know it; these curves let the feature capture follow it too.
// Each crossing pair of triangles gives the segment along which they cross (where each
// crosses the other's plane, overlapped); segment ends closer than a tolerance of the
// surface's size are one point, as CAD surfaces often cross along each other's edges and
// through their points, and the segments join into polylines there.
#pragma once

#include <array>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "surface/SurfaceSearch.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
struct IntersectionCurve
{
    std::vector<Point> points;
    bool closed = false; // points.front() == points.back()
    // The two crossing triangles of each segment (points[i], points[i+1]).
    std::vector<std::array<label, 2>> segmentTriangles;
};

struct SurfaceIntersections
{
    std::vector<IntersectionCurve> curves;
    label nCrossingPairs = 0; // crossing triangle pairs found
    label nSegments = 0;      // of them, pairs that cross along a segment (not just touch)
};

// The crossing curves of s, from selfIntersectingPairs (pairs that share an edge are not
// tested; pairs that share one point cross from that point). A curve runs between points
// where three or more segments meet, or the open ends, or round a closed loop. A curve
// every point of which lies on an earlier one (a part duplicated in place crosses a third
// part twice along the same line) is dropped.
// Deterministic: independent of the thread count.
// search (may be null): a SurfaceSearch of s to use instead of building one.
SurfaceIntersections surfaceIntersections(const TriSurface& s,
                                          const SurfaceSearch* search = nullptr);
} // namespace pm
