#include "layers/OrthogonalityPolish.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/Log.hpp"
#include "fitting/CellGeometry.hpp"
#include "quality/MeshGeometry.hpp"

namespace pm
{
namespace
{
double cosineOf(const Vector& a, const Vector& d)
{
    return a.dot(d) / (a.norm() * d.norm() + VSMALL);
}

// The mesh's geometry as the polish keeps it up to date.
struct Geometry
{
    std::vector<Point> fc, cc;
    std::vector<Vector> fa;
    std::vector<scalar> cv;
};

// One point's neighbourhood: the faces holding it (lFaces, their geometry with the point at
// a trial position), its cells (lCells: centres, volumes) and every face of those cells
// (uFaces: the figures at the start position, to compare with).
struct Neighbourhood
{
    struct CellFace
    {
        label face, slot; // slot in lFaces, or -1
        bool owned;
    };
    struct FaceSlots
    {
        label own, nei, slot; // slots in lCells (or -1) and in lFaces (or -1)
    };
    std::vector<label> lFaces, lCells, uFaces, cellFaceStart;
    std::vector<CellFace> cellFaces;
    std::vector<FaceSlots> uSlots;
    std::vector<Point> lfc, lcc;
    std::vector<Vector> lfa;
    std::vector<scalar> lcv;
    std::vector<double> cos0, skew0;

    // The point's faces given, the rest follows.
    void build(const PolyMesh& mesh, const CellFaceAddressing& cells)
    {
        const label nI = mesh.nInternalFaces();
        std::sort(lFaces.begin(), lFaces.end());
        lCells.clear();
        for (label f : lFaces)
        {
            lCells.push_back(mesh.owner[f]);
            if (f < nI) lCells.push_back(mesh.neighbour[f]);
        }
        std::sort(lCells.begin(), lCells.end());
        lCells.erase(std::unique(lCells.begin(), lCells.end()), lCells.end());
        uFaces.clear();
        for (label c : lCells) uFaces.insert(uFaces.end(), cells.begin(c), cells.end(c));
        std::sort(uFaces.begin(), uFaces.end());
        uFaces.erase(std::unique(uFaces.begin(), uFaces.end()), uFaces.end());
        auto slotOf = [](const std::vector<label>& list, label x)
        {
            const auto it = std::lower_bound(list.begin(), list.end(), x);
            return it != list.end() && *it == x ? static_cast<label>(it - list.begin()) : -1;
        };
        cellFaceStart.assign(1, 0);
        cellFaces.clear();
        for (label c : lCells)
        {
            for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                cellFaces.push_back({*fp, slotOf(lFaces, *fp), cells.owns(c, fp)});
            cellFaceStart.push_back(static_cast<label>(cellFaces.size()));
        }
        uSlots.resize(uFaces.size());
        for (std::size_t k = 0; k < uFaces.size(); ++k)
        {
            const label f = uFaces[k];
            uSlots[k] = {slotOf(lCells, mesh.owner[f]),
                         f < nI ? slotOf(lCells, mesh.neighbour[f]) : -1, slotOf(lFaces, f)};
        }
        lfc.resize(lFaces.size());
        lfa.resize(lFaces.size());
        lcc.resize(lCells.size());
        lcv.resize(lCells.size());
        cos0.assign(uFaces.size(), 1.0);
        skew0.assign(uFaces.size(), 0.0);
    }

