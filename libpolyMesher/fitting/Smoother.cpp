#include "fitting/Smoother.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "fitting/CellGeometry.hpp"

namespace pm
{
namespace
{
// Worst cos(non-orthogonality) over the faces of each of cells (boundary faces count
// as 1); faces: the internal faces of those cells (ascending; empty: all internal
// faces), whose cosines go to faceCos first, by index into faces; faceSlot: that index
// per internal face (when faces is not empty).
void cellWorstCosines(const PolyMesh& mesh, const MeshAddressing& addr, const FittingGeometry& geom,
                      const std::vector<label>& cells, const std::vector<label>& faces,
                      const std::vector<label>& faceSlot, std::vector<double>& faceCos,
                      std::vector<double>& worst)
{
    const label nI = mesh.nInternalFaces();
    const bool all = faces.empty();
    const std::size_t nFaces = all ? std::size_t(nI) : faces.size();
    faceCos.resize(nFaces);
    worst.resize(mesh.nCells());
    tbb::parallel_for(std::size_t(0), nFaces,
                      [&](std::size_t i)
                      {
                          const label f = all ? static_cast<label>(i) : faces[i];
                          const Vector& sf = geom.faceAreas[f];
                          const Vector d = geom.cells[mesh.neighbour[f]].centre -
                                           geom.cells[mesh.owner[f]].centre;
                          faceCos[i] = d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
                      });
    tbb::parallel_for(std::size_t(0), cells.size(),
                      [&](std::size_t i)
                      {
                          const label c = cells[i];
                          double w = 1.0;
                          for (label f : addr.cellFaces[c])
                          {
                              if (f >= nI) continue;
                              const std::size_t k = all ? std::size_t(f) : std::size_t(faceSlot[f]);
                              w = std::min(w, faceCos[k]);
                          }
                          worst[c] = w;
                      });
}

double worstAroundPoint(const MeshAddressing& addr, const std::vector<double>& cellWorst, label p)
{
    double w = 1.0;
    for (label c : addr.pointCells[p]) w = std::min(w, cellWorst[c]);
    return w;
}
} // namespace

std::vector<label> bandPoints(const PolyMesh& mesh, const MeshAddressing& addr,
                              const std::vector<label>& seeds, int nLayers)
{
    std::vector<char> pointIn(mesh.nPoints(), 0), cellIn(mesh.nCells(), 0);
    std::vector<label> front = seeds, next;
    for (label p : front) pointIn[p] = 1;
    for (int layer = 0; layer < nLayers && !front.empty(); ++layer)
    {
        next.clear();
        for (label p : front)
        {
            for (label c : addr.pointCells[p])
            {
                if (cellIn[c]) continue;
                cellIn[c] = 1;
                for (label f : addr.cellFaces[c])
                {
                    for (label v : mesh.face(f))
                    {
                        if (pointIn[v]) continue;
                        pointIn[v] = 1;
                        next.push_back(v);
                    }
                }
            }
        }
        front.swap(next);
    }
    std::vector<label> out;
    for (label p = 0; p < mesh.nPoints(); ++p)
    {
        if (pointIn[p]) out.push_back(p);
    }
    return out;
}

SmootherResult smoothMesh(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<char>& fixed, const SmootherOptions& options,
                          const NearestSurface* surface)
{
    FittingGeometry geom(mesh, addr);
    return smoothMesh(mesh, addr, fixed, options, surface, geom);
}

SmootherResult smoothMesh(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<char>& fixed, const SmootherOptions& options,
                          const NearestSurface* surface, FittingGeometry& geom)
{
    SmootherResult res;
    const label nP = mesh.nPoints();
    const bool doBoundary = options.smoothBoundary && surface != nullptr;
    const double guardCos = std::cos(options.qualityGuardAngle * pi / 180.0);
    std::vector<double> worstBefore, worstAfter;
    // Trial positions of the active points only (by index into active); the positions
    // before the move are those SafeMove keeps of the points that moved.
    std::vector<Point> trial, before, undoTo;
    std::vector<label> movedPoints, undoPoints;
    std::vector<std::pair<std::size_t, Point>> boundaryAsked;
    std::vector<char> undo;
    // Points whose move the quality guard undid: their next proposal would mostly be
    // undone again, so they wait for the next call.
    std::vector<char> frozen(nP, 0);
    // The points that may move and the cells around them, ascending.
    std::vector<label> active, activeCells;
    if (options.nBandLayers > 0)
    {
        active = bandPoints(mesh, addr,
                            options.bandSeeds.empty() ? addr.boundaryPoints : options.bandSeeds,
                            options.nBandLayers);
        std::vector<char> cellIn(mesh.nCells(), 0);
        for (label p : active)
        {
            for (label c : addr.pointCells[p]) cellIn[c] = 1;
        }
        for (label c = 0; c < mesh.nCells(); ++c)
        {
            if (cellIn[c]) activeCells.push_back(c);
        }
    }
    else
    {
        active.resize(nP);
        for (label p = 0; p < nP; ++p) active[p] = p;
        activeCells.resize(mesh.nCells());
        for (label c = 0; c < mesh.nCells(); ++c) activeCells[c] = c;
    }
    std::vector<label> activeFaces; // empty: every internal face
    std::vector<label> faceSlot;    // index into activeFaces per internal face
    if (static_cast<label>(activeCells.size()) != mesh.nCells())
    {
        faceSlot.assign(mesh.nInternalFaces(), noLabel);
        for (label c : activeCells)
        {
            for (label f : addr.cellFaces[c])
            {
                if (f < mesh.nInternalFaces()) faceSlot[f] = 0;
            }
        }
        for (label f = 0; f < mesh.nInternalFaces(); ++f)
        {
            if (faceSlot[f] == noLabel) continue;
            faceSlot[f] = static_cast<label>(activeFaces.size());
            activeFaces.push_back(f);
        }
    }
    std::vector<double> faceCos;
    const double minMove3 = options.minMove * options.minMove * options.minMove;
    const std::size_t nActive = active.size();
    trial.resize(nActive);
    for (int it = 0; it < options.nIterations; ++it)
    {
        cellWorstCosines(mesh, addr, geom, activeCells, activeFaces, faceSlot, faceCos,
                         worstBefore);
        tbb::parallel_for(std::size_t(0), nActive,
                          [&](std::size_t i)
                          {
                              const label p = active[i];
                              trial[i] = mesh.points[p];
                              if ((!fixed.empty() && fixed[p]) || frozen[p]) return;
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
                                  if (hit.hit()) trial[i] = hit.point;
                                  return;
                              }
                              const auto cells = addr.pointCells[p];
                              if (cells.empty()) return;
                              Point avg = Point::Zero();
                              double volume = 0.0;
                              for (label c : cells)
                              {
                                  avg += geom.cells[c].centre;
                                  volume += std::abs(geom.cells[c].volume);
                              }
                              avg /= static_cast<double>(cells.size());
                              const Vector step = options.relax * (avg - mesh.points[p]);
                              // |step| < minMove h with h^3 the mean cell volume, cubed.
                              const double s2 = step.squaredNorm();
                              const double m3h3 = minMove3 * volume / cells.size();
                              if (s2 * s2 * s2 < m3h3 * m3h3) return;
                              trial[i] = mesh.points[p] + step;
                          });
        // The places on the surface asked for the boundary points (by index into active).
        boundaryAsked.clear();
        if (doBoundary)
        {
            for (std::size_t i = 0; i < nActive; ++i)
            {
                const label p = active[i];
                if (addr.isBoundaryPoint[p] && trial[i] != mesh.points[p])
                    boundaryAsked.emplace_back(i, trial[i]);
            }
        }
        SafeMoveResult mv =
            moveSafely(mesh, addr, active, trial, options.safe, geom, &movedPoints, &before);
        res.nRejected += mv.nReverted;
        // A boundary point SafeMove took only part of the way lies on the chord to its
        // place, off a curved surface or across an edge: back where it was, unless the
        // part brought it nearer the surface (it came from off it).
        if (!boundaryAsked.empty())
        {
            undoPoints.clear();
            undoTo.clear();
            for (const auto& [i, asked] : boundaryAsked)
            {
                const label p = active[i];
                if (mesh.points[p] == asked) continue;
                const std::size_t k = std::lower_bound(movedPoints.begin(), movedPoints.end(), p) -
                                      movedPoints.begin();
                if (k == movedPoints.size() || movedPoints[k] != p) continue;
                if (mesh.points[p] == before[k]) continue;
                if (surface->nearest(mesh.points[p]).distanceSqr <=
                    surface->nearest(before[k]).distanceSqr)
                    continue;
                undoPoints.push_back(p);
                undoTo.push_back(before[k]);
            }
            if (!undoPoints.empty()) moveSafely(mesh, addr, undoPoints, undoTo, options.safe, geom);
        }

        // Quality guard: undo moves that made the worst face around a point worse
        // than both its old worst and the guard angle (only a point that moved can).
        cellWorstCosines(mesh, addr, geom, activeCells, activeFaces, faceSlot, faceCos, worstAfter);
        undo.assign(movedPoints.size(), 0);
        tbb::parallel_for(std::size_t(0), movedPoints.size(),
                          [&](std::size_t k)
                          {
                              const label p = movedPoints[k];
                              if (mesh.points[p] == before[k]) return;
                              const double wb = worstAroundPoint(addr, worstBefore, p);
                              const double wa = worstAroundPoint(addr, worstAfter, p);
                              undo[k] = wa < wb - 1e-12 && wa < guardCos;
                          });
        undoPoints.clear();
        undoTo.clear();
        for (std::size_t k = 0; k < movedPoints.size(); ++k)
        {
            if (!undo[k]) continue;
            undoPoints.push_back(movedPoints[k]);
            undoTo.push_back(before[k]);
            frozen[movedPoints[k]] = options.freezeUndone;
        }
        const label nUndo = static_cast<label>(undoPoints.size());
        if (nUndo > 0) moveSafely(mesh, addr, undoPoints, undoTo, options.safe, geom);
        label nMoved = 0;
        for (std::size_t k = 0; k < movedPoints.size(); ++k)
            nMoved += mesh.points[movedPoints[k]] != before[k];
        res.nMoved += nMoved;
        res.nRejected += nUndo;
        if (nMoved == 0) break;
    }
    return res;
}
} // namespace pm
