#include "fitting/QualityGuard.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "fitting/CellGeometry.hpp"

namespace pm
{
double faceSkewness(const PolyMesh& mesh, const std::vector<Point>& points,
                    const std::vector<Point>& cellCentres, label f)
{
    Point cf;
    Vector sf;
    faceCentreAndArea(points, mesh.face(f), cf, sf);
    const bool internal = f < mesh.nInternalFaces();
    return faceSkewness(mesh, points, f, cf, sf, cellCentres[mesh.owner[f]],
                        internal ? &cellCentres[mesh.neighbour[f]] : nullptr);
}

namespace
{
struct FaceFigures
{
    double cosNonOrtho = 1.0;
    double skewness = 0.0;
    bool pyramidsOk = true;
    bool cellsInverted = false; // a decomposition tet of a cell of the face is not positive
};

// Figures of face f from its centre and area and its cells' shapes (nei null on the
// boundary).
FaceFigures faceFigures(const PolyMesh& mesh, const std::vector<Point>& points, label f,
                        const Point& cf, const Vector& sf, const CellFigures& own,
                        const CellFigures* nei)
{
    FaceFigures r;
    r.cellsInverted = own.minTetVolume <= 0.0 || (nei && nei->minTetVolume <= 0.0);
    const Point& co = own.centre;
    r.pyramidsOk = sf.dot(cf - co) > 0.0;
    if (nei)
    {
        const Point& cn = nei->centre;
        const Vector d = cn - co;
        r.cosNonOrtho = d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
        r.pyramidsOk = r.pyramidsOk && sf.dot(cn - cf) > 0.0;
    }
    r.skewness = faceSkewness(mesh, points, f, cf, sf, co, nei ? &nei->centre : nullptr);
    return r;
}

FaceFigures faceFigures(const PolyMesh& mesh, const std::vector<Point>& points,
                        const FittingGeometry& geom, label f)
{
    const bool internal = f < mesh.nInternalFaces();
    return faceFigures(mesh, points, f, geom.faceCentre(f), geom.faceAreas[f],
                       geom.cells[mesh.owner[f]],
                       internal ? &geom.cells[mesh.neighbour[f]] : nullptr);
}

// A face fails if it is worse than the bound and than it was in the reference mesh.
bool failsBound(const FaceFigures& now, const FaceFigures& ref, double cosBound, double maxSkew)
{
    if (now.cellsInverted && !ref.cellsInverted) return true;
    if (!now.pyramidsOk && ref.pyramidsOk) return true;
    if (now.cosNonOrtho < std::min(cosBound, ref.cosNonOrtho - 1e-9)) return true;
    return now.skewness > std::max(maxSkew, ref.skewness + 1e-9);
}

// A reference face inside the bound with positive pyramids and tets: failsBound then
// compares with the bound alone (the min and the max above pick the bound), so its
// figures need not be kept.
bool plainReference(const FaceFigures& ref, double cosBound, double maxSkew)
{
    return !ref.cellsInverted && ref.pyramidsOk && ref.cosNonOrtho - 1e-9 >= cosBound &&
           ref.skewness + 1e-9 <= maxSkew;
}

bool failsBoundPlain(const FaceFigures& now, double cosBound, double maxSkew)
{
    return now.cellsInverted || !now.pyramidsOk || now.cosNonOrtho < cosBound ||
           now.skewness > maxSkew;
}
} // namespace

QualityGuardResult guardQuality(PolyMesh& mesh, const MeshAddressing& addr,
                                const std::vector<Point>& reference,
                                const QualityGuardOptions& options)
{
    FittingGeometry geom(mesh, addr);
    return guardQuality(mesh, addr, reference, options, geom);
}

namespace
{
// A set of labels (points, cells or faces) as an ascending list. A set that is a large part
// of the mesh also has a flag per label, for membership without a search; a small one has
// none, so a guard over a few points costs time and memory by those points, not by the mesh
// (the feature capture guards each point it moves alone: the passes and arrays of the mesh's
// size were most of that time).
struct LabelSet
{
    std::vector<label> list;
    std::vector<char> flag; // empty for a small set

