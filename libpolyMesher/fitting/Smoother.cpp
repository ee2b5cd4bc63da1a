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
    // By mover index: away from the place before the move, to be undone, and (by undone
    // point) back at that place after the undo.
    std::vector<std::uint64_t> movedBits, undoBits, undoneAtTarget;
    // Points whose move the quality guard undid: their next proposal would mostly be
    // undone again, so they wait for the next call.
    std::vector<std::uint64_t> frozen((std::size_t(nP) + 63) / 64, 0); // a bit per point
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
        const std::vector<label> active =
            bandPoints(mesh, addr, boundarySeeds ? addr.boundaryPoints : options.bandSeeds,
                       options.nBandLayers);
        bd.activeBits.assign((std::size_t(nP) + 63) / 64, 0);
        for (label p : active) bd.activeBits[p >> 6] |= std::uint64_t(1) << (p & 63);
        bd.nActive = active.size();
        bd.activeCells.clear();
        bd.cellIn.clear();
        {
            std::vector<char> cellIn(mesh.nCells(), 0);
            for (label p : active)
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
    const std::vector<std::uint64_t>& activeBits = bd.activeBits;
    const std::vector<label>& activeCells = bd.activeCells;
    const std::vector<char>& cellIn = bd.cellIn; // empty: all cells are in
    const std::size_t nActive = band ? bd.nActive : std::size_t(nP);
    auto isActive = [&](label p) { return !band || ((activeBits[p >> 6] >> (p & 63)) & 1); };
    auto isFrozen = [&](label p) { return (frozen[p >> 6] >> (p & 63)) & 1; };
    const double minMove3 = options.minMove * options.minMove * options.minMove;
    // Where point p would go from the current state (its own position if it stays).
    auto proposal = [&](label p) -> Point
    {
        if ((!fixed.empty() && fixed[p]) || isFrozen(p)) return mesh.points[p];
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
    // Proposals are made in parallel for a chunk of points at a time (a multiple of 64, so a
    // chunk's active bits are whole words) and only those that move are kept, so no position
    // is held for the points that stay.
    constexpr std::size_t chunk = std::size_t(1) << 16;
    std::vector<Point> chunkTrial(std::min(chunk, std::size_t(nP)));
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
        for (std::size_t c0 = 0; c0 < std::size_t(nP); c0 += chunk)
        {
            const std::size_t n = std::min(chunk, std::size_t(nP) - c0);
            if (band &&
                std::all_of(activeBits.begin() + c0 / 64, activeBits.begin() + (c0 + n + 63) / 64,
                            [](std::uint64_t w) { return w == 0; }))
                continue;
            tbb::parallel_for(std::size_t(0), n,
                              [&](std::size_t i)
                              {
                                  const label p = static_cast<label>(c0 + i);
                                  if (!isActive(p)) return;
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
                n,
                [&](std::size_t i)
                {
                    const label p = static_cast<label>(c0 + i);
                    return isActive(p) && chunkTrial[i] != mesh.points[p];
                },
                [&](std::size_t nNew)
                {
                    resizeAsPushBack(movers, base + nNew);
                    resizeAsPushBack(trial, base + nNew);
                },
                [&](std::size_t i, std::size_t k)
                {
                    movers[base + k] = static_cast<label>(c0 + i);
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
            // At most one each: reserved (untouched room costs nothing), not grown by doubling.
            undoPoints.reserve(boundaryAsked.size());
            undoTo.reserve(boundaryAsked.size());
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
            // In place: the points ascend and are away from their targets; undoTo is not read
            // again.
            if (!undoPoints.empty())
                moveSafelyInPlace(mesh, addr, undoPoints, undoTo, options.safe, geom);
            std::vector<Point>().swap(undoTo);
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
        const std::size_t nWords = (movers.size() + 63) / 64;
        movedBits.assign(nWords, 0);
        undoBits.assign(nWords, 0);
        tbb::parallel_for(std::size_t(0), nWords,
                          [&](std::size_t w)
                          {
                              std::uint64_t moved = 0, undo = 0;
                              const std::size_t end = std::min(movers.size(), 64 * w + 64);
                              for (std::size_t k = 64 * w; k < end; ++k)
                              {
                                  const label p = movers[k];
                                  if (mesh.points[p] == before[k]) continue;
                                  const std::uint64_t bit = std::uint64_t(1) << (k - 64 * w);
                                  moved |= bit;
                                  const double wb = worstAroundPoint(addr, worstBefore, p);
                                  const double wa = worstAroundPoint(addr, worstAfter, p);
                                  if (wa < wb - 1e-12 && wa < guardCos) undo |= bit;
                              }
                              movedBits[w] = moved;
                              undoBits[w] = undo;
                          });
        auto forEachUndone = [&](const auto& fn)
        {
            std::size_t j = 0;
            for (std::size_t w = 0; w < nWords; ++w)
                for (std::uint64_t bits = undoBits[w]; bits != 0; bits &= bits - 1)
                    fn(64 * w + __builtin_ctzll(bits), j++);
        };
        undoPoints.clear();
        {
            std::size_t nUndo = 0;
            for (std::uint64_t w : undoBits) nUndo += __builtin_popcountll(w);
            undoPoints.reserve(nUndo);
        }
        // The undone movers' targets, their places before the move, go to the front of before
        // (the j-th from index k >= j): the undo needs no array of its own for them (they were
        // 48 MB of the saw's peak, in the final smoothing's first iteration). The other
        // movers' places are not read again: whether they moved is in movedBits.
        forEachUndone(
            [&](std::size_t k, std::size_t j)
            {
                undoPoints.push_back(movers[k]);
                before[j] = before[k];
                if (options.freezeUndone)
                    frozen[movers[k] >> 6] |= std::uint64_t(1) << (movers[k] & 63);
            });
        const label nUndo = static_cast<label>(undoPoints.size());
        // In place: every undone point is away from its place before the move (ascending, as
        // the movers are); no copy of the undone points and their targets is made (up to a
        // third of the movers on the saw's first iteration). An undone point moved in this
        // iteration unless the undo took it all the way back.
        if (nUndo > 0)
        {
            before.resize(std::size_t(nUndo));
            moveSafelyInPlace(mesh, addr, undoPoints, before, options.safe, geom, &undoneAtTarget);
            forEachUndone(
                [&](std::size_t k, std::size_t j)
                {
                    if ((undoneAtTarget[j >> 6] >> (j & 63)) & 1)
                        movedBits[k >> 6] &= ~(std::uint64_t(1) << (k & 63));
                });
        }
        label nMoved = 0;
        for (std::uint64_t w : movedBits) nMoved += __builtin_popcountll(w);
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
                              if (!((movedBits[k >> 6] >> (k & 63)) & 1)) return;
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
