#include "fitting/WorstFaces.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

namespace pm
{
namespace
{
double faceCosine(const Vector& sf, const Point& co, const Point& cn)
{
    const Vector d = cn - co;
    return d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
}

// Internal faces whose non-orthogonality is above thresholdCos (ascending) and the worst
// cosine of all; in chunks (figures in parallel, collected in face order), with no array
// of the mesh's size.
void scanFaces(const PolyMesh& mesh, const FittingGeometry& geom, double thresholdCos,
               std::vector<label>* bad, double& worstCos)
{
    constexpr label chunk = label(1) << 16;
    const label nI = mesh.nInternalFaces();
    std::vector<double> cosines(std::min(chunk, nI));
    worstCos = 1.0;
    for (label f0 = 0; f0 < nI; f0 += chunk)
    {
        const label n = std::min(chunk, nI - f0);
        tbb::parallel_for(label(0), n,
                          [&](label j)
                          {
                              const label f = f0 + j;
                              cosines[j] =
                                  faceCosine(geom.faceAreas[f], geom.cells[mesh.owner[f]].centre,
                                             geom.cells[mesh.neighbour[f]].centre);
                          });
        for (label j = 0; j < n; ++j)
        {
            worstCos = std::min(worstCos, cosines[j]);
            if (bad && cosines[j] < thresholdCos) bad->push_back(f0 + j);
        }
    }
}

bool faceHasPoint(const PolyMesh& mesh, label f, label p)
{
    for (label v : mesh.face(f))
    {
        if (v == p) return true;
    }
    return false;
}

// The figures of the faces of the cells around one point, for a trial position of it.
struct Figures
{
    double worstCos = 1.0;
    double softMax = 0.0;           // soft maximum of the internal faces' angles (degrees)
    double sumOneMinusCos = 0.0;    // over the internal faces: the average's share
    double worstEdgeCos = 1.0;      // of the boundary edges, when they count
    std::vector<double> skewness;   // per face of the neighbourhood
    std::vector<double> tetQuality; // per cell
};

// The cells around point p and all their faces, and the arithmetic of a trial move.
class Neighbourhood
{
public:
    // skewFloor: the skewness is held only above it (faceSkewnessAbove), the bound a move
    // is judged against.
    Neighbourhood(const PolyMesh& mesh, const MeshAddressing& addr, const FittingGeometry& geom,
                  double softness, double edgeWeight, double skewFloor)
        : mesh_(mesh), addr_(addr), geom_(geom), softness_(softness), edgeWeight_(edgeWeight),
          skewFloor_(skewFloor)
    {
    }

