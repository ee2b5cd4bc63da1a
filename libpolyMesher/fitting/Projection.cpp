#include "fitting/Projection.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace pm
{
label smoothBoundaryStairs(PolyMesh& mesh, const MeshAddressing& addr,
                           const std::vector<char>& fixed, int nIterations, double relax,
                           const SafeMoveOptions& safe)
{
    label nMoved = 0;
    std::vector<Point> trial;
    const label nB = static_cast<label>(addr.boundaryPoints.size());
    for (int it = 0; it < nIterations; ++it)
    {
        trial = mesh.points;
        tbb::parallel_for(label(0), nB,
                          [&](label i)
                          {
                              const label p = addr.boundaryPoints[i];
                              if (!fixed.empty() && fixed[p]) return;
                              const auto nb = addr.boundaryPointPoints[p];
                              if (nb.empty()) return;
                              Point avg = Point::Zero();
                              for (label q : nb) avg += mesh.points[q];
                              avg /= static_cast<double>(nb.size());
                              trial[p] = mesh.points[p] + relax * (avg - mesh.points[p]);
                          });
        const SafeMoveResult r = moveSafely(mesh, addr, trial, safe);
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

ProjectionResult measureBoundaryDistance(const PolyMesh& mesh, const MeshAddressing& addr,
                                         const NearestSurface& surface)
{
    const std::vector<double> size = boundaryPointSize(mesh, addr);
    const label nB = static_cast<label>(addr.boundaryPoints.size());
    std::vector<double> dist(nB);
    tbb::parallel_for(label(0), nB,
                      [&](label i)
                      {
                          const NearestHit hit =
                              surface.nearest(mesh.points[addr.boundaryPoints[i]]);
                          dist[i] = hit.hit() ? std::sqrt(hit.distanceSqr) : GREAT;
                      });
    ProjectionResult r;
    r.nBoundaryPoints = nB;
    for (label i = 0; i < nB; ++i)
    {
        const label p = addr.boundaryPoints[i];
        const double rel = dist[i] / std::max(size[p], VSMALL);
        r.maxDistance = std::max(r.maxDistance, dist[i]);
        r.maxRelativeDistance = std::max(r.maxRelativeDistance, rel);
        if (rel > 1e-3) ++r.nOffSurface;
    }
    return r;
}

ProjectionResult projectBoundary(PolyMesh& mesh, const MeshAddressing& addr,
                                 const NearestSurface& surface, const std::vector<char>& fixed,
                                 const ProjectionOptions& options)
{
    if (options.stairIterations > 0)
    {
        smoothBoundaryStairs(mesh, addr, fixed, options.stairIterations, options.stairRelax,
                             options.safe);
    }
    SmootherOptions so;
    so.nIterations = options.interiorIterationsPerStep;
    so.relax = options.interiorRelax;
    so.safe = options.safe;
    so.qualityGuardAngle = 90.0; // during attraction only validity matters
    const label nB = static_cast<label>(addr.boundaryPoints.size());
    std::vector<Point> trial, stepStart;
    const int nTotal = options.nSteps + options.extraSteps;
    for (int step = 0; step < nTotal; ++step)
    {
        // Fraction of the remaining distance covered in this step: 1/n, 1/(n-1), ... 1.
        const double frac = step < options.nSteps ? 1.0 / (options.nSteps - step) : 1.0;
        if (options.guardEachStep) stepStart = mesh.points;
        trial = mesh.points;
        tbb::parallel_for(label(0), nB,
                          [&](label i)
                          {
                              const label p = addr.boundaryPoints[i];
                              if (!fixed.empty() && fixed[p]) return;
                              const NearestHit hit = surface.nearest(mesh.points[p]);
                              if (!hit.hit()) return;
                              trial[p] = mesh.points[p] + frac * (hit.point - mesh.points[p]);
                          });
        moveSafely(mesh, addr, trial, options.safe);
        if (so.nIterations > 0) smoothMesh(mesh, addr, fixed, so, nullptr);
        if (options.guardEachStep) guardQuality(mesh, addr, stepStart, options.stepGuard);
        if (step >= options.nSteps - 1)
        {
            const ProjectionResult r = measureBoundaryDistance(mesh, addr, surface);
            if (r.nOffSurface == 0) break;
        }
    }
    return measureBoundaryDistance(mesh, addr, surface);
}
} // namespace pm
