#include "fitting/FeatureCapture.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iterator>
#include <map>
#include <optional>
#include <tuple>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "core/DisjointSets.hpp"
#include "core/Log.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/FeatureCaptureSlide.hpp"
#include "fitting/FeatureChains.hpp"
#include "fitting/Projection.hpp"
#include "fitting/QualityGuard.hpp"
#include "fitting/Smoother.hpp"
#include "surface/FeatureEdges.hpp"
#include "surface/SurfaceEdges.hpp"
#include "surface/SurfaceIntersections.hpp"
#include "surface/SurfaceParts.hpp"

namespace pm
{

SurfaceFeatures surfaceFeatures(const TriSurface& surface, double featureAngle)
{
    return surfaceFeatures(surface, SurfaceEdges(surface), featureAngle);
}

SurfaceFeatures surfaceFeatures(const TriSurface& surface, const SurfaceEdges& se,
                                double featureAngle)
{
    SurfaceFeatures sf;
    FeatureEdgeOptions fo;
    fo.featureAngle = featureAngle;
    const FeatureEdges fe = findFeatureEdges(surface, se, fo);
    sf.edges = fe.edges;
    sf.corners = fe.corners;
    sf.chains = fe.chains;
    // Union-find over triangles: regions joined by a non-feature edge, parts by any edge.
    const label nT = surface.nTriangles();
    DisjointSets region(nT), part(nT);
    // fe.edges is the sorted subset of se.edges that are features: walked alongside.
    std::size_t f = 0;
    for (label e = 0; e < se.nEdges(); ++e)
    {
        while (f < fe.edges.size() && fe.edges[f] < se.edges[e]) ++f;
        const bool feature = f < fe.edges.size() && fe.edges[f] == se.edges[e];
        const label* first = se.facesBegin(e);
        for (const label* it = first + 1; it != se.facesEnd(e); ++it)
        {
            part.join(*first, *it);
            if (!feature) region.join(*first, *it);
        }
    }
    // SurfaceEdges leaves out the collapsed sides (both ends one point); the triangles with
    // a collapsed side at the same point stay joined through it, as they always were.
    {
        std::vector<std::pair<label, label>> collapsed; // (point, triangle)
        for (label t = 0; t < nT; ++t)
            for (int k = 0; k < 3; ++k)
                if (surface.triangles[t][k] == surface.triangles[t][(k + 1) % 3])
                    collapsed.emplace_back(surface.triangles[t][k], t);
        std::sort(collapsed.begin(), collapsed.end());
        for (std::size_t i = 1; i < collapsed.size(); ++i)
            if (collapsed[i].first == collapsed[i - 1].first)
            {
                part.join(collapsed[i - 1].second, collapsed[i].second);
                region.join(collapsed[i - 1].second, collapsed[i].second);
            }
    }
    // Across smooth seams (unwelded vertices, T-junctions) the triangles are one region too.
    for (const auto& [t0, t1] : fe.seams) region.join(t0, t1);
    // Numbered in place (no second array per triangle).
    sf.triangleRegion = std::move(region).numbers(sf.nRegions);
    sf.trianglePart = std::move(part).numbers(sf.nParts);
    return sf;
}

FeatureCaptureResult captureFeatures(PolyMesh& mesh, MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options)
{
    FittingGeometry geom(mesh, addr);
    return captureFeatures(mesh, addr, surface, fixed, options, geom);
}

namespace
{
// Points within nLayers edges of the seeds, by layer (layerOf: 0 for the seeds, -1
// elsewhere; the caller resets it). Boundary points join only the first
// nBoundaryLayers layers, and held points never (they stay where they are).
void neighbourLayers(const MeshAddressing& addr, const std::vector<label>& seeds, int nLayers,
                     int nBoundaryLayers, const std::vector<char>& held,
                     std::vector<std::vector<label>>& layers, std::vector<signed char>& layerOf)
{
    layers.clear();
    nLayers = std::min(nLayers, 127); // layerOf holds a byte per point
    for (label p : seeds) layerOf[p] = 0;
    const std::vector<label>* front = &seeds;
    for (int l = 1; l <= nLayers; ++l)
    {
        std::vector<label> next;
        for (label p : *front)
        {
            for (label q : addr.pointPoints[p])
            {
                if (layerOf[q] >= 0) continue;
                if (held[q] || (addr.isBoundaryPoint[q] && l > nBoundaryLayers)) continue;
                layerOf[q] = static_cast<signed char>(l);
                next.push_back(q);
            }
        }
        std::sort(next.begin(), next.end());
        layers.push_back(std::move(next));
        front = &layers.back();
    }
}

// Puts a boundary point on the surface region it belongs to (the region of the
// boundary faces around it, between the chains): the nearest surface point if it lies
// in that region, else the point's plane of its home triangle (a triangle of its
// region near it), so points next to a feature do not jump across it.
struct RegionProjector
{
    const NearestSurface& surface;
    const std::vector<label>& triangleRegion;
    const MeshAddressing& addr;
    // By boundary point (index into addr.boundaryPoints): only they have a region.
    std::vector<label> pointRegion;  // noLabel: any region (not known or on a chain)
    std::vector<label> homeTriangle; // noLabel: none

