#include "fitting/Smoother.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "fitting/CellGeometry.hpp"

namespace pm
{
namespace
{
// cos(non-orthogonality) of every internal face (1 for boundary faces).
void faceCosines(const PolyMesh& mesh, const std::vector<Point>& centres,
                 std::vector<double>& cosines)
{
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    cosines.assign(nF, 1.0);
    tbb::parallel_for(label(0), nI,
                      [&](label f)
                      {
                          Point cf;
                          Vector sf;
                          faceCentreAndArea(mesh.points, mesh.face(f), cf, sf);
                          const Vector d = centres[mesh.neighbour[f]] - centres[mesh.owner[f]];
                          cosines[f] = d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
                      });
}

double worstAroundPoint(const MeshAddressing& addr, const std::vector<double>& cosines, label p)
{
    double w = 1.0;
    for (label c : addr.pointCells[p])
    {
        for (label f : addr.cellFaces[c]) w = std::min(w, cosines[f]);
    }
    return w;
}
} // namespace

SmootherResult smoothMesh(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<char>& fixed, const SmootherOptions& options,
                          const NearestSurface* surface)
{
    SmootherResult res;
    const label nP = mesh.nPoints();
    const bool doBoundary = options.smoothBoundary && surface != nullptr;
    const double guardCos = std::cos(options.qualityGuardAngle * pi / 180.0);
    std::vector<Point> centres;
    std::vector<double> cosBefore, cosAfter;
    std::vector<Point> trial;
    for (int it = 0; it < options.nIterations; ++it)
    {
        cellCentres(mesh, addr, mesh.points, centres);
        faceCosines(mesh, centres, cosBefore);
        trial = mesh.points;
        tbb::parallel_for(label(0), nP,
                          [&](label p)
                          {
                              if (!fixed.empty() && fixed[p]) return;
                              if (addr.isBoundaryPoint[p])
                              {
                                  if (!doBoundary) return;
                                  const auto nb = addr.boundaryPointPoints[p];
                                  if (nb.empty()) return;
                                  Point avg = Point::Zero();
                                  for (label q : nb) avg += mesh.points[q];
                                  avg /= static_cast<double>(nb.size());
                                  const Point moved =
                                      mesh.points[p] + options.relax * (avg - mesh.points[p]);
                                  const NearestHit hit = surface->nearest(moved);
                                  if (hit.hit()) trial[p] = hit.point;
                                  return;
                              }
                              const auto cells = addr.pointCells[p];
                              if (cells.empty()) return;
                              Point avg = Point::Zero();
                              for (label c : cells) avg += centres[c];
                              avg /= static_cast<double>(cells.size());
                              trial[p] = mesh.points[p] + options.relax * (avg - mesh.points[p]);
                          });
        const std::vector<Point> before = mesh.points;
        SafeMoveResult mv = moveSafely(mesh, addr, trial, options.safe);
        res.nRejected += mv.nReverted;

        // Quality guard: undo moves that made the worst face around a point worse
        // than both its old worst and the guard angle.
        cellCentres(mesh, addr, mesh.points, centres);
        faceCosines(mesh, centres, cosAfter);
        std::vector<char> undo(nP, 0);
        tbb::parallel_for(label(0), nP,
                          [&](label p)
                          {
                              if (mesh.points[p] == before[p]) return;
                              const double wb = worstAroundPoint(addr, cosBefore, p);
                              const double wa = worstAroundPoint(addr, cosAfter, p);
                              undo[p] = wa < wb - 1e-12 && wa < guardCos;
                          });
        trial = mesh.points;
        label nUndo = 0;
        for (label p = 0; p < nP; ++p)
        {
            if (undo[p])
            {
                trial[p] = before[p];
                ++nUndo;
            }
        }
        if (nUndo > 0) moveSafely(mesh, addr, trial, options.safe);
        label nMoved = 0;
        for (label p = 0; p < nP; ++p) nMoved += mesh.points[p] != before[p];
        res.nMoved += nMoved;
        res.nRejected += nUndo;
        if (nMoved == 0) break;
    }
    return res;
}
} // namespace pm