    // Sum of 1 - cos over uFaces with point p at x. With check: false if a face gets a
    // pyramid or a cell volume not positive, or goes beyond the bounds and beyond its start
    // figures. With record, the figures become the start figures. mesh.points[p] is x for
    // the while (no other point being tried at the same time reads it).
    bool evaluate(PolyMesh& mesh, const Geometry& g, label p, const Point& x, bool check,
                  bool record, double cosLimit, double skewLimit, double& cost)
    {
        const label nI = mesh.nInternalFaces();
        const Point saved = mesh.points[p];
        mesh.points[p] = x;
        for (std::size_t k = 0; k < lFaces.size(); ++k)
            faceCentreAndArea(mesh, lFaces[k], lfc[k], lfa[k]);
        bool ok = true;
        for (std::size_t k = 0; k < lCells.size(); ++k)
        {
            const CellFace* b0 = cellFaces.data() + cellFaceStart[k];
            const CellFace* b1 = cellFaces.data() + cellFaceStart[k + 1];
            Point est = Point::Zero();
            for (const CellFace* cf = b0; cf != b1; ++cf)
                est += cf->slot >= 0 ? lfc[cf->slot] : g.fc[cf->face];
            est /= scalar(b1 - b0);
            Vector sumC = Vector::Zero();
            scalar sumV = 0.0;
            for (const CellFace* cf = b0; cf != b1; ++cf)
            {
                const Point& c = cf->slot >= 0 ? lfc[cf->slot] : g.fc[cf->face];
                const Vector& a = cf->slot >= 0 ? lfa[cf->slot] : g.fa[cf->face];
                const scalar v3 = cf->owned ? dotOf(a, c - est) : dotOf(a, est - c);
                sumC += v3 * ((3.0 / 4.0) * c + (1.0 / 4.0) * est);
                sumV += v3;
            }
            lcc[k] = std::abs(sumV) > VSMALL ? Point(sumC / sumV) : est;
            lcv[k] = sumV / 3.0;
            ok = ok && lcv[k] > 0.0;
        }
        cost = 0.0;
        for (std::size_t k = 0; k < uFaces.size() && (ok || !check); ++k)
        {
            const label f = uFaces[k];
            const FaceSlots& sl = uSlots[k];
            const Point& cf = sl.slot >= 0 ? lfc[sl.slot] : g.fc[f];
            const Vector& af = sl.slot >= 0 ? lfa[sl.slot] : g.fa[f];
            const Point& co = sl.own >= 0 ? lcc[sl.own] : g.cc[mesh.owner[f]];
            const double tol = 1e-12 * af.squaredNorm();
            if (f < nI)
            {
                const Point& cn = sl.nei >= 0 ? lcc[sl.nei] : g.cc[mesh.neighbour[f]];
                const double c = cosineOf(af, cn - co);
                cost += 1.0 - c;
                if (!check && !record) continue;
                const double skew =
                    faceSkewnessAbove(mesh, mesh.points, f, cf, af, co, &cn, skewLimit);
                if (record)
                {
                    cos0[k] = c;
                    skew0[k] = skew;
                }
                ok = ok && af.dot(cf - co) > tol && af.dot(cf - cn) < -tol &&
                     c >= std::min(cosLimit, cos0[k]) - 1e-12 &&
                     skew <= std::max(skewLimit, skew0[k]) + 1e-12;
            }
            else if (check || record)
            {
                const double skew =
                    faceSkewnessAbove(mesh, mesh.points, f, cf, af, co, nullptr, skewLimit);
                if (record) skew0[k] = skew;
                ok = ok && af.dot(cf - co) > tol && skew <= std::max(skewLimit, skew0[k]) + 1e-12;
            }
        }
        mesh.points[p] = saved;
        return ok;
    }
};
} // namespace

OrthogonalityPolishStats polishOrthogonality(PolyMesh& mesh, const std::vector<label>& points,
                                             const std::vector<Vector>& keepNormal,
                                             const OrthogonalityPolishSettings& s)
{
    Timer timer;
    OrthogonalityPolishStats stats;
    stats.nPoints = static_cast<label>(points.size());
    const CellFaceAddressing cells = makeCellFaceAddressing(mesh);
    Geometry g;
    computeFaceGeometry(mesh, g.fc, g.fa);
    computeCellGeometry(mesh, cells, g.fc, g.fa, g.cc, g.cv);
    const label nI = mesh.nInternalFaces();
    auto total = [&]()
    {
        double sum = 0.0;
        for (label f = 0; f < nI; ++f)
            sum += 1.0 - cosineOf(g.fa[f], g.cc[mesh.neighbour[f]] - g.cc[mesh.owner[f]]);
        return sum;
    };
    stats.sumBefore = total();
    if (points.empty())
    {
        stats.sumAfter = stats.sumBefore;
        return stats;
    }
    // A face may not go beyond the mesh's worst either: the maxima do not rise.
    double worstCos = 1.0, worstSkew = 0.0;
    for (label f = 0; f < mesh.nFaces(); ++f)
    {
        const Point& co = g.cc[mesh.owner[f]];
        if (f < nI)
        {
            const Point& cn = g.cc[mesh.neighbour[f]];
            worstCos = std::min(worstCos, cosineOf(g.fa[f], cn - co));
            worstSkew = std::max(worstSkew, faceSkewness(mesh, f, g.fc[f], g.fa[f], co, cn));
        }
        else
        {
            worstSkew = std::max(worstSkew, boundaryFaceSkewness(mesh, f, g.fc[f], g.fa[f], co));
        }
    }
    const double cosLimit = std::max(std::cos(s.maxNonOrthogonality * pi / 180.0), worstCos);
    const double skewLimit = std::min(s.maxSkewness, worstSkew);

    // The faces holding each listed point.
    std::vector<label> slot(mesh.nPoints(), -1);
    for (std::size_t i = 0; i < points.size(); ++i) slot[points[i]] = static_cast<label>(i);
    std::vector<label> start(points.size() + 1, 0), pointFaces;
    for (label f = 0; f < mesh.nFaces(); ++f)
    {
        for (label v : mesh.face(f))
        {
            if (slot[v] >= 0) ++start[slot[v] + 1];
        }
    }
    for (std::size_t i = 0; i < points.size(); ++i) start[i + 1] += start[i];
    pointFaces.resize(start.back());
    {
        std::vector<label> fill(start.begin(), start.end() - 1);
        for (label f = 0; f < mesh.nFaces(); ++f)
        {
            for (label v : mesh.face(f))
            {
                if (slot[v] >= 0) pointFaces[fill[slot[v]]++] = f;
            }
        }
    }
    std::vector<label>().swap(slot);

    // Points whose moves do not touch what the other reads (no cell of one is a cell or a
    // face neighbour of a cell of the other) are tried at the same time: greedy colours in
    // point order, so the groups, and the result, do not depend on the thread count. A
    // point that finds all 64 colours taken goes in a group of its own, tried alone.
    std::vector<std::uint8_t> colour(points.size(), 0);
    label nColours = 0;
    std::vector<label> alone;
    {
        std::vector<std::uint64_t> used(mesh.nCells(), 0);
        Neighbourhood nb;
        for (std::size_t i = 0; i < points.size(); ++i)
        {
            nb.lFaces.assign(pointFaces.begin() + start[i], pointFaces.begin() + start[i + 1]);
            nb.build(mesh, cells);
            std::uint64_t taken = 0;
            for (label f : nb.uFaces)
            {
                taken |= used[mesh.owner[f]];
                if (f < nI) taken |= used[mesh.neighbour[f]];
            }
            if (~taken == 0)
            {
                colour[i] = 64;
                alone.push_back(static_cast<label>(i));
                continue;
            }
            int k = 0;
            while (taken >> k & 1) ++k;
            colour[i] = static_cast<std::uint8_t>(k);
            nColours = std::max<label>(nColours, k + 1);
            for (label c : nb.lCells) used[c] |= std::uint64_t(1) << k;
        }
    }
    std::vector<std::vector<label>> groups(nColours);
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        if (colour[i] < 64) groups[colour[i]].push_back(static_cast<label>(i));
    }
    for (label i : alone) groups.push_back({i});
    std::vector<std::uint8_t>().swap(colour);