    void set(label p)
    {
        p_ = p;
        const auto pc = addr_.pointCells[p];
        cells_.assign(pc.begin(), pc.end());
        faces_.clear();
        for (label c : cells_)
            for (label f : addr_.cellFaces[c]) faces_.push_back(f);
        std::sort(faces_.begin(), faces_.end());
        faces_.erase(std::unique(faces_.begin(), faces_.end()), faces_.end());
        hasPoint_.resize(faces_.size());
        centres_.resize(faces_.size());
        areas_.resize(faces_.size());
        // The faces without p keep their figures while p moves: taken once from geom.
        for (std::size_t i = 0; i < faces_.size(); ++i)
        {
            const label f = faces_[i];
            hasPoint_[i] = faceHasPoint(mesh_, f, p);
            if (hasPoint_[i]) continue;
            centres_[i] = geom_.faceCentre(f);
            areas_[i] = geom_.faceAreas[f];
        }
        // Per cell, its faces' slots in faces_; per face, its cells' slots in cells_.
        cellSlots_.clear();
        for (label c : cells_)
            for (label f : addr_.cellFaces[c]) cellSlots_.push_back(slotOf(faces_, f));
        ownerSlot_.resize(faces_.size());
        neighbourSlot_.resize(faces_.size());
        const label nI = mesh_.nInternalFaces();
        for (std::size_t i = 0; i < faces_.size(); ++i)
        {
            const label f = faces_[i];
            ownerSlot_[i] = slotOf(cells_, mesh_.owner[f]);
            neighbourSlot_[i] = f < nI ? slotOf(cells_, mesh_.neighbour[f]) : noLabel;
        }
        shapes_.resize(cells_.size());
        // The boundary edges whose figure p moves: every edge of its boundary faces (their
        // centres move), with the boundary faces on either side.
        edges_.clear();
        if (edgeWeight_ > 0.0 && addr_.isBoundaryPoint[p])
        {
            const auto bFaces = addr_.pointBoundaryFaces[p];
            for (label f : bFaces)
            {
                const auto fv = mesh_.face(f);
                for (std::size_t j = 0; j < fv.size(); ++j)
                {
                    const label a = fv[j], b = fv[(j + 1) % fv.size()];
                    label other = noLabel;
                    for (label g : addr_.pointBoundaryFaces[a])
                    {
                        if (g != f && faceHasPoint(mesh_, g, b)) other = g;
                    }
                    // Each edge once: from its lower face, unless that face is not p's.
                    if (other == noLabel) continue;
                    if (other < f && std::binary_search(bFaces.begin(), bFaces.end(), other))
                        continue;
                    edges_.push_back({a, b, f, other});
                }
            }
        }
        double volume = 0.0;
        for (label c : cells_) volume += std::abs(geom_.cells[c].volume);
        size_ = std::cbrt(volume / std::max<std::size_t>(cells_.size(), 1));
    }

    double size() const { return size_; }

    // Figures with p at x; mesh.points is only read (other trials read it meanwhile).
    // withSkewness false (a probe for the gradient): no skewness nor tet quality; withSoftMax
    // false: no soft maximum.
    void evaluate(const Point& x, Figures& out, bool withSkewness, bool withSoftMax = true)
    {
        const PointsWithOneAt at{mesh_.points, p_, x};
        // The faces with p, then the cells from them: the numbers of cellShape, each face
        // computed once.
        for (std::size_t i = 0; i < faces_.size(); ++i)
        {
            if (hasPoint_[i]) faceCentreAndArea(at, mesh_.face(faces_[i]), centres_[i], areas_[i]);
        }
        for (std::size_t i = 0, k = 0; i < cells_.size(); ++i)
        {
            shapes_[i] = cellShapeFromSlots(mesh_, addr_, at, cells_[i], cellSlots_.data() + k,
                                            centres_.data(), areas_.data(), withSkewness);
            k += addr_.cellFaces[cells_[i]].size();
        }
        out.worstCos = 1.0;
        out.skewness.resize(faces_.size());
        out.tetQuality.resize(cells_.size());
        for (std::size_t i = 0; i < cells_.size(); ++i) out.tetQuality[i] = shapes_[i].tetQuality;
        // Angles first, then their soft maximum relative to the worst (no overflow).
        angles_.clear();
        out.sumOneMinusCos = 0.0;
        const label nI = mesh_.nInternalFaces();
        for (std::size_t i = 0; i < faces_.size(); ++i)
        {
            const label f = faces_[i];
            const Point& cf = centres_[i];
            const Vector& sf = areas_[i];
            const Point& co = centreAt(ownerSlot_[i], mesh_.owner[f]);
            if (f < nI)
            {
                const Point& cn = centreAt(neighbourSlot_[i], mesh_.neighbour[f]);
                const double cosine = faceCosine(sf, co, cn);
                out.worstCos = std::min(out.worstCos, cosine);
                out.sumOneMinusCos += 1.0 - cosine;
                if (withSoftMax)
                    angles_.push_back(std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / pi);
                out.skewness[i] = withSkewness
                                      ? faceSkewnessAbove(mesh_, at, f, cf, sf, co, &cn, skewFloor_)
                                      : 0.0;
            }
            else
            {
                out.skewness[i] =
                    withSkewness ? faceSkewnessAbove(mesh_, at, f, cf, sf, co, nullptr, skewFloor_)
                                 : 0.0;
            }
        }
        // A boundary edge stands for the side faces of the prism layers to come: the line
        // joining its two faces' centres against its normal in the surface.
        out.worstEdgeCos = 1.0;
        for (const Edge& e : edges_)
        {
            Point ca, cb;
            Vector sa, sb;
            face(e.faceA, ca, sa);
            face(e.faceB, cb, sb);
            Vector n = sa + sb;
            const double magN = n.norm();
            if (magN < VSMALL) continue;
            n /= magN;
            Vector d = cb - ca;
            d -= d.dot(n) * n;
            const Vector side = (at(e.b) - at(e.a)).cross(n);
            const double magD = d.norm(), magSide = side.norm();
            if (magD < VSMALL || magSide < VSMALL) continue;
            const double cosine = std::abs(d.dot(side)) / (magD * magSide);
            out.worstEdgeCos = std::min(out.worstEdgeCos, cosine);
            out.sumOneMinusCos += edgeWeight_ * (1.0 - cosine);
        }
        if (!withSoftMax)
        {
            out.softMax = 0.0;
            return;
        }
        double worst = 0.0;
        for (double a : angles_) worst = std::max(worst, a);
        double sum = 0.0;
        for (double a : angles_) sum += std::exp((a - worst) / softness_);
        out.softMax = worst + softness_ * std::log(std::max(sum, 1.0));
    }

private:
    struct Edge
    {
        label a, b, faceA, faceB;
    };

