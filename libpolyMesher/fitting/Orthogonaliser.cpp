#include "fitting/Orthogonaliser.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include <tbb/parallel_for.h>

#include "fitting/ParallelCompact.hpp"

namespace pm
{
namespace
{
struct FaceFigures
{
    double cosine = 1.0; // of the non-orthogonality; 1 for boundary faces
    double skewness = 0.0;
};

// The skewness is held only above skewFloor (faceSkewnessAbove): it is compared with the
// bound alone.
FaceFigures faceFigures(const PolyMesh& mesh, const FittingGeometry& geom, label f,
                        double skewFloor)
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
        ff.skewness = faceSkewnessAbove(mesh, mesh.points, f, cf, sf, co, &cn, skewFloor);
    }
    else
    {
        ff.skewness = faceSkewnessAbove(mesh, mesh.points, f, cf, sf, co, nullptr, skewFloor);
    }
    return ff;
}

// Worst cosine and worst skewness over the faces of each cell in cells. Each face is
// evaluated once, not once per cell: the faces of the cells go in chunks (figures in
// parallel, then each one taken into its cells' worst), so no per-face array of the
// mesh's size is held. Min and max do not depend on the order the faces come in.
struct CellWorst
{
    static constexpr std::size_t chunk = std::size_t(1) << 16;
    double skewFloor = 0.0;
    std::vector<FaceFigures> chunkFig;
    std::vector<char> faceMark, cellIn;
    std::vector<label> faces;

