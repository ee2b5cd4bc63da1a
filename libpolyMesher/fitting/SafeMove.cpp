#include "fitting/SafeMove.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include <tbb/parallel_for.h>

#include "fitting/ParallelCompact.hpp"

namespace pm
{
SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr, std::vector<Point>& trial,
                          const SafeMoveOptions& options)
{
    FittingGeometry geom(mesh, addr);
    return moveSafely(mesh, addr, trial, options, geom);
}

namespace
{
// geom.recordStart(moved[i], from[i]) for every i, in that order: which points a journal
// lacks is found in parallel (a bit per point, in words of 64 so no two threads write one),
// and the entries are written in parallel too (a pass over every moved point's journal entry,
// then over the points to record, was a serial share of the whole-mesh moves).
void recordStarts(FittingGeometry& geom, const std::vector<label>& moved,
                  const std::vector<Point>& from)
{
    const std::size_t n = moved.size();
    // Few points (most calls): one by one; the parallel passes pay only for a large move.
    if (n < 16384)
    {
        for (PointJournal* j : geom.journals)
        {
            for (std::size_t i = 0; i < n; ++i) j->record(moved[i], from[i]);
        }
        return;
    }
    std::vector<std::uint64_t> lacks((n + 63) / 64);
    for (PointJournal* j : geom.journals)
    {
        tbb::parallel_for(std::size_t(0), lacks.size(),
                          [&](std::size_t w)
                          {
                              std::uint64_t bits = 0;
                              const std::size_t end = std::min(n, 64 * w + 64);
                              for (std::size_t i = 64 * w; i < end; ++i)
                              {
                                  if (!j->recorded[moved[i]])
                                      bits |= std::uint64_t(1) << (i - 64 * w);
                              }
                              lacks[w] = bits;
                          });
        // Each word's entries go after those of the words before it: counted, then written in
        // parallel, in the order of record one by one (moved holds no point twice).
        constexpr std::size_t wordsPerBlock = 256;
        const std::size_t nBlocks = (lacks.size() + wordsPerBlock - 1) / wordsPerBlock;
        std::vector<std::size_t> blockFirst(nBlocks + 1, 0);
        tbb::parallel_for(std::size_t(0), nBlocks,
                          [&](std::size_t b)
                          {
                              std::size_t n = 0;
                              const std::size_t end =
                                  std::min(lacks.size(), wordsPerBlock * b + wordsPerBlock);
                              for (std::size_t w = wordsPerBlock * b; w < end; ++w)
                                  n += __builtin_popcountll(lacks[w]);
                              blockFirst[b + 1] = n;
                          });
        for (std::size_t b = 0; b < nBlocks; ++b) blockFirst[b + 1] += blockFirst[b];
        const std::size_t first = j->points.size();
        resizeAsPushBack(j->points, first + blockFirst[nBlocks]);
        resizeAsPushBack(j->start, first + blockFirst[nBlocks]);
        tbb::parallel_for(std::size_t(0), nBlocks,
                          [&](std::size_t b)
                          {
                              std::size_t at = first + blockFirst[b];
                              const std::size_t end =
                                  std::min(lacks.size(), wordsPerBlock * b + wordsPerBlock);
                              for (std::size_t w = wordsPerBlock * b; w < end; ++w)
                              {
                                  for (std::uint64_t bits = lacks[w]; bits != 0; bits &= bits - 1)
                                  {
                                      const std::size_t i = 64 * w + __builtin_ctzll(bits);
                                      j->recorded[moved[i]] = 1;
                                      j->points[at] = moved[i];
                                      j->start[at] = from[i];
                                      ++at;
                                  }
                              }
                          });
    }
}

// The halving and reverting on the points in moved (ascending, each with a target
// position different from its own): target(k) is the trial position of moved[k].
// oldPos receives the positions before the move. inPlace: oldPos holds the targets on
// entry (target is not called) and they are swapped with the points, so the targets and
// the old positions share one array. A target is read again only for the few points
// that are halved, and is kept for them from mesh.points when they first are.
template <class Target>
SafeMoveResult moveMoved(PolyMesh& mesh, const MeshAddressing& addr,
                         const std::vector<label>& moved, const Target& target,
                         const SafeMoveOptions& options, FittingGeometry& geom,
                         std::vector<Point>& oldPos, bool inPlace = false,
                         std::vector<std::uint64_t>* atTarget = nullptr)
{
    const label nC = mesh.nCells();
    SafeMoveResult res;
    // Per-point and per-cell state is kept for the moved points and the cells around
    // them only (found by binary search in these ascending lists), not for the mesh.
    res.nRequested = static_cast<label>(moved.size());
    if (!inPlace) oldPos.clear();
    if (atTarget) atTarget->clear();
    if (moved.empty()) return res;
    // Many moved points (the smoother's whole-mesh moves): the search for a point's index
    // starts from where its block of 1024 point labels begins in moved, so it runs over a
    // few kilobytes instead of the whole list (the binary search over all of it was half of
    // this function's own time); a label per 1024 points.
    constexpr int blockShift = 10;
    std::vector<label> blockStart;
    if (moved.size() > 4096)
    {
        const std::size_t nBlocks = (std::size_t(mesh.nPoints()) >> blockShift) + 2;
        blockStart.assign(nBlocks, 0);
        for (label p : moved) ++blockStart[(std::size_t(p) >> blockShift) + 1];
        for (std::size_t b = 1; b < nBlocks; ++b) blockStart[b] += blockStart[b - 1];
    }
    auto movedIndex = [&](label p) -> label
    {
        auto first = moved.begin(), last = moved.end();
        if (!blockStart.empty())
        {
            const std::size_t b = std::size_t(p) >> blockShift;
            first = moved.begin() + blockStart[b];
            last = moved.begin() + blockStart[b + 1];
        }
        const auto it = std::lower_bound(first, last, p);
        return it != last && *it == p ? static_cast<label>(it - moved.begin()) : noLabel;
    };

    // Every cell touching a moved point (ascending), with the quality it may not fall
    // below. Few moved points (most calls): their cells sorted, not a pass over the mesh.
    std::vector<label> affected;
    std::size_t nPointCells = 0;
    for (label p : moved) nPointCells += addr.pointCells[p].size();
    if (nPointCells * 16 < std::size_t(nC))
    {
        for (label p : moved)
        {
            for (label c : addr.pointCells[p]) affected.push_back(c);
        }
        std::sort(affected.begin(), affected.end());
        affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
    }
    else
    {
        // Marked in parallel: every writer stores the same 1 (atomically, so no two writes
        // race), and the list is then read off in cell order.
        std::vector<char> cellFlag(nC, 0);
        tbb::parallel_for(
            std::size_t(0), moved.size(),
            [&](std::size_t i)
            {
                for (label c : addr.pointCells[moved[i]])
                    std::atomic_ref<char>(cellFlag[c]).store(1, std::memory_order_relaxed);
            });
        for (label c = 0; c < nC; ++c)
        {
            if (cellFlag[c]) affected.push_back(c);
        }
    }
    std::vector<double> limit(affected.size());
    tbb::parallel_for(std::size_t(0), affected.size(),
                      [&](std::size_t i) {
                          limit[i] =
                              std::min(options.minTetQuality, geom.cells[affected[i]].tetQuality);
                      });

    // How often each move was halved (0: all the way), or cutBack once it is given up: a byte
    // per moved point, not a float scale (the smoother's whole-band moves hold the fitting's
    // memory peak). The scale is 2^-halvings, as halving a float 1 as often gives.
    constexpr unsigned char cutBack = 255;
    std::vector<unsigned char> halvings(moved.size(), 0);
    auto scaleOf = [](unsigned char h) { return h == cutBack ? 0.0f : std::ldexp(1.0f, -int(h)); };
    // The moves in parallel (each moved point once), then the journals in order.
    if (!inPlace) oldPos.resize(moved.size());
    tbb::parallel_for(std::size_t(0), moved.size(),
                      [&](std::size_t i)
                      {
                          const label p = moved[i];
                          if (inPlace)
                              std::swap(mesh.points[p], oldPos[i]);
                          else
                          {
                              oldPos[i] = mesh.points[p];
                              mesh.points[p] = target(i);
                          }
                      });
    recordStarts(geom, moved, oldPos);
    // Targets of the points halved so far, by moved index (ascending): a list of those, not a
    // slot per moved point. Each round's newly halved ones are merged in after the round.
    std::vector<label> halvedIndex, newIndex, mergedIndex;
    std::vector<Point> halvedTarget, newTarget, mergedTarget;
    geom.update(mesh, addr, moved);

    std::vector<label> toCheck = affected;
    std::vector<char> bad;
    // A bit per moved point, not a byte: this function holds the fitting's memory peak on
    // a large mesh (the smoother's whole-band moves). Set in parallel (an atomic or on the
    // word), so the set does not depend on the order the bad cells come in.
    std::vector<std::uint64_t> changed((moved.size() + 63) / 64, 0);
    std::vector<label> changedPoints; // moved indices, then points
    for (int round = 0;; ++round)
    {
        const label nCheck = static_cast<label>(toCheck.size());
        bad.assign(nCheck, 0);
        tbb::parallel_for(
            label(0), nCheck,
            [&](label i)
            {
                const label c = toCheck[i];
                const std::size_t k =
                    round == 0 ? std::size_t(i)
                               : std::size_t(std::lower_bound(affected.begin(), affected.end(), c) -
                                             affected.begin());
                bad[i] = geom.cells[c].tetQuality < limit[k];
            });
        // The moved points of the bad cells that can still be cut back, marked in parallel
        // (the whole-mesh moves have many bad cells: the search for each of their points was
        // this function's largest serial share), then listed in ascending order.
        auto markBad = [&](label i)
        {
            if (!bad[i]) return;
            for (label f : addr.cellFaces[toCheck[i]])
            {
                for (label v : mesh.face(f))
                {
                    const label k = movedIndex(v);
                    if (k == noLabel || halvings[k] == cutBack) continue;
                    const std::uint64_t bit = std::uint64_t(1) << (k & 63);
                    std::atomic_ref<std::uint64_t> word(changed[k >> 6]);
                    if (!(word.load(std::memory_order_relaxed) & bit))
                        word.fetch_or(bit, std::memory_order_relaxed);
                }
            }
        };
        // Few cells to check (most calls): in this thread, as a parallel loop pays only for
        // many.
        if (nCheck < 2048)
        {
            for (label i = 0; i < nCheck; ++i) markBad(i);
        }
        else
            tbb::parallel_for(label(0), nCheck, markBad);
        changedPoints.clear();
        for (std::size_t w = 0; w < changed.size(); ++w)
        {
            for (std::uint64_t bits = changed[w]; bits != 0; bits &= bits - 1)
                changedPoints.push_back(static_cast<label>(64 * w + __builtin_ctzll(bits)));
            changed[w] = 0;
        }
        if (changedPoints.empty()) break;
        newIndex.clear();
        newTarget.clear();
        std::size_t from = 0; // into halvedIndex: changedPoints ascend
        for (label& k : changedPoints)
        {
            const label v = moved[k];
            Point t;
            if (halvings[k] == 0)
            {
                // Not halved before: the point is at its target.
                t = mesh.points[v];
                newIndex.push_back(k);
                newTarget.push_back(t);
            }
            else
            {
                from =
                    std::size_t(std::lower_bound(halvedIndex.begin() + from, halvedIndex.end(), k) -
                                halvedIndex.begin());
                t = halvedTarget[from];
            }
            // A float halved past 2^-149 is 0: the move is given up then too.
            const unsigned char h = halvings[k];
            halvings[k] = round < options.maxHalvings && h < 149 ? h + 1 : cutBack;
            mesh.points[v] = oldPos[k] + double(scaleOf(halvings[k])) * (t - oldPos[k]);
            k = v;
        }
        if (!newIndex.empty())
        {
            mergedIndex.resize(halvedIndex.size() + newIndex.size());
            mergedTarget.resize(mergedIndex.size());
            std::size_t a = 0, b = 0;
            for (std::size_t i = 0; i < mergedIndex.size(); ++i)
            {
                const bool takeOld = b == newIndex.size() ||
                                     (a < halvedIndex.size() && halvedIndex[a] < newIndex[b]);
                mergedIndex[i] = takeOld ? halvedIndex[a] : newIndex[b];
                mergedTarget[i] = takeOld ? halvedTarget[a++] : newTarget[b++];
            }
            halvedIndex.swap(mergedIndex);
            halvedTarget.swap(mergedTarget);
        }
        geom.update(mesh, addr, changedPoints);
        toCheck.clear();
        std::size_t nCells = 0;
        for (label v : changedPoints) nCells += addr.pointCells[v].size();
        if (nCells * 16 < std::size_t(nC))
        {
            for (label v : changedPoints)
            {
                for (label c : addr.pointCells[v]) toCheck.push_back(c);
            }
            std::sort(toCheck.begin(), toCheck.end());
            toCheck.erase(std::unique(toCheck.begin(), toCheck.end()), toCheck.end());
        }
        else
        {
            // Many: marked in parallel by their place in affected (which holds every cell of a
            // moved point), in bad's room (free until the next round), and read off in order.
            bad.assign(affected.size(), 0);
            tbb::parallel_for(std::size_t(0), changedPoints.size(),
                              [&](std::size_t i)
                              {
                                  for (label c : addr.pointCells[changedPoints[i]])
                                  {
                                      const auto at =
                                          std::lower_bound(affected.begin(), affected.end(), c);
                                      std::atomic_ref<char>(bad[at - affected.begin()])
                                          .store(1, std::memory_order_relaxed);
                                  }
                              });
            for (std::size_t i = 0; i < affected.size(); ++i)
            {
                if (bad[i]) toCheck.push_back(affected[i]);
            }
        }
    }
    changedPoints.clear();
    if (atTarget) atTarget->assign((moved.size() + 63) / 64, 0);
    std::size_t from = 0; // into halvedIndex
    for (std::size_t k = 0; k < moved.size(); ++k)
    {
        const label p = moved[k];
        const std::uint64_t bit = std::uint64_t(1) << (k & 63);
        if (halvings[k] == 0)
        {
            ++res.nFull;
            if (atTarget) (*atTarget)[k >> 6] |= bit;
        }
        else if (halvings[k] != cutBack)
        {
            ++res.nPartial;
            if (!atTarget) continue;
            from = std::size_t(std::lower_bound(halvedIndex.begin() + from, halvedIndex.end(),
                                                static_cast<label>(k)) -
                               halvedIndex.begin());
            if (mesh.points[p] == halvedTarget[from]) (*atTarget)[k >> 6] |= bit;
        }
        else
        {
            ++res.nReverted;
            if (mesh.points[p] != oldPos[k])
            {
                mesh.points[p] = oldPos[k];
                changedPoints.push_back(p);
            }
        }
    }
    geom.update(mesh, addr, changedPoints);
    return res;
}
} // namespace

SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr, std::vector<Point>& trial,
                          const SafeMoveOptions& options, FittingGeometry& geom)
{
    const label nP = mesh.nPoints();
    std::vector<label> moved;
    for (label p = 0; p < nP; ++p)
    {
        if (trial[p] != mesh.points[p]) moved.push_back(p);
    }
    std::vector<Point> oldPos;
    const SafeMoveResult res = moveMoved(
        mesh, addr, moved, [&](std::size_t k) -> const Point& { return trial[moved[k]]; }, options,
        geom, oldPos);
    for (label p : moved) trial[p] = mesh.points[p];
    return res;
}

SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr,
                          const std::vector<label>& points, std::vector<Point>& trial,
                          const SafeMoveOptions& options, FittingGeometry& geom,
                          std::vector<label>* movedPoints, std::vector<Point>* oldPositions)
{
    std::vector<Point> ownOld;
    std::vector<Point>& oldPos = oldPositions ? *oldPositions : ownOld;
    std::vector<label> ownMoved, slot;
    std::vector<label>& moved = movedPoints ? *movedPoints : ownMoved;
    moved.clear();
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        if (trial[i] == mesh.points[points[i]]) continue;
        moved.push_back(points[i]);
        slot.push_back(static_cast<label>(i));
    }
    const SafeMoveResult res = moveMoved(
        mesh, addr, moved, [&](std::size_t k) -> const Point& { return trial[slot[k]]; }, options,
        geom, oldPos);
    for (std::size_t k = 0; k < moved.size(); ++k) trial[slot[k]] = mesh.points[moved[k]];
    return res;
}

SafeMoveResult moveSafelyInPlace(PolyMesh& mesh, const MeshAddressing& addr,
                                 const std::vector<label>& points, std::vector<Point>& positions,
                                 const SafeMoveOptions& options, FittingGeometry& geom,
                                 std::vector<std::uint64_t>* atTarget)
{
    return moveMoved(
        mesh, addr, points, [](std::size_t) -> Point { return Point::Zero(); }, options, geom,
        positions, /*inPlace=*/true, atTarget);
}
} // namespace pm
