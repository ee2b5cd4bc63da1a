#include "fitting/Untangler.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <tbb/parallel_for.h>

#include "core/Log.hpp"
#include "fitting/CellGeometry.hpp"

namespace pm
{
namespace
{
// Quality of the neighbourhood of one point: fewer inverted cells first, then the
// larger smallest tet volume (relative to the point's local size cubed).
struct LocalScore
{
    label nInverted = 0;
    double minTet = GREAT;
    bool betterThan(const LocalScore& o) const
    {
        if (nInverted != o.nInverted) return nInverted < o.nInverted;
        return minTet > o.minTet * (1.0 + 1e-9) + 1e-300;
    }
};

LocalScore score(const PolyMesh& mesh, const MeshAddressing& addr, label p, double refVolume,
                 double cap)
{
    LocalScore s;
    for (label c : addr.pointCells[p])
    {
        const CellFigures cs = cellShape(mesh, addr, mesh.points, c);
        if (cs.minTetVolume <= 0.0) ++s.nInverted;
        s.minTet = std::min(s.minTet, std::min(cs.minTetVolume / refVolume, cap));
    }
    return s;
}

double localSize(const PolyMesh& mesh, const MeshAddressing& addr, label p)
{
    const auto nb = addr.pointPoints[p];
    double s = 0.0;
    for (label q : nb) s += (mesh.points[q] - mesh.points[p]).norm();
    return nb.empty() ? 1.0 : s / static_cast<double>(nb.size());
}

// Pattern search around the current position of p; writes the best position found.
void optimisePoint(PolyMesh& mesh, const MeshAddressing& addr, label p)
{
    const double h0 = localSize(mesh, addr, p);
    const double ref = h0 * h0 * h0;
    const double cap = 0.02; // beyond this min tet volume / h^3 the point is good enough
    Point best = mesh.points[p];
    LocalScore bestScore = score(mesh, addr, p, ref, cap);
    if (bestScore.nInverted == 0 && bestScore.minTet >= cap) return;
    // Direction to the mean of the cell centres first: the centroidal position is a
    // good guess for a tangled point.
    Point centroid = Point::Zero();
    for (label c : addr.pointCells[p]) centroid += cellShape(mesh, addr, mesh.points, c).centre;
    centroid /= static_cast<double>(std::max<std::size_t>(addr.pointCells[p].size(), 1));
    Vector toCentroid = centroid - best;
    const double dc = toCentroid.norm();
    if (dc > VSMALL) toCentroid /= dc;
    const Vector dirs[7] = {toCentroid,       Vector::UnitX(), -Vector::UnitX(), Vector::UnitY(),
                            -Vector::UnitY(), Vector::UnitZ(), -Vector::UnitZ()};
    double h = 0.25 * h0;
    for (int iter = 0; iter < 24 && h > 1e-2 * h0; ++iter)
    {
        Point cand = best;
        LocalScore candScore = bestScore;
        for (const Vector& d : dirs)
        {
            if (d.squaredNorm() < 0.5) continue;
            mesh.points[p] = best + h * d;
            const LocalScore s = score(mesh, addr, p, ref, cap);
            if (s.betterThan(candScore))
            {
                candScore = s;
                cand = mesh.points[p];
            }
        }
        if (cand != best)
        {
            best = cand;
            bestScore = candScore;
            if (bestScore.nInverted == 0 && bestScore.minTet >= cap) break;
        }
        else
        {
            h *= 0.5;
        }
    }
    mesh.points[p] = best;
}

// Greedy colouring in ascending point order: no two points of a colour share a cell.
std::vector<std::vector<label>> colourPoints(const PolyMesh& mesh, const MeshAddressing& addr,
                                             const std::vector<label>& points)
{
    std::vector<int> colour(mesh.nPoints(), -1);
    std::vector<std::vector<label>> colours;
    std::vector<char> used;
    for (label p : points)
    {
        used.assign(colours.size() + 1, 0);
        for (label c : addr.pointCells[p])
        {
            for (label f : addr.cellFaces[c])
            {
                for (label q : mesh.face(f))
                {
                    if (colour[q] >= 0) used[colour[q]] = 1;
                }
            }
        }
        int k = 0;
        while (used[k]) ++k;
        colour[p] = k;
        if (k == static_cast<int>(colours.size())) colours.emplace_back();
        colours[k].push_back(p);
    }
    return colours;
}

// Free points of the given cells, grown by nRings rings of edge neighbours.
std::vector<label> regionPoints(const PolyMesh& mesh, const MeshAddressing& addr,
                                const std::vector<label>& cells, int nRings,
                                const std::vector<char>& movable)
{
    std::vector<char> in(mesh.nPoints(), 0);
    std::vector<label> front;
    for (label c : cells)
    {
        for (label f : addr.cellFaces[c])
        {
            for (label v : mesh.face(f))
            {
                if (!in[v])
                {
                    in[v] = 1;
                    front.push_back(v);
                }
            }
        }
    }
    for (int r = 0; r < nRings; ++r)
    {
        std::vector<label> next;
        for (label v : front)
        {
            for (label q : addr.pointPoints[v])
            {
                if (!in[q])
                {
                    in[q] = 1;
                    next.push_back(q);
                }
            }
        }
        front.swap(next);
    }
    std::vector<label> out;
    for (label p = 0; p < mesh.nPoints(); ++p)
    {
        if (in[p] && movable[p]) out.push_back(p);
    }
    return out;
}

// One Gauss-Seidel pass over the colours; returns the largest move relative to the
// local size (a deterministic maximum, merged sequentially).
double sweep(PolyMesh& mesh, const MeshAddressing& addr,
             const std::vector<std::vector<label>>& colours)
{
    double maxMove = 0.0;
    std::vector<double> moved;
    for (const auto& pts : colours)
    {
        moved.assign(pts.size(), 0.0);
        tbb::parallel_for(std::size_t(0), pts.size(),
                          [&](std::size_t i)
                          {
                              const Point before = mesh.points[pts[i]];
                              optimisePoint(mesh, addr, pts[i]);
                              moved[i] = (mesh.points[pts[i]] - before).norm() /
                                         localSize(mesh, addr, pts[i]);
                          });
        for (double m : moved) maxMove = std::max(maxMove, m);
    }
    return maxMove;
}
} // namespace

UntanglerResult untangle(PolyMesh& mesh, const MeshAddressing& addr, const std::vector<char>& fixed,
                         const UntanglerOptions& options)
{
    FittingGeometry geom(mesh, addr);
    return untangle(mesh, addr, fixed, options, geom);
}

UntanglerResult untangle(PolyMesh& mesh, const MeshAddressing& addr, const std::vector<char>& fixed,
                         const UntanglerOptions& options, FittingGeometry& geom)
{
    UntanglerResult res;
    const label nP = mesh.nPoints();
    std::vector<label> bad = badCells(geom, options.targetTetQuality);
    res.nBadBefore = static_cast<label>(bad.size());
    if (bad.empty()) return res;
    // Only the points of a phase's region move: the positions before untangling and those
    // geom was computed for are kept for them, not for every point (two copies of every
    // point were hundreds of MB on a large mesh).
    PointJournal start(nP);
    std::vector<label> region;
    std::vector<Point> synced; // per region point
    std::vector<label> movedSinceSync;
    auto syncGeometry = [&]()
    {
        movedSinceSync.clear();
        for (std::size_t i = 0; i < region.size(); ++i)
        {
            const label p = region[i];
            if (mesh.points[p] != synced[i])
            {
                geom.recordStart(p, synced[i]);
                movedSinceSync.push_back(p);
                synced[i] = mesh.points[p];
            }
        }
        geom.update(mesh, addr, movedSinceSync);
    };

    std::vector<char> movable(nP, 0);
    for (label p = 0; p < nP; ++p)
        movable[p] = !addr.isBoundaryPoint[p] && (fixed.empty() || !fixed[p]);

    for (int phase = 0; phase < 2 && !bad.empty(); ++phase)
    {
        if (phase == 1)
        {
            if (!options.releaseBoundary) break;
            // Give up the surface constraint for boundary points of the cells that are
            // still inverted.
            std::vector<label> inverted;
            for (label c : bad)
            {
                if (cellShape(mesh, addr, mesh.points, c).minTetVolume <= 0.0)
                    inverted.push_back(c);
            }
            for (label c : inverted)
            {
                for (label f : addr.cellFaces[c])
                {
                    for (label v : mesh.face(f))
                    {
                        if (movable[v] || !addr.isBoundaryPoint[v] || (!fixed.empty() && fixed[v]))
                            continue;
                        movable[v] = 1;
                        ++res.nReleasedBoundaryPoints;
                        std::ostringstream os;
                        os << "point " << v << " at (" << mesh.points[v].x() << ' '
                           << mesh.points[v].y() << ' ' << mesh.points[v].z()
                           << ") released from the surface: cell " << c
                           << " stays inverted after moving its interior points";
                        res.releaseLog.push_back(os.str());
                    }
                }
            }
            if (inverted.empty()) break;
            bad = inverted;
        }
        region = regionPoints(mesh, addr, bad, options.nRings, movable);
        synced.resize(region.size());
        for (std::size_t i = 0; i < region.size(); ++i)
        {
            synced[i] = mesh.points[region[i]];
            start.record(region[i], synced[i]);
        }
        const auto colours = colourPoints(mesh, addr, region);
        for (int s = 0; s < options.nSweeps; ++s)
        {
            const double maxMove = sweep(mesh, addr, colours);
            bool anyBad = false;
            bool anyInverted = false;
            for (label c : bad)
            {
                const CellFigures cs = cellShape(mesh, addr, mesh.points, c);
                anyBad = anyBad || cs.tetQuality < options.targetTetQuality;
                anyInverted = anyInverted || cs.minTetVolume <= 0.0;
            }
            if (!anyBad || maxMove < 1e-3 || (!anyInverted && maxMove < 2e-2)) break;
        }
        syncGeometry();
        bad = badCells(geom, options.targetTetQuality);
    }
    res.nBadAfter = static_cast<label>(bad.size());
    for (label c : bad)
        res.nInvertedAfter += cellShape(mesh, addr, mesh.points, c).minTetVolume <= 0.0;
    for (std::size_t i = 0; i < start.points.size(); ++i)
        res.nMovedPoints += mesh.points[start.points[i]] != start.start[i];
    return res;
}
} // namespace pm
