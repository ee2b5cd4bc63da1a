#include "fitting/FeatureCapture.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "fitting/CellGeometry.hpp"
#include "fitting/Projection.hpp"
#include "fitting/Smoother.hpp"
#include "surface/FeatureEdges.hpp"

namespace pm
{
namespace
{
// Root of t in a union-find forest (out of line: inlined, GCC 12 warns falsely).
[[gnu::noinline]] label rootOf(const std::vector<label>& parent, label t)
{
    while (parent[t] != t) t = parent[t];
    return t;
}
} // namespace

SurfaceFeatures surfaceFeatures(const TriSurface& surface, double featureAngle)
{
    SurfaceFeatures sf;
    FeatureEdgeOptions fo;
    fo.featureAngle = featureAngle;
    const FeatureEdges fe = findFeatureEdges(surface, fo);
    sf.edges = fe.edges;
    sf.corners = fe.corners;
    // Flood fill triangles across edges that are not features.
    const label nT = surface.nTriangles();
    std::vector<std::pair<std::array<label, 2>, label>> edgeTri;
    edgeTri.reserve(3 * nT);
    for (label t = 0; t < nT; ++t)
    {
        const auto& tr = surface.triangles[t];
        for (int k = 0; k < 3; ++k)
        {
            const label a = tr[k], b = tr[(k + 1) % 3];
            edgeTri.push_back({{std::min(a, b), std::max(a, b)}, t});
        }
    }
    std::sort(edgeTri.begin(), edgeTri.end());
    auto isFeature = [&](const std::array<label, 2>& e)
    { return std::binary_search(sf.edges.begin(), sf.edges.end(), e); };
    // Union-find over triangles joined by a non-feature edge.
    std::vector<label> parent(nT);
    for (label t = 0; t < nT; ++t) parent[t] = t;
    auto findRoot = [&parent](label t) { return rootOf(parent, t); };
    for (std::size_t i = 0; i < edgeTri.size();)
    {
        std::size_t j = i;
        while (j < edgeTri.size() && edgeTri[j].first == edgeTri[i].first) ++j;
        if (!isFeature(edgeTri[i].first))
        {
            const label t0 = edgeTri[i].second;
            for (auto it = edgeTri.begin() + i + 1; it != edgeTri.begin() + j; ++it)
            {
                const label a = findRoot(t0), b = findRoot(it->second);
                if (a != b) parent[std::max(a, b)] = std::min(a, b);
            }
        }
        i = j;
    }
    sf.triangleRegion.assign(nT, 0);
    std::vector<label> regionOfRoot(nT, noLabel);
    for (label t = 0; t < nT; ++t)
    {
        const label r = findRoot(t);
        if (regionOfRoot[r] == noLabel) regionOfRoot[r] = sf.nRegions++;
        sf.triangleRegion[t] = regionOfRoot[r];
    }
    return sf;
}

namespace
{
// Uniform grid of feature segments for nearest-segment queries.
class SegmentGrid
{
public:
    SegmentGrid(const std::vector<Point>& pts, const std::vector<std::array<label, 2>>& segs,
                double cell)
        : pts_(pts), segs_(segs), cell_(cell)
    {
        for (label s = 0; s < static_cast<label>(segs.size()); ++s)
        {
            BoundBox b;
            b.add(pts[segs[s][0]]);
            b.add(pts[segs[s][1]]);
            const auto lo = key(b.min), hi = key(b.max);
            for (long i = lo[0]; i <= hi[0]; ++i)
                for (long j = lo[1]; j <= hi[1]; ++j)
                    for (long k = lo[2]; k <= hi[2]; ++k) bins_[{i, j, k}].push_back(s);
        }
    }
    // Nearest point on any segment within radius; returns false if none.
    bool nearest(const Point& p, double radius, Point& best, label& bestSeg) const
    {
        const auto lo = key(p - Vector::Constant(radius)), hi = key(p + Vector::Constant(radius));
        double bestD = radius * radius;
        bool found = false;
        for (long i = lo[0]; i <= hi[0]; ++i)
            for (long j = lo[1]; j <= hi[1]; ++j)
                for (long k = lo[2]; k <= hi[2]; ++k)
                {
                    auto it = bins_.find({i, j, k});
                    if (it == bins_.end()) continue;
                    for (label s : it->second)
                    {
                        const Point q =
                            closestPointOnSegment(p, pts_[segs_[s][0]], pts_[segs_[s][1]]);
                        const double d = (q - p).squaredNorm();
                        if (d < bestD || (d == bestD && found && s < bestSeg))
                        {
                            bestD = d;
                            best = q;
                            bestSeg = s;
                            found = true;
                        }
                    }
                }
        return found;
    }

private:
    std::array<long, 3> key(const Point& p) const
    {
        return {long(std::floor(p.x() / cell_)), long(std::floor(p.y() / cell_)),
                long(std::floor(p.z() / cell_))};
    }
    const std::vector<Point>& pts_;
    const std::vector<std::array<label, 2>>& segs_;
    double cell_;
    std::map<std::array<long, 3>, std::vector<label>> bins_;
};
} // namespace

FeatureCaptureResult captureFeatures(PolyMesh& mesh, const MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options)
{
    FittingGeometry geom(mesh, addr);
    return captureFeatures(mesh, addr, surface, fixed, options, geom);
}

FeatureCaptureResult captureFeatures(PolyMesh& mesh, const MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options, FittingGeometry& geom)
{
    FeatureCaptureResult res;
    const TriSurface& s = surface.surface();
    const SurfaceFeatures sf = surfaceFeatures(s, options.featureAngle);
    res.nFeatureEdges = static_cast<label>(sf.edges.size());
    res.nCorners = static_cast<label>(sf.corners.size());
    res.nRegions = sf.nRegions;
    if (sf.edges.empty()) return res;

    const label nI = mesh.nInternalFaces();
    const label nBF = mesh.nBoundaryFaces();
    std::vector<label> faceRegion(nBF, 0);
    tbb::parallel_for(label(0), nBF,
                      [&](label b)
                      {
                          Point cf;
                          Vector sa;
                          faceCentreAndArea(mesh.points, mesh.face(nI + b), cf, sa);
                          const NearestHit hit = surface.nearest(cf);
                          faceRegion[b] = hit.hit() ? sf.triangleRegion[hit.triangle] : 0;
                      });
    const std::vector<double> size = boundaryPointSize(mesh, addr);
    double meanSize = 0.0;
    for (label p : addr.boundaryPoints) meanSize += size[p];
    meanSize /= std::max<std::size_t>(addr.boundaryPoints.size(), 1);
    const SegmentGrid grid(s.points, sf.edges, std::max(meanSize, VSMALL) * 2.0);

    // Regions seen by each boundary point.
    const label nB = static_cast<label>(addr.boundaryPoints.size());
    std::vector<int> nRegionsSeen(nB, 0);
    tbb::parallel_for(label(0), nB,
                      [&](label i)
                      {
                          label seen[8];
                          int n = 0;
                          for (label f : addr.pointBoundaryFaces[addr.boundaryPoints[i]])
                          {
                              const label r = faceRegion[f - nI];
                              if (std::find(seen, seen + n, r) == seen + n && n < 8) seen[n++] = r;
                          }
                          nRegionsSeen[i] = n;
                      });

    std::vector<Point> trial = mesh.points;
    // Corners: the nearest point that sees >= 3 regions (else any boundary point) within
    // reach takes each corner.
    std::vector<char> isCorner(mesh.nPoints(), 0);
    for (label corner : sf.corners)
    {
        const Point& c = s.points[corner];
        label best = noLabel;
        double bestD = GREAT;
        for (int pass = 0; pass < 2 && best == noLabel; ++pass)
        {
            for (label i = 0; i < nB; ++i)
            {
                const label p = addr.boundaryPoints[i];
                if ((pass == 0 && nRegionsSeen[i] < 3) || isCorner[p] || fixed[p]) continue;
                const double d = (mesh.points[p] - c).norm();
                if (d < bestD && d <= options.maxSnapDistance * size[p])
                {
                    bestD = d;
                    best = p;
                }
            }
        }
        if (best != noLabel)
        {
            isCorner[best] = 1;
            trial[best] = c;
        }
    }
    // Edge points.
    std::vector<char> isEdge(mesh.nPoints(), 0);
    tbb::parallel_for(
        label(0), nB,
        [&](label i)
        {
            const label p = addr.boundaryPoints[i];
            if (isCorner[p] || fixed[p] || nRegionsSeen[i] < 2) return;
            Point q;
            label seg = noLabel;
            if (grid.nearest(mesh.points[p], options.maxSnapDistance * size[p], q, seg))
            {
                trial[p] = q;
                isEdge[p] = 1;
            }
        });
    const std::vector<Point> target = trial;
    // A few partial steps, each followed by interior smoothing, so the cells next to the
    // feature make room before the last part of the move.
    std::vector<char> captured(mesh.nPoints(), 0);
    for (label p : addr.boundaryPoints) captured[p] = isCorner[p] || isEdge[p] || fixed[p];
    SmootherOptions so;
    so.nIterations = 2;
    so.qualityGuardAngle = 90.0;
    so.safe = options.safe;
    // The smoothing makes room around the points that go onto the features.
    so.nBandLayers = options.nBandLayers;
    for (label p : addr.boundaryPoints)
    {
        if (isCorner[p] || isEdge[p]) so.bandSeeds.push_back(p);
    }
    for (int step = 0; step < options.nSteps + 2; ++step)
    {
        const double frac = step < options.nSteps ? 1.0 / (options.nSteps - step) : 1.0;
        trial = mesh.points;
        for (label p : addr.boundaryPoints)
        {
            if (isCorner[p] || isEdge[p])
                trial[p] = mesh.points[p] + frac * (target[p] - mesh.points[p]);
            if (step >= options.nSteps - 1 && (isCorner[p] || isEdge[p])) trial[p] = target[p];
        }
        moveSafely(mesh, addr, trial, options.safe, geom);
        smoothMesh(mesh, addr, captured, so, nullptr, geom);
    }
    for (label p : addr.boundaryPoints)
    {
        if (!isCorner[p] && !isEdge[p]) continue;
        if (mesh.points[p] != target[p])
        {
            ++res.nRejected; // held back (partly or fully) by the validity check
            continue;
        }
        fixed[p] = 1;
        if (isCorner[p])
            ++res.nCornerPoints;
        else
            ++res.nEdgePoints;
    }
    return res;
}
} // namespace pm
