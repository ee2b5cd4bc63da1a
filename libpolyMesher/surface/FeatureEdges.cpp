#include "surface/FeatureEdges.hpp"

#include <algorithm>
#include <cmath>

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
} // namespace

label FeatureEdges::count(Reason r) const
{
    label n = 0;
    for (auto x : reasons) n += (x & r) != 0;
    return n;
}

FeatureEdges findFeatureEdges(const TriSurface& s, const FeatureEdgeOptions& options)
{
    FeatureEdges result;
    const SurfaceEdges edges(s);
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

    for (label e = 0; e < nE; ++e)
    {
        const label nf = edges.nFaces(e);
        const label* f = edges.facesBegin(e);
        if (nf == 1 && options.openEdges) why[e] |= FeatureEdges::open;
        if (nf > 2 && options.nonManifoldEdges) why[e] |= FeatureEdges::nonManifold;
        if (options.patchBorders)
            for (label k = 1; k < nf; ++k)
                if (s.trianglePatch[f[k]] != s.trianglePatch[f[0]])
                    why[e] |= FeatureEdges::patchBorder;
        if (nf == 2)
        {
            const Vector& n0 = unitNormal[f[0]];
            Vector n1 = unitNormal[f[1]];
            // Zero-area triangles have no normal: they cannot make an edge sharp.
            if (n0.squaredNorm() > 0 && n1.squaredNorm() > 0)
            {
                if (SurfaceEdges::direction(s, f[0], edges.edges[e]) ==
                    SurfaceEdges::direction(s, f[1], edges.edges[e]))
                    n1 = -n1;
                if (n0.dot(n1) < cosLimit) why[e] |= FeatureEdges::sharp;
            }
        }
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
