#include "surface/FeatureEdges.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "core/Log.hpp"
#include "core/NumberText.hpp"
#include "surface/SurfaceEdges.hpp"

namespace pm
{
namespace
{
// Points used by the feature edges, ascending, and the surface-to-local numbering.
std::vector<label> featurePoints(const TriSurface& s, const FeatureEdges& f,
                                 std::vector<label>& local)
{
    local.assign(s.nPoints(), noLabel);
    std::vector<label> pts;
    for (const auto& e : f.edges)
        for (label v : e) local[v] = 0;
    for (label i = 0; i < s.nPoints(); ++i)
        if (local[i] == 0)
        {
            local[i] = static_cast<label>(pts.size());
            pts.push_back(i);
        }
    return pts;
}

// Open edges that lie along another open edge: seams of a CAD export whose vertices were not
// welded (a hairline gap, a slit) or whose triangles meet at a T-junction. e lies along f
// when its midpoint is within tol of segment f (a tenth of e's length, at most 1e-3 of the
// surface's size) and the two run parallel (within 10 degrees). Returns, per open edge in
// `open`, the edges it lies along.
std::vector<std::vector<label>> seamPartners(const TriSurface& s, const SurfaceEdges& edges,
                                             const std::vector<label>& open)
{
    std::vector<std::vector<label>> partners(open.size());
    if (open.size() < 2) return partners;
    const BoundBox bb = s.bounds();
    const double cap = 1e-3 * (bb.max - bb.min).norm();
    std::vector<double> lengths(open.size());
    for (std::size_t i = 0; i < open.size(); ++i)
    {
        const auto& e = edges.edges[open[i]];
        lengths[i] = (s.points[e[1]] - s.points[e[0]]).norm();
    }
    std::vector<double> sorted(lengths);
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double cell = std::max(sorted[sorted.size() / 2], 1e-12 * (bb.max - bb.min).norm());
    if (!(cell > 0.0)) return partners;
    // Uniform grid of the median edge length. Each edge's midpoint goes in its one cell; each
    // edge then visits the cells its box (grown by the cap) overlaps, at most 64 per axis so a
    // few long edges cannot blow it up, and meets the midpoints there: filing every edge in
    // every cell of its box (up to 64^3) took 400 MB of hash-map nodes for the sliver edges
    // of buildings. Cells are told apart by their hashed key only (colliding cells share one).
    auto key = [](std::int64_t i, std::int64_t j, std::int64_t k)
    { return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791); };
    auto cellOf = [&](double x, int axis)
    { return static_cast<std::int64_t>(std::floor((x - bb.min[axis]) / cell)); };
    std::vector<Point> mid(open.size());
    std::vector<std::pair<std::int64_t, label>> byCell; // (key of the midpoint's cell, edge)
    byCell.reserve(open.size());
    for (std::size_t i = 0; i < open.size(); ++i)
    {
        const auto& e = edges.edges[open[i]];
        mid[i] = 0.5 * (s.points[e[0]] + s.points[e[1]]);
        if (!(lengths[i] > 0.0)) continue;
        const Point& m = mid[i];
        byCell.emplace_back(key(cellOf(m[0], 0), cellOf(m[1], 1), cellOf(m[2], 2)),
                            static_cast<label>(i));
    }
    std::sort(byCell.begin(), byCell.end());
    std::unordered_map<std::int64_t, std::size_t> firstInCell; // key -> first slot in byCell
    firstInCell.reserve(byCell.size());
    for (std::size_t k = 0; k < byCell.size(); ++k)
        if (k == 0 || byCell[k].first != byCell[k - 1].first)
            firstInCell.emplace(byCell[k].first, k);
    const double cosParallel = std::cos(10.0 * pi / 180.0);
    // j ascending, so each edge's partners come ascending (a repeated key repeats a partner).
    for (std::size_t j = 0; j < open.size(); ++j)
    {
        if (!(lengths[j] > 0.0)) continue;
        const auto& f = edges.edges[open[j]];
        const Point c = s.points[f[0]], d = s.points[f[1]];
        const Vector v = (d - c) / lengths[j];
        std::int64_t lo[3], hi[3];
        for (int a = 0; a < 3; ++a)
        {
            const double x0 = std::min(s.points[f[0]][a], s.points[f[1]][a]) - cap;
            const double x1 = std::max(s.points[f[0]][a], s.points[f[1]][a]) + cap;
            lo[a] = cellOf(x0, a);
            hi[a] = std::min(cellOf(x1, a), lo[a] + 63);
        }
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
            for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
                for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
                {
                    const std::int64_t k = key(x, y, z);
                    const auto it = firstInCell.find(k);
                    if (it == firstInCell.end()) continue;
                    for (std::size_t q = it->second; q < byCell.size() && byCell[q].first == k; ++q)
                    {
                        const label i = byCell[q].second;
                        if (i == static_cast<label>(j)) continue;
                        const auto& e = edges.edges[open[i]];
                        const Vector u = (s.points[e[1]] - s.points[e[0]]) / lengths[i];
                        if (std::abs(u.dot(v)) < cosParallel) continue;
                        const Point& m = mid[i];
                        const double tol = std::min(0.1 * lengths[i], cap);
                        const double t = std::clamp((m - c).dot(v), 0.0, lengths[j]);
                        if ((m - (c + t * v)).norm() > tol) continue;
                        partners[i].push_back(static_cast<label>(j));
                    }
                }
    }
    return partners;
}
} // namespace

