#include "layers/SurfaceOrthogonaliser.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "quality/MeshGeometry.hpp"

namespace pm
{
namespace
{
struct EdgeRef
{
    label lo, hi, face; // face: boundary index
    bool operator<(const EdgeRef& o) const
    {
        return lo != o.lo ? lo < o.lo : (hi != o.hi ? hi < o.hi : face < o.face);
    }
};

struct BoundaryEdge
{
    label a, b;   // points
    label fA, fB; // boundary faces
    bool feature;
};

// checkMesh's figures of every face: cosine of the non-orthogonality (internal faces),
// skewness (all faces), and whether its pyramids and its cells' volumes are positive.
struct FaceFigures
{
    std::vector<double> cosine, skewness;
    std::vector<char> invalid;
};

Point closestOnSegment(const Point& p, const Point& a, const Point& b)
{
    const Vector ab = b - a;
    const double t = std::clamp(ab.dot(p - a) / (ab.squaredNorm() + VSMALL), 0.0, 1.0);
    return a + t * ab;
}

FaceFigures faceFigures(const PolyMesh& m, const CellFaceAddressing& cells)
{
    std::vector<Point> fc, cc;
    std::vector<Vector> fa;
    std::vector<scalar> cv;
    computeFaceGeometry(m, fc, fa);
    computeCellGeometry(m, cells, fc, fa, cc, cv);
    const label nI = m.nInternalFaces(), nF = m.nFaces();
    FaceFigures r;
    r.cosine.assign(nI, 1.0);
    r.skewness.assign(nF, 0.0);
    r.invalid.assign(nF, 0);
    tbb::parallel_for(label(0), nF,
                      [&](label f)
                      {
                          const Vector& a = fa[f];
                          const label o = m.owner[f];
                          const double tol = 1e-12 * a.squaredNorm();
                          bool bad = a.dot(fc[f] - cc[o]) <= tol || cv[o] <= 0.0;
                          if (f < nI)
                          {
                              const label n = m.neighbour[f];
                              const Vector d = cc[n] - cc[o];
                              r.cosine[f] = a.dot(d) / (a.norm() * d.norm() + VSMALL);
                              r.skewness[f] = faceSkewness(m, f, fc[f], a, cc[o], cc[n]);
                              bad = bad || a.dot(fc[f] - cc[n]) >= -tol || cv[n] <= 0.0;
                          }
                          else
                          {
                              r.skewness[f] = boundaryFaceSkewness(m, f, fc[f], a, cc[o]);
                          }
                          r.invalid[f] = bad;
                      });
    return r;
}
} // namespace

SurfaceOrthogonaliserStats orthogonaliseLayerSurface(PolyMesh& mesh,
                                                     const std::vector<char>& layered,
                                                     const SurfaceOrthogonaliserSettings& s)
{
    SurfaceOrthogonaliserStats stats;
    const label nP = mesh.nPoints(), nI = mesh.nInternalFaces(), nB = mesh.nBoundaryFaces();
    std::vector<label> patchOf(nB, -1);
    for (label p = 0; p < static_cast<label>(mesh.patches.size()); ++p)
    {
        const Patch& patch = mesh.patches[p];
        for (label f = patch.start; f < patch.start + patch.size; ++f) patchOf[f - nI] = p;
    }
    std::vector<Point> centre(nB);
    std::vector<Vector> normal(nB);
    tbb::parallel_for(label(0), nB,
                      [&](label b)
                      {
                          Vector a;
                          faceCentreAndArea(mesh, nI + b, centre[b], a);
                          normal[b] = a / (a.norm() + VSMALL);
                      });

    // Boundary edges with their two faces; an edge of another count holds its points.
    std::vector<EdgeRef> uses;
    for (label b = 0; b < nB; ++b)
    {
        auto fv = mesh.face(nI + b);
        for (std::size_t j = 0; j < fv.size(); ++j)
        {
            const label a = fv[j], c = fv[(j + 1) % fv.size()];
            uses.push_back({std::min(a, c), std::max(a, c), b});
        }
    }
    std::sort(uses.begin(), uses.end());
    // A feature edge: two patches meet, or the faces turn by more than 30 degrees.
    const double cosFeature = std::cos(30.0 * pi / 180.0);
    std::vector<BoundaryEdge> edges;
    std::vector<char> held(nP, 0);
    for (std::size_t e = 0; e < uses.size();)
    {
        std::size_t g = e;
        while (g < uses.size() && uses[g].lo == uses[e].lo && uses[g].hi == uses[e].hi) ++g;
        if (g - e == 2)
        {
            const label fA = uses[e].face, fB = uses[e + 1].face;
            const bool feature =
                patchOf[fA] != patchOf[fB] || normal[fA].dot(normal[fB]) < cosFeature;
            edges.push_back({uses[e].lo, uses[e].hi, fA, fB, feature});
        }
        else
        {
            held[uses[e].lo] = held[uses[e].hi] = 1;
        }
        e = g;
    }
    std::vector<EdgeRef>().swap(uses);
    const label nE = static_cast<label>(edges.size());
    // CSR tables: edges of each boundary face, boundary faces and edges at each point.
    auto csr = [](label n, const std::vector<std::pair<label, label>>& pairs,
                  std::vector<label>& start, std::vector<label>& items)
    {
        start.assign(n + 1, 0);
        for (const auto& pr : pairs) ++start[pr.first + 1];
        for (label i = 0; i < n; ++i) start[i + 1] += start[i];
        items.resize(pairs.size());
        std::vector<label> fill(start.begin(), start.end() - 1);
        for (const auto& pr : pairs) items[fill[pr.first]++] = pr.second;
    };
    std::vector<label> faceEdgeStart, faceEdges, pointEdgeStart, pointEdges;
    {
        std::vector<std::pair<label, label>> fe, pe;
        for (label e = 0; e < nE; ++e)
        {
            fe.push_back({edges[e].fA, e});
            fe.push_back({edges[e].fB, e});
            pe.push_back({edges[e].a, e});
            pe.push_back({edges[e].b, e});
        }
        csr(nB, fe, faceEdgeStart, faceEdges);
        csr(nP, pe, pointEdgeStart, pointEdges);
    }
    std::vector<label> pointFaceStart, pointFaces;
    {
        std::vector<std::pair<label, label>> pf;
        for (label b = 0; b < nB; ++b)
        {
            for (label v : mesh.face(nI + b)) pf.push_back({v, b});
        }
        csr(nP, pf, pointFaceStart, pointFaces);
    }

    auto edgeCost = [&](const BoundaryEdge& e, const Point& cA, const Point& cB)
    {
        // 1 - cos of the angle between the centre line and the edge's normal: the centre
        // line's part along the edge. Across a feature edge it is the faces' stagger.
        const Vector d = cB - cA, t = mesh.points[e.b] - mesh.points[e.a];
        const double sn = d.dot(t) / (d.norm() * t.norm() + VSMALL);
        return 1.0 - std::sqrt(std::max(0.0, 1.0 - sn * sn));
    };
    auto counted = [&](const BoundaryEdge& e) { return layered[e.fA] && layered[e.fB]; };
    auto average = [&]()
    {
        double sum = 0.0;
        label n = 0;
        for (const BoundaryEdge& e : edges)
        {
            if (!counted(e)) continue;
            sum += edgeCost(e, centre[e.fA], centre[e.fB]);
            ++n;
        }
        return n ? std::acos(std::max(-1.0, 1.0 - sum / n)) * 180.0 / pi : 0.0;
    };
    stats.averageBefore = average();

    // Which points move, and how: 1 in the tangent plane, 2 along the feature line.
    enum Mode : char
    {
        Fixed = 0,
        Plane = 1,
        Line = 2
    };
    std::vector<char> mode(nP, Fixed);
    std::vector<Vector> axis1(nP, Vector::Zero()), axis2(nP, Vector::Zero());
    std::vector<label> lineEnd1(nP, -1), lineEnd2(nP, -1);
    std::vector<double> reach(nP, 0.0);
    const double cosFlat = std::cos(15.0 * pi / 180.0);
    const double cosStraight = std::cos(20.0 * pi / 180.0);
    std::vector<label> movable;
    for (label v = 0; v < nP; ++v)
    {
        const label f0 = pointFaceStart[v], f1 = pointFaceStart[v + 1];
        if (f0 == f1 || held[v]) continue;
        bool allLayered = true;
        Vector n = Vector::Zero();
        for (label k = f0; k < f1; ++k)
        {
            allLayered = allLayered && layered[pointFaces[k]];
            n += normal[pointFaces[k]];
        }
        if (!allLayered || n.norm() < VSMALL) continue;
        n.normalize();
        std::vector<label> feat;
        double length = 0.0;
        for (label k = pointEdgeStart[v]; k < pointEdgeStart[v + 1]; ++k)
        {
            const BoundaryEdge& e = edges[pointEdges[k]];
            length += (mesh.points[e.b] - mesh.points[e.a]).norm();
            if (e.feature) feat.push_back(e.a == v ? e.b : e.a);
        }
        const label nEdges = pointEdgeStart[v + 1] - pointEdgeStart[v];
        if (nEdges == 0) continue;
        reach[v] = s.maxMoveFraction * length / nEdges;
        const double tolerance = s.surfaceTolerance * length / nEdges;
        if (feat.empty())
        {
            bool flat = true;
            for (label k = f0; k < f1; ++k) flat = flat && normal[pointFaces[k]].dot(n) >= cosFlat;
            if (!flat) continue;
            const Vector ref = std::abs(n.x()) < 0.6   ? Vector(1, 0, 0)
                               : std::abs(n.y()) < 0.6 ? Vector(0, 1, 0)
                                                       : Vector(0, 0, 1);
            axis1[v] = n.cross(ref).normalized();
            axis2[v] = n.cross(axis1[v]);
            mode[v] = Plane;
            // The tangent plane leaves a curved surface by about k r^2 / 2 at a distance r:
            // the curvature k from the neighbours' heights above the plane, and r held to
            // keep that below surfaceTolerance of the edge length.
            double curvature = 0.0;
            for (label k = pointEdgeStart[v]; k < pointEdgeStart[v + 1]; ++k)
            {
                const BoundaryEdge& e = edges[pointEdges[k]];
                const Vector d = mesh.points[e.a == v ? e.b : e.a] - mesh.points[v];
                const double h = std::abs(d.dot(n));
                const double r2 = (d - d.dot(n) * n).squaredNorm();
                if (r2 > VSMALL) curvature = std::max(curvature, 2.0 * h / r2);
            }
            if (curvature > VSMALL)
                reach[v] = std::min(reach[v], std::sqrt(2.0 * tolerance / curvature));
        }
        else if (feat.size() == 2)
        {
            const Vector t1 = (mesh.points[feat[0]] - mesh.points[v]).normalized();
            const Vector t2 = (mesh.points[feat[1]] - mesh.points[v]).normalized();
            if (t1.dot(t2) > -cosStraight) continue;
            lineEnd1[v] = feat[0];
            lineEnd2[v] = feat[1];
            mode[v] = Line;
            // On a chord of length l a distance r from its end, a curved line is about
            // r l k / 2 away (k: the turn between the two edges over their mean length).
            const double l1 = (mesh.points[feat[0]] - mesh.points[v]).norm();
            const double l2 = (mesh.points[feat[1]] - mesh.points[v]).norm();
            const double turn = std::acos(std::clamp(-t1.dot(t2), -1.0, 1.0));
            const double curvature = 2.0 * turn / (l1 + l2 + VSMALL);
            if (curvature > VSMALL)
                reach[v] = std::min(reach[v], 2.0 * tolerance / (curvature * std::max(l1, l2)));
        }
        if (mode[v] != Fixed) movable.push_back(v);
    }
    stats.nMovable = static_cast<label>(movable.size());
    const std::vector<Point> original = mesh.points;
    // A line point goes onto its feature line's two edges as they were (the fitted line);
    // a plane point stays in its tangent plane.
    auto onSurface = [&](label v, const Point& y)
    {
        if (mode[v] != Line) return y;
        const Point a = closestOnSegment(y, original[v], original[lineEnd1[v]]);
        const Point b = closestOnSegment(y, original[v], original[lineEnd2[v]]);
        return (y - a).squaredNorm() <= (y - b).squaredNorm() ? a : b;
    };

    // The cost of the edges of the faces around v with v at x.
    std::vector<label> localEdges;
    std::vector<Point> localCentre;
    auto gatherEdges = [&](label v)
    {
        localEdges.clear();
        for (label k = pointFaceStart[v]; k < pointFaceStart[v + 1]; ++k)
        {
            const label b = pointFaces[k];
            for (label j = faceEdgeStart[b]; j < faceEdgeStart[b + 1]; ++j)
            {
                if (counted(edges[faceEdges[j]])) localEdges.push_back(faceEdges[j]);
            }
        }
        std::sort(localEdges.begin(), localEdges.end());
        localEdges.erase(std::unique(localEdges.begin(), localEdges.end()), localEdges.end());
    };
    auto localCost = [&](label v, const Point& x)
    {
        const Point saved = mesh.points[v];
        mesh.points[v] = x;
        const label f0 = pointFaceStart[v], f1 = pointFaceStart[v + 1];
        localCentre.resize(f1 - f0);
        for (label k = f0; k < f1; ++k)
        {
            Vector a;
            faceCentreAndArea(mesh, nI + pointFaces[k], localCentre[k - f0], a);
        }
        auto centreOf = [&](label b) -> const Point&
        {
            for (label k = f0; k < f1; ++k)
            {
                if (pointFaces[k] == b) return localCentre[k - f0];
            }
            return centre[b];
        };
        double sum = 0.0;
        for (label e : localEdges)
        {
            sum += edgeCost(edges[e], centreOf(edges[e].fA), centreOf(edges[e].fB));
        }
        mesh.points[v] = saved;
        return sum;
    };
    const double steps[] = {1.0, 0.5, 0.25, 0.125};
    // A point is tried again only once a point its cost depends on has moved since its last
    // try (the same outcome otherwise: no move), which saves most of the later sweeps.
    std::vector<char> dirty(nP, 1);
    for (int sweep = 0; sweep < s.nSweeps; ++sweep)
    {
        label nMoves = 0;
        for (label v : movable)
        {
            if (!dirty[v]) continue;
            dirty[v] = 0;
            gatherEdges(v);
            const Point x = mesh.points[v];
            const double c0 = localCost(v, x);
            if (c0 < 1e-6) continue;
            double best = c0;
            Point bestX = x;
            auto tryAt = [&](const Point& target)
            {
                const Point y = onSurface(v, target);
                if ((y - original[v]).norm() > reach[v]) return;
                const double c = localCost(v, y);
                if (c < best)
                {
                    best = c;
                    bestX = y;
                }
            };
            if (mode[v] == Plane)
            {
                const double h = 1e-4 * reach[v];
                const double g1 = localCost(v, x + h * axis1[v]) - localCost(v, x - h * axis1[v]);
                const double g2 = localCost(v, x + h * axis2[v]) - localCost(v, x - h * axis2[v]);
                const Vector g = g1 * axis1[v] + g2 * axis2[v];
                if (g.norm() < VSMALL) continue;
                const Vector dir = -g.normalized();
                for (double f : steps) tryAt(x + 0.5 * f * reach[v] * dir);
            }
            else
            {
                for (label q : {lineEnd1[v], lineEnd2[v]})
                {
                    // Towards a neighbour on the line, onto the line as it was.
                    const Vector u = original[q] - x;
                    for (double f : steps) tryAt(x + 0.25 * f * u);
                }
            }
            if (best < c0 - 1e-12 * (1.0 + c0))
            {
                mesh.points[v] = bestX;
                for (label k = pointFaceStart[v]; k < pointFaceStart[v + 1]; ++k)
                {
                    const label b = pointFaces[k];
                    Vector a;
                    faceCentreAndArea(mesh, nI + b, centre[b], a);
                    // The costs that changed: of the edges of b, in the points of their faces.
                    for (label j = faceEdgeStart[b]; j < faceEdgeStart[b + 1]; ++j)
                    {
                        const BoundaryEdge& e = edges[faceEdges[j]];
                        for (label g : {e.fA, e.fB})
                        {
                            for (label w : mesh.face(nI + g)) dirty[w] = 1;
                        }
                    }
                }
                ++nMoves;
            }
        }
        if (nMoves == 0) break;
    }

    // The cells around the moved points, as checkMesh sees them: a face worse than before
    // and beyond the bounds (or a pyramid not positive) puts back the moved points of its
    // cells; after a few rounds, every point goes back.
    const CellFaceAddressing cells = makeCellFaceAddressing(mesh);
    const std::vector<Point> moved = mesh.points;
    mesh.points = original;
    const FaceFigures before = faceFigures(mesh, cells);
    mesh.points = moved;
    const double cosBound = std::cos(s.maxNonOrthogonality * pi / 180.0);
    std::vector<char> restore(nP, 0);
    for (int round = 0;; ++round)
    {
        const FaceFigures now = faceFigures(mesh, cells);
        std::fill(restore.begin(), restore.end(), 0);
        label nBad = 0;
        for (label f = 0; f < mesh.nFaces(); ++f)
        {
            bool bad = now.invalid[f] && !before.invalid[f];
            bad = bad || now.skewness[f] > std::max(s.maxSkewness, before.skewness[f]) + 1e-12;
            if (f < nI) bad = bad || now.cosine[f] < std::min(cosBound, before.cosine[f]) - 1e-12;
            if (!bad) continue;
            ++nBad;
            const label own = mesh.owner[f];
            const label nei = f < nI ? mesh.neighbour[f] : own;
            for (label c : {own, nei})
            {
                for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                {
                    for (label v : mesh.face(*fp)) restore[v] = 1;
                }
            }
        }
        if (nBad == 0) break;
        label nBack = 0;
        for (label v = 0; v < nP; ++v)
        {
            if ((restore[v] || round >= 8) && mesh.points[v] != original[v])
            {
                mesh.points[v] = original[v];
                ++nBack;
            }
        }
        stats.nUndone += nBack;
        if (nBack == 0) break;
    }
    for (label v : movable) stats.nMoved += mesh.points[v] != original[v];
    tbb::parallel_for(label(0), nB,
                      [&](label b)
                      {
                          Vector a;
                          faceCentreAndArea(mesh, nI + b, centre[b], a);
                      });
    stats.averageAfter = average();
    return stats;
}
} // namespace pm
