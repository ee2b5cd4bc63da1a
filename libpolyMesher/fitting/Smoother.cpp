#include "fitting/Smoother.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "fitting/CellGeometry.hpp"
#include "fitting/ParallelCompact.hpp"

namespace pm
{
namespace
{
// The cells whose worst cosine can differ after the points in moved changed place: the
// cells of those points (every face with a moved point is one of theirs) and the cells
// across a face from them, in cells (marks cleared). False, with cells partial, when there
// are more than maxCells: a full pass is then cheaper.
bool cellsAround(const PolyMesh& mesh, const MeshAddressing& addr, const std::vector<label>& moved,
                 std::size_t maxCells, std::vector<char>& mark, std::vector<label>& cells)
{
    const label nI = mesh.nInternalFaces();
    mark.resize(mesh.nCells(), 0);
    cells.clear();
    bool few = true;
    for (std::size_t k = 0; k < moved.size() && few; ++k)
    {
        for (label c : addr.pointCells[moved[k]])
        {
            if (mark[c]) continue;
            mark[c] = 1;
            cells.push_back(c);
        }
        few = cells.size() <= maxCells;
    }
    const std::size_t nDirty = cells.size();
    for (std::size_t i = 0; i < nDirty && few; ++i)
    {
        const label c = cells[i];
        for (label f : addr.cellFaces[c])
        {
            if (f >= nI) continue;
            const label other = mesh.owner[f] == c ? mesh.neighbour[f] : mesh.owner[f];
            if (mark[other]) continue;
            mark[other] = 1;
            cells.push_back(other);
        }
        few = cells.size() <= maxCells;
    }
    for (label c : cells) mark[c] = 0;
    return few;
}

// worst[c] for the given cells (those of cellIn, when it is not empty) from their internal
// faces: each face's cosine is the expression of cellWorstCosines, and a minimum does not
// depend on order, so the figures of a full pass.
void recomputeWorstCosines(const PolyMesh& mesh, const MeshAddressing& addr,
                           const FittingGeometry& geom, const std::vector<char>& cellIn,
                           const std::vector<label>& cells, std::vector<double>& worst)
{
    const label nI = mesh.nInternalFaces();
    tbb::parallel_for(std::size_t(0), cells.size(),
                      [&](std::size_t i)
                      {
                          const label c = cells[i];
                          if (!cellIn.empty() && !cellIn[c]) return;
                          double w = 1.0;
                          for (label f : addr.cellFaces[c])
                          {
                              if (f >= nI) continue;
                              const Vector& sf = geom.faceAreas[f];
                              const Vector d = geom.cells[mesh.neighbour[f]].centre -
                                               geom.cells[mesh.owner[f]].centre;
                              w = std::min(w, d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL));
                          }
                          worst[c] = w;
                      });
}

// Worst cos(non-orthogonality) over the internal faces of each of cells: every cell from
// its own faces, in parallel. Each internal face is computed by both its cells, but no
// serial pass takes the faces' figures into their cells (with 2 threads that pass was the
// smoother's largest serial share); the figures of recomputeWorstCosines.
void cellWorstCosines(const PolyMesh& mesh, const MeshAddressing& addr, const FittingGeometry& geom,
                      const std::vector<label>& cells, std::vector<double>& worst)
{
    worst.resize(mesh.nCells());
    recomputeWorstCosines(mesh, addr, geom, {}, cells, worst);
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
    std::vector<label> front, next, out;
    for (label p : seeds)
    {
        if (pointIn[p]) continue;
        pointIn[p] = 1;
        front.push_back(p);
    }
    out = front;
    // A layer's cells and points are marked in parallel: each is taken by the one thread whose
    // exchange finds it unmarked. The points a layer reaches are those of the cells of the
    // front not in before, in an order that depends on the threads, but the band is listed
    // in ascending order below.
    tbb::enumerable_thread_specific<std::vector<label>> reached;
    for (int layer = 0; layer < nLayers && !front.empty(); ++layer)
    {
        auto reach = [&](std::size_t i)
        {
            std::vector<label>& mine = reached.local();
            for (label c : addr.pointCells[front[i]])
            {
                std::atomic_ref<char> cell(cellIn[c]);
                if (cell.load(std::memory_order_relaxed) ||
                    cell.exchange(1, std::memory_order_relaxed))
                    continue;
                for (label f : addr.cellFaces[c])
                {
                    for (label v : mesh.face(f))
                    {
                        std::atomic_ref<char> point(pointIn[v]);
                        if (point.load(std::memory_order_relaxed) ||
                            point.exchange(1, std::memory_order_relaxed))
                            continue;
                        mine.push_back(v);
                    }
                }
            }
        };
        // A small front in this thread: the parallel loop pays only for a large one.
        if (front.size() < 1024)
        {
            for (std::size_t i = 0; i < front.size(); ++i) reach(i);
        }
        else
            tbb::parallel_for(std::size_t(0), front.size(), reach);
        next.clear();
        for (std::vector<label>& mine : reached)
        {
            next.insert(next.end(), mine.begin(), mine.end());
            mine.clear();
        }
        out.insert(out.end(), next.begin(), next.end());
        front.swap(next);
    }
    // Ascending: a small band by sorting what it found, a large one by a pass over the marks.
    if (out.size() * 16 < std::size_t(mesh.nPoints()))
    {
        std::sort(out.begin(), out.end());
        return out;
    }
    out.clear();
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
    // Trial positions of the points that move only (movers, ascending); SafeMove leaves
    // their positions before the move in the same array (before, by index into movers).
    std::vector<Point> trial, before, undoTo;
    std::vector<label> movers, undoPoints;
    std::vector<std::pair<std::size_t, Point>> boundaryAsked; // by index into movers
    std::vector<char> undo;
    // Points whose move the quality guard undid: their next proposal would mostly be
    // undone again, so they wait for the next call.
    std::vector<char> frozen(nP, 0);
    // The points that may move (a band, ascending; every point when there is no band)
    // and the cells around them, ascending.
    const bool band = options.nBandLayers > 0;
    SmootherBand ownBand;
    SmootherBand& bd = band && options.bandCache ? *options.bandCache : ownBand;
    const bool boundarySeeds = options.bandSeeds.empty();
    if (!band)
    {
        bd.activeCells.resize(mesh.nCells());
        for (label c = 0; c < mesh.nCells(); ++c) bd.activeCells[c] = c;
    }
    else if (!bd.built || bd.nLayers != options.nBandLayers || bd.boundarySeeds != boundarySeeds ||
             (!boundarySeeds && bd.seeds != options.bandSeeds))
    {
        bd.built = true;
        bd.nLayers = options.nBandLayers;
        bd.boundarySeeds = boundarySeeds;
        bd.seeds = options.bandSeeds;
        bd.active = bandPoints(mesh, addr, boundarySeeds ? addr.boundaryPoints : options.bandSeeds,
                               options.nBandLayers);
        bd.activeCells.clear();
        bd.cellIn.clear();
        {
            std::vector<char> cellIn(mesh.nCells(), 0);
            for (label p : bd.active)
            {
                for (label c : addr.pointCells[p]) cellIn[c] = 1;
            }
            for (label c = 0; c < mesh.nCells(); ++c)
            {
                if (cellIn[c]) bd.activeCells.push_back(c);
            }
        }
        if (static_cast<label>(bd.activeCells.size()) != mesh.nCells())
        {
            bd.cellIn.assign(mesh.nCells(), 0);
            for (label c : bd.activeCells) bd.cellIn[c] = 1;
        }
    }
    const std::vector<label>& active = bd.active;
    const std::vector<label>& activeCells = bd.activeCells;
    const std::vector<char>& cellIn = bd.cellIn; // empty: all cells are in
    const std::size_t nActive = band ? active.size() : std::size_t(nP);
    auto activePoint = [&](std::size_t i) { return band ? active[i] : static_cast<label>(i); };
    const double minMove3 = options.minMove * options.minMove * options.minMove;
    // Where point p would go from the current state (its own position if it stays).
    auto proposal = [&](label p) -> Point
    {
        if ((!fixed.empty() && fixed[p]) || frozen[p]) return mesh.points[p];
        if (addr.isBoundaryPoint[p])
        {
            if (!doBoundary) return mesh.points[p];
            const auto nb = addr.boundaryPointPoints[p];
            if (nb.empty()) return mesh.points[p];
            Point avg = Point::Zero();
            for (label q : nb) avg += mesh.points[q];
            avg /= static_cast<double>(nb.size());
            const Point moved = mesh.points[p] + options.relax * (avg - mesh.points[p]);
            const NearestHit hit = surface->nearest(moved);
            return hit.hit() ? hit.point : mesh.points[p];
        }
        const auto cells = addr.pointCells[p];
        if (cells.empty()) return mesh.points[p];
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
        if (s2 * s2 * s2 < m3h3 * m3h3) return mesh.points[p];
        return mesh.points[p] + step;
    };
    // Proposals are made in parallel for a chunk of points at a time and only those that
    // move are kept, so no position is held for the points that stay.
    constexpr std::size_t chunk = std::size_t(1) << 16;
    std::vector<Point> chunkTrial(std::min(chunk, nActive));
    // The cells' worst cosines are brought up to date from the last figures where the
    // points moved since touch few cells (cellsAround), instead of a pass over every face.
    std::vector<char> cellMark;
    std::vector<label> refreshCells;
    const std::size_t maxRefresh = activeCells.size() / 4;
    // Cells holding a point that changed place in the last iteration, and the points that
    // were asked to move then. A point not asked (it stayed) none of whose cells is one reads
    // the same figures now (its cells' centres and volumes, its boundary neighbours, its own
    // position and state: a point asked and put back is where it was, and figures worked out
    // again from the same positions are the same): it stays again, with no proposal worked
    // out. Bits: the smoother's whole-band moves hold the fitting's memory peak on a large
    // mesh.
    // Allocated before the iterations' large buffers: a small block taken between them
    // kept the heap from shrinking (2 MiB more peak on the scaled elbow).
    std::vector<std::uint64_t> cellMoved((std::size_t(mesh.nCells()) + 63) / 64, 0);
    std::vector<std::uint64_t> pointAsked((std::size_t(nP) + 63) / 64, 0);
    auto movedCell = [&](label c) { return (cellMoved[c >> 6] >> (c & 63)) & 1; };
    auto asked = [&](label p) { return (pointAsked[p >> 6] >> (p & 63)) & 1; };
    for (int it = 0; it < options.nIterations; ++it)
    {
        if (it == 0)
            cellWorstCosines(mesh, addr, geom, activeCells, worstBefore);
        else
        {
            // The state now is the one worstAfter was taken from, less the moves undone.
            worstBefore.swap(worstAfter);
            if (cellsAround(mesh, addr, undoPoints, maxRefresh, cellMark, refreshCells))
                recomputeWorstCosines(mesh, addr, geom, cellIn, refreshCells, worstBefore);
            else
                cellWorstCosines(mesh, addr, geom, activeCells, worstBefore);
        }
        movers.clear();
        // One buffer, reserved for every active point (only the pages the movers fill
        // count): it holds the trial positions, then the positions before the move.
        if (trial.capacity() < before.capacity()) trial.swap(before);
        trial.reserve(nActive);
        trial.clear();
        for (std::size_t c0 = 0; c0 < nActive; c0 += chunk)
        {
            const std::size_t n = std::min(chunk, nActive - c0);
            tbb::parallel_for(std::size_t(0), n,
                              [&](std::size_t i)
                              {
                                  const label p = activePoint(c0 + i);
                                  if (it > 0 && !asked(p))
                                  {
                                      bool around = false;
                                      for (label c : addr.pointCells[p]) around |= movedCell(c);
                                      if (!around)
                                      {
                                          chunkTrial[i] = mesh.points[p];
                                          return;
                                      }
                                  }
                                  chunkTrial[i] = proposal(p);
                              });
            const std::size_t base = movers.size();
            compactInOrder(
                n, [&](std::size_t i) { return chunkTrial[i] != mesh.points[activePoint(c0 + i)]; },
                [&](std::size_t nNew)
                {
                    resizeAsPushBack(movers, base + nNew);
                    resizeAsPushBack(trial, base + nNew);
                },
                [&](std::size_t i, std::size_t k)
                {
                    movers[base + k] = activePoint(c0 + i);
                    trial[base + k] = chunkTrial[i];
                });
        }
        // The places on the surface asked for the boundary points (by index into movers).
        boundaryAsked.clear();
        if (doBoundary)
        {
            // Sized once: doubling left the smaller buffers behind in the heap.
            std::size_t nAsked = 0;
            for (label p : movers) nAsked += addr.isBoundaryPoint[p] != 0;
            boundaryAsked.reserve(nAsked);
            for (std::size_t k = 0; k < movers.size(); ++k)
            {
                if (addr.isBoundaryPoint[movers[k]]) boundaryAsked.emplace_back(k, trial[k]);
            }
        }
        // On return trial holds the movers' positions before the move.
        SafeMoveResult mv = moveSafelyInPlace(mesh, addr, movers, trial, options.safe, geom);
        before.swap(trial);
        res.nRejected += mv.nReverted;
        // A boundary point SafeMove took only part of the way lies on the chord to its
        // place, off a curved surface or across an edge: back where it was, unless the
        // part brought it nearer the surface (it came from off it).
        if (!boundaryAsked.empty())
        {
            undoPoints.clear();
            undoTo.clear();
            for (const auto& [k, asked] : boundaryAsked)
            {
                const label p = movers[k];
                if (mesh.points[p] == asked) continue;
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
        if (cellsAround(mesh, addr, movers, maxRefresh, cellMark, refreshCells))
        {
            worstAfter.resize(mesh.nCells());
            tbb::parallel_for(std::size_t(0), activeCells.size(),
                              [&](std::size_t i)
                              { worstAfter[activeCells[i]] = worstBefore[activeCells[i]]; });
            recomputeWorstCosines(mesh, addr, geom, cellIn, refreshCells, worstAfter);
        }
        else
            cellWorstCosines(mesh, addr, geom, activeCells, worstAfter);
        undo.assign(movers.size(), 0);
        tbb::parallel_for(std::size_t(0), movers.size(),
                          [&](std::size_t k)
                          {
                              const label p = movers[k];
                              if (mesh.points[p] == before[k]) return;
                              const double wb = worstAroundPoint(addr, worstBefore, p);
                              const double wa = worstAroundPoint(addr, worstAfter, p);
                              undo[k] = wa < wb - 1e-12 && wa < guardCos;
                          });
        undoPoints.clear();
        undoTo.clear();
        {
            const std::size_t nUndo = std::size_t(std::count(undo.begin(), undo.end(), char(1)));
            undoPoints.reserve(nUndo);
            undoTo.reserve(nUndo);
        }
        for (std::size_t k = 0; k < movers.size(); ++k)
        {
            if (!undo[k]) continue;
            undoPoints.push_back(movers[k]);
            undoTo.push_back(before[k]);
            frozen[movers[k]] = options.freezeUndone;
        }
        const label nUndo = static_cast<label>(undoPoints.size());
        // In place: every undone point is away from its place before the move (ascending, as
        // the movers are), and undoTo is not read again; no copy of the undone points and
        // their targets is made (up to a third of the movers on the saw's first iteration).
        if (nUndo > 0) moveSafelyInPlace(mesh, addr, undoPoints, undoTo, options.safe, geom);
        // Given back, not kept for the next iteration: the first one's (a third of the movers
        // on the saw) were held through the second's trial positions and moves.
        std::vector<Point>().swap(undoTo);
        label nMoved = 0;
        for (std::size_t k = 0; k < movers.size(); ++k)
            nMoved += mesh.points[movers[k]] != before[k];
        res.nMoved += nMoved;
        res.nRejected += nUndo;
        if (nMoved == 0) break;
        // Every point SafeMove or the undos touched this iteration is one of the movers.
        std::fill(cellMoved.begin(), cellMoved.end(), 0);
        std::fill(pointAsked.begin(), pointAsked.end(), 0);
        tbb::parallel_for(std::size_t(0), movers.size(),
                          [&](std::size_t k)
                          {
                              const label p = movers[k];
                              std::atomic_ref<std::uint64_t>(pointAsked[p >> 6])
                                  .fetch_or(std::uint64_t(1) << (p & 63),
                                            std::memory_order_relaxed);
                              if (mesh.points[p] == before[k]) return;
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