    Point project(label p, const Point& x) const
    {
        const NearestHit hit = surface.nearest(x);
        if (!hit.hit()) return x;
        const label b = addr.boundarySlot(p);
        const label r = b == noLabel ? noLabel : pointRegion[b];
        if (r == noLabel || triangleRegion[hit.triangle] == r) return hit.point;
        const label t = homeTriangle[b];
        if (t == noLabel) return x;
        const TriSurface& s = surface.surface();
        const auto& tr = s.triangles[t];
        Vector n = (s.points[tr[1]] - s.points[tr[0]]).cross(s.points[tr[2]] - s.points[tr[0]]);
        if (n.norm() <= VSMALL) return x;
        n.normalize();
        return x - n * (x - s.points[tr[0]]).dot(n);
    }
};

// The seeds' displacements (trial - points) carried into the layers, fading linearly to
// nothing one layer beyond the last, so the cells next to a moved boundary point move
// with it instead of being squashed (as the projection does). Boundary points that
// follow stay on the plane of the surface triangle they are on (planeOf).
void carryDisplacement(const PolyMesh& mesh, const MeshAddressing& addr,
                       const std::vector<std::vector<label>>& layers,
                       const std::vector<signed char>& layerOf, const RegionProjector& onRegion,
                       const std::vector<label>& movers, std::vector<Point>& trial)
{
    // trial[i] is the trial position of movers[i] (ascending: the seeds and the layers).
    auto trialOf = [&](label q) -> Point&
    { return trial[std::lower_bound(movers.begin(), movers.end(), q) - movers.begin()]; };
    const int n = static_cast<int>(layers.size());
    for (int l = 1; l <= n; ++l)
    {
        const std::vector<label>& pts = layers[l - 1];
        const double fade = double(n + 1 - l) / double(n + 2 - l);
        std::vector<Vector> d(pts.size(), Vector::Zero());
        tbb::parallel_for(std::size_t(0), pts.size(),
                          [&](std::size_t i)
                          {
                              const label p = pts[i];
                              Vector sum = Vector::Zero();
                              int k = 0;
                              for (label q : addr.pointPoints[p])
                              {
                                  if (layerOf[q] != l - 1) continue;
                                  sum += trialOf(q) - mesh.points[q];
                                  ++k;
                              }
                              if (k > 0) d[i] = fade * sum / k;
                              if (!addr.isBoundaryPoint[p] || k == 0) return;
                              d[i] = onRegion.project(p, mesh.points[p] + d[i]) - mesh.points[p];
                          });
        for (std::size_t i = 0; i < pts.size(); ++i) trialOf(pts[i]) = mesh.points[pts[i]] + d[i];
    }
}

// Jacobi boundary Laplacian, each point put back on its region, of the free boundary
// points within options.nRelaxRings boundary rings of the seeds; the interior next to
// them follows (one layer).
void relaxBoundaryBand(PolyMesh& mesh, const MeshAddressing& addr, const RegionProjector& onRegion,
                       const std::vector<label>& seeds, const std::vector<char>& held,
                       const FeatureCaptureOptions& options, FittingGeometry& geom)
{
    if (options.nRelaxRings <= 0 || options.nRelaxIterations <= 0) return;
    std::vector<char> in(mesh.nPoints(), 0);
    std::vector<label> band, front = seeds;
    for (label p : seeds) in[p] = 1;
    for (int ring = 0; ring < options.nRelaxRings; ++ring)
    {
        std::vector<label> next;
        for (label p : front)
            for (label q : addr.boundaryPointPoints[p])
                if (!in[q] && !held[q]) in[q] = 1, next.push_back(q);
        band.insert(band.end(), next.begin(), next.end());
        front.swap(next);
    }
    std::sort(band.begin(), band.end());
    if (band.empty()) return;
    std::vector<signed char> layerOf(mesh.nPoints(), -1);
    std::vector<std::vector<label>> layers;
    // Trial positions of the band (by index into band) and of the interior ring next to
    // it only: no copy of every point.
    std::vector<Point> bandTrial(band.size()), ringTrial, moverTrial;
    std::vector<label> movers;
    auto bandSlot = [&](label q)
    { return std::lower_bound(band.begin(), band.end(), q) - band.begin(); };
    for (int it = 0; it < options.nRelaxIterations; ++it)
    {
        tbb::parallel_for(std::size_t(0), band.size(),
                          [&](std::size_t i)
                          {
                              const label p = band[i];
                              bandTrial[i] = mesh.points[p];
                              Point mean = Point::Zero();
                              int k = 0;
                              for (label q : addr.boundaryPointPoints[p])
                                  mean += mesh.points[q], ++k;
                              if (k == 0) return;
                              const Point x = mesh.points[p] + 0.5 * (mean / k - mesh.points[p]);
                              bandTrial[i] = onRegion.project(p, x);
                          });
        neighbourLayers(addr, band, 1, 0, held, layers, layerOf);
        // carryDisplacement for the one layer, reading the band's trial positions.
        const std::vector<label>& ring = layers[0];
        const double fade = 1.0 / 2.0;
        ringTrial.assign(ring.size(), Point::Zero());
        tbb::parallel_for(std::size_t(0), ring.size(),
                          [&](std::size_t i)
                          {
                              const label p = ring[i];
                              Vector d = Vector::Zero();
                              Vector sum = Vector::Zero();
                              int k = 0;
                              for (label q : addr.pointPoints[p])
                              {
                                  if (layerOf[q] != 0) continue;
                                  sum += bandTrial[bandSlot(q)] - mesh.points[q];
                                  ++k;
                              }
                              if (k > 0) d = fade * sum / k;
                              if (addr.isBoundaryPoint[p] && k > 0)
                                  d = onRegion.project(p, mesh.points[p] + d) - mesh.points[p];
                              ringTrial[i] = mesh.points[p] + d;
                          });
        for (label p : band) layerOf[p] = -1;
        for (const auto& l : layers)
            for (label q : l) layerOf[q] = -1;
        movers.clear();
        moverTrial.clear();
        std::size_t i = 0, j = 0;
        while (i < band.size() || j < ring.size())
        {
            if (j == ring.size() || (i < band.size() && band[i] < ring[j]))
                movers.push_back(band[i]), moverTrial.push_back(bandTrial[i++]);
            else
                movers.push_back(ring[j]), moverTrial.push_back(ringTrial[j++]);
        }
        moveSafely(mesh, addr, movers, moverTrial, options.safe, geom);
    }
}

struct MoveOutcome
{
    label nReached = 0;
    label nGaveUp = 0;
    label nAlone = 0; // of the reached: moved on their own at the end
    label worstPoint = noLabel;
    double worstDistance = 0.0;
    // Seconds in the moves, the boundary relaxation, the smoothing, beforeGuard (the
    // slides) and the guard.
    double tMoves = 0.0, tRelax = 0.0, tSmooth = 0.0, tBeforeGuard = 0.0, tGuard = 0.0;
};

// Moves the points onto their targets in steps, the interior around them following,
// each step followed by smoothing of a band of cells around them; points held back by
// the validity check try again with a wider neighbourhood following them. target[i] is the
// target of pts[i] (pts ascending).
MoveOutcome moveOntoTargets(PolyMesh& mesh, const MeshAddressing& addr,
                            const RegionProjector& onRegion, const std::vector<label>& pts,
                            std::vector<Point>& target, const std::vector<char>& held,
                            const FeatureCaptureOptions& options, FittingGeometry& geom,
                            const std::function<void()>& beforeGuard = {})
{
    MoveOutcome out;
    if (pts.empty()) return out;
    auto targetOf = [&](label p) -> const Point&
    { return target[std::lower_bound(pts.begin(), pts.end(), p) - pts.begin()]; };
    std::vector<signed char> layerOf(mesh.nPoints(), -1);
    std::vector<std::vector<label>> layers;
    // Only the interior is smoothed (it makes room), and not its held points (a fitting
    // band's frozen points).
    std::vector<char> still = held;
    for (label p : addr.boundaryPoints) still[p] = 1;
    SmootherOptions so;
    so.nIterations = 2;
    so.qualityGuardAngle = 90.0;
    so.safe = options.safe;
    so.nBandLayers = options.nBandLayers;
    so.minMove = options.bandMinMove;
    SmootherBand band; // the steps on the same points smooth the same band
    so.bandCache = &band;
    auto step = [&](const std::vector<label>& active, double frac, int nLayers)
    {
        Timer clock;
        auto lap = [&clock](double& acc)
        {
            acc += clock.seconds();
            clock.reset();
        };
        // Where the moved points were when the step started (the guard's reference).
        PointJournal before(mesh.nPoints());
        const JournalScope recording(geom, before);
        neighbourLayers(addr, active, nLayers, 2, held, layers, layerOf);
        // Trial positions for the points that may move only (the seeds and their layers).
        std::vector<label> movers = active;
        for (const auto& l : layers) movers.insert(movers.end(), l.begin(), l.end());
        std::sort(movers.begin(), movers.end());
        std::vector<Point> trial(movers.size());
        for (std::size_t i = 0; i < movers.size(); ++i) trial[i] = mesh.points[movers[i]];
        for (label p : active)
            trial[std::lower_bound(movers.begin(), movers.end(), p) - movers.begin()] =
                mesh.points[p] + frac * (targetOf(p) - mesh.points[p]);
        carryDisplacement(mesh, addr, layers, layerOf, onRegion, movers, trial);
        for (label p : active) layerOf[p] = -1;
        for (const auto& l : layers)
            for (label q : l) layerOf[q] = -1;
        moveSafely(mesh, addr, movers, trial, options.safe, geom);
        std::vector<Point>().swap(trial); // dead: not held through the band relaxation
        std::vector<label>().swap(movers);
        lap(out.tMoves);
        // The boundary points around spread out on their own regions (boundary
        // Laplacian, projected), so the faces next to the chains do not stay squashed.
        relaxBoundaryBand(mesh, addr, onRegion, active, held, options, geom);
        lap(out.tRelax);
        so.bandSeeds = active;
        smoothMesh(mesh, addr, still, so, nullptr, geom);
        lap(out.tSmooth);
        if (beforeGuard) beforeGuard();
        lap(out.tBeforeGuard);
        // Faces pushed beyond the bound go back towards where the step started (as in
        // the projection); the next step tries again from there.
        guardQuality(mesh, addr, before, options.stepGuard, geom);
        lap(out.tGuard);
    };
    const int nSteps = options.nSteps;
    for (int s = 0; s < nSteps; ++s) step(pts, 1.0 / (nSteps - s), 3);
    // Retries for the points held back, with more of the neighbourhood moving with them.
    std::vector<label> left;
    for (int retry = 0; retry <= options.nRetries; ++retry)
    {
        left.clear();
        for (std::size_t i = 0; i < pts.size(); ++i)
            if (mesh.points[pts[i]] != target[i]) left.push_back(pts[i]);
        if (left.empty() || retry == options.nRetries) break;
        so.nBandLayers = options.nBandLayers + 2 * (retry + 1);
        // Half way, then the rest: a held-back point is often one whose last part of
        // the move needed the smoothing after the first.
        step(left, 0.5, 3 + 2 * (retry + 1));
        step(left, 1.0, 3 + 2 * (retry + 1));
    }
    // Last, each point still held back on its own, every other point where it is: a point
    // is often held back by a neighbour's move in the same step (SafeMove cuts the moves of
    // all the points of a failing cell, and the guard blends them all back), and alone it can
    // reach its place (cut cube: 54 -> 29 of 819 samples off mesh edges). A point that gets
    // part of the way only goes back (off its target is off its curve).
    if (options.nSinglePasses > 0 && !left.empty())
    {
        Timer clock;
        PointJournal before(mesh.nPoints());
        std::vector<label> one(1);
        std::vector<Point> trial(1);
        for (int pass = 0; pass < options.nSinglePasses; ++pass)
        {
            for (label p : left)
            {
                const Point from = mesh.points[p];
                const Point& to = targetOf(p);
                if (from == to) continue;
                before.clear();
                const JournalScope recording(geom, before);
                one[0] = p;
                trial[0] = to;
                moveSafely(mesh, addr, one, trial, options.safe, geom);
                if (mesh.points[p] != to)
                {
                    if (mesh.points[p] == from) continue;
                    geom.recordStart(p, mesh.points[p]);
                    mesh.points[p] = from;
                    geom.update(mesh, addr, one);
                    continue;
                }
                guardQuality(mesh, addr, before, options.stepGuard, geom);
                out.nAlone += mesh.points[p] == to;
            }
        }
        left.clear();
        for (std::size_t i = 0; i < pts.size(); ++i)
            if (mesh.points[pts[i]] != target[i]) left.push_back(pts[i]);
        out.tMoves += clock.seconds();
    }
    out.nGaveUp = static_cast<label>(left.size());
    out.nReached = static_cast<label>(pts.size()) - out.nGaveUp;
    for (label p : left)
    {
        const double d = (mesh.points[p] - targetOf(p)).norm();
        if (d > out.worstDistance)
        {
            out.worstDistance = d;
            out.worstPoint = p;
        }
    }
    return out;
}

// Along a concave curve the chain may zigzag across it: two chain points next to each other,
// one on either wall, whose nearest places on the curve come in the wrong order (cut cube: at
// (0 0 0)-(1 0 0) a pair that snapTargets then put 0.006 apart, with cells of 0.05). Snapped,
// their edge lies along the curve while the faces round it were across it, and a cell round it
// turns inside out (SafeMove refused both points whatever the step: 3 of the curve's 39
// samples stayed off mesh edges). Such a pair is merged into one point (an edge merge, as at
// the reflex nodes): the point nearer the curve is kept, at its place, half way, or at the
// other's, whichever keeps the cells round both valid (tet quality at least
// min(minTetQuality, before)), and the chain loses the other. Node points, fixed points and
// the pairs next to a node where a concave curve meets a convex one are never merged.
std::vector<EdgeMerge> mergeCrowdedConcaveChainPoints(PolyMesh& mesh, const MeshAddressing& addr,
                                                      const FeatureCurves& fc,
                                                      MeshFeatureChains& mc,
                                                      const std::vector<char>& fixed,
                                                      double minTetQuality, FittingGeometry& geom)
{
    std::vector<EdgeMerge> merges;
    std::vector<char> touched(mesh.nCells(), 0); // a cell is edited once (addr goes stale)
    // Nodes where a concave curve meets a convex one: the reflex-node opening edits the faces
    // next to them (ReflexNodes), and a merge there as well left the cut cube's (0 0 1) node
    // and its top curves off their places (8 points instead of 3).
    std::vector<char> hasConcave(fc.nodes.size(), 0), hasConvex(fc.nodes.size(), 0);
    for (const FeatureCurve& curve : fc.curves)
        for (const label n : {curve.startNode, curve.endNode})
            if (n != noLabel && n < static_cast<label>(fc.nodes.size()))
                (curve.concave ? hasConcave : hasConvex)[n] = 1;
    auto mixed = [&](label n)
    {
        return n != noLabel && n < static_cast<label>(fc.nodes.size()) && hasConcave[n] &&
               hasConvex[n];
    };
    for (std::size_t c = 0; c < fc.curves.size() && c < mc.chains.size(); ++c)
    {
        const FeatureCurve& curve = fc.curves[c];
        std::vector<label>& chain = mc.chains[c];
        if (!curve.concave || chain.size() < 4) continue;
        std::vector<double> along(chain.size()), off(chain.size());
        for (std::size_t i = 0; i < chain.size(); ++i)
            along[i] = curve.nearestParameter(mesh.points[chain[i]], off[i]);
        std::vector<char> gone(chain.size(), 0);
        // Interior pairs only: the chain's ends are node points.
        for (std::size_t i = 1; i + 2 < chain.size(); ++i)
        {
            if (gone[i]) continue;
            const std::size_t j = i + 1;
            const label p = chain[i], q = chain[j];
            if (fixed[p] || fixed[q]) continue;
            if ((i == 1 && mixed(curve.startNode)) ||
                (j + 2 == chain.size() && mixed(curve.endNode)))
                continue;
            // Out of order only: merging pairs closer than a quarter cell as well took 17 pairs
            // on the cut cube and left 10 points off their places instead of 3.
            if (along[j] >= along[i]) continue;
            const label kept = off[i] <= off[j] ? p : q, removed = kept == p ? q : p;
            const std::vector<label> cells = cellsOfPoints(addr, p, q);
            if (std::any_of(cells.begin(), cells.end(), [&](label cell) { return touched[cell]; }))
                continue;
            std::optional<EdgeMerge> m =
                mergeEdgeKeepingCells(mesh, addr, kept, removed, cells, minTetQuality, geom);
            if (!m) continue;
            merges.push_back(std::move(*m));
            for (label cell : cells) touched[cell] = 1;
            gone[kept == p ? j : i] = 1;
        }
        std::vector<label> remaining;
        remaining.reserve(chain.size());
        for (std::size_t i = 0; i < chain.size(); ++i)
            if (!gone[i]) remaining.push_back(chain[i]);
        chain.swap(remaining);
    }
    return merges;
}

// Drops the crossing curves whose two parts meet at less than featureAngle (the angle between
// the crossing triangles' normals, averaged along the curve by length): a crease that shallow
// is no feature, as a surface edge between such triangles is not (following one costs the
// faces along it their orthogonality for nothing). Returns how many were dropped.
label dropShallowCrossings(const TriSurface& s, double featureAngle,
                           std::vector<IntersectionCurve>& curves)
{
    const double limit = featureAngle * M_PI / 180.0;
    const std::size_t n = curves.size();
    curves.erase(std::remove_if(curves.begin(), curves.end(),
                                [&](const IntersectionCurve& c)
                                {
                                    double sum = 0.0, length = 0.0;
                                    for (std::size_t g = 0; g < c.segmentTriangles.size(); ++g)
                                    {
                                        const Vector n1 = s.areaNormal(c.segmentTriangles[g][0]);
                                        const Vector n2 = s.areaNormal(c.segmentTriangles[g][1]);
                                        const double l = (c.points[g + 1] - c.points[g]).norm();
                                        const double d = n1.norm() * n2.norm();
                                        if (d <= 0.0) continue;
                                        sum += l * std::acos(std::clamp(n1.dot(n2) / d, -1.0, 1.0));
                                        length += l;
                                    }
                                    return length > 0.0 && sum < limit * length;
                                }),
                 curves.end());
    return static_cast<label>(n - curves.size());
}

// Per triangle, whether its normal points out of the mesh (+1) or into it (-1), by connected
// part of the surface (sf.trianglePart): the boundary faces nearest to the part's triangles
// vote (faceTriangle by boundary face), and a part that is mostly inside out is flipped as a
// whole, as exports flip whole bodies; a part not seen keeps its normals.
std::vector<signed char> outwardSigns(const PolyMesh& mesh, const TriSurface& s,
                                      const SurfaceFeatures& sf,
                                      const std::vector<label>& faceTriangle,
                                      const FittingGeometry& geom)
{
    const label nI = mesh.nInternalFaces();
    const label nT = s.nTriangles();
    std::vector<double> vote(sf.nParts, 0.0);
    for (std::size_t b = 0; b < faceTriangle.size(); ++b)
    {
        const label t = faceTriangle[b];
        if (t == noLabel) continue;
        const double o = geom.faceAreas[nI + static_cast<label>(b)].dot(s.areaNormal(t));
        vote[sf.trianglePart[t]] += o > 0 ? 1.0 : (o < 0 ? -1.0 : 0.0);
    }
    std::vector<signed char> sign(nT, 1);
    for (label t = 0; t < nT; ++t) sign[t] = vote[sf.trianglePart[t]] < 0.0 ? -1 : 1;
    return sign;
}

// Which crossing curves are concave seen from the mesh. Only the mesh knows which halves of
// two crossing triangles are its boundary (the visible ones) and which way their normals
// point: each boundary face whose nearest surface triangle crosses another tells how that
// triangle's normal points (out of the mesh or into it), and on which side of the other
// triangle's plane its visible half lies. With normals out of the mesh, a crossing is concave
// where each visible half lies in front of the other's plane (the surface features' rule), so
// a face votes concave when it lies in front of its partner triangle's plane, oriented by
// the faces nearest to that triangle (or partSign, its part's, where none is). faceTriangle
// by boundary face.
std::vector<char> crossingConcavity(const PolyMesh& mesh, const TriSurface& s,
                                    const std::vector<IntersectionCurve>& crossings,
                                    const std::vector<label>& faceTriangle,
                                    const std::vector<signed char>& partSign,
                                    const FittingGeometry& geom)
{
    const label nI = mesh.nInternalFaces();
    const label nBF = static_cast<label>(faceTriangle.size());
    // (triangle, curve, segment) for both triangles of every crossing segment.
    std::vector<std::tuple<label, label, label>> sides;
    for (std::size_t c = 0; c < crossings.size(); ++c)
        for (std::size_t g = 0; g < crossings[c].segmentTriangles.size(); ++g)
            for (label t : crossings[c].segmentTriangles[g])
                sides.emplace_back(t, static_cast<label>(c), static_cast<label>(g));
    std::sort(sides.begin(), sides.end());
    std::vector<label> tris;
    for (const auto& e : sides)
        if (tris.empty() || tris.back() != std::get<0>(e)) tris.push_back(std::get<0>(e));
    auto slotOf = [&](label t) -> label
    {
        const auto it = std::lower_bound(tris.begin(), tris.end(), t);
        return it != tris.end() && *it == t ? static_cast<label>(it - tris.begin()) : noLabel;
    };
    std::vector<double> outward(tris.size(), 0.0); // > 0: the normal points out of the mesh
    std::vector<label> near;                       // boundary faces next to a crossing
    for (label b = 0; b < nBF; ++b)
    {
        const label k = faceTriangle[b] == noLabel ? noLabel : slotOf(faceTriangle[b]);
        if (k == noLabel) continue;
        const double o = geom.faceAreas[nI + b].dot(s.areaNormal(faceTriangle[b]));
        outward[k] += o > 0 ? 1.0 : (o < 0 ? -1.0 : 0.0);
        near.push_back(b);
    }
    std::vector<double> vote(crossings.size(), 0.0);
    for (const label b : near)
    {
        const Point& cf = geom.faceCentre(nI + b);
        const label t = faceTriangle[b];
        // The segment of t nearest the face: its partner triangle's plane is the other side.
        auto range = std::equal_range(
            sides.begin(), sides.end(), std::make_tuple(t, label(0), label(0)),
            [](const auto& x, const auto& y) { return std::get<0>(x) < std::get<0>(y); });
        double best = GREAT;
        label bestCurve = noLabel, partner = noLabel;
        Point onCurve = cf;
        for (auto it = range.first; it != range.second; ++it)
        {
            const auto [tt, c, g] = *it;
            const IntersectionCurve& x = crossings[c];
            const Point q = closestPointOnSegment(cf, x.points[g], x.points[g + 1]);
            const double d = (q - cf).squaredNorm();
            if (d >= best) continue;
            best = d;
            bestCurve = c;
            onCurve = q;
            const auto& st = x.segmentTriangles[g];
            partner = st[0] == tt ? st[1] : st[0];
        }
        const label k = partner == noLabel ? noLabel : slotOf(partner);
        if (k == noLabel) continue;
        // A partner whose visible half is a sliver has no face of its own: its part's way.
        const double out = outward[k] != 0.0 ? outward[k] : double(partSign[partner]);
        const double side = (cf - onCurve).dot(s.areaNormal(partner)) * out;
        vote[bestCurve] += side > 0 ? 1.0 : (side < 0 ? -1.0 : 0.0);
    }
    std::vector<char> concave(crossings.size(), 0);
    for (std::size_t c = 0; c < crossings.size(); ++c) concave[c] = vote[c] > 0;
    return concave;
}
} // namespace

FeatureCaptureResult captureFeatures(PolyMesh& mesh, MeshAddressing& addr,
                                     const NearestSurface& surface, std::vector<char>& fixed,
                                     const FeatureCaptureOptions& options, FittingGeometry& geom)
{
    FeatureCaptureResult res;
    const TriSurface& s = surface.surface();
    // One edge table for the features, the regions and the parts (sorting a large surface's
    // sides is the costly part of each), given back once they are known.
    std::optional<SurfaceParts> parts;
    SurfaceFeatures sf;
    {
        const SurfaceEdges edges(s);
        sf = surfaceFeatures(s, edges, options.featureAngle);
        // Which parts overlap, for the curves buried in another part (below).
        if (surface.search()) parts.emplace(s, *surface.search(), edges);
    }
    res.nFeatureEdges = static_cast<label>(sf.edges.size());
    res.nCorners = static_cast<label>(sf.corners.size());
    res.nRegions = sf.nRegions;
    SurfaceIntersections crossings;
    if (options.followCrossings) crossings = surfaceIntersections(s, surface.search());
    res.nCrossingCurves = static_cast<label>(crossings.curves.size());
    res.nShallowCrossings = dropShallowCrossings(s, options.featureAngle, crossings.curves);
    if (sf.edges.empty() && crossings.curves.empty()) return res;

    // The chains look for points by the cell size (the cube root of the volume of the
    // cells around a point): boundary edges of the dual are much shorter than its cells,
    // and a rounded corner can be a couple of cells from the surface corner.
    std::vector<double> cellSize(mesh.nPoints(), 0.0);
    tbb::parallel_for(std::size_t(0), addr.boundaryPoints.size(),
                      [&](std::size_t i)
                      {
                          const label p = addr.boundaryPoints[i];
                          double sum = 0.0;
                          for (label c : addr.pointCells[p])
                              sum += std::cbrt(std::max(geom.cells[c].volume, 0.0));
                          cellSize[p] = sum / std::max<std::size_t>(addr.pointCells[p].size(), 1);
                      });
    FeatureChainOptions co;
    co.maxSnapDistance = options.maxSnapDistance;
    // Regions seen by each boundary point (its faces' nearest triangles).
    const label nI = mesh.nInternalFaces();
    label nBF = addr.boundaryEnd - nI; // the fitted boundary faces
    std::vector<label> faceRegion(nBF, 0), faceTriangle(nBF, noLabel);
    // Boundary face f's region and triangle, from the triangle nearest to its centre.
    auto nearestToFace = [&](label f)
    {
        const NearestHit hit = surface.nearest(geom.faceCentre(f));
        faceRegion[f - nI] = hit.hit() ? sf.triangleRegion[hit.triangle] : 0;
        faceTriangle[f - nI] = hit.triangle;
    };
    tbb::parallel_for(label(0), nBF, [&](label b) { nearestToFace(nI + b); });
    // The curves, and the chains of mesh edges that will follow them: the feature curves,
    // then the crossing curves (appended once the mesh has told which are concave). Their
    // concavity is seen from the mesh, whichever way the export's normals point.
    std::vector<signed char> partSign = outwardSigns(mesh, s, sf, faceTriangle, geom);
    FeatureCurves fc = featureCurves(s, sf.chains, partSign);
    std::vector<label>().swap(sf.trianglePart); // not needed after the signs: a label a triangle
    std::size_t firstCrossingCurve = fc.curves.size();
    if (!crossings.curves.empty())
    {
        const std::size_t firstCrossingNode = fc.nodes.size();
        appendCrossingCurves(
            fc, crossings.curves,
            crossingConcavity(mesh, s, crossings.curves, faceTriangle, partSign, geom));
        // The feature curves that pierce another part end at the crossing there.
        firstCrossingCurve =
            cutCurvesAtNodes(fc, firstCrossingCurve, firstCrossingNode, 1e-8 * s.bounds().mag());
        fc.nConcave = 0;
        for (const FeatureCurve& c : fc.curves) fc.nConcave += c.concave;
    }
    std::vector<signed char>().swap(partSign);
    // A part's curves inside another part (an assembly's overlap: the buried end of a bolt,
    // the edge of a wall the appendage passes through) are not on the union's boundary:
    // followed, they pull the boundary points near the crossing into the solid.
    if (parts && parts->anyOverlap())
    {
        // Buried by less than half a cell (a copy exported twice, shifted a little) the
        // curve is on the union's boundary as far as the mesh can tell: still followed
        // (dropped there, the machined part shifted by 1e-3 of its size had 23 points
        // off the surface instead of 17). Half the median boundary cell size.
        double minDepth = 0.0;
        {
            std::vector<double> sizes;
            sizes.reserve(addr.boundaryPoints.size());
            for (label p : addr.boundaryPoints) sizes.push_back(cellSize[p]);
            if (!sizes.empty())
            {
                std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
                minDepth = 0.5 * sizes[sizes.size() / 2];
            }
        }
        {
            std::vector<char> drop(fc.curves.size(), 0);
            tbb::parallel_for(std::size_t(0), firstCrossingCurve,
                              [&](std::size_t c)
                              {
                                  const FeatureCurve& curve = fc.curves[c];
                                  const Point x = curve.at(0.5 * curve.length());
                                  const NearestHit h = surface.nearest(x);
                                  drop[c] = h.hit() &&
                                            parts->buried(x, parts->partOf(h.triangle), minDepth);
                              });
            const std::size_t nDropped = dropCurves(fc, drop);
            firstCrossingCurve -= nDropped;
            res.nBuriedCurves = static_cast<label>(nDropped);
        }
    }
    parts.reset();
    res.nCurves = static_cast<label>(fc.curves.size());
    res.nConcaveCurves = fc.nConcave;
    std::vector<unsigned char> pointRegions(mesh.nPoints(), 0);
    tbb::parallel_for(std::size_t(0), addr.boundaryPoints.size(),
                      [&](std::size_t i)
                      {
                          const label p = addr.boundaryPoints[i];
                          label seen[8];
                          int n = 0;
                          for (label f : addr.pointBoundaryFaces[p])
                          {
                              const label r = faceRegion[f - nI];
                              if (n < 8 && std::find(seen, seen + n, r) == seen + n) seen[n++] = r;
                          }
                          pointRegions[p] = n;
                      });
    MeshFeatureChains mc = findMeshChains(mesh, addr, fc, cellSize, pointRegions, co);
    std::vector<std::pair<label, Point>> splitTargets;
    // The figures are worked out again once, after the merges and the splits: nothing in
    // between reads them.
    bool geomStale = false;
    if (options.openReflexNodes)
    {
        ReflexNodeResult rn =
            openReflexNodes(mesh, addr, s, sf.triangleRegion, fc, mc, fixed, options.reflex, geom);
        splitTargets = std::move(rn.splitTargets);
        res.nReflexNodes = rn.nReflexNodes;
        res.nOpenedNodes = rn.nOpened;
        res.merges = std::move(rn.merges);
        if (rn.nOpened > 0)
        {
            // The per-point and per-face figures above stay valid: no point or face is
            // renumbered, the merged points are just no longer used.
            addr.rebuild(mesh);
            geomStale = true;
        }
    }
    if (options.mergeCrowdedConcavePoints && fc.nConcave > 0)
    {
        std::vector<EdgeMerge> crowded = mergeCrowdedConcaveChainPoints(
            mesh, addr, fc, mc, fixed, options.reflex.minTetQuality, geom);
        res.nMergedConcavePoints = static_cast<label>(crowded.size());
        if (!crowded.empty())
        {
            for (EdgeMerge& m : crowded) res.merges.push_back(std::move(m));
            addr.rebuild(mesh);
            geomStale = true;
        }
    }
    // After the reflex nodes (which see each node point's faces as the dual made them).
    if (options.splitWrappedFaces)
    {
        // The faces merged at reflex nodes stay whole (the merges are undone by their
        // vertex lists if the template is kept instead), and those of the patches asked to.
        std::vector<label> keepWhole;
        for (const EdgeMerge& m : res.merges)
            for (const FaceEdit& e : m.after) keepWhole.push_back(e.face);
        for (std::size_t p = 0; p < options.keepWholePatch.size() && p < mesh.patches.size(); ++p)
        {
            if (!options.keepWholePatch[p]) continue;
            const Patch& patch = mesh.patches[p];
            for (label f = patch.start; f < std::min(patch.start + patch.size, addr.boundaryEnd);
                 ++f)
                keepWhole.push_back(f);
        }
        std::sort(keepWhole.begin(), keepWhole.end());
        const WrappedFaceSplits ws =
            shortcutWrappedFaces(mesh, addr, fc, mc, keepWhole, firstCrossingCurve);
        res.nSplitFaces = static_cast<label>(ws.splits.size());
        res.nConcaveWrapped = ws.nConcaveLeft;
        if (!ws.splits.empty())
        {
            const std::vector<label> oldToNew = splitBoundaryFaces(mesh, ws.splits);
            // Each split face's second half follows it: the fitted boundary grows by as many
            // (rebuild keeps addr's boundaryEnd).
            addr.boundaryEnd += res.nSplitFaces;
            addr.rebuild(mesh);
            geom.build(mesh, addr);
            geomStale = false;
            const label newNBF = addr.boundaryEnd - nI;
            std::vector<label> newRegion(newNBF, 0), newTriangle(newNBF, noLabel);
            for (label b = 0; b < nBF; ++b)
            {
                newRegion[oldToNew[nI + b] - nI] = faceRegion[b];
                newTriangle[oldToNew[nI + b] - nI] = faceTriangle[b];
            }
            faceRegion.swap(newRegion);
            faceTriangle.swap(newTriangle);
            // Both halves of a split face lie on other regions than the whole did.
            for (const FaceSplit& fs : ws.splits)
                for (label f : {oldToNew[fs.face], oldToNew[fs.face] + 1}) nearestToFace(f);
            nBF = newNBF;
        }
    }
    if (geomStale) geom.build(mesh, addr);
    res.nChains = mc.nCapturedCurves;
    for (std::size_t c = firstCrossingCurve; c < fc.curves.size(); ++c)
        res.nCrossingChains += !mc.chains[c].empty();

    // Targets: the node points onto their nodes, the chain points onto their curves in
    // order along them.
    const label nP = mesh.nPoints();
    // The targets as (point, target) in the order they are set, not a copy of every
    // point: a later one for the same point replaces an earlier one.
    std::vector<std::pair<label, Point>> targets;
    std::vector<char> role(nP, 0); // 1 edge point, 2 corner (node) point, 3 sector split
    for (label n = 0; n < static_cast<label>(fc.nodes.size()); ++n)
    {
        const label p = mc.nodePoint[n];
        if (p == noLabel || fixed[p]) continue;
        targets.emplace_back(p, fc.nodes[n]);
        role[p] = 2;
    }
    for (std::size_t c = 0; c < fc.curves.size(); ++c)
    {
        const std::vector<label>& chain = mc.chains[c];
        if (chain.size() < 2) continue;
        const std::vector<Point> t = snapTargets(mesh, fc.curves[c], chain);
        for (std::size_t i = 1; i + 1 < chain.size(); ++i)
        {
            if (fixed[chain[i]]) continue;
            targets.emplace_back(chain[i], t[i]);
            role[chain[i]] = 1;
        }
    }
    // The points splitting the reflex sectors at the opened nodes go onto their bisectors.
    for (const auto& [b, x] : splitTargets)
    {
        if (fixed[b] || role[b]) continue;
        const NearestHit hit = surface.nearest(x);
        if (!hit.hit()) continue;
        targets.emplace_back(b, hit.point);
        role[b] = 3;
    }
    // By point, the last one set last among those of a point.
    std::stable_sort(targets.begin(), targets.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<label> corners, edgePoints;
    for (label p : addr.boundaryPoints)
    {
        if (role[p] == 2) corners.push_back(p);
        if (role[p] == 1 || role[p] == 3) edgePoints.push_back(p);
    }
    // The regions on the mesh: the boundary faces joined across edges that are not on a
    // chain, each part taking the region most of its faces are nearest to.
    const std::size_t nBP = addr.boundaryPoints.size();
    RegionProjector onRegion{surface, sf.triangleRegion, addr, std::vector<label>(nBP, noLabel),
                             std::vector<label>(nBP, noLabel)};
    {
        std::vector<std::pair<label, label>> chainEdges;
        for (const std::vector<label>& chain : mc.chains)
            for (std::size_t i = 1; i < chain.size(); ++i)
                chainEdges.emplace_back(std::minmax(chain[i - 1], chain[i]));
        std::sort(chainEdges.begin(), chainEdges.end());
        std::vector<std::tuple<label, label, label>> edgeFaces; // lower, higher, face
        for (label b = 0; b < nBF; ++b)
        {
            const auto f = mesh.face(nI + b);
            for (std::size_t k = 0; k < f.size(); ++k)
            {
                const auto [lo, hi] = std::minmax(f[k], f[(k + 1) % f.size()]);
                edgeFaces.emplace_back(lo, hi, b);
            }
        }
        std::sort(edgeFaces.begin(), edgeFaces.end());
        DisjointSets faceParts(nBF);
        for (std::size_t i = 0; i + 1 < edgeFaces.size(); ++i)
        {
            const auto [lo, hi, b] = edgeFaces[i];
            const auto [lo2, hi2, b2] = edgeFaces[i + 1];
            if (lo != lo2 || hi != hi2) continue;
            if (std::binary_search(chainEdges.begin(), chainEdges.end(), std::make_pair(lo, hi)))
                continue;
            faceParts.join(b, b2);
        }
        std::map<std::pair<label, label>, label> votes; // (part, region) -> faces
        std::vector<label> part(nBF);
        for (label b = 0; b < nBF; ++b)
        {
            part[b] = faceParts.find(b);
            ++votes[{part[b], faceRegion[b]}];
        }
        std::vector<label> partRegion(nBF, noLabel), best(nBF, 0);
        for (const auto& [key, n] : votes)
            if (n > best[key.first]) best[key.first] = n, partRegion[key.first] = key.second;
        for (std::size_t bi = 0; bi < nBP; ++bi)
        {
            const label p = addr.boundaryPoints[bi];
            if (role[p]) continue; // on a chain: between regions
            label r = noLabel;
            bool one = true;
            for (label f : addr.pointBoundaryFaces[p])
            {
                const label rf = partRegion[part[f - nI]];
                if (r != noLabel && rf != r) one = false;
                r = rf;
            }
            if (!one) continue;
            onRegion.pointRegion[bi] = r;
            for (label f : addr.pointBoundaryFaces[p])
            {
                const label t = faceTriangle[f - nI];
                if (t != noLabel && sf.triangleRegion[t] == r)
                {
                    onRegion.homeTriangle[bi] = t;
                    break;
                }
            }
        }
    }
    // The corners were placed first (their points chosen before the chains); the
    // moves go together, so the cells at a corner keep their shape while they open.
    std::vector<label> snapped = corners;
    snapped.insert(snapped.end(), edgePoints.begin(), edgePoints.end());
    std::sort(snapped.begin(), snapped.end());
    // Held: fixed before, and every point of a chain (the chain points that reached their
    // place stay there while the others retry).
    std::vector<char> held = fixed;
    for (label p : snapped) held[p] = 1;
    // The targets of the snapped points only (by index into snapped).
    std::vector<Point> snappedTarget(snapped.size());
    for (std::size_t i = 0; i < snapped.size(); ++i)
    {
        const auto last = std::upper_bound(targets.begin(), targets.end(), snapped[i],
                                           [](label p, const auto& t) { return p < t.first; });
        snappedTarget[i] = std::prev(last)->second;
    }
    std::vector<std::pair<label, Point>>().swap(targets);
    // The chain points at their places slide along their curves before each step's
    // guard (see FeatureCaptureSlide); those that slid take their new place as target.
    label nSlid = 0;
    auto slide = [&]()
    {
        std::vector<std::vector<char>> slides(mc.chains.size());
        for (std::size_t c = 0; c < mc.chains.size(); ++c)
        {
            slides[c].assign(mc.chains[c].size(), 0);
            for (std::size_t i = 1; i + 1 < mc.chains[c].size(); ++i)
            {
                const label p = mc.chains[c][i];
                if (role[p] != 1) continue;
                const std::size_t k =
                    std::lower_bound(snapped.begin(), snapped.end(), p) - snapped.begin();
                slides[c][i] = mesh.points[p] == snappedTarget[k];
            }
        }
        ChainSlideOptions so;
        so.safe = options.safe;
        const ChainSlideResult sr =
            slideChainPoints(mesh, addr, fc, mc.chains, slides, cellSize, so, geom);
        for (std::size_t c = 0; c < mc.chains.size(); ++c)
            for (std::size_t i = 1; i + 1 < mc.chains[c].size(); ++i)
            {
                if (!slides[c][i]) continue;
                const label p = mc.chains[c][i];
                snappedTarget[std::lower_bound(snapped.begin(), snapped.end(), p) -
                              snapped.begin()] = mesh.points[p];
            }
        nSlid += sr.nSlid;
    };
    const MoveOutcome oe =
        moveOntoTargets(mesh, addr, onRegion, snapped, snappedTarget, held, options, geom, slide);
    for (label p : addr.boundaryPoints)
    {
        if (!role[p] ||
            mesh.points[p] != snappedTarget[std::lower_bound(snapped.begin(), snapped.end(), p) -
                                            snapped.begin()])
            continue;
        fixed[p] = 1;
        if (role[p] == 2)
            ++res.nCornerPoints;
        else if (role[p] == 1)
            ++res.nEdgePoints;
    }
    res.nRejected = oe.nGaveUp;
    res.nSlid = nSlid;
    const MoveOutcome& worst = oe;
    if (worst.worstPoint != noLabel)
    {
        res.worstGaveUp = mesh.points[worst.worstPoint];
        res.worstGaveUpDistance = worst.worstDistance;
        res.worstGaveUpRelative =
            worst.worstDistance / std::max(cellSize[worst.worstPoint], VSMALL);
    }

    // The boundary points around the chains, which the moves may have left off the
    // surface, go back onto it.
    std::vector<label> seeds = corners;
    seeds.insert(seeds.end(), edgePoints.begin(), edgePoints.end());
    std::vector<char> nearChain(nP, 0);
    for (label p : seeds) nearChain[p] = 1;
    for (int ring = 0; ring < 2; ++ring)
    {
        std::vector<label> next;
        for (label p : seeds)
            for (label q : addr.boundaryPointPoints[p])
                if (!nearChain[q]) next.push_back(q), nearChain[q] = 1;
        seeds = next;
    }
    std::vector<label> back;
    for (label p : addr.boundaryPoints)
        if (nearChain[p] && !fixed[p]) back.push_back(p);
    std::vector<Point> onSurface(back.size()); // by index into back
    tbb::parallel_for(std::size_t(0), back.size(),
                      [&](std::size_t i)
                      { onSurface[i] = onRegion.project(back[i], mesh.points[back[i]]); });
    label nOff = 0;
    std::vector<char> wasOff(back.size(), 0);
    for (std::size_t i = 0; i < back.size(); ++i)
    {
        wasOff[i] = onSurface[i] != mesh.points[back[i]];
        nOff += wasOff[i];
    }
    // Short moves: one step and one retry.
    FeatureCaptureOptions backOptions = options;
    backOptions.nSteps = 1;
    backOptions.nRetries = 1;
    const MoveOutcome ob =
        moveOntoTargets(mesh, addr, onRegion, back, onSurface, held, backOptions, geom);
    // Counted on the points that were off (a move may also push an on-surface neighbour).
    res.nReprojected = 0;
    for (std::size_t i = 0; i < back.size(); ++i)
        res.nReprojected += wasOff[i] && mesh.points[back[i]] == onSurface[i];
    info() << "    feature chains: " << res.nCurves << " curves (" << res.nConcaveCurves
           << " concave), " << fc.nodes.size() << " nodes; " << mc.nCapturedNodes << " nodes and "
           << res.nChains << " curves found on the mesh; " << res.nCornerPoints + res.nEdgePoints
           << " points snapped (" << res.nSlid << " slides along the curves, " << oe.nAlone
           << " moved alone at the end), " << res.nRejected << " gave up";
    if (res.nRejected > 0)
        info() << " (worst at (" << res.worstGaveUp.x() << ' ' << res.worstGaveUp.y() << ' '
               << res.worstGaveUp.z() << "), " << res.worstGaveUpRelative
               << " of the local cell size from its place)";
    info() << "; " << res.nReprojected << " of " << nOff
           << " points around them off their surface region put back on it";
    if (res.nSplitFaces > 0)
        info() << "; " << res.nSplitFaces << " boundary faces wrapped round a convex curve split "
               << "along the chain";
    if (res.nConcaveWrapped > 0)
        info() << "; " << res.nConcaveWrapped << " chain detours round a face along concave curves "
               << "left";
    if (res.nMergedConcavePoints > 0)
        info() << "; " << res.nMergedConcavePoints
               << " pairs of chain points out of order along a concave curve merged";
    if (mc.nShortCurves > 0)
        info() << "; " << mc.nShortCurves << " curves shorter than the cell size not followed";
    if (res.nReflexNodes > 0)
        info() << "; " << res.nReflexNodes << " nodes where a region is reflex had one face of it, "
               << res.nOpenedNodes << " of them given a second by merging an edge";
    if (res.nCrossingCurves > 0)
        info() << "; of the curves, " << fc.curves.size() - firstCrossingCurve << " pieces of "
               << res.nCrossingCurves << " curves where the surface crosses itself ("
               << crossings.nSegments << " crossing triangle pairs), " << res.nCrossingChains
               << " of them found on the mesh";
    if (res.nShallowCrossings > 0)
        info() << "; " << res.nShallowCrossings << " of those curves not followed: their parts "
               << "meet at less than the feature angle";
    if (res.nBuriedCurves > 0)
        info() << "; " << res.nBuriedCurves << " curves of a part inside another part (buried "
               << "in the union) not followed";
    info() << '\n';
    info() << "    feature capture: time in moves " << std::fixed << std::setprecision(2)
           << oe.tMoves + ob.tMoves << " s, boundary relaxation " << oe.tRelax + ob.tRelax
           << " s, smoothing " << oe.tSmooth + ob.tSmooth << " s, slides " << oe.tBeforeGuard
           << " s, quality guard " << oe.tGuard + ob.tGuard << " s\n"
           << std::defaultfloat << std::setprecision(6);
    return res;
}
} // namespace pm