label FeatureEdges::count(Reason r) const
{
    label n = 0;
    for (auto x : reasons) n += (x & r) != 0;
    return n;
}

FeatureEdges findFeatureEdges(const TriSurface& s, const FeatureEdgeOptions& options)
{
    return findFeatureEdges(s, SurfaceEdges(s), options);
}

FeatureEdges findFeatureEdges(const TriSurface& s, const SurfaceEdges& edges,
                              const FeatureEdgeOptions& options)
{
    FeatureEdges result;
    const label nE = edges.nEdges();
    std::vector<std::uint8_t> why(nE, 0);
    const double cosLimit = std::cos(options.featureAngle * pi / 180.0);

    std::vector<Vector> unitNormal(s.nTriangles());
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        const Vector n = s.areaNormal(t);
        const double m = n.norm();
        unitNormal[t] = m > VSMALL ? Vector(n / m) : Vector::Zero();
    }

    // Zero-area triangles (collapsed, or slivers along an edge, as exports leave them) are
    // left out of the edges' topology: they make no edge non-manifold, and the edges round a
    // sliver then lie along each other and are judged as seams below.
    std::vector<label> oneFace(nE, noLabel); // the one triangle with an area, if one
    for (label e = 0; e < nE; ++e)
    {
        label rf[2] = {noLabel, noLabel};
        label nf = 0;
        for (const label* f = edges.facesBegin(e); f != edges.facesEnd(e); ++f)
        {
            if (unitNormal[*f].squaredNorm() == 0) continue;
            if (nf < 2) rf[nf] = *f;
            ++nf;
            if (options.patchBorders && s.trianglePatch[*f] != s.trianglePatch[rf[0]])
                why[e] |= FeatureEdges::patchBorder;
        }
        if (nf == 1)
        {
            oneFace[e] = rf[0];
            if (options.openEdges) why[e] |= FeatureEdges::open;
        }
        if (nf > 2 && options.nonManifoldEdges) why[e] |= FeatureEdges::nonManifold;
        if (nf == 2)
        {
            const Vector& n0 = unitNormal[rf[0]];
            Vector n1 = unitNormal[rf[1]];
            if (SurfaceEdges::direction(s, rf[0], edges.edges[e]) ==
                SurfaceEdges::direction(s, rf[1], edges.edges[e]))
                n1 = -n1;
            if (n0.dot(n1) < cosLimit) why[e] |= FeatureEdges::sharp;
        }
    }
    // Seams: an open edge along another open edge is no open edge of the body. It is a
    // feature only where the triangles across the seam meet at a sharp angle or belong to
    // different patches, and then on one side only (the longer edge, else the lower
    // triangle), so a seam gives one feature line, not two a hair apart.
    if (options.openEdges)
    {
        std::vector<label> open;
        for (label e = 0; e < nE; ++e)
            if (oneFace[e] != noLabel) open.push_back(e);
        const std::vector<std::vector<label>> partners = seamPartners(s, edges, open);
        for (std::size_t i = 0; i < open.size(); ++i)
        {
            if (partners[i].empty()) continue;
            const label e = open[i], t = oneFace[e];
            const auto& ep = edges.edges[e];
            const Vector de =
                (s.points[ep[1]] - s.points[ep[0]]) * double(SurfaceEdges::direction(s, t, ep));
            const double le = de.norm();
            bool feature = false, dominated = false;
            for (const label j : partners[i])
            {
                const label f = open[j], tf = oneFace[f];
                const auto& fp = edges.edges[f];
                const Vector df = (s.points[fp[1]] - s.points[fp[0]]) *
                                  double(SurfaceEdges::direction(s, tf, fp));
                Vector n1 = unitNormal[tf];
                // Consistently oriented triangles run along a shared edge in opposite ways.
                if (de.dot(df) > 0) n1 = -n1;
                const bool sharp = unitNormal[t].dot(n1) < cosLimit;
                const bool border =
                    options.patchBorders && s.trianglePatch[t] != s.trianglePatch[tf];
                if (sharp || border)
                {
                    feature = true;
                    why[e] |= sharp ? FeatureEdges::sharp : FeatureEdges::patchBorder;
                }
                const double lf = df.norm();
                if (lf > le * (1.0 + 1e-6) || (lf >= le * (1.0 - 1e-6) && tf < t)) dominated = true;
                if (!sharp && !border) result.seams.push_back({std::min(t, tf), std::max(t, tf)});
            }
            why[e] &= ~FeatureEdges::open;
            if (!feature || dominated) why[e] &= ~(FeatureEdges::sharp | FeatureEdges::patchBorder);
        }
        std::sort(result.seams.begin(), result.seams.end());
        result.seams.erase(std::unique(result.seams.begin(), result.seams.end()),
                           result.seams.end());
    }

    if (options.givenEdges)
        for (const auto& g : s.featureEdges)
        {
            const label e = edges.find(g[0], g[1]);
            if (e == noLabel)
                ++result.givenNotOnSurface;
            else
                why[e] |= FeatureEdges::given;
        }
    if (result.givenNotOnSurface > 0)
        warning(std::to_string(result.givenNotOnSurface) +
                " feature edges given by the surface file are not edges of any triangle; ignored");

    for (label e = 0; e < nE; ++e)
        if (why[e])
        {
            result.edges.push_back(edges.edges[e]);
            result.reasons.push_back(why[e]);
        }

    // Feature graph: point -> incident feature edges (CSR, ascending edge order).
    const label nF = result.nEdges();
    std::vector<label> start(s.nPoints() + 1, 0), incident(2 * static_cast<size_t>(nF));
    for (const auto& e : result.edges)
    {
        ++start[e[0] + 1];
        ++start[e[1] + 1];
    }
    for (label i = 0; i < s.nPoints(); ++i) start[i + 1] += start[i];
    {
        std::vector<label> fill(start.begin(), start.end() - 1);
        for (label e = 0; e < nF; ++e)
        {
            incident[fill[result.edges[e][0]]++] = e;
            incident[fill[result.edges[e][1]]++] = e;
        }
    }
    auto degree = [&](label p) { return start[p + 1] - start[p]; };
    for (label p = 0; p < s.nPoints(); ++p)
        if (degree(p) >= 3 || degree(p) == 1) result.corners.push_back(p);

    // Chains: walk from every corner along each unused edge to the next corner; what is
    // left are closed loops of degree-2 points, each started at its lowest point.
    std::vector<char> used(nF, 0);
    auto walk = [&](label p0, label e0)
    {
        std::vector<label> chain{p0};
        label p = p0, e = e0;
        while (true)
        {
            used[e] = 1;
            const label q = result.edges[e][0] == p ? result.edges[e][1] : result.edges[e][0];
            chain.push_back(q);
            if (q == p0 || degree(q) != 2) break;
            const label a = incident[start[q]], b = incident[start[q] + 1];
            const label next = a == e ? b : a;
            if (used[next]) break;
            p = q;
            e = next;
        }
        result.chains.push_back(std::move(chain));
    };
    for (label c : result.corners)
        for (label k = start[c]; k < start[c + 1]; ++k)
            if (!used[incident[k]]) walk(c, incident[k]);
    for (label p = 0; p < s.nPoints(); ++p)
        if (degree(p) == 2 && !used[incident[start[p]]]) walk(p, incident[start[p]]);
    return result;
}

