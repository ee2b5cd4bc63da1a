#include "fitting/OrthogonalityPolish.hpp"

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
std::vector<signed char> edgeRings(const PolyMesh& m, const std::vector<char>& seed,
                                   const std::vector<char>& blocked, int nRings)
{
    std::vector<signed char> ring(m.nPoints(), -1);
    for (label v = 0; v < m.nPoints(); ++v)
        if (v < static_cast<label>(seed.size()) && seed[v]) ring[v] = 0;
    auto isBlocked = [&](label v) { return v >= static_cast<label>(blocked.size()) || blocked[v]; };
    for (int r = 1; r <= nRings; ++r)
    {
        for (label f = 0; f < m.nFaces(); ++f)
        {
            auto fv = m.face(f);
            const std::size_t n = fv.size();
            for (std::size_t j = 0; j < n; ++j)
            {
                const label a = fv[j], b = fv[(j + 1) % n];
                for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, a}})
                {
                    if (ring[p] < 0 && ring[q] == r - 1 && !isBlocked(p))
                        ring[p] = static_cast<signed char>(r);
                }
            }
        }
    }
    return ring;
}

namespace
{
double cosineOf(const Vector& a, const Vector& d)
{
    return a.dot(d) / (a.norm() * d.norm() + VSMALL);
}

// The part of the mesh the polish reads, in its own numbering: the cells of the listed
// points (inner), the cells across their faces (outer: their centres enter the inner faces'
// figures) and every face of both, with the geometry kept up to date. Its size follows the
// listed points, not the mesh (a pass over the whole mesh's faces each was the memory of a
// polish after fitting a mesh of millions of cells).
struct Local
{
    std::vector<label> face;     // mesh face of each local face, ascending
    std::vector<label> own, nei; // local cells of each local face, -1 outside (or boundary)
    std::vector<char> inner;     // per local cell
    // Faces of each local cell (local numbers): the owned ones ascending, then the others
    // ascending, the order checkMesh sums a cell's pyramids in.
    std::vector<label> offsets, faces, nOwned;
    std::vector<Point> fc, cc;
    std::vector<Vector> fa;
    std::vector<scalar> cv;
    label nInternal = 0; // the mesh's internal faces

    bool internal(label k) const { return face[k] < nInternal; }
    const label* begin(label c) const { return faces.data() + offsets[c]; }
    const label* end(label c) const { return faces.data() + offsets[c + 1]; }
    bool owns(label c, const label* fp) const { return fp - begin(c) < nOwned[c]; }

