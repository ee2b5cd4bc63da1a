#include "fitting/Orthogonaliser.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace pm
{
namespace
{
struct FaceFigures
{
    double cosine = 1.0; // of the non-orthogonality; 1 for boundary faces
    double skewness = 0.0;
};

FaceFigures faceFigures(const PolyMesh& mesh, const FittingGeometry& geom, label f)
{
    FaceFigures ff;
    const Point& cf = geom.faceCentre(f);
    const Vector& sf = geom.faceAreas[f];
    const Point& co = geom.cells[mesh.owner[f]].centre;
    if (f < mesh.nInternalFaces())
    {
        const Point& cn = geom.cells[mesh.neighbour[f]].centre;
        const Vector d = cn - co;
        ff.cosine = d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
        ff.skewness = faceSkewness(mesh, mesh.points, f, cf, sf, co, &cn);
    }
    else
    {
        ff.skewness = faceSkewness(mesh, mesh.points, f, cf, sf, co, nullptr);
    }
    return ff;
}

// Worst cosine and worst skewness over the faces of each cell in cells. Each face is
// evaluated once (into faceCos and faceSkew, by face), not once per cell.
struct CellWorst
{
    std::vector<double> faceCos, faceSkew;
    std::vector<char> faceMark;
    std::vector<label> faces;

    void operator()(const PolyMesh& mesh, const MeshAddressing& addr, const FittingGeometry& geom,
                    const std::vector<label>& cells, std::vector<double>& worstCos,
                    std::vector<double>& worstSkew)
    {
        const label nF = mesh.nFaces();
        faceCos.resize(nF);
        faceSkew.resize(nF);
        faceMark.resize(nF, 0);
        faces.clear();
        for (label c : cells)
        {
            for (label f : addr.cellFaces[c])
            {
                if (faceMark[f]) continue;
                faceMark[f] = 1;
                faces.push_back(f);
            }
        }
        tbb::parallel_for(std::size_t(0), faces.size(),
                          [&](std::size_t i)
                          {
                              const label f = faces[i];
                              const FaceFigures ff = faceFigures(mesh, geom, f);
                              faceCos[f] = ff.cosine;
                              faceSkew[f] = ff.skewness;
                          });
        for (label f : faces) faceMark[f] = 0;
        tbb::parallel_for(std::size_t(0), cells.size(),
                          [&](std::size_t i)
                          {
                              const label c = cells[i];
                              double wc = 1.0, ws = 0.0;
                              for (label f : addr.cellFaces[c])
                              {
                                  wc = std::min(wc, faceCos[f]);
                                  ws = std::max(ws, faceSkew[f]);
                              }
                              worstCos[c] = wc;
                              worstSkew[c] = ws;
                          });
    }
};

bool faceHasPoint(const PolyMesh& mesh, label f, label p)
{
    for (label v : mesh.face(f))
    {
        if (v == p) return true;
    }
    return false;
}

// The faces around the points that may move and, per iteration, each one's ideal plane
// (through its centre, normal to the line joining its cell centres; a boundary face's
// own plane) and weight. Built once per call; a face is evaluated once per iteration,
// not once per point on it.
struct IdealPlanes
{
    std::vector<label> faces; // ascending
    CsrList pointSlots;       // per moving point: indices into faces
    std::vector<Vector> normal;
    std::vector<double> weight;
    const FittingGeometry* geom = nullptr; // the face centres, at the last update

    IdealPlanes(const PolyMesh& mesh, const MeshAddressing& addr, const std::vector<label>& points)
    {
        // Each face of a point once: from its owner cell, which holds the point too.
        std::vector<label> pointFaces;
        pointSlots.offsets.reserve(points.size() + 1);
        for (label p : points)
        {
            for (label c : addr.pointCells[p])
            {
                for (label f : addr.cellFaces[c])
                {
                    if (mesh.owner[f] == c && faceHasPoint(mesh, f, p)) pointFaces.push_back(f);
                }
            }
            pointSlots.offsets.push_back(static_cast<label>(pointFaces.size()));
        }
        faces = pointFaces;
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        pointSlots.list.resize(pointFaces.size());
        for (std::size_t i = 0; i < pointFaces.size(); ++i)
        {
            pointSlots.list[i] = static_cast<label>(
                std::lower_bound(faces.begin(), faces.end(), pointFaces[i]) - faces.begin());
        }
        normal.resize(faces.size());
        weight.resize(faces.size());
    }

    void update(const PolyMesh& mesh, const FittingGeometry& g, double badFaceWeight)
    {
        geom = &g;
        tbb::parallel_for(std::size_t(0), faces.size(),
                          [&](std::size_t i)
                          {
                              const label f = faces[i];
                              const Vector& sf = g.faceAreas[f];
                              Vector n = f < mesh.nInternalFaces()
                                             ? Vector(g.cells[mesh.neighbour[f]].centre -
                                                      g.cells[mesh.owner[f]].centre)
                                             : sf;
                              const double mag = n.norm();
                              const double magS = sf.norm();
                              if (mag < VSMALL || magS < VSMALL)
                              {
                                  normal[i] = Vector::Zero();
                                  weight[i] = 0.0;
                                  return;
                              }
                              n /= mag;
                              normal[i] = n;
                              // Faces far from orthogonal pull harder, so the worst improve too.
                              weight[i] = 1.0 + badFaceWeight * (1.0 - n.dot(sf) / magS);
                          });
    }

    // Mean of the projections of x (the i-th moving point) onto its faces' ideal planes,
    // as a displacement.
    Vector step(std::size_t i, const Point& x) const
    {
        Vector sum = Vector::Zero();
        double wSum = 0.0;
        for (label k : pointSlots[static_cast<label>(i)])
        {
            sum -= weight[k] * ((x - geom->faceCentre(faces[k])).dot(normal[k])) * normal[k];
            wSum += weight[k];
        }
        return wSum > 0 ? Vector(sum / wSum) : Vector(Vector::Zero());
    }
};
} // namespace

OrthogonaliserResult orthogonalise(PolyMesh& mesh, const MeshAddressing& addr,
                                   const std::vector<char>& fixed,
                                   const OrthogonaliserOptions& options,
                                   const NearestSurface* surface, FittingGeometry& geom)
{
    OrthogonaliserResult res;
    const label nP = mesh.nPoints();
    const label nC = mesh.nCells();
    const bool slide = options.slideBoundary && surface != nullptr;
    const double activeCos = std::cos(options.activeAngle * pi / 180.0);
    const double allowedCos = std::cos(options.allowedWorstAngle * pi / 180.0);

    std::vector<double> worstCos(nC, 1.0), worstSkew(nC, 0.0);
    CellWorst cellWorst;
    {
        std::vector<label> all(nC);
        for (label c = 0; c < nC; ++c) all[c] = c;
        cellWorst(mesh, addr, geom, all, worstCos, worstSkew);
    }
    // Points that may move: free, and with a cell that is not orthogonal already.
    std::vector<label> active;
    for (label p = 0; p < nP; ++p)
    {
        if (!fixed.empty() && fixed[p]) continue;
        if (addr.isBoundaryPoint[p] && !slide) continue;
        bool bad = false;
        for (label c : addr.pointCells[p]) bad = bad || worstCos[c] < activeCos;
        if (bad) active.push_back(p);
    }
    res.nActivePoints = static_cast<label>(active.size());
    const double minMove3 = options.minMove * options.minMove * options.minMove;
    // Per moving point (index into active), not per mesh point: the fitting's memory
    // peak is here on large meshes.
    struct PointState
    {
        double cosBefore = 1.0, skewBefore = 0.0; // worst around it before this iteration
        float stepScale = 1.0f;                   // halved at every undo
        char frozen = 0, undo = 0;
    };
    std::vector<PointState> state(active.size());
    std::vector<Point> trial, moverBefore;
    std::vector<label> movers, undone, undonePoints, changedCells;
    std::vector<std::pair<std::size_t, Point>> boundaryAsked; // by index into movers
    std::vector<char> cellMark(nC, 0);
    auto pointWorst = [&](label p, double& wc, double& ws)
    {
        wc = 1.0;
        ws = 0.0;
        for (label c : addr.pointCells[p])
        {
            wc = std::min(wc, worstCos[c]);
            ws = std::max(ws, worstSkew[c]);
        }
    };
    auto cellsAround = [&](const std::vector<label>& points, std::vector<label>& cells)
    {
        cells.clear();
        for (label p : points)
        {
            for (label c : addr.pointCells[p])
            {
                if (cellMark[c]) continue;
                cellMark[c] = 1;
                cells.push_back(c);
            }
        }
        for (label c : cells) cellMark[c] = 0;
        std::sort(cells.begin(), cells.end());
    };
    IdealPlanes planes(mesh, addr, active);
    // Trial positions by index into active, not per mesh point.
    trial.resize(active.size());
    for (std::size_t i = 0; i < active.size(); ++i) trial[i] = mesh.points[active[i]];
    for (int it = 0; it < options.nIterations && !active.empty(); ++it)
    {
        ++res.nIterations;
        planes.update(mesh, geom, options.badFaceWeight);
        tbb::parallel_for(std::size_t(0), active.size(),
                          [&](std::size_t i)
                          {
                              const label p = active[i];
                              PointState& st = state[i];
                              if (st.frozen) return;
                              pointWorst(p, st.cosBefore, st.skewBefore);
                              Vector step =
                                  st.stepScale * options.relax * planes.step(i, mesh.points[p]);
                              double volume = 0.0;
                              for (label c : addr.pointCells[p])
                                  volume += std::abs(geom.cells[c].volume);
                              const double s2 = step.squaredNorm();
                              const double m3h3 = minMove3 * volume /
                                                  static_cast<double>(addr.pointCells[p].size());
                              if (s2 * s2 * s2 < m3h3 * m3h3) return;
                              if (addr.isBoundaryPoint[p])
                              {
                                  // Slide: drop the normal part, then back onto the surface.
                                  Vector n = Vector::Zero();
                                  for (label f : addr.pointBoundaryFaces[p]) n += geom.faceAreas[f];
                                  const double mag = n.norm();
                                  if (mag < VSMALL) return;
                                  n /= mag;
                                  step -= step.dot(n) * n;
                                  const NearestHit hit = surface->nearest(mesh.points[p] + step);
                                  if (!hit.hit()) return;
                                  trial[i] = hit.point;
                                  return;
                              }
                              trial[i] = mesh.points[p] + step;
                          });
        // The points that move (indices into active) and the cells that change with them.
        movers.clear();
        undonePoints.clear();
        for (std::size_t i = 0; i < active.size(); ++i)
        {
            const label p = active[i];
            if (trial[i] == mesh.points[p]) continue;
            movers.push_back(static_cast<label>(i));
            undonePoints.push_back(p); // the movers' points, for cellsAround
        }
        if (movers.empty()) break;
        cellsAround(undonePoints, changedCells);
        boundaryAsked.clear();
        if (slide)
        {
            for (std::size_t k = 0; k < movers.size(); ++k)
            {
                const label i = movers[k];
                if (addr.isBoundaryPoint[active[i]]) boundaryAsked.emplace_back(k, trial[i]);
            }
        }
        // SafeMove keeps the movers' positions before the move (its moved points are the
        // movers' points, in the same order).
        moveSafely(mesh, addr, active, trial, options.safe, geom, nullptr, &moverBefore);
        // A sliding point SafeMove took only part of the way lies on the chord to its
        // place, off a curved surface or across an edge: back where it was, unless the
        // part brought it nearer the surface.
        if (!boundaryAsked.empty())
        {
            bool any = false;
            for (const auto& [k, asked] : boundaryAsked)
            {
                const label i = movers[k];
                const label p = active[i];
                if (mesh.points[p] == asked || mesh.points[p] == moverBefore[k]) continue;
                if (surface->nearest(mesh.points[p]).distanceSqr <=
                    surface->nearest(moverBefore[k]).distanceSqr)
                    continue;
                trial[i] = moverBefore[k];
                any = true;
            }
            if (any) moveSafely(mesh, addr, active, trial, options.safe, geom);
        }

        // Undo, until none is left, the moves that made the worst face around a point
        // worse than allowed; undoing one can change its neighbours' verdict, so the
        // cells around the undone points are measured again and every mover rechecked.
        label nUndoneNow = 0;
        for (int round = 0; round < 8; ++round)
        {
            cellWorst(mesh, addr, geom, changedCells, worstCos, worstSkew);
            tbb::parallel_for(std::size_t(0), movers.size(),
                              [&](std::size_t k)
                              {
                                  const label i = movers[k];
                                  const label p = active[i];
                                  PointState& st = state[i];
                                  st.undo = 0;
                                  if (mesh.points[p] == moverBefore[k]) return;
                                  double wc, ws;
                                  pointWorst(p, wc, ws);
                                  const bool worseCos =
                                      wc < st.cosBefore - 1e-12 && wc < allowedCos;
                                  const bool worseSkew =
                                      ws > st.skewBefore + 1e-12 && ws > options.maxSkewness;
                                  st.undo = worseCos || worseSkew;
                              });
            undone.clear();
            for (std::size_t k = 0; k < movers.size(); ++k)
            {
                PointState& st = state[movers[k]];
                if (!st.undo) continue;
                const label p = active[movers[k]];
                trial[movers[k]] = moverBefore[k];
                // Retried with half the step; a point undone three times stays.
                st.stepScale *= 0.5f;
                st.frozen = st.stepScale < 0.2f;
                undone.push_back(p);
            }
            if (undone.empty()) break;
            nUndoneNow += static_cast<label>(undone.size());
            moveSafely(mesh, addr, active, trial, options.safe, geom);
            cellsAround(undone, changedCells);
        }
        // The figures must be those of the accepted positions for the next iteration.
        if (!undone.empty()) cellWorst(mesh, addr, geom, changedCells, worstCos, worstSkew);
        res.nUndone += nUndoneNow;
        label nMoved = 0;
        for (std::size_t k = 0; k < movers.size(); ++k)
            nMoved += mesh.points[active[movers[k]]] != moverBefore[k];
        res.nMoved += nMoved;
        if (nMoved == 0) break;
    }
    return res;
}
} // namespace pm