std::string formatEdgeMesh(const TriSurface& s, const FeatureEdges& f,
                           const std::string& objectName)
{
    std::vector<label> local;
    const std::vector<label> pts = featurePoints(s, f, local);
    std::string out;
    out += "/*--------------------------------*- C++ -*----------------------------------*\\\n"
           "  polyMesher surfaceFeatureEdges\n"
           "\\*---------------------------------------------------------------------------*/\n"
           "FoamFile\n{\n    version     2.0;\n    format      ascii;\n"
           "    class       featureEdgeMesh;\n    location    \"constant/triSurface\";\n"
           "    object      " +
           objectName + ";\n}\n\n";
    out += "// points:\n\n";
    appendLabel(out, static_cast<long long>(pts.size()));
    out += "\n(\n";
    for (label p : pts)
    {
        out += '(';
        appendNumber(out, s.points[p][0]);
        out += ' ';
        appendNumber(out, s.points[p][1]);
        out += ' ';
        appendNumber(out, s.points[p][2]);
        out += ")\n";
    }
    out += ")\n\n\n// edges:\n\n";
    appendLabel(out, f.nEdges());
    out += "\n(\n";
    for (const auto& e : f.edges)
    {
        out += '(';
        appendLabel(out, local[e[0]]);
        out += ' ';
        appendLabel(out, local[e[1]]);
        out += ")\n";
    }
    out +=
        ")\n\n\n// ************************************************************************* //\n";
    return out;
}