    void operator()(const PolyMesh& mesh, const MeshAddressing& addr, const FittingGeometry& geom,
                    const std::vector<label>& cells, std::vector<double>& worstCos,
                    std::vector<double>& worstSkew)
    {
        const label nF = mesh.nFaces();
        const label nC = mesh.nCells();
        // Every cell, or most (the moves of a whole-mesh iteration): every face, in order,
        // with no list of them (a serial pass over the cells' faces was slower than the
        // figures of the faces of the few other cells).
        const bool all = static_cast<label>(cells.size()) * 2 > nC;
        faceMark.resize(nF, 0);
        cellIn.resize(nC, 0);
        faces.clear();
        for (label c : cells)
        {
            worstCos[c] = 1.0;
            worstSkew[c] = 0.0;
            cellIn[c] = 1;
            if (all) continue;
            for (label f : addr.cellFaces[c])
            {
                if (faceMark[f]) continue;
                faceMark[f] = 1;
                faces.push_back(f);
            }
        }
        const std::size_t nFaces = all ? std::size_t(nF) : faces.size();
        chunkFig.resize(std::min(chunk, nFaces));
        auto take = [&](label c, const FaceFigures& ff)
        {
            if (!cellIn[c]) return;
            worstCos[c] = std::min(worstCos[c], ff.cosine);
            worstSkew[c] = std::max(worstSkew[c], ff.skewness);
        };
        for (std::size_t i0 = 0; i0 < nFaces; i0 += chunk)
        {
            const std::size_t n = std::min(chunk, nFaces - i0);
            auto faceAt = [&](std::size_t i) { return all ? label(i) : faces[i]; };
            tbb::parallel_for(std::size_t(0), n,
                              [&](std::size_t j) {
                                  chunkFig[j] = faceFigures(mesh, geom, faceAt(i0 + j), skewFloor);
                              });
            for (std::size_t j = 0; j < n; ++j)
            {
                const label f = faceAt(i0 + j);
                take(mesh.owner[f], chunkFig[j]);
                if (f < mesh.nInternalFaces()) take(mesh.neighbour[f], chunkFig[j]);
            }
        }
        for (label f : faces) faceMark[f] = 0;
        for (label c : cells) cellIn[c] = 0;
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

// The faces around the points that may move; each one's ideal plane (through its centre,
// normal to the line joining its cell centres; a boundary face's own plane; optionally the
// boundary edges, as the side faces of prism layers to come) and weight
// are worked out where a point asks for them, from the geometry of the last update: a
// table of them for every face around the moving points was the fitting's memory peak on
// a sphere in a large box. So are the point's faces (from its cells' faces): a list of
// them per moving point was 100 MB of the saw's peak, the orthogonaliser's first iteration
// (the look-up costs about a fifth more of its time: 8.8 -> 10.5 s, scaled singleOrifice).
struct IdealPlanes
{
    const PolyMesh* mesh = nullptr;
    const MeshAddressing* addressing = nullptr;
    const std::vector<label>* moving = nullptr; // the moving points
    const FittingGeometry* geom = nullptr;      // the figures, at the last update
    double badFaceWeight = 0.0;

    // Boundary edges of the moving boundary points, when they count (edgeWeight > 0): per
    // moving point, the other end of each edge and the two boundary faces along it.
    struct BoundaryEdge
    {
        label other, faceA, faceB;
    };
    std::vector<BoundaryEdge> edges;
    CsrList pointEdges;
    double edgeWeight = 0.0;

    IdealPlanes(const PolyMesh& m, const MeshAddressing& addr, const std::vector<label>& points,
                double weightOfEdges, const NearestSurface* surface)
        : mesh(&m), addressing(&addr), moving(&points), edgeWeight(weightOfEdges)
    {
        // Boundary points off the surface (the projection could not place them), by their
        // slot in addr.boundaryPoints: their edges do not count, since turning an edge
        // shortens it, and so the local size their distance is measured against (measured:
        // without this, 2 more points above the fidelity tolerance on socket and sBend).
        std::vector<char> offSurface;
        if (edgeWeight > 0.0 && surface)
        {
            const auto& bp = addr.boundaryPoints;
            offSurface.assign(bp.size(), 0);
            tbb::parallel_for(std::size_t(0), bp.size(),
                              [&](std::size_t i)
                              {
                                  const label p = bp[i];
                                  double len = 0.0;
                                  label n = 0;
                                  for (label q : addr.boundaryPointPoints[p])
                                  {
                                      len += (m.points[q] - m.points[p]).norm();
                                      ++n;
                                  }
                                  if (n == 0) return;
                                  const double tol = 1e-6 * len / n;
                                  offSurface[i] =
                                      surface->nearest(m.points[p]).distanceSqr > tol * tol;
                              });
        }
        if (edgeWeight > 0.0)
        {
            pointEdges.offsets.reserve(points.size() + 1);
            for (label p : points)
            {
                const auto bFaces = addr.pointBoundaryFaces[p];
                for (label f : bFaces)
                {
                    const auto fv = m.face(f);
                    const std::size_t n = fv.size();
                    for (std::size_t j = 0; j < n; ++j)
                    {
                        if (fv[j] != p) continue;
                        for (label q : {fv[(j + 1) % n], fv[(j + n - 1) % n]})
                        {
                            // The other face along p-q; each edge once, from its lower face.
                            label g = noLabel;
                            for (label h : bFaces)
                            {
                                if (h != f && faceHasPoint(m, h, q)) g = h;
                            }
                            if (g == noLabel || g < f) continue;
                            if (!offSurface.empty() && (offSurface[addr.boundarySlot(p)] ||
                                                        offSurface[addr.boundarySlot(q)]))
                                continue;
                            edges.push_back({q, f, g});
                        }
                    }
                }
                pointEdges.offsets.push_back(static_cast<label>(edges.size()));
            }
        }
        else
        {
            pointEdges.offsets.assign(points.size() + 1, 0);
        }
    }

    // Each face of point p once: from its owner cell, which holds the point too (in the
    // order of the cells, then of their faces). An internal face of p has both its cells
    // among p's: the faces whose neighbour is not are passed over before their points are
    // read (the look-up was most of the orthogonaliser's own time).
    template <class Fn> void forFacesOf(label p, const Fn& fn) const
    {
        const auto cellsOfP = addressing->pointCells[p];
        const label nI = mesh->nInternalFaces();
        for (label c : cellsOfP)
        {
            for (label f : addressing->cellFaces[c])
            {
                if (mesh->owner[f] != c) continue;
                if (f < nI && std::find(cellsOfP.begin(), cellsOfP.end(), mesh->neighbour[f]) ==
                                  cellsOfP.end())
                    continue;
                if (faceHasPoint(*mesh, f, p)) fn(f);
            }
        }
    }

    void update(const FittingGeometry& g, double weightOfBadFaces)
    {
        geom = &g;
        badFaceWeight = weightOfBadFaces;
    }

    // Unit normal and weight of the plane of face f (zero for a degenerate face).
    void plane(label f, Vector& normal, double& weight) const
    {
        const FittingGeometry& g = *geom;
        const Vector& sf = g.faceAreas[f];
        Vector n = f < mesh->nInternalFaces()
                       ? Vector(g.cells[mesh->neighbour[f]].centre - g.cells[mesh->owner[f]].centre)
                       : sf;
        const double mag = n.norm();
        const double magS = sf.norm();
        if (mag < VSMALL || magS < VSMALL)
        {
            normal = Vector::Zero();
            weight = 0.0;
            return;
        }
        n /= mag;
        normal = n;
        // Faces far from orthogonal pull harder, so the worst improve too.
        weight = 1.0 + badFaceWeight * (1.0 - n.dot(sf) / magS);
    }

    // Mean of the projections of x (the i-th moving point) onto its faces' ideal planes,
    // as a displacement.
    Vector step(std::size_t i, const Point& x) const
    {
        Vector sum = Vector::Zero();
        double wSum = 0.0;
        forFacesOf((*moving)[i],
                   [&](label f)
                   {
                       Vector normal;
                       double weight;
                       plane(f, normal, weight);
                       sum -= weight * ((x - geom->faceCentre(f)).dot(normal)) * normal;
                       wSum += weight;
                   });
        // A boundary edge stands for the side faces of the prism layers to come: its ideal
        // line (in the surface) is normal to the line joining its two faces' centres.
        for (label k = pointEdges.offsets[i]; k < pointEdges.offsets[i + 1]; ++k)
        {
            const BoundaryEdge& e = edges[k];
            const FittingGeometry& g = *geom;
            Vector n = g.faceAreas[e.faceA] + g.faceAreas[e.faceB];
            const double magN = n.norm();
            if (magN < VSMALL) continue;
            n /= magN;
            Vector d = g.faceCentre(e.faceB) - g.faceCentre(e.faceA);
            d -= d.dot(n) * n;
            const Point& q = mesh->points[e.other];
            const Vector edge = q - x;
            const Vector side = edge.cross(n);
            const double magD = d.norm(), magSide = side.norm();
            if (magD < VSMALL || magSide < VSMALL) continue;
            d /= magD;
            const double cosine = std::abs(d.dot(side)) / magSide;
            const double weight = edgeWeight * (1.0 + badFaceWeight * (1.0 - cosine));
            const Point mid = 0.5 * (x + q);
            sum -= weight * ((x - mid).dot(d)) * d;
            wSum += weight;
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
    // A point's move is undone for its skewness only above the bound: below it (less a
    // margin beyond the comparison's 1e-12) the figure does not change a verdict.
    cellWorst.skewFloor = options.maxSkewness - 1e-11;
    {
        std::vector<label> all(nC);
        for (label c = 0; c < nC; ++c) all[c] = c;
        cellWorst(mesh, addr, geom, all, worstCos, worstSkew);
    }
    // Points that may move: free, and with a cell that is not orthogonal already.
    std::vector<label> active;
    compactInOrder(
        std::size_t(nP),
        [&](std::size_t i)
        {
            const label p = static_cast<label>(i);
            if (!fixed.empty() && fixed[p]) return false;
            if (addr.isBoundaryPoint[p] && !slide) return false;
            bool bad = false;
            for (label c : addr.pointCells[p]) bad = bad || worstCos[c] < activeCos;
            return bad;
        },
        [&](std::size_t n) { active.resize(n); },
        [&](std::size_t i, std::size_t k) { active[k] = static_cast<label>(i); });
    res.nActivePoints = static_cast<label>(active.size());
    const double minMove3 = options.minMove * options.minMove * options.minMove;
    // Per moving point (index into active), not per mesh point: the fitting's memory
    // peak is here on large meshes. The worst figures around a point before an iteration
    // come from the cells' figures as they were then (worstCosBefore, worstSkewBefore), not
    // kept per point: 4 bytes a point instead of 24 (4.3 M points on the saw).
    struct PointState
    {
        unsigned char halvings = 0; // of its step, one at every undo
        char frozen = 0, undo = 0;
        char asked = 0; // a mover in the last iteration
    };
    std::vector<PointState> state(active.size());
    std::vector<double> worstCosBefore, worstSkewBefore;
    // Trial positions of the movers only; SafeMove leaves their positions before the
    // move in the same array (moverBefore).
    std::vector<Point> trial, moverBefore, backTo;
    std::vector<label> movers, undone, undonePoints, changedCells, backPoints;
    std::vector<std::pair<std::size_t, Point>> boundaryAsked; // by index into movers
    std::vector<char> cellMark(nC, 0);
    // Cells with a point that changed place in the last iteration. A point that was not a
    // mover then and none of whose cells is one reads the same figures now (its faces' planes
    // and weights come from its cells, its boundary edges' other ends are points of them, its
    // state is unchanged): it stays again, with no step worked out.
    std::vector<std::uint64_t> cellMoved((std::size_t(nC) + 63) / 64, 0);
    auto movedCell = [&](label c) { return (cellMoved[c >> 6] >> (c & 63)) & 1; };
    // The cells changed in an undo round after the first (a bit per cell, clear between them).
    std::vector<std::uint64_t> roundCell((std::size_t(nC) + 63) / 64, 0);
    // The worst figures of p's cells, from the cells' figures given (now, or before the
    // iteration).
    auto pointWorst = [&](label p, const std::vector<double>& cellCos,
                          const std::vector<double>& cellSkew, double& wc, double& ws)
    {
        wc = 1.0;
        ws = 0.0;
        for (label c : addr.pointCells[p])
        {
            wc = std::min(wc, cellCos[c]);
            ws = std::max(ws, cellSkew[c]);
        }
    };
    auto cellsAround = [&](const std::vector<label>& points, std::vector<label>& cells)
    {
        cells.clear();
        // A whole-mesh iteration's movers: marked in parallel (each writer stores the same 1)
        // and read off in cell order, in parallel too (this was a serial pass over every
        // mover's cells per iteration).
        if (points.size() * 4 > std::size_t(nP))
        {
            tbb::parallel_for(
                std::size_t(0), points.size(),
                [&](std::size_t i)
                {
                    for (label c : addr.pointCells[points[i]])
                        std::atomic_ref<char>(cellMark[c]).store(1, std::memory_order_relaxed);
                });
            compactInOrder(
                std::size_t(nC), [&](std::size_t c) { return cellMark[c] != 0; },
                [&](std::size_t n) { cells.resize(n); },
                [&](std::size_t c, std::size_t k)
                {
                    cells[k] = static_cast<label>(c);
                    cellMark[c] = 0;
                });
            return;
        }
        for (label p : points)
        {
            for (label c : addr.pointCells[p])
            {
                if (cellMark[c]) continue;
                cellMark[c] = 1;
                cells.push_back(c);
            }
        }
        // Many (a whole-mesh iteration's movers): in order by a pass over the marks, cheaper
        // than sorting them.
        if (cells.size() * 16 > std::size_t(nC))
        {
            cells.clear();
            for (label c = 0; c < nC; ++c)
            {
                if (!cellMark[c]) continue;
                cellMark[c] = 0;
                cells.push_back(c);
            }
            return;
        }
        for (label c : cells) cellMark[c] = 0;
        std::sort(cells.begin(), cells.end());
    };
    IdealPlanes planes(mesh, addr, active, slide ? options.boundaryEdgeWeight : 0.0,
                       slide ? surface : nullptr);
    // Proposals go in chunks of the active points; only those that move are kept.
    constexpr std::size_t chunk = std::size_t(1) << 16;
    std::vector<Point> chunkTrial(std::min(chunk, active.size()));
    for (int it = 0; it < options.nIterations && !active.empty(); ++it)
    {
        ++res.nIterations;
        planes.update(geom, options.badFaceWeight);
        worstCosBefore = worstCos;
        worstSkewBefore = worstSkew;
        // The points that move (indices into active, their points and trial positions).
        movers.clear();
        undonePoints.clear();
        // One buffer, reserved for every active point (only the pages the movers fill
        // count): it holds the trial positions, then the positions before the move.
        if (trial.capacity() < moverBefore.capacity()) trial.swap(moverBefore);
        trial.reserve(active.size());
        trial.clear();
        for (std::size_t i0 = 0; i0 < active.size(); i0 += chunk)
        {
            const std::size_t n = std::min(chunk, active.size() - i0);
            tbb::parallel_for(
                std::size_t(0), n,
                [&](std::size_t j)
                {
                    const std::size_t i = i0 + j;
                    const label p = active[i];
                    Point& to = chunkTrial[j];
                    to = mesh.points[p];
                    PointState& st = state[i];
                    if (st.frozen) return;
                    if (options.skipUnchanged && it > 0 && !st.asked)
                    {
                        bool around = false;
                        for (label c : addr.pointCells[p]) around |= movedCell(c);
                        if (!around) return;
                    }
                    const float stepScale = std::ldexp(1.0f, -st.halvings);
                    Vector step = stepScale * options.relax * planes.step(i, mesh.points[p]);
                    double volume = 0.0;
                    for (label c : addr.pointCells[p]) volume += std::abs(geom.cells[c].volume);
                    const double s2 = step.squaredNorm();
                    const double m3h3 =
                        minMove3 * volume / static_cast<double>(addr.pointCells[p].size());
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
                        to = hit.point;
                        return;
                    }
                    to = mesh.points[p] + step;
                });
            const std::size_t base = movers.size();
            compactInOrder(
                n, [&](std::size_t j) { return chunkTrial[j] != mesh.points[active[i0 + j]]; },
                [&](std::size_t nNew)
                {
                    resizeAsPushBack(movers, base + nNew);
                    // the movers' points, for cellsAround
                    resizeAsPushBack(undonePoints, base + nNew);
                    resizeAsPushBack(trial, base + nNew);
                },
                [&](std::size_t j, std::size_t k)
                {
                    movers[base + k] = static_cast<label>(i0 + j);
                    undonePoints[base + k] = active[i0 + j];
                    trial[base + k] = chunkTrial[j];
                });
        }
        if (movers.empty()) break;
        cellsAround(undonePoints, changedCells);
        boundaryAsked.clear();
        if (slide)
        {
            // Sized once (as the undo lists below): doubling left the smaller buffers behind in
            // the heap, up to a tenth of the peak on the saw.
            std::size_t nAsked = 0;
            for (label i : movers) nAsked += addr.isBoundaryPoint[active[i]] != 0;
            boundaryAsked.reserve(nAsked);
            for (std::size_t k = 0; k < movers.size(); ++k)
            {
                const label i = movers[k];
                if (addr.isBoundaryPoint[active[i]]) boundaryAsked.emplace_back(k, trial[k]);
            }
        }
        // SafeMove leaves the movers' positions before the move in trial (its moved points
        // are the movers' points, in the same order).
        moveSafelyInPlace(mesh, addr, undonePoints, trial, options.safe, geom);
        moverBefore.swap(trial);
        // A sliding point SafeMove took only part of the way lies on the chord to its
        // place, off a curved surface or across an edge: back where it was, unless the
        // part brought it nearer the surface.
        if (!boundaryAsked.empty())
        {
            backPoints.clear();
            backTo.clear();
            for (const auto& [k, asked] : boundaryAsked)
            {
                const label i = movers[k];
                const label p = active[i];
                if (mesh.points[p] == asked || mesh.points[p] == moverBefore[k]) continue;
                if (surface->nearest(mesh.points[p]).distanceSqr <=
                    surface->nearest(moverBefore[k]).distanceSqr)
                    continue;
                backPoints.push_back(p);
                backTo.push_back(moverBefore[k]);
            }
            if (!backPoints.empty()) moveSafely(mesh, addr, backPoints, backTo, options.safe, geom);
        }

        // Undo, until none is left, the moves that made the worst face around a point
        // worse than allowed; undoing one can change its neighbours' verdict, so the
        // cells around the undone points are measured again and every mover rechecked.
        label nUndoneNow = 0;
        for (int round = 0; round < 8; ++round)
        {
            cellWorst(mesh, addr, geom, changedCells, worstCos, worstSkew);
            // After the first round only the cells around the points undone in the round
            // before changed: a mover with none of them has the figures, and so the verdict,
            // of the round before (kept: had it been undone, its cells would be among them).
            const bool later = round > 0;
            if (later)
                for (label c : changedCells) roundCell[c >> 6] |= std::uint64_t(1) << (c & 63);
            tbb::parallel_for(
                std::size_t(0), movers.size(),
                [&](std::size_t k)
                {
                    const label i = movers[k];
                    const label p = active[i];
                    PointState& st = state[i];
                    st.undo = 0;
                    if (mesh.points[p] == moverBefore[k]) return;
                    if (later)
                    {
                        bool near = false;
                        for (label c : addr.pointCells[p])
                            near |= (roundCell[c >> 6] >> (c & 63)) & 1;
                        if (!near) return;
                    }
                    double wc, ws, cosBefore, skewBefore;
                    pointWorst(p, worstCos, worstSkew, wc, ws);
                    pointWorst(p, worstCosBefore, worstSkewBefore, cosBefore, skewBefore);
                    const bool worseCos = wc < cosBefore - 1e-12 && wc < allowedCos;
                    const bool worseSkew = ws > skewBefore + 1e-12 && ws > options.maxSkewness;
                    st.undo = worseCos || worseSkew;
                });
            undone.clear();
            backTo.clear();
            {
                std::size_t nUndo = 0;
                for (label i : movers) nUndo += state[i].undo != 0;
                undone.reserve(nUndo);
                backTo.reserve(nUndo);
            }
            for (std::size_t k = 0; k < movers.size(); ++k)
            {
                PointState& st = state[movers[k]];
                if (!st.undo) continue;
                const label p = active[movers[k]];
                backTo.push_back(moverBefore[k]);
                // Retried with half the step; a point undone three times stays.
                ++st.halvings;
                st.frozen = st.halvings >= 3; // its step below a fifth
                undone.push_back(p);
            }
            if (later)
                for (label c : changedCells) roundCell[c >> 6] = 0;
            if (undone.empty()) break;
            nUndoneNow += static_cast<label>(undone.size());
            // In place: every undone point is away from backTo (ascending, as the movers are).
            moveSafelyInPlace(mesh, addr, undone, backTo, options.safe, geom);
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
        std::fill(cellMoved.begin(), cellMoved.end(), 0);
        for (PointState& st : state) st.asked = 0;
        tbb::parallel_for(std::size_t(0), movers.size(),
                          [&](std::size_t k)
                          {
                              state[movers[k]].asked = 1;
                              const label p = active[movers[k]];
                              if (mesh.points[p] == moverBefore[k]) return;
                              for (label c : addr.pointCells[p])
                              {
                                  const std::uint64_t bit = std::uint64_t(1) << (c & 63);
                                  std::atomic_ref<std::uint64_t> word(cellMoved[c >> 6]);
                                  if (!(word.load(std::memory_order_relaxed) & bit))
                                      word.fetch_or(bit, std::memory_order_relaxed);
                              }
                          });
    }
    return res;
}
} // namespace pm