    tbb::enumerable_thread_specific<Neighbourhood> scratch;
    std::vector<char> active(points.size(), 1);
    // Tries point i: the gradient by forward differences (in the plane normal to
    // keepNormal when it is given), then Newton's step along it from the curvature of a
    // secant a twentieth of the scale long, at most a fifth of the scale, halved until the
    // sum falls and every check passes. Returns whether it moved.
    auto tryPoint = [&](label i)
    {
        Neighbourhood& nb = scratch.local();
        const label p = points[i];
        nb.lFaces.assign(pointFaces.begin() + start[i], pointFaces.begin() + start[i + 1]);
        nb.build(mesh, cells);
        // The scale: the mean edge at the point (each edge is in two of its faces).
        double length = 0.0;
        label nEdges = 0;
        for (label f : nb.lFaces)
        {
            const auto fv = mesh.face(f);
            const std::size_t n = fv.size();
            for (std::size_t j = 0; j < n; ++j)
            {
                if (fv[j] != p) continue;
                length += (mesh.points[fv[(j + 1) % n]] - mesh.points[p]).norm();
                ++nEdges;
            }
        }
        if (nEdges == 0)
        {
            active[i] = 0;
            return false;
        }
        const double scale = length / nEdges;
        const Point x0 = mesh.points[p];
        double c0 = 0.0;
        nb.evaluate(mesh, g, p, x0, false, true, cosLimit, skewLimit, c0);
        if (c0 < 1e-9)
        {
            active[i] = 0;
            return false;
        }
        const double h = 1e-4 * scale;
        const Vector& n = keepNormal[i];
        Vector axes[3] = {Vector(1, 0, 0), Vector(0, 1, 0), Vector(0, 0, 1)};
        int nAxes = 3;
        if (n.squaredNorm() > 0.0)
        {
            const Vector ref = std::abs(n.x()) < 0.6   ? Vector(1, 0, 0)
                               : std::abs(n.y()) < 0.6 ? Vector(0, 1, 0)
                                                       : Vector(0, 0, 1);
            axes[0] = n.cross(ref).normalized();
            axes[1] = n.cross(axes[0]);
            nAxes = 2;
        }
        Vector grad = Vector::Zero();
        for (int a = 0; a < nAxes; ++a)
        {
            double cp = 0.0;
            nb.evaluate(mesh, g, p, x0 + h * axes[a], false, false, cosLimit, skewLimit, cp);
            grad += ((cp - c0) / h) * axes[a];
        }
        const double gn = grad.norm();
        if (gn < VSMALL)
        {
            active[i] = 0;
            return false;
        }
        const Vector dir = -grad / gn;
        const double secant = 0.05 * scale;
        double cs = 0.0;
        nb.evaluate(mesh, g, p, x0 + secant * dir, false, false, cosLimit, skewLimit, cs);
        const double curvature = 2.0 * (cs - c0 + gn * secant) / (secant * secant);
        double step = curvature > 0.0 ? gn / curvature : 0.2 * scale;
        step = std::min(step, 0.2 * scale);
        for (int halving = 0; halving < 5; ++halving, step *= 0.5)
        {
            const Point x = x0 + step * dir;
            double c = 0.0;
            if (!nb.evaluate(mesh, g, p, x, true, false, cosLimit, skewLimit, c) ||
                !(c < c0 - 1e-12 * (1.0 + c0)))
                continue;
            // A point that gained little is done: later sweeps skip it.
            if (c0 - c < s.convergedFraction * c0) active[i] = 0;
            // Kept: the figures of this evaluation are the mesh's now.
            mesh.points[p] = x;
            for (std::size_t k = 0; k < nb.lFaces.size(); ++k)
            {
                g.fc[nb.lFaces[k]] = nb.lfc[k];
                g.fa[nb.lFaces[k]] = nb.lfa[k];
            }
            for (std::size_t k = 0; k < nb.lCells.size(); ++k)
            {
                g.cc[nb.lCells[k]] = nb.lcc[k];
                g.cv[nb.lCells[k]] = nb.lcv[k];
            }
            return true;
        }
        active[i] = 0;
        return false;
    };
    for (int sweep = 0; sweep < s.nSweeps; ++sweep)
    {
        std::atomic<label> nMoves{0};
        for (const std::vector<label>& group : groups)
        {
            tbb::parallel_for(std::size_t(0), group.size(),
                              [&](std::size_t j)
                              {
                                  if (active[group[j]] && tryPoint(group[j])) ++nMoves;
                              });
        }
        stats.nMoves += nMoves;
        if (nMoves == 0) break;
    }
    stats.sumAfter = total();
    stats.seconds = timer.seconds();
    return stats;
}
} // namespace pm