    // From labels below n, with repeats, in any order: forEach(fn) calls fn with each of
    // them, nItems of them in all. A large set is marked, not listed and sorted (no list of
    // every repeat is held).
    template <class ForEach> void assign(std::size_t nItems, label n, const ForEach& forEach)
    {
        list.clear();
        flag.clear();
        if (nItems * 16 < std::size_t(n))
        {
            list.reserve(nItems);
            forEach([&](label x) { list.push_back(x); });
            std::sort(list.begin(), list.end());
            list.erase(std::unique(list.begin(), list.end()), list.end());
            return;
        }
        flag.assign(n, 0);
        forEach([&](label x) { flag[x] = 1; });
        for (label x = 0; x < n; ++x)
            if (flag[x]) list.push_back(x);
    }
    bool contains(label x) const
    {
        if (!flag.empty()) return flag[x] != 0;
        return std::binary_search(list.begin(), list.end(), x);
    }
    // Position of x, which is in the set.
    label indexOf(label x) const
    {
        return static_cast<label>(std::lower_bound(list.begin(), list.end(), x) - list.begin());
    }
};

// Sorts v and drops repeats.
void sortUnique(std::vector<label>& v)
{
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}

// The guard for any reference: moved lists the points away from their reference position
// (ascending), refOf(p) gives the reference position of a point not yet blended, and
// withReference(fn) calls fn with every point at its reference position.
template <class RefOf, class WithReference>
QualityGuardResult guardMoved(PolyMesh& mesh, const MeshAddressing& addr,
                              const std::vector<label>& moved, const RefOf& refOf,
                              const WithReference& withReference,
                              const QualityGuardOptions& options, FittingGeometry& geom)
{
    QualityGuardResult res;
    const label nP = mesh.nPoints();
    const label nC = mesh.nCells();
    const label nF = mesh.nFaces();
    const double cosBound = std::cos(options.maxNonOrtho * pi / 180.0);
    // No point away from its reference: every face is its reference shape (a stage that
    // moved nothing), without the passes over the mesh below.
    if (moved.empty()) return res;

    // Only the faces of cells with a point away from its reference position can differ
    // from the reference (and so fail); every other face is its reference shape, and
    // stays so while points are blended back.
    // Figures of candidates are kept in lists by candidate index (a search in the candidate
    // cells and faces), so a guard over a small region needs little memory.
    LabelSet cCells, cFaces;
    {
        std::size_t n = 0;
        for (label p : moved) n += addr.pointCells[p].size();
        cCells.assign(n, nC,
                      [&](const auto& fn)
                      {
                          for (label p : moved)
                              for (label c : addr.pointCells[p]) fn(c);
                      });
        n = 0;
        for (label c : cCells.list) n += addr.cellFaces[c].size();
        cFaces.assign(n, nF,
                      [&](const auto& fn)
                      {
                          for (label c : cCells.list)
                              for (label f : addr.cellFaces[c]) fn(f);
                      });
    }
    // A candidate face with no point away from its reference position (2) has the same
    // figures in the reference as now: they are taken from geom, not recomputed.
    // faceState by candidate index.
    std::vector<char> faceState(cFaces.list.size(), 0);
    {
        // Many moved points: a flag each; few: a search in moved.
        std::vector<char> movedFlag;
        if (moved.size() * 16 >= std::size_t(nP))
        {
            movedFlag.assign(nP, 0);
            for (label p : moved) movedFlag[p] = 1;
        }
        auto isMoved = [&](label v)
        {
            return movedFlag.empty() ? std::binary_search(moved.begin(), moved.end(), v)
                                     : movedFlag[v] != 0;
        };
        tbb::parallel_for(std::size_t(0), cFaces.list.size(),
                          [&](std::size_t i)
                          {
                              bool any = false;
                              for (label v : mesh.face(cFaces.list[i])) any = any || isMoved(v);
                              faceState[i] = any ? 1 : 2;
                          });
    }
    // Reference figures by candidate index, learnt only for the faces outside the bound now
    // (a face inside it does not fail whatever its reference) and kept only where they can
    // decide (see plainReference). refState: 0 not learnt, 1 plain, 2 kept.
    std::vector<char> refState(cFaces.list.size(), 0);
    std::vector<label> keptSlots; // candidate indices, ascending
    std::vector<FaceFigures> keptFig;
    // The reference figures of the candidate faces need (candidate indices, ascending, not
    // learnt): the same numbers as from the reference shapes of every candidate cell.
    std::vector<label> refCells, newSlots;
    std::vector<CellFigures> refCell;
    std::vector<FaceFigures> refFig, newFig;
    auto learnReference = [&](const std::vector<label>& need)
    {
        if (need.empty()) return;
        refCells.clear();
        for (label i : need)
        {
            const label f = cFaces.list[i];
            if (cCells.contains(mesh.owner[f])) refCells.push_back(mesh.owner[f]);
            if (f < mesh.nInternalFaces() && cCells.contains(mesh.neighbour[f]))
                refCells.push_back(mesh.neighbour[f]);
        }
        sortUnique(refCells);
        refCell.resize(refCells.size());
        refFig.resize(need.size());
        withReference(
            [&](const std::vector<Point>& reference)
            {
                tbb::parallel_for(std::size_t(0), refCells.size(),
                                  [&](std::size_t k)
                                  {
                                      // Every face of a candidate cell is a candidate face.
                                      const label c = refCells[k];
                                      const auto faces = addr.cellFaces[c];
                                      char local[64];
                                      std::vector<char> heap;
                                      char* same = local;
                                      if (faces.size() > 64)
                                      {
                                          heap.resize(faces.size());
                                          same = heap.data();
                                      }
                                      for (std::size_t j = 0; j < faces.size(); ++j)
                                          same[j] = faceState[cFaces.indexOf(faces[j])] == 2;
                                      refCell[k] =
                                          cellShapeReusing(mesh, addr, reference, c, geom, same);
                                  });
                // Other cells have no point away from the reference: as they are now.
                auto refShape = [&](label c) -> const CellFigures&
                {
                    const auto it = std::lower_bound(refCells.begin(), refCells.end(), c);
                    if (it == refCells.end() || *it != c) return geom.cells[c];
                    return refCell[it - refCells.begin()];
                };
                tbb::parallel_for(
                    std::size_t(0), need.size(),
                    [&](std::size_t j)
                    {
                        const label f = cFaces.list[need[j]];
                        const bool internal = f < mesh.nInternalFaces();
                        Point refCentre;
                        Vector refArea;
                        if (faceState[need[j]] == 2)
                        {
                            refCentre = geom.faceCentres[f];
                            refArea = geom.faceAreas[f];
                        }
                        else
                            faceCentreAndArea(reference, mesh.face(f), refCentre, refArea);
                        refFig[j] = faceFigures(mesh, reference, f, refCentre, refArea,
                                                refShape(mesh.owner[f]),
                                                internal ? &refShape(mesh.neighbour[f]) : nullptr);
                    });
            });
        newSlots.clear();
        newFig.clear();
        for (std::size_t j = 0; j < need.size(); ++j)
        {
            if (plainReference(refFig[j], cosBound, options.maxSkewness))
            {
                refState[need[j]] = 1;
                continue;
            }
            refState[need[j]] = 2;
            newSlots.push_back(need[j]);
            newFig.push_back(refFig[j]);
        }
        if (newSlots.empty()) return;
        // Merged into the kept ones, by candidate index.
        std::vector<label> slots;
        std::vector<FaceFigures> figs;
        std::size_t a = 0, b = 0;
        while (a < keptSlots.size() || b < newSlots.size())
        {
            if (b == newSlots.size() || (a < keptSlots.size() && keptSlots[a] < newSlots[b]))
                slots.push_back(keptSlots[a]), figs.push_back(keptFig[a++]);
            else
                slots.push_back(newSlots[b]), figs.push_back(newFig[b++]);
        }
        keptSlots.swap(slots);
        keptFig.swap(figs);
    };
    // Whether face f (candidate index i, its reference learnt if it is outside the bound now)
    // fails now; outside: whether it is outside the bound now.
    auto outside = [&](label f) {
        return failsBoundPlain(faceFigures(mesh, mesh.points, geom, f), cosBound,
                               options.maxSkewness);
    };
    auto fails = [&](std::size_t i, label f)
    {
        const FaceFigures now = faceFigures(mesh, mesh.points, geom, f);
        if (!failsBoundPlain(now, cosBound, options.maxSkewness)) return false;
        if (refState[i] == 1) return true;
        const std::size_t k =
            std::lower_bound(keptSlots.begin(), keptSlots.end(), static_cast<label>(i)) -
            keptSlots.begin();
        return failsBound(now, keptFig[k], cosBound, options.maxSkewness);
    };
    // Whether a candidate face fails, by candidate index.
    std::vector<char> bad(cFaces.list.size(), 0);
    std::vector<label> need;
    {
        std::vector<char> out(cFaces.list.size(), 0);
        tbb::parallel_for(std::size_t(0), cFaces.list.size(),
                          [&](std::size_t i) { out[i] = outside(cFaces.list[i]); });
        for (std::size_t i = 0; i < cFaces.list.size(); ++i)
            if (out[i]) need.push_back(static_cast<label>(i));
    }
    learnReference(need);
    tbb::parallel_for(std::size_t(0), need.size(),
                      [&](std::size_t j) { bad[need[j]] = fails(need[j], cFaces.list[need[j]]); });
    // Candidate indices, ascending (as the faces).
    std::vector<label> badSlots;
    for (label i : need)
    {
        if (bad[i]) badSlots.push_back(i);
    }
    res.nBadFacesBefore = static_cast<label>(badSlots.size());
    if (badSlots.empty()) return res;

    // The points blended back so far (ascending, blendPoints; blendSlot: their index into
    // fitted, refPos and alpha), their fitted position and alpha (1: fitted position, 0:
    // reference position); every other point is at its fitted position, alpha 1.
    std::vector<label> blendPoints, blendSlot;
    std::vector<Point> fitted, refPos;
    std::vector<double> alpha;
    auto blendIndex = [&](label p) -> label
    {
        const auto it = std::lower_bound(blendPoints.begin(), blendPoints.end(), p);
        return it != blendPoints.end() && *it == p ? blendSlot[it - blendPoints.begin()] : noLabel;
    };
    auto alphaOf = [&](label p)
    {
        const label k = blendIndex(p);
        return k == noLabel ? 1.0 : alpha[k];
    };
    std::vector<label> changed, dirtyCells, checkFaces, checkSlots, nextBad;
    std::vector<label> newPoints, mergedPoints, mergedSlot;
    for (int round = 0; round < options.maxRounds && !badSlots.empty(); ++round)
    {
        res.nRounds = round + 1;
        // Points of the cells on both sides of every failing face step back.
        changed.clear();
        for (label i : badSlots)
        {
            const label f = cFaces.list[i];
            const label cells[2] = {mesh.owner[f],
                                    f < mesh.nInternalFaces() ? mesh.neighbour[f] : noLabel};
            for (label c : cells)
            {
                if (c == noLabel) continue;
                for (label cfi : addr.cellFaces[c])
                {
                    for (label v : mesh.face(cfi)) changed.push_back(v);
                }
            }
        }
        sortUnique(changed);
        changed.erase(std::remove_if(changed.begin(), changed.end(),
                                     [&](label v) { return !(alphaOf(v) > 0.0); }),
                      changed.end());
        if (changed.empty()) break; // every failing face is back at its reference shape
        dirtyCells.clear();
        newPoints.clear();
        for (label v : changed)
        {
            label k = blendIndex(v);
            if (k == noLabel)
            {
                k = static_cast<label>(fitted.size());
                newPoints.push_back(v);
                fitted.push_back(mesh.points[v]);
                refPos.push_back(refOf(v));
                alpha.push_back(1.0);
            }
            alpha[k] = alpha[k] > 0.2 ? alpha[k] - 0.25 : 0.0;
            geom.recordStart(v, mesh.points[v]);
            mesh.points[v] = refPos[k] + alpha[k] * (fitted[k] - refPos[k]);
            for (label c : addr.pointCells[v]) dirtyCells.push_back(c);
        }
        // The new blended points (ascending, their slots from the end of fitted) merged in.
        if (!newPoints.empty())
        {
            const label first = static_cast<label>(fitted.size() - newPoints.size());
            mergedPoints.clear();
            mergedSlot.clear();
            std::size_t a = 0, b = 0;
            while (a < blendPoints.size() || b < newPoints.size())
            {
                if (b == newPoints.size() ||
                    (a < blendPoints.size() && blendPoints[a] < newPoints[b]))
                {
                    mergedPoints.push_back(blendPoints[a]);
                    mergedSlot.push_back(blendSlot[a++]);
                }
                else
                {
                    mergedPoints.push_back(newPoints[b]);
                    mergedSlot.push_back(first + static_cast<label>(b++));
                }
            }
            blendPoints.swap(mergedPoints);
            blendSlot.swap(mergedSlot);
        }
        sortUnique(dirtyCells);
        checkFaces.clear();
        for (label c : dirtyCells)
        {
            for (label f : addr.cellFaces[c]) checkFaces.push_back(f);
        }
        sortUnique(checkFaces);
        // Only candidate faces can fail: the others are their reference shape.
        checkSlots.clear();
        for (label f : checkFaces)
        {
            if (cFaces.contains(f)) checkSlots.push_back(cFaces.indexOf(f));
        }
        geom.update(mesh, addr, changed);
        // First which faces are outside the bound now (bad holds it for the time), then the
        // reference of those not learnt yet, then whether they fail.
        tbb::parallel_for(std::size_t(0), checkSlots.size(),
                          [&](std::size_t j)
                          {
                              const label i = checkSlots[j];
                              bad[i] = outside(cFaces.list[i]);
                          });
        need.clear();
        for (label i : checkSlots)
        {
            if (bad[i] && !refState[i]) need.push_back(i);
        }
        learnReference(need);
        tbb::parallel_for(std::size_t(0), checkSlots.size(),
                          [&](std::size_t j)
                          {
                              const label i = checkSlots[j];
                              if (bad[i]) bad[i] = fails(i, cFaces.list[i]);
                          });
        // Faces not checked keep their state: the failing ones are the old failing ones
        // and the checked ones that fail now.
        nextBad.clear();
        std::set_union(badSlots.begin(), badSlots.end(), checkSlots.begin(), checkSlots.end(),
                       std::back_inserter(nextBad));
        badSlots.clear();
        for (label i : nextBad)
        {
            if (bad[i]) badSlots.push_back(i);
        }
    }
    res.nBadFacesAfter = static_cast<label>(badSlots.size());

    // Report the points that gave up (part of) their fitted position.
    BoundBox box;
    label nLogged = 0;
    for (std::size_t b = 0; b < blendPoints.size(); ++b)
    {
        const label p = blendPoints[b];
        const label k = blendSlot[b];
        if (alpha[k] >= 1.0) continue;
        ++res.nBlendedPoints;
        if (!addr.isBoundaryPoint[p]) continue;
        ++res.nReleasedBoundaryPoints;
        box.add(fitted[k]);
        if (nLogged < 10)
        {
            ++nLogged;
            std::ostringstream os;
            os << "point " << p << " at (" << fitted[k].x() << ' ' << fitted[k].y() << ' '
               << fitted[k].z() << ") moved back " << 1.0 - alpha[k]
               << " of the way to its template position: a face of its cells was above the"
               << " quality bound (non-orthogonality " << options.maxNonOrtho << ", skewness "
               << options.maxSkewness << ") or had a negative pyramid";
            res.releaseLog.push_back(os.str());
        }
    }
    if (res.nReleasedBoundaryPoints > 0)
    {
        std::ostringstream os;
        os << res.nReleasedBoundaryPoints << " boundary points gave up the surface constraint "
           << "for quality, in the box (" << box.min.x() << ' ' << box.min.y() << ' ' << box.min.z()
           << ") (" << box.max.x() << ' ' << box.max.y() << ' ' << box.max.z() << ")";
        res.releaseLog.insert(res.releaseLog.begin(), os.str());
    }
    return res;
}
} // namespace

QualityGuardResult guardQuality(PolyMesh& mesh, const MeshAddressing& addr,
                                const std::vector<Point>& reference,
                                const QualityGuardOptions& options, FittingGeometry& geom)
{
    std::vector<label> moved;
    for (label p = 0; p < mesh.nPoints(); ++p)
    {
        if (mesh.points[p] != reference[p]) moved.push_back(p);
    }
    return guardMoved(
        mesh, addr, moved, [&](label p) -> const Point& { return reference[p]; },
        [&](const auto& fn) { fn(reference); }, options, geom);
}

QualityGuardResult guardQuality(PolyMesh& mesh, const MeshAddressing& addr, PointJournal& reference,
                                const QualityGuardOptions& options, FittingGeometry& geom)
{
    // The journal's moved points by point (for the look-up) and their start positions.
    std::vector<label> order(reference.points.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<label>(i);
    // No point is twice in the journal: one order whatever the sort (in parallel: a serial
    // sort of a step's whole boundary was a serial share of the projection).
    tbb::parallel_sort(order.begin(), order.end(),
                       [&](label a, label b) { return reference.points[a] < reference.points[b]; });
    std::vector<label> moved, movedEntry, sortedPoints(order.size());
    for (std::size_t i = 0; i < order.size(); ++i)
    {
        const label p = reference.points[order[i]];
        sortedPoints[i] = p;
        if (mesh.points[p] == reference.start[order[i]]) continue;
        moved.push_back(p);
        movedEntry.push_back(order[i]);
    }
    // A point not in the journal has not moved: its reference is where it is.
    auto refOf = [&](label p) -> Point
    {
        const auto it = std::lower_bound(sortedPoints.begin(), sortedPoints.end(), p);
        if (it == sortedPoints.end() || *it != p) return mesh.points[p];
        return reference.start[order[it - sortedPoints.begin()]];
    };
    // The reference figures are made on mesh.points with the moved points put back for the
    // time (the same numbers as from a full copy), then the fitted positions restored.
    auto withReference = [&](const auto& fn)
    {
        for (std::size_t i = 0; i < moved.size(); ++i)
            std::swap(mesh.points[moved[i]], reference.start[movedEntry[i]]);
        fn(mesh.points);
        for (std::size_t i = 0; i < moved.size(); ++i)
            std::swap(mesh.points[moved[i]], reference.start[movedEntry[i]]);
    };
    return guardMoved(mesh, addr, moved, refOf, withReference, options, geom);
}
} // namespace pm