    // innerCells: per mesh cell, whether it is inner.
    void build(const PolyMesh& mesh, std::vector<char> state)
    {
        const label nF = mesh.nFaces(), nC = mesh.nCells();
        nInternal = mesh.nInternalFaces();
        // The outer cells: across an inner cell's internal face (state 2).
        for (label f = 0; f < nInternal; ++f)
        {
            const label o = mesh.owner[f], n = mesh.neighbour[f];
            if (state[o] == 1 && state[n] == 0) state[n] = 2;
            if (state[n] == 1 && state[o] == 0) state[o] = 2;
        }
        std::vector<label> local(nC, -1);
        label nLocal = 0;
        for (label c = 0; c < nC; ++c)
        {
            if (!state[c]) continue;
            local[c] = nLocal++;
            inner.push_back(state[c] == 1);
        }
        std::vector<char>().swap(state);
        for (label f = 0; f < nF; ++f)
        {
            const label o = local[mesh.owner[f]];
            const label n = f < nInternal ? local[mesh.neighbour[f]] : -1;
            if (o < 0 && n < 0) continue;
            face.push_back(f);
            own.push_back(o);
            nei.push_back(n);
        }
        std::vector<label>().swap(local);
        const label nL = static_cast<label>(face.size());
        offsets.assign(nLocal + 1, 0);
        nOwned.assign(nLocal, 0);
        for (label k = 0; k < nL; ++k)
        {
            if (own[k] >= 0) ++offsets[own[k] + 1], ++nOwned[own[k]];
            if (nei[k] >= 0) ++offsets[nei[k] + 1];
        }
        for (label c = 0; c < nLocal; ++c) offsets[c + 1] += offsets[c];
        faces.resize(offsets.back());
        std::vector<label> fillOwn(offsets.begin(), offsets.end() - 1), fillNei(nLocal);
        for (label c = 0; c < nLocal; ++c) fillNei[c] = offsets[c] + nOwned[c];
        for (label k = 0; k < nL; ++k)
        {
            if (own[k] >= 0) faces[fillOwn[own[k]]++] = k;
            if (nei[k] >= 0) faces[fillNei[nei[k]]++] = k;
        }
        fc.resize(nL);
        fa.resize(nL);
        tbb::parallel_for(label(0), nL,
                          [&](label k) { faceCentreAndArea(mesh, face[k], fc[k], fa[k]); });
        cc.resize(nLocal);
        cv.resize(nLocal);
        tbb::parallel_for(label(0), nLocal,
                          [&](label c)
                          {
                              Point est = Point::Zero();
                              for (const label* fp = begin(c); fp != end(c); ++fp) est += fc[*fp];
                              est /= scalar(end(c) - begin(c));
                              Vector sumC = Vector::Zero();
                              scalar sumV = 0.0;
                              for (const label* fp = begin(c); fp != end(c); ++fp)
                              {
                                  const label k = *fp;
                                  const scalar v3 = owns(c, fp) ? dotOf(fa[k], fc[k] - est)
                                                                : dotOf(fa[k], est - fc[k]);
                                  sumC += v3 * ((3.0 / 4.0) * fc[k] + (1.0 / 4.0) * est);
                                  sumV += v3;
                              }
                              cc[c] = std::abs(sumV) > VSMALL ? Point(sumC / sumV) : est;
                              cv[c] = sumV * (1.0 / 3.0);
                          });
    }

    // The local face of mesh face f (which must be one).
    label slotOfFace(label f) const
    {
        return static_cast<label>(std::lower_bound(face.begin(), face.end(), f) - face.begin());
    }
};

// One point's neighbourhood, in local numbers: the faces holding it (lFaces, their geometry
// with the point at a trial position), its cells (lCells: centres, volumes) and every face
// of those cells (uFaces: the figures at the start position, to compare with).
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
    bool positiveTets = false; // checks the decomposition tets too

