#include "fitting/Projection.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <tbb/parallel_for.h>

#include "core/Log.hpp"

namespace pm
{
label smoothBoundaryStairs(PolyMesh& mesh, const MeshAddressing& addr,
                           const std::vector<char>& fixed, int nIterations, double relax,
                           const SafeMoveOptions& safe, FittingGeometry& geom)
{
    label nMoved = 0;
    // Trial positions of the boundary points only (by index into boundaryPoints).
    std::vector<Point> trial;
    const label nB = static_cast<label>(addr.boundaryPoints.size());
    trial.resize(nB);
    for (int it = 0; it < nIterations; ++it)
    {
        tbb::parallel_for(label(0), nB,
                          [&](label i)
                          {
                              const label p = addr.boundaryPoints[i];
                              trial[i] = mesh.points[p];
                              if (!fixed.empty() && fixed[p]) return;
                              const auto nb = addr.boundaryPointPoints[p];
                              if (nb.empty()) return;
                              Point avg = Point::Zero();
                              for (label q : nb) avg += mesh.points[q];
                              avg /= static_cast<double>(nb.size());
                              trial[i] = mesh.points[p] + relax * (avg - mesh.points[p]);
                          });
        const SafeMoveResult r = moveSafely(mesh, addr, addr.boundaryPoints, trial, safe, geom);
        nMoved += r.nFull + r.nPartial;
    }
    return nMoved;
}

std::vector<double> boundaryPointSize(const PolyMesh& mesh, const MeshAddressing& addr)
{
    std::vector<double> size(mesh.nPoints(), 0.0);
    tbb::parallel_for(std::size_t(0), addr.boundaryPoints.size(),
                      [&](std::size_t i)
                      {
                          const label p = addr.boundaryPoints[i];
                          const auto nb = addr.boundaryPointPoints[p];
                          double s = 0.0;
                          for (label q : nb) s += (mesh.points[q] - mesh.points[p]).norm();
                          size[p] = nb.empty() ? 0.0 : s / static_cast<double>(nb.size());
                      });
    return size;
}

namespace
{
// The fidelity figures of boundary points (ascending) with their local sizes.
ProjectionResult distanceFigures(const PolyMesh& mesh, const NearestSurface& surface,
                                 const std::vector<label>& points, const std::vector<double>& size)
{
    const label nB = static_cast<label>(points.size());
    std::vector<double> dist(nB);
    tbb::parallel_for(label(0), nB,
                      [&](label i)
                      {
                          const NearestHit hit = surface.nearest(mesh.points[points[i]]);
                          dist[i] = hit.hit() ? std::sqrt(hit.distanceSqr) : GREAT;
                      });
    ProjectionResult r;
    r.nBoundaryPoints = nB;
    std::vector<double> relative(nB);
    for (label i = 0; i < nB; ++i)
    {
        const label p = points[i];
        const double rel = dist[i] / std::max(size[i], VSMALL);
        relative[i] = rel;
        r.maxDistance = std::max(r.maxDistance, dist[i]);
        if (rel > r.maxRelativeDistance || r.farthestPoint < 0)
        {
            r.maxRelativeDistance = rel;
            r.farthestPoint = p;
        }
        if (rel > 1e-3)
        {
            ++r.nOffSurface;
            r.offSurfacePoints.push_back(p);
        }
        if (rel > fidelityTolerance) ++r.nAboveTolerance;
    }
    if (nB > 0)
    {
        // Nearest-rank percentile: the value below which 99 % of the points lie.
        const std::size_t k =
            std::min<std::size_t>(nB - 1, static_cast<std::size_t>(std::ceil(0.99 * nB)) - 1);
        std::nth_element(relative.begin(), relative.begin() + k, relative.end());
        r.p99RelativeDistance = relative[k];
    }
    return r;
}
} // namespace

ProjectionResult measureBoundaryDistance(const PolyMesh& mesh, const MeshAddressing& addr,
                                         const NearestSurface& surface)
{
    const std::vector<double> size = boundaryPointSize(mesh, addr);
    std::vector<double> sizeOf(addr.boundaryPoints.size());
    for (std::size_t i = 0; i < sizeOf.size(); ++i) sizeOf[i] = size[addr.boundaryPoints[i]];
    return distanceFigures(mesh, surface, addr.boundaryPoints, sizeOf);
}

ProjectionResult measureBoundaryDistance(const PolyMesh& mesh, const NearestSurface& surface)
{
    // Boundary points numbered in point order; each face edge adds its length at both ends.
    std::vector<label> slot(mesh.nPoints(), -1);
    for (label f = mesh.nInternalFaces(); f < mesh.nFaces(); ++f)
        for (label v : mesh.face(f)) slot[v] = 0;
    std::vector<label> points;
    for (label v = 0; v < mesh.nPoints(); ++v)
        if (slot[v] == 0)
        {
            slot[v] = static_cast<label>(points.size());
            points.push_back(v);
        }
    std::vector<double> size(points.size(), 0.0);
    std::vector<label> nEdges(points.size(), 0);
    for (label f = mesh.nInternalFaces(); f < mesh.nFaces(); ++f)
    {
        const auto fv = mesh.face(f);
        for (std::size_t j = 0; j < fv.size(); ++j)
        {
            const label a = fv[j], b = fv[(j + 1) % fv.size()];
            const double l = (mesh.points[b] - mesh.points[a]).norm();
            size[slot[a]] += l;
            size[slot[b]] += l;
            nEdges[slot[a]] += 1;
            nEdges[slot[b]] += 1;
        }
    }
    std::vector<label>().swap(slot);
    for (std::size_t i = 0; i < size.size(); ++i) size[i] /= std::max<label>(1, nEdges[i]);
    return distanceFigures(mesh, surface, points, size);
}

ProjectionResult projectBoundary(PolyMesh& mesh, const MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options)
{
    FittingGeometry geom(mesh, addr);
    return projectBoundary(mesh, addr, surface, fixed, options, geom);
}

namespace
{
// Interior points by their edge distance to the boundary, layer 1 .. nLayers, each
// layer ascending; layerOf: 0 on the boundary, -1 beyond the last layer.
void displacementLayers(const MeshAddressing& addr, label nPoints, int nLayers,
                        std::vector<std::vector<label>>& layers, std::vector<signed char>& layerOf)
{
    nLayers = std::min(nLayers, 127); // layerOf holds a byte per point
    layerOf.assign(nPoints, -1);
    for (label p : addr.boundaryPoints) layerOf[p] = 0;
    layers.clear();
    const std::vector<label>* front = &addr.boundaryPoints;
    for (int l = 1; l <= nLayers; ++l)
    {
        std::vector<label> next;
        for (label p : *front)
        {
            for (label q : addr.pointPoints[p])
            {
                if (layerOf[q] >= 0) continue;
                layerOf[q] = static_cast<signed char>(l);
                next.push_back(q);
            }
        }
        std::sort(next.begin(), next.end());
        layers.push_back(std::move(next));
        front = &layers.back();
        if (front->empty()) break;
    }
}

// Per layer, each point's slot in movable and the slots of its neighbours one layer out
// (in pointPoints order): the same in every step, so they are found once, not by a
// binary search per neighbour and step. Fixed points have no links (they stay).
struct LayerLinks
{
    std::vector<label> slot;
    CsrList outer;
};

std::vector<LayerLinks> layerLinks(const MeshAddressing& addr, const std::vector<char>& fixed,
                                   const std::vector<std::vector<label>>& layers,
                                   const std::vector<signed char>& layerOf,
                                   const std::vector<label>& movable)
{
    auto slotOf = [&](label q)
    {
        return static_cast<label>(std::lower_bound(movable.begin(), movable.end(), q) -
                                  movable.begin());
    };
    std::vector<LayerLinks> links(layers.size());
    for (std::size_t l = 1; l <= layers.size(); ++l)
    {
        LayerLinks& ll = links[l - 1];
        for (label p : layers[l - 1])
        {
            ll.slot.push_back(slotOf(p));
            if (fixed.empty() || !fixed[p])
            {
                for (label q : addr.pointPoints[p])
                    if (layerOf[q] == static_cast<int>(l) - 1) ll.outer.list.push_back(slotOf(q));
            }
            ll.outer.offsets.push_back(static_cast<label>(ll.outer.list.size()));
        }
    }
    return links;
}

// trial - mesh.points on the boundary, carried into the layers: each point takes the
// mean displacement of its neighbours one layer out, scaled so it fades linearly to
// nothing one layer beyond the last. trial[i] is the trial position of movable[i] (the
// boundary points and the layers, ascending).
void carryDisplacement(const PolyMesh& mesh, const std::vector<LayerLinks>& links,
                       const std::vector<label>& movable, std::vector<Point>& trial)
{
    const int nLayers = static_cast<int>(links.size());
    for (int l = 1; l <= nLayers; ++l)
    {
        const LayerLinks& ll = links[l - 1];
        const double fade = double(nLayers + 1 - l) / double(nLayers + 2 - l);
        tbb::parallel_for(std::size_t(0), ll.slot.size(),
                          [&](std::size_t i)
                          {
                              const auto outer = ll.outer[static_cast<label>(i)];
                              if (outer.empty()) return;
                              Vector sum = Vector::Zero();
                              for (label s : outer) sum += trial[s] - mesh.points[movable[s]];
                              const label s = ll.slot[i];
                              trial[s] = mesh.points[movable[s]] +
                                         (fade / static_cast<int>(outer.size())) * sum;
                          });
    }
}

// aside: addr, when its stored neighbour rows go aside once the layers are found.
ProjectionResult projectBoundary(PolyMesh& mesh, const MeshAddressing& addr, MeshAddressing* aside,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options, FittingGeometry& geom)
{
    std::vector<std::vector<label>> layers;
    std::vector<signed char> layerOf; // a byte per point
    if (options.nDisplacementLayers > 0)
        displacementLayers(addr, mesh.nPoints(), options.nDisplacementLayers, layers, layerOf);
    if (options.stairIterations > 0)
    {
        smoothBoundaryStairs(mesh, addr, fixed, options.stairIterations, options.stairRelax,
                             options.safe, geom);
    }
    SmootherOptions so;
    so.nIterations = options.interiorIterationsPerStep;
    so.relax = options.interiorRelax;
    so.safe = options.safe;
    so.nBandLayers = options.nBandLayers;
    so.qualityGuardAngle = 90.0; // during attraction only validity matters
    SmootherBand band;           // the same band in every step but the extra ones
    SmootherBand extraBand;      // theirs: the final relaxation then finds band still built
    so.bandCache = &band;
    const label nB = static_cast<label>(addr.boundaryPoints.size());
    // The points a step can move (the boundary points and the layers, ascending) and
    // their trial positions by index into them: no copy of every point.
    std::vector<label> movable = addr.boundaryPoints;
    for (const std::vector<label>& layer : layers)
    {
        const std::size_t mid = movable.size();
        movable.insert(movable.end(), layer.begin(), layer.end());
        std::inplace_merge(movable.begin(), movable.begin() + mid, movable.end());
    }
    std::vector<label> boundarySlot(nB); // of boundary point i in movable
    for (label i = 0; i < nB; ++i)
        boundarySlot[i] = static_cast<label>(
            std::lower_bound(movable.begin(), movable.end(), addr.boundaryPoints[i]) -
            movable.begin());
    const std::vector<LayerLinks> links = layerLinks(addr, fixed, layers, layerOf, movable);
    // The steps need the slots only (movable and links), not the layers' points.
    std::vector<std::vector<label>>().swap(layers);
    std::vector<signed char>().swap(layerOf);
    if (aside) aside->setNearRowsAside();
    std::vector<Point> trial;
    // The guard's reference: where the points a step moves were when it started (a journal
    // of those points, not a copy of every point).
    std::optional<PointJournal> stepStart;
    auto startStep = [&]()
    {
        if (!options.guardEachStep) return;
        stepStart.emplace(mesh.nPoints());
        geom.journals.push_back(&*stepStart);
    };
    auto guardStep = [&]()
    {
        if (!options.guardEachStep) return;
        geom.journals.pop_back();
        guardQuality(mesh, addr, *stepStart, options.stepGuard, geom);
        stepStart.reset();
    };
    // Boundary points that may move in this step: all in the first steps, then only
    // those still off the surface, with the cells around them.
    std::vector<char> moves(mesh.nPoints(), 1);
    bool restricted = false;
    double tMoves = 0.0, tSmooth = 0.0, tGuard = 0.0, tMeasure = 0.0;
    Timer clock;
    auto lap = [&clock](double& acc)
    {
        acc += clock.seconds();
        clock.reset();
    };
    const int nTotal = options.nSteps + options.extraSteps;
    for (int step = 0; step < nTotal; ++step)
    {
        // Fraction of the remaining distance covered in this step: 1/n, 1/(n-1), ... 1.
        const double frac = step < options.nSteps ? 1.0 / (options.nSteps - step) : 1.0;
        clock.reset();
        startStep();
        trial.resize(movable.size());
        tbb::parallel_for(std::size_t(0), movable.size(),
                          [&](std::size_t i) { trial[i] = mesh.points[movable[i]]; });
        tbb::parallel_for(label(0), nB,
                          [&](label i)
                          {
                              const label p = addr.boundaryPoints[i];
                              if ((!fixed.empty() && fixed[p]) || !moves[p]) return;
                              const NearestHit hit = surface.nearest(mesh.points[p]);
                              if (!hit.hit()) return;
                              trial[boundarySlot[i]] =
                                  mesh.points[p] + frac * (hit.point - mesh.points[p]);
                          });
        if (!links.empty()) carryDisplacement(mesh, links, movable, trial);
        moveSafely(mesh, addr, movable, trial, options.safe, geom);
        // Not held while the smoother makes its own trial positions.
        std::vector<Point>().swap(trial);
        lap(tMoves);
        // so.smoothBoundary is set in the extra steps only; the boundary points then slide
        // on the surface.
        if (so.nIterations > 0)
            smoothMesh(mesh, addr, fixed, so, so.smoothBoundary ? &surface : nullptr, geom);
        lap(tSmooth);
        guardStep();
        lap(tGuard);
        if (step >= options.nSteps - 1)
        {
            const ProjectionResult r = measureBoundaryDistance(mesh, addr, surface);
            lap(tMeasure);
            if (r.nOffSurface == 0) break;
            if (options.extraStepBandLayers > 0)
            {
                std::fill(moves.begin(), moves.end(), 0);
                for (label p : r.offSurfacePoints) moves[p] = 1;
                so.bandSeeds = r.offSurfacePoints;
                so.nBandLayers = options.extraStepBandLayers;
                so.bandCache = &extraBand;
                // Not in the last step: a boundary point the smoothing took only part of
                // the way would lie on a chord, off the surface, with no step left.
                so.smoothBoundary = options.smoothBoundaryInExtraSteps && step + 2 < nTotal;
                restricted = true;
            }
        }
    }
    // Only needed when the last steps smoothed around the held-back points alone.
    if (restricted && options.finalRelaxSteps > 0 && so.nIterations > 0)
    {
        so.nBandLayers = options.nBandLayers;
        so.bandSeeds.clear();
        so.bandCache = &band;
        so.smoothBoundary = false;
        so.nIterations = options.finalRelaxSteps * options.interiorIterationsPerStep;
        clock.reset();
        startStep();
        smoothMesh(mesh, addr, fixed, so, nullptr, geom);
        lap(tSmooth);
        guardStep();
        lap(tGuard);
    }
    ProjectionResult res = measureBoundaryDistance(mesh, addr, surface);
    res.secondsMoves = tMoves;
    res.secondsSmoothing = tSmooth;
    res.secondsGuard = tGuard;
    res.secondsMeasure = tMeasure;
    return res;
}
} // namespace

ProjectionResult projectBoundary(PolyMesh& mesh, const MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options, FittingGeometry& geom)
{
    return projectBoundary(mesh, addr, nullptr, surface, fixed, options, geom);
}

ProjectionResult projectBoundary(PolyMesh& mesh, MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options, FittingGeometry& geom,
                                 bool setRowsAside)
{
    return projectBoundary(mesh, addr, setRowsAside ? &addr : nullptr, surface, fixed, options,
                           geom);
}
} // namespace pm