std::string formatFeaturesVtk(const TriSurface& s, const FeatureEdges& f)
{
    std::vector<label> local;
    const std::vector<label> pts = featurePoints(s, f, local);
    // Chain index of each edge, for colouring.
    std::vector<label> chainOf(f.nEdges(), -1);
    {
        for (size_t c = 0; c < f.chains.size(); ++c)
            for (size_t k = 0; k + 1 < f.chains[c].size(); ++k)
            {
                const label a = std::min(f.chains[c][k], f.chains[c][k + 1]);
                const label b = std::max(f.chains[c][k], f.chains[c][k + 1]);
                auto it =
                    std::lower_bound(f.edges.begin(), f.edges.end(), std::array<label, 2>{a, b});
                if (it != f.edges.end() && (*it)[0] == a && (*it)[1] == b)
                    chainOf[it - f.edges.begin()] = static_cast<label>(c);
            }
    }
    std::string out =
        "# vtk DataFile Version 2.0\npolyMesher feature edges\nASCII\nDATASET POLYDATA\nPOINTS ";
    appendLabel(out, static_cast<long long>(pts.size()));
    out += " double\n";
    for (label p : pts)
    {
        appendNumber(out, s.points[p][0]);
        out += ' ';
        appendNumber(out, s.points[p][1]);
        out += ' ';
        appendNumber(out, s.points[p][2]);
        out += '\n';
    }
    const long long nc = static_cast<long long>(f.corners.size());
    out += "VERTICES ";
    appendLabel(out, nc);
    out += ' ';
    appendLabel(out, 2 * nc);
    out += '\n';
    for (label c : f.corners)
    {
        out += "1 ";
        appendLabel(out, local[c]);
        out += '\n';
    }
    out += "LINES ";
    appendLabel(out, f.nEdges());
    out += ' ';
    appendLabel(out, 3ll * f.nEdges());
    out += '\n';
    for (const auto& e : f.edges)
    {
        out += "2 ";
        appendLabel(out, local[e[0]]);
        out += ' ';
        appendLabel(out, local[e[1]]);
        out += '\n';
    }
    // Cells: corners first, then edges (VTK's order of VERTICES before LINES).
    out += "CELL_DATA ";
    appendLabel(out, nc + f.nEdges());
    out += "\nFIELD attributes 2\nchain 1 ";
    appendLabel(out, nc + f.nEdges());
    out += " int\n";
    for (long long i = 0; i < nc; ++i) out += "-1\n";
    for (label c : chainOf)
    {
        appendLabel(out, c);
        out += '\n';
    }
    out += "reason 1 ";
    appendLabel(out, nc + f.nEdges());
    out += " int\n";
    for (long long i = 0; i < nc; ++i) out += "0\n";
    for (auto r : f.reasons)
    {
        appendLabel(out, r);
        out += '\n';
    }
    return out;
}
} // namespace pm