    // The point's faces given, the rest follows.
    void build(const Local& L)
    {
        std::sort(lFaces.begin(), lFaces.end());
        lCells.clear();
        for (label f : lFaces)
        {
            lCells.push_back(L.own[f]);
            if (L.internal(f)) lCells.push_back(L.nei[f]);
        }
        std::sort(lCells.begin(), lCells.end());
        lCells.erase(std::unique(lCells.begin(), lCells.end()), lCells.end());
        uFaces.clear();
        for (label c : lCells) uFaces.insert(uFaces.end(), L.begin(c), L.end(c));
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
            for (const label* fp = L.begin(c); fp != L.end(c); ++fp)
                cellFaces.push_back({*fp, slotOf(lFaces, *fp), L.owns(c, fp)});
            cellFaceStart.push_back(static_cast<label>(cellFaces.size()));
        }
        uSlots.resize(uFaces.size());
        for (std::size_t k = 0; k < uFaces.size(); ++k)
        {
            const label f = uFaces[k];
            uSlots[k] = {slotOf(lCells, L.own[f]), L.internal(f) ? slotOf(lCells, L.nei[f]) : -1,
                         slotOf(lFaces, f)};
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
    bool evaluate(PolyMesh& mesh, const Local& L, label p, const Point& x, bool check, bool record,
                  double cosLimit, double skewLimit, double& cost)
    {
        const Point saved = mesh.points[p];
        mesh.points[p] = x;
        for (std::size_t k = 0; k < lFaces.size(); ++k)
            faceCentreAndArea(mesh, L.face[lFaces[k]], lfc[k], lfa[k]);
        bool ok = true;
        for (std::size_t k = 0; k < lCells.size(); ++k)
        {
            const CellFace* b0 = cellFaces.data() + cellFaceStart[k];
            const CellFace* b1 = cellFaces.data() + cellFaceStart[k + 1];
            Point est = Point::Zero();
            for (const CellFace* cf = b0; cf != b1; ++cf)
                est += cf->slot >= 0 ? lfc[cf->slot] : L.fc[cf->face];
            est /= scalar(b1 - b0);
            Vector sumC = Vector::Zero();
            scalar sumV = 0.0;
            for (const CellFace* cf = b0; cf != b1; ++cf)
            {
                const Point& c = cf->slot >= 0 ? lfc[cf->slot] : L.fc[cf->face];
                const Vector& a = cf->slot >= 0 ? lfa[cf->slot] : L.fa[cf->face];
                const scalar v3 = cf->owned ? dotOf(a, c - est) : dotOf(a, est - c);
                sumC += v3 * ((3.0 / 4.0) * c + (1.0 / 4.0) * est);
                sumV += v3;
            }
            lcc[k] = std::abs(sumV) > VSMALL ? Point(sumC / sumV) : est;
            lcv[k] = sumV / 3.0;
            ok = ok && lcv[k] > 0.0;
        }
        // Every tet of a cell's decomposition (its centre, a face's centre and an edge of
        // the face) positive, with a margin for the fitting's other sums of the centre.
        for (std::size_t k = 0; k < lCells.size() && ok && check && positiveTets; ++k)
        {
            const CellFace* b0 = cellFaces.data() + cellFaceStart[k];
            const CellFace* b1 = cellFaces.data() + cellFaceStart[k + 1];
            for (const CellFace* cf = b0; cf != b1 && ok; ++cf)
            {
                const Point& c = cf->slot >= 0 ? lfc[cf->slot] : L.fc[cf->face];
                const Vector toCentre = cf->owned ? Vector(c - lcc[k]) : Vector(lcc[k] - c);
                const auto fv = mesh.face(L.face[cf->face]);
                const std::size_t n = fv.size();
                for (std::size_t j = 0; j < n && ok; ++j)
                {
                    const Vector a = mesh.points[fv[j]] - c;
                    const Vector b = mesh.points[fv[(j + 1) % n]] - c;
                    const Vector ab = a.cross(b);
                    ok = ab.dot(toCentre) > 1e-9 * ab.norm() * toCentre.norm();
                }
            }
        }
        cost = 0.0;
        for (std::size_t k = 0; k < uFaces.size() && (ok || !check); ++k)
        {
            const label f = uFaces[k];
            const label mf = L.face[f];
            const FaceSlots& sl = uSlots[k];
            const Point& cf = sl.slot >= 0 ? lfc[sl.slot] : L.fc[f];
            const Vector& af = sl.slot >= 0 ? lfa[sl.slot] : L.fa[f];
            const Point& co = sl.own >= 0 ? lcc[sl.own] : L.cc[L.own[f]];
            const double tol = 1e-12 * af.squaredNorm();
            if (L.internal(f))
            {
                const Point& cn = sl.nei >= 0 ? lcc[sl.nei] : L.cc[L.nei[f]];
                const double c = cosineOf(af, cn - co);
                cost += 1.0 - c;
                if (!check && !record) continue;
                const double skew =
                    faceSkewnessAbove(mesh, mesh.points, mf, cf, af, co, &cn, skewLimit);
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
                    faceSkewnessAbove(mesh, mesh.points, mf, cf, af, co, nullptr, skewLimit);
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
                                             const OrthogonalityPolishSettings& s,
                                             const PlacePoint& place)
{
    Timer timer;
    OrthogonalityPolishStats stats;
    stats.nPoints = static_cast<label>(points.size());
    if (points.empty()) return stats;
    const label nI = mesh.nInternalFaces();

    // The faces holding each listed point, and the cells around them.
    std::vector<label> start(points.size() + 1, 0), pointFaces;
    std::vector<char> state(mesh.nCells(), 0);
    {
        std::vector<label> slot(mesh.nPoints(), -1);
        for (std::size_t i = 0; i < points.size(); ++i) slot[points[i]] = static_cast<label>(i);
        for (label f = 0; f < mesh.nFaces(); ++f)
        {
            for (label v : mesh.face(f))
            {
                if (slot[v] >= 0) ++start[slot[v] + 1];
            }
        }
        for (std::size_t i = 0; i < points.size(); ++i) start[i + 1] += start[i];
        pointFaces.resize(start.back());
        std::vector<label> fill(start.begin(), start.end() - 1);
        for (label f = 0; f < mesh.nFaces(); ++f)
        {
            bool held = false;
            for (label v : mesh.face(f))
            {
                if (slot[v] < 0) continue;
                pointFaces[fill[slot[v]]++] = f;
                held = true;
            }
            if (!held) continue;
            state[mesh.owner[f]] = 1;
            if (f < nI) state[mesh.neighbour[f]] = 1;
        }
    }
    Local L;
    L.build(mesh, std::move(state));
    for (label& f : pointFaces) f = L.slotOfFace(f);
    const label nL = static_cast<label>(L.face.size());

    // The sum over the faces the moves can change: the inner cells' internal faces.
    auto summed = [&](label k)
    { return L.internal(k) && (L.inner[L.own[k]] || L.inner[L.nei[k]]); };
    auto total = [&]()
    {
        double sum = 0.0;
        for (label k = 0; k < nL; ++k)
        {
            if (summed(k)) sum += 1.0 - cosineOf(L.fa[k], L.cc[L.nei[k]] - L.cc[L.own[k]]);
        }
        return sum;
    };
    for (label k = 0; k < nL; ++k) stats.nFaces += summed(k);
    stats.sumBefore = total();
    // A face may not go beyond the worst of the faces read here either: the maxima do not
    // rise. Per local cell, the worst cosine of its faces, for the points' choice below.
    double worstCos = 1.0, worstSkew = 0.0;
    std::vector<double> cellCos(L.inner.size(), 1.0);
    for (label k = 0; k < nL; ++k)
    {
        const label o = L.own[k], n = L.nei[k];
        if (o < 0 || (L.internal(k) && n < 0)) continue; // a cell outside: not read
        const label f = L.face[k];
        const Point& co = L.cc[o];
        if (L.internal(k))
        {
            const Point& cn = L.cc[n];
            const double c = cosineOf(L.fa[k], cn - co);
            worstCos = std::min(worstCos, c);
            cellCos[o] = std::min(cellCos[o], c);
            cellCos[n] = std::min(cellCos[n], c);
            worstSkew = std::max(worstSkew, faceSkewness(mesh, f, L.fc[k], L.fa[k], co, cn));
        }
        else
        {
            worstSkew = std::max(worstSkew, boundaryFaceSkewness(mesh, f, L.fc[k], L.fa[k], co));
        }
    }
    const double cosLimit = std::max(std::cos(s.maxNonOrthogonality * pi / 180.0), worstCos);
    const double skewLimit = std::min(s.maxSkewness, worstSkew);

    // The points tried: those with a cell that has a face above minAngle.
    std::vector<label> tried;
    {
        const double minCos = std::cos(s.minAngle * pi / 180.0);
        for (std::size_t i = 0; i < points.size(); ++i)
        {
            bool bad = s.minAngle <= 0.0;
            for (label j = start[i]; j < start[i + 1] && !bad; ++j)
            {
                const label k = pointFaces[j];
                bad = cellCos[L.own[k]] < minCos || (L.internal(k) && cellCos[L.nei[k]] < minCos);
            }
            if (bad) tried.push_back(static_cast<label>(i));
        }
    }
    std::vector<double>().swap(cellCos);
    stats.nTried = static_cast<label>(tried.size());

    // Points whose moves do not touch what the other reads (no cell of one is a cell or a
    // face neighbour of a cell of the other) are tried at the same time: greedy colours in
    // point order, so the groups, and the result, do not depend on the thread count. A
    // point that finds all 64 colours taken goes in a group of its own, tried alone.
    std::vector<std::uint8_t> colour(tried.size(), 0);
    label nColours = 0;
    std::vector<label> alone;
    {
        std::vector<std::uint64_t> used(L.inner.size(), 0);
        // The point's cells (those of its faces) and, through their faces, the cells on both
        // sides of every face of them: the cells of the neighbourhood's faces, read straight
        // from L (a whole Neighbourhood built per point, in this thread, was most of the
        // colouring's time). Or-ing a cell twice changes nothing.
        std::vector<label> lCells;
        for (std::size_t t = 0; t < tried.size(); ++t)
        {
            const label i = tried[t];
            lCells.clear();
            for (label j = start[i]; j < start[i + 1]; ++j)
            {
                const label k = pointFaces[j];
                for (label c : {L.own[k], L.internal(k) ? L.nei[k] : label(-1)})
                {
                    if (c >= 0 && std::find(lCells.begin(), lCells.end(), c) == lCells.end())
                        lCells.push_back(c);
                }
            }
            std::uint64_t taken = 0;
            for (label c : lCells)
            {
                for (const label* fp = L.begin(c); fp != L.end(c); ++fp)
                {
                    taken |= used[L.own[*fp]];
                    if (L.internal(*fp)) taken |= used[L.nei[*fp]];
                }
            }
            if (~taken == 0)
            {
                colour[t] = 64;
                alone.push_back(i);
                continue;
            }
            int k = 0;
            while (taken >> k & 1) ++k;
            colour[t] = static_cast<std::uint8_t>(k);
            nColours = std::max<label>(nColours, k + 1);
            for (label c : lCells) used[c] |= std::uint64_t(1) << k;
        }
    }
    std::vector<std::vector<label>> groups(nColours);
    for (std::size_t t = 0; t < tried.size(); ++t)
    {
        if (colour[t] < 64) groups[colour[t]].push_back(tried[t]);
    }
    for (label i : alone) groups.push_back({i});
    std::vector<std::uint8_t>().swap(colour);
    tbb::enumerable_thread_specific<Neighbourhood> scratch;
    std::vector<char> active(points.size(), 1);
    // Tries point i: the gradient by forward differences (in the plane normal to
    // keepNormal when it is given), then Newton's step along it from the curvature of a
    // secant a twentieth of the scale long, at most a fifth of the scale, halved until the
    // sum falls and every check passes; each trial position through place. Returns whether
    // it moved.
    auto tryPoint = [&](label i)
    {
        Neighbourhood& nb = scratch.local();
        nb.positiveTets = s.positiveTets;
        const label p = points[i];
        nb.lFaces.assign(pointFaces.begin() + start[i], pointFaces.begin() + start[i + 1]);
        nb.build(L);
        // The scale: the mean edge at the point (each edge is in two of its faces).
        double length = 0.0;
        label nEdges = 0;
        for (label f : nb.lFaces)
        {
            const auto fv = mesh.face(L.face[f]);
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
        nb.evaluate(mesh, L, p, x0, false, true, cosLimit, skewLimit, c0);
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
            Point xa = x0 + h * axes[a];
            if (place && !place(p, xa)) continue;
            nb.evaluate(mesh, L, p, xa, false, false, cosLimit, skewLimit, cp);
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
        Point xs = x0 + secant * dir;
        const bool placed = !place || place(p, xs);
        if (placed) nb.evaluate(mesh, L, p, xs, false, false, cosLimit, skewLimit, cs);
        const double curvature = placed ? 2.0 * (cs - c0 + gn * secant) / (secant * secant) : -1.0;
        double step = curvature > 0.0 ? gn / curvature : 0.2 * scale;
        step = std::min(step, 0.2 * scale);
        for (int halving = 0; halving < 5; ++halving, step *= 0.5)
        {
            Point x = x0 + step * dir;
            double c = 0.0;
            if ((place && !place(p, x)) ||
                !nb.evaluate(mesh, L, p, x, true, false, cosLimit, skewLimit, c) ||
                !(c < c0 - 1e-12 * (1.0 + c0)))
                continue;
            // A point that gained little is done: later sweeps skip it.
            if (c0 - c < s.convergedFraction * c0) active[i] = 0;
            // Kept: the figures of this evaluation are the mesh's now.
            mesh.points[p] = x;
            for (std::size_t k = 0; k < nb.lFaces.size(); ++k)
            {
                L.fc[nb.lFaces[k]] = nb.lfc[k];
                L.fa[nb.lFaces[k]] = nb.lfa[k];
            }
            for (std::size_t k = 0; k < nb.lCells.size(); ++k)
            {
                L.cc[nb.lCells[k]] = nb.lcc[k];
                L.cv[nb.lCells[k]] = nb.lcv[k];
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
