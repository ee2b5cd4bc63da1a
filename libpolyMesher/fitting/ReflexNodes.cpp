#include "fitting/ReflexNodes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace pm
{
namespace
{
// A chain that ends at a node point: its curve, and the chain's next point from there.
struct ChainEnd
{
    std::size_t curve = 0;
    bool atStart = true;
    label next = noLabel;      // the chain's second point from the node
    Point curveNext;           // the curve's second point from the node (a surface point)
    std::size_t chainSize = 0; // points in the chain
};

// The neighbour of a in face f other than p.
label otherNeighbour(std::span<const label> f, label a, label p)
{
    const auto [before, after] = faceNeighbours(f, a);
    return before == p ? after : before;
}
} // namespace

ReflexNodeResult openReflexNodes(PolyMesh& mesh, const MeshAddressing& addr, const TriSurface& s,
                                 const std::vector<label>& triangleRegion, const FeatureCurves& fc,
                                 MeshFeatureChains& mc, const std::vector<char>& fixed,
                                 const ReflexNodeOptions& options, FittingGeometry& geom)
{
    ReflexNodeResult res;
    const label nNodes = static_cast<label>(std::min(fc.nodes.size(), mc.nodePoint.size()));
    auto surfacePointOf = [&](label n) {
        return n < static_cast<label>(fc.nodeSurfacePoint.size()) ? fc.nodeSurfacePoint[n]
                                                                  : noLabel;
    };
    // The surface triangles round each meshed node's surface point.
    std::map<label, std::vector<label>> trianglesAt; // surface point -> triangles
    for (label n = 0; n < nNodes; ++n)
        if (mc.nodePoint[n] != noLabel && surfacePointOf(n) != noLabel)
            trianglesAt[surfacePointOf(n)];
    for (label t = 0; t < s.nTriangles() && !trianglesAt.empty(); ++t)
        for (label v : s.triangles[t])
        {
            const auto it = trianglesAt.find(v);
            if (it != trianglesAt.end()) it->second.push_back(t);
        }
    // Cells a merge changed: a later node next to them would read stale addressing.
    std::vector<char> touched(mesh.nCells(), 0);
    const double reflex = options.minReflexAngle * M_PI / 180.0;

    // The face of node point p whose two edges at p are the first edges of the chains of
    // e1 and e2, noLabel if none.
    auto faceBetween = [&](label p, const ChainEnd& e1, const ChainEnd& e2)
    {
        for (label f : addr.pointBoundaryFaces[p])
        {
            const auto [x, y] = faceNeighbours(mesh.face(f), p);
            if ((x == e1.next && y == e2.next) || (x == e2.next && y == e1.next)) return f;
        }
        return noLabel;
    };
    // Gives node n's point p a second face in the reflex sector between the curves of
    // border (its only face there is wrap; normal: the region's there): merges p with one of
    // the two chains' next points whose third boundary face lies in the sector (the face
    // across its edge that is not a chain edge, held by wrap).
    auto open = [&](label n, label p, label wrap, const std::array<const ChainEnd*, 2>& border,
                    Vector normal)
    {
        for (const ChainEnd* e : border)
        {
            const label a = e->next;
            if (e->chainSize < 3 || fixed[a]) continue;
            if (addr.pointBoundaryFaces[a].size() != 3) continue;
            std::vector<label>& chain = mc.chains[e->curve];
            const label afterA = e->atStart ? chain[2] : chain[chain.size() - 3];
            // b: a's neighbour in the wrapping face, joined to the node point after.
            const label b = otherNeighbour(mesh.face(wrap), a, p);
            if (b == afterA) continue; // that face's edge at a is the chain's
            const std::vector<label> cells = cellsOfPoints(addr, p, a);
            if (std::any_of(cells.begin(), cells.end(), [&](label c) { return touched[c]; }))
                continue;
            // The node point goes where it was, half way, or where the other point was.
            std::optional<EdgeMerge> m =
                mergeEdgeKeepingCells(mesh, addr, p, a, cells, options.minTetQuality, geom);
            if (!m) continue;
            res.merges.push_back(std::move(*m));
            // The node point's new edge (to b) goes along the bisector of the sector, away
            // from both bordering curves, in the region's tangent plane.
            const Point& node = fc.nodes[n];
            Vector bisector = -((border[0]->curveNext - node).normalized() +
                                (border[1]->curveNext - node).normalized());
            if (normal.norm() > 0.0) normal.normalize();
            bisector -= bisector.dot(normal) * normal;
            if (bisector.norm() > 1e-6)
            {
                const double reach = (mesh.points[b] - mesh.points[p]).norm();
                res.splitTargets.emplace_back(b, node + reach * bisector.normalized());
            }
            for (label c : cells) touched[c] = 1;
            if (e->atStart)
                chain.erase(chain.begin() + 1);
            else
                chain.erase(chain.end() - 2);
            ++res.nOpened;
            return;
        }
    };

    for (label n = 0; n < nNodes; ++n)
    {
        const label p = mc.nodePoint[n];
        if (p == noLabel || fixed[p]) continue;
        std::vector<ChainEnd> ends;
        for (std::size_t c = 0; c < mc.chains.size(); ++c)
        {
            const std::vector<label>& chain = mc.chains[c];
            const FeatureCurve& curve = fc.curves[c];
            if (chain.size() < 2 || curve.points.size() < 2) continue;
            if (curve.startNode == n && chain.front() == p)
                ends.push_back({c, true, chain[1], curve.points[1], chain.size()});
            if (curve.endNode == n && chain.back() == p)
                ends.push_back({c, false, chain[chain.size() - 2],
                                curve.points[curve.points.size() - 2], chain.size()});
        }
        if (ends.size() < 2) continue;
        const Point& node = fc.nodes[n];
        const label v = surfacePointOf(n);
        if (v == noLabel)
        {
            // A node of the crossing curves (no surface point, no regions round it): a face
            // between two chains is the only one of a reflex sector when it lies on the far
            // side of the node from the two curves' directions.
            for (std::size_t i = 0; i < ends.size(); ++i)
                for (std::size_t j = i + 1; j < ends.size(); ++j)
                {
                    const label wrap = faceBetween(p, ends[i], ends[j]);
                    if (wrap == noLabel) continue;
                    const Vector t = (ends[i].curveNext - node).normalized() +
                                     (ends[j].curveNext - node).normalized();
                    Point centre;
                    Vector area;
                    faceCentreAndArea(mesh.points, mesh.face(wrap), centre, area);
                    if (t.norm() < 0.1 || (centre - node).dot(t) >= 0.0) continue;
                    ++res.nReflexNodes;
                    open(n, p, wrap, {&ends[i], &ends[j]}, area);
                }
            continue;
        }
        const std::vector<label>& tris = trianglesAt[v];
        // Each region's angle round the node.
        std::map<label, double> angle;
        for (label t : tris)
        {
            const auto& tr = s.triangles[t];
            const int k = tr[0] == v ? 0 : (tr[1] == v ? 1 : 2);
            const Vector e1 = s.points[tr[(k + 1) % 3]] - s.points[v];
            const Vector e2 = s.points[tr[(k + 2) % 3]] - s.points[v];
            const double l = e1.norm() * e2.norm();
            if (l <= 0.0) continue;
            angle[triangleRegion[t]] += std::acos(std::clamp(e1.dot(e2) / l, -1.0, 1.0));
        }
        for (const auto& [region, a] : angle)
        {
            if (a < reflex) continue;
            // The two curves bordering the region at the node: their first edge is an edge
            // of one of its triangles there.
            std::vector<const ChainEnd*> border;
            for (const ChainEnd& e : ends)
            {
                bool borders = false;
                for (label t : tris)
                {
                    if (triangleRegion[t] != region) continue;
                    for (label w : s.triangles[t])
                        borders = borders || (w != v && s.points[w] == e.curveNext);
                }
                if (borders) border.push_back(&e);
            }
            if (border.size() != 2) continue;
            // The face of the node point between those two chains: the region's only face
            // there, wrapping round the node.
            const label wrap = faceBetween(p, *border[0], *border[1]);
            if (wrap == noLabel) continue;
            ++res.nReflexNodes;
            Vector normal = Vector::Zero();
            for (label t : tris)
                if (triangleRegion[t] == region) normal += s.areaNormal(t);
            open(n, p, wrap, {border[0], border[1]}, normal);
        }
    }
    return res;
}

std::vector<label> cellsOfPoints(const MeshAddressing& addr, label p, label q)
{
    std::vector<label> cells;
    for (label x : {p, q})
        for (label c : addr.pointCells[x]) cells.push_back(c);
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
}

std::optional<EdgeMerge> mergeEdgeKeepingCells(PolyMesh& mesh, const MeshAddressing& addr,
                                               label kept, label removed,
                                               const std::vector<label>& cells,
                                               double minTetQuality, FittingGeometry& geom)
{
    std::vector<label> faces;
    std::vector<double> qualityBefore;
    for (label c : cells)
    {
        for (label f : addr.cellFaces[c]) faces.push_back(f);
        qualityBefore.push_back(cellShape(mesh, addr, mesh.points, c).tetQuality);
    }
    const Point from = mesh.points[kept];
    std::optional<std::vector<FaceEdit>> before = mergeEdgePoints(mesh, faces, kept, removed);
    if (!before) return std::nullopt;
    bool valid = false;
    for (const Point& x : {from, Point(0.5 * (from + mesh.points[removed])), mesh.points[removed]})
    {
        mesh.points[kept] = x;
        valid = true;
        for (std::size_t i = 0; i < cells.size() && valid; ++i)
        {
            const double q = cellShape(mesh, addr, mesh.points, cells[i]).tetQuality;
            valid = q >= std::min(minTetQuality, qualityBefore[i]) && q > 0.0;
        }
        if (valid) break;
    }
    const Point to = mesh.points[kept];
    mesh.points[kept] = from;
    if (!valid)
    {
        replaceFaces(mesh, *before);
        return std::nullopt;
    }
    if (to != from)
    {
        geom.recordStart(kept, from);
        mesh.points[kept] = to;
    }
    EdgeMerge m{kept, removed, std::move(*before), {}};
    for (const FaceEdit& fe : m.before)
    {
        const auto fv = mesh.face(fe.face);
        m.after.push_back({fe.face, std::vector<label>(fv.begin(), fv.end())});
    }
    return m;
}

bool undoEdgeMerges(PolyMesh& mesh, const std::vector<EdgeMerge>& merges)
{
    if (merges.empty()) return true;
    // The faces holding a merge's kept point, from one pass over the faces: every face a
    // merge changed holds its kept point after it, or the point a later merge kept instead.
    std::vector<label> kept;
    for (const EdgeMerge& m : merges) kept.push_back(m.kept);
    std::sort(kept.begin(), kept.end());
    kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
    std::vector<label> candidates;
    for (label f = 0; f < mesh.nFaces(); ++f)
        for (label v : mesh.face(f))
            if (std::binary_search(kept.begin(), kept.end(), v))
            {
                candidates.push_back(f);
                break;
            }
    // Undone last first, into a pending list (one pass over the face arrays at the end): a
    // face's content is its pending one if it has one.
    std::map<label, std::vector<label>> pending;
    for (auto m = merges.rbegin(); m != merges.rend(); ++m)
    {
        for (std::size_t i = 0; i < m->after.size(); ++i)
        {
            const std::vector<label>& now = m->after[i].vertices;
            label found = noLabel;
            for (label f : candidates)
            {
                const auto it = pending.find(f);
                const std::span<const label> fv =
                    it != pending.end() ? std::span<const label>(it->second) : mesh.face(f);
                if (std::equal(fv.begin(), fv.end(), now.begin(), now.end()))
                {
                    found = f;
                    break;
                }
            }
            if (found == noLabel) return false;
            pending[found] = m->before[i].vertices;
        }
    }
    std::vector<FaceEdit> back;
    for (auto& [f, vertices] : pending) back.push_back({f, std::move(vertices)});
    replaceFaces(mesh, back);
    return true;
}
} // namespace pm