    // Centre and area of face f at the trial position.
    void face(label f, Point& cf, Vector& sf) const
    {
        const auto it = std::lower_bound(faces_.begin(), faces_.end(), f);
        if (it != faces_.end() && *it == f)
        {
            cf = centres_[it - faces_.begin()];
            sf = areas_[it - faces_.begin()];
            return;
        }
        cf = geom_.faceCentre(f);
        sf = geom_.faceAreas[f];
    }

    template <class List> static label slotOf(const List& sorted, label x)
    {
        const auto it = std::lower_bound(sorted.begin(), sorted.end(), x);
        return it != sorted.end() && *it == x ? static_cast<label>(it - sorted.begin()) : noLabel;
    }

    const Point& centreAt(label slot, label c) const
    {
        return slot != noLabel ? shapes_[slot].centre : geom_.cells[c].centre;
    }

    const PolyMesh& mesh_;
    const MeshAddressing& addr_;
    const FittingGeometry& geom_;
    double softness_;
    double edgeWeight_;
    double skewFloor_;
    label p_ = noLabel;
    double size_ = 0.0;
    std::vector<label> cells_, faces_;
    std::vector<label> cellSlots_, ownerSlot_, neighbourSlot_;
    std::vector<char> hasPoint_;
    std::vector<CellFigures> shapes_;
    std::vector<double> angles_;
    std::vector<Point> centres_;
    std::vector<Vector> areas_;
    std::vector<Edge> edges_;
};
} // namespace

WorstFacesResult lowerWorstFaces(PolyMesh& mesh, const MeshAddressing& addr,
                                 const std::vector<char>& fixed, const WorstFacesOptions& options,
                                 const NearestSurface* surface, FittingGeometry& geom)
{
    WorstFacesResult res;
    const double thresholdCos = std::cos(options.threshold * pi / 180.0);
    // Not above the threshold: the average's moves would undo the maximum's.
    const double allowedCos =
        std::cos(std::min(options.allowedWorstAngle, options.threshold) * pi / 180.0);
    const double allowedEdgeCos = std::cos(options.allowedEdgeAngle * pi / 180.0);
    std::vector<label> bad;
    double worstCos = 1.0;
    scanFaces(mesh, geom, thresholdCos, &bad, worstCos);
    res.nBadFacesBefore = static_cast<label>(bad.size());
    res.worstBefore = std::acos(std::clamp(worstCos, -1.0, 1.0)) * 180.0 / pi;
    res.worstAfter = res.worstBefore;
    if (bad.empty()) return res;
    const bool slide = options.slideBoundary && surface != nullptr;
    // Against the mean normal: half the angle between two faces.
    const double featureCos = std::cos(0.5 * options.featureAngle * pi / 180.0);

    // The points of the given cells that may move, ascending, and for boundary points the
    // patch they slide on: only where they lie on the surface away from feature edges.
    std::vector<label> patchOf;
    auto freePoints = [&](const std::vector<label>& cells)
    {
        std::vector<label> points;
        for (label c : cells)
        {
            for (label fc : addr.cellFaces[c])
                for (label v : mesh.face(fc)) points.push_back(v);
        }
        std::sort(points.begin(), points.end());
        points.erase(std::unique(points.begin(), points.end()), points.end());
        // Each point's verdict in parallel (the nearest-surface queries), kept in order.
        constexpr label skip = -2; // noLabel (-1) stands for an interior point
        auto verdict = [&](label p) -> label
        {
            if (!fixed.empty() && fixed[p]) return skip;
            if (addr.isBoundaryPoint[p])
            {
                if (!slide) return skip;
                const NearestHit hit = surface->nearest(mesh.points[p]);
                double len = 0.0;
                label n = 0;
                for (label q : addr.boundaryPointPoints[p])
                {
                    len += (mesh.points[q] - mesh.points[p]).norm();
                    ++n;
                }
                if (!hit.hit() || n == 0) return skip;
                const double tol = 1e-6 * len / n;
                if (hit.distanceSqr > tol * tol) return skip;
                // Nor next to a point off the surface: a move would change the local size
                // its distance is measured against (asmo: one more point above the fidelity
                // tolerance without this).
                bool nextToOff = false;
                for (label q : addr.boundaryPointPoints[p])
                    nextToOff =
                        nextToOff || surface->nearest(mesh.points[q]).distanceSqr > tol * tol;
                if (nextToOff) return skip;
                Vector mean = Vector::Zero();
                for (label f : addr.pointBoundaryFaces[p])
                    mean += geom.faceAreas[f] / (geom.faceAreas[f].norm() + VSMALL);
                mean /= mean.norm() + VSMALL;
                bool smooth = true;
                for (label f : addr.pointBoundaryFaces[p])
                    smooth = smooth &&
                             geom.faceAreas[f].dot(mean) >= featureCos * geom.faceAreas[f].norm();
                if (!smooth) return skip;
                return hit.patch;
            }
            return noLabel;
        };
        std::vector<label> patchAt(points.size());
        tbb::parallel_for(std::size_t(0), points.size(),
                          [&](std::size_t i) { patchAt[i] = verdict(points[i]); });
        std::vector<label> kept;
        patchOf.clear();
        for (std::size_t i = 0; i < points.size(); ++i)
        {
            if (patchAt[i] == skip) continue;
            kept.push_back(points[i]);
            patchOf.push_back(patchAt[i]);
        }
        return kept;
    };

    std::vector<label> badCells;
    for (label f : bad)
    {
        badCells.push_back(mesh.owner[f]);
        badCells.push_back(mesh.neighbour[f]);
    }
    std::vector<label> points = freePoints(badCells);
    res.nPoints = static_cast<label>(points.size());

    // The neighbourhood of the point that moves and its figures.
    struct Worker
    {
        Neighbourhood nb;
        Figures now, trial, probe;
    };
    const double edgeWeight = slide ? options.boundaryEdgeWeight : 0.0;
    // One per thread: the trials of several points run at once (see descend).
    tbb::enumerable_thread_specific<Worker> workers(
        [&]
        {
            return Worker{
                Neighbourhood(mesh, addr, geom, options.softness, edgeWeight, options.maxSkewness),
                {},
                {},
                {}};
        });
    std::vector<char> movedHere(points.size(), 0);

    // Gauss-Seidel descent over points in ascending order: lowerMax moves down the soft
    // maximum and keeps a move that lowers the worst face; otherwise down the sum of
    // 1 - cos (the average), keeping a move that raises the sum of cosines without the
    // worst face passing max(its angle, allowedWorstAngle). run takes point pts[ip] through
    // its steps with the figures of its own neighbourhood only (no other figure changes
    // while it moves; the mesh keeps its position until it is done) and returns the
    // accepted moves; its last place in to.
    auto run = [&](Worker& w, const std::vector<label>& pts, std::size_t ip, bool lowerMax,
                   Point& to) -> label
    {
        Neighbourhood& nb = w.nb;
        Figures& now = w.now;
        Figures& trial = w.trial;
        Figures& probe = w.probe;
        const label p = pts[ip];
        to = mesh.points[p];
        nb.set(p);
        // Whether the worst face around p is above the threshold needs no skewness, tet
        // quality nor soft maximum (the same worst cosine as the full figures).
        if (lowerMax)
        {
            nb.evaluate(to, now, false, false);
            if (now.worstCos >= thresholdCos) return 0;
        }
        nb.evaluate(to, now, true, lowerMax);
        const double h = nb.size();
        const double eps = 1e-4 * h;
        double stepLength = options.initialStep * h;
        Vector normal = Vector::Zero();
        if (addr.isBoundaryPoint[p])
        {
            for (label f : addr.pointBoundaryFaces[p]) normal += geom.faceAreas[f];
            const double mag = normal.norm();
            if (mag < VSMALL) return 0;
            normal /= mag;
        }
        auto objective = [&](const Figures& fig)
        { return lowerMax ? fig.softMax : fig.sumOneMinusCos; };
        label nAccepted = 0;
        for (int step = 0; step < options.nSteps; ++step)
        {
            const Point x0 = to;
            Vector grad;
            for (int d = 0; d < 3; ++d)
            {
                Point x = x0;
                x[d] += eps;
                nb.evaluate(x, probe, false, lowerMax);
                grad[d] = (objective(probe) - objective(now)) / eps;
            }
            if (addr.isBoundaryPoint[p]) grad -= grad.dot(normal) * normal;
            const double gMag = grad.norm();
            if (!(gMag > VSMALL)) break;
            const Vector dir = -grad / gMag;
            bool accepted = false;
            for (int halving = 0; halving < 5 && !accepted; ++halving, stepLength *= 0.5)
            {
                Point x = x0 + stepLength * dir;
                if (addr.isBoundaryPoint[p])
                {
                    const NearestHit hit = surface->nearest(x);
                    if (!hit.hit() || hit.patch != patchOf[ip]) continue;
                    x = hit.point;
                }
                // The tests on the angles first, from figures without the skewness and the
                // tet quality (the same angles as the full figures): most trials fail them
                // (every descent ends with a step all of whose halvings do).
                nb.evaluate(x, trial, false, false);
                if (lowerMax)
                {
                    if (!(trial.worstCos > now.worstCos + 1e-9)) continue;
                    // The faces around may pay for the worst's gain, within a budget.
                    if (trial.sumOneMinusCos >
                        now.sumOneMinusCos + options.sumBudget * (trial.worstCos - now.worstCos))
                        continue;
                }
                else
                {
                    if (!(trial.sumOneMinusCos < now.sumOneMinusCos - 1e-12)) continue;
                    if (trial.worstCos < std::min(now.worstCos, allowedCos)) continue;
                }
                // The layers' side faces: no edge past max(its angle, allowed).
                if (trial.worstEdgeCos < std::min(now.worstEdgeCos, allowedEdgeCos)) continue;
                nb.evaluate(x, trial, true, lowerMax);
                bool ok = true;
                for (std::size_t i = 0; ok && i < trial.skewness.size(); ++i)
                    ok =
                        trial.skewness[i] <= std::max(options.maxSkewness, now.skewness[i]) + 1e-12;
                for (std::size_t i = 0; ok && i < trial.tetQuality.size(); ++i)
                    ok = trial.tetQuality[i] >= std::min(options.minTetQuality, now.tetQuality[i]);
                if (!ok) continue;
                to = x;
                std::swap(now, trial);
                accepted = true;
                ++nAccepted;
            }
            if (!accepted) break;
            stepLength *= 4.0; // undo the last halving, and try a longer step next
            if (lowerMax && now.worstCos >= thresholdCos) break;
        }
        return nAccepted;
    };
    // The cells whose figures run reads for point p (reads) and those a move of p changes
    // (writes: its cells). run reads the points and faces of p's cells, the cells across their
    // faces and, with edges counted, the boundary faces by p's boundary faces (taken by their
    // owners, which hold their points); a move of q changes q's faces and cells, all of them
    // in q's cells, so a move of q can change what run reads for p only if q's cells meet p's
    // reads.
    const label nI = mesh.nInternalFaces();
    auto forReads = [&](label p, const auto& fn)
    {
        for (label c : addr.pointCells[p])
        {
            fn(c);
            for (label f : addr.cellFaces[c])
            {
                if (f < nI) fn(mesh.owner[f] == c ? mesh.neighbour[f] : mesh.owner[f]);
            }
        }
        if (edgeWeight > 0.0 && addr.isBoundaryPoint[p])
        {
            for (label f : addr.pointBoundaryFaces[p])
                for (label a : mesh.face(f))
                    for (label g : addr.pointBoundaryFaces[a]) fn(mesh.owner[g]);
        }
    };
    // Gauss-Seidel in ascending order, run level by level: a point's level is one more than
    // the highest of the earlier points it conflicts with (one whose move can change what it
    // reads, or which reads what it can move), so the points of a level conflict with none
    // of the others and run at once, each after every earlier point that can touch its reads
    // has moved and before any later one has: it sees the state the one-at-a-time sweep would
    // give it, and the moves are those of that sweep whatever the thread count. The levels
    // depend on the connectivity only: found once per list of points.
    struct Outcome
    {
        label n = 0;
        Point to;
    };
    std::vector<Outcome> outcomes;
    std::vector<label> levelMoved;
    std::vector<label> byLevel, levelStart;
    auto findLevels = [&](const std::vector<label>& pts)
    {
        // Per point, the cells it reads (each once), found in parallel: the serial pass below
        // then only takes maxima (the reads collected, sorted and searched in one thread were
        // most of this function's time).
        const std::size_t nPts = pts.size();
        std::vector<label> readStart(nPts + 1, 0), nReads(nPts);
        tbb::parallel_for(std::size_t(0), nPts,
                          [&](std::size_t ip)
                          {
                              label n = 0;
                              forReads(pts[ip], [&](label) { ++n; });
                              readStart[ip + 1] = n;
                          });
        for (std::size_t ip = 0; ip < nPts; ++ip) readStart[ip + 1] += readStart[ip];
        std::vector<label> reads(readStart.back());
        tbb::parallel_for(std::size_t(0), nPts,
                          [&](std::size_t ip)
                          {
                              label* first = reads.data() + readStart[ip];
                              label* last = first;
                              forReads(pts[ip], [&](label c) { *last++ = c; });
                              std::sort(first, last);
                              nReads[ip] = static_cast<label>(std::unique(first, last) - first);
                          });
        // The cells the points read, ascending; per cell the highest level of the points so
        // far that read it and that move it (no array of the mesh's size).
        std::vector<label> cells;
        for (std::size_t ip = 0; ip < nPts; ++ip)
            cells.insert(cells.end(), reads.begin() + readStart[ip],
                         reads.begin() + readStart[ip] + nReads[ip]);
        tbb::parallel_sort(cells.begin(), cells.end());
        cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
        auto slot = [&](label c)
        { return std::lower_bound(cells.begin(), cells.end(), c) - cells.begin(); };
        tbb::parallel_for(std::size_t(0), nPts,
                          [&](std::size_t ip)
                          {
                              for (label k = readStart[ip]; k < readStart[ip] + nReads[ip]; ++k)
                                  reads[k] = static_cast<label>(slot(reads[k]));
                          });
        std::vector<label> readLevel(cells.size(), 0), writeLevel(cells.size(), 0);
        std::vector<label> level(nPts);
        label nLevels = 0;
        for (std::size_t ip = 0; ip < nPts; ++ip)
        {
            const label p = pts[ip];
            const label* r0 = reads.data() + readStart[ip];
            const label* r1 = r0 + nReads[ip];
            label l = 0;
            for (const label* r = r0; r != r1; ++r) l = std::max(l, writeLevel[*r]);
            for (label c : addr.pointCells[p]) l = std::max(l, readLevel[slot(c)]);
            level[ip] = options.oneAtATime ? static_cast<label>(ip) + 1 : ++l;
            l = level[ip];
            nLevels = std::max(nLevels, l);
            for (const label* r = r0; r != r1; ++r) readLevel[*r] = std::max(readLevel[*r], l);
            for (label c : addr.pointCells[p]) writeLevel[slot(c)] = l;
        }
        // The points by level, ascending within each.
        levelStart.assign(nLevels + 2, 0);
        for (label l : level) ++levelStart[l + 1];
        for (label l = 1; l <= nLevels + 1; ++l) levelStart[l] += levelStart[l - 1];
        byLevel.resize(pts.size());
        std::vector<label> fill(levelStart.begin(), levelStart.end() - 1);
        for (std::size_t ip = 0; ip < pts.size(); ++ip)
            byLevel[fill[level[ip]]++] = static_cast<label>(ip);
    };
    auto descend =
        [&](const std::vector<label>& pts, bool lowerMax, int nSweeps, std::vector<char>* moved)
    {
        label nAccepted = 0;
        findLevels(pts);
        const label nLevels = static_cast<label>(levelStart.size()) - 2;
        for (int sweep = 0; sweep < nSweeps; ++sweep)
        {
            label nMovedSweep = 0;
            for (label l = 1; l <= nLevels; ++l)
            {
                const label first = levelStart[l], n = levelStart[l + 1] - first;
                outcomes.resize(n);
                tbb::parallel_for(label(0), n,
                                  [&](label i)
                                  {
                                      Outcome& o = outcomes[i];
                                      o.n = run(workers.local(), pts, byLevel[first + i], lowerMax,
                                                o.to);
                                  });
                levelMoved.clear();
                for (label i = 0; i < n; ++i)
                {
                    if (outcomes[i].n == 0) continue;
                    const label ip = byLevel[first + i];
                    const label p = pts[ip];
                    nAccepted += outcomes[i].n;
                    nMovedSweep += outcomes[i].n;
                    if (moved) (*moved)[ip] = 1;
                    geom.recordStart(p, mesh.points[p]);
                    mesh.points[p] = outcomes[i].to;
                    levelMoved.push_back(p);
                }
                // The figures are those of the positions alone: one update for the level's
                // moves (one per move was a serial share of the step).
                geom.update(mesh, addr, levelMoved);
            }
            if (nMovedSweep == 0) break;
        }
        return nAccepted;
    };
    res.nMoved = descend(points, true, options.nSweeps, &movedHere);

    // The moves raised the faces around the worst: the points of the moved points' cells
    // then lower the average without the worst face around them getting worse.
    if (options.nAverageSweeps > 0)
    {
        std::vector<label> cells;
        for (std::size_t i = 0; i < points.size(); ++i)
        {
            if (!movedHere[i]) continue;
            for (label c : addr.pointCells[points[i]]) cells.push_back(c);
        }
        const std::vector<label> around = freePoints(cells);
        res.nAveragePoints = static_cast<label>(around.size());
        res.nAverageMoved = descend(around, false, options.nAverageSweeps, nullptr);
    }

    std::vector<label> after;
    scanFaces(mesh, geom, thresholdCos, &after, worstCos);
    res.nBadFacesAfter = static_cast<label>(after.size());
    res.worstAfter = std::acos(std::clamp(worstCos, -1.0, 1.0)) * 180.0 / pi;
    return res;
}
} // namespace pm
