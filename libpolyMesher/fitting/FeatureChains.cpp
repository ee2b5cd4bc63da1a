#include "fitting/FeatureChains.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "fitting/NearestSurface.hpp"

namespace pm
{
double FeatureCurve::nearestParameter(const Point& p, double& distance) const
{
    double best = GREAT, bestS = 0.0;
    for (std::size_t i = 0; i + 1 < points.size(); ++i)
    {
        const Vector d = points[i + 1] - points[i];
        const double l2 = d.squaredNorm();
        const double t = l2 > VSMALL ? std::clamp((p - points[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
        const double dist = (points[i] + t * d - p).norm();
        if (dist < best)
        {
            best = dist;
            bestS = arcLength[i] + t * (arcLength[i + 1] - arcLength[i]);
        }
    }
    distance = best;
    return bestS;
}

Point FeatureCurve::at(double s) const
{
    if (points.size() < 2 || s <= 0.0) return points.front();
    if (s >= length()) return points.back();
    const auto it = std::upper_bound(arcLength.begin(), arcLength.end(), s);
    const std::size_t i = std::min<std::size_t>(it - arcLength.begin(), points.size() - 1) - 1;
    const double l = arcLength[i + 1] - arcLength[i];
    const double t = l > VSMALL ? (s - arcLength[i]) / l : 0.0;
    return points[i] + t * (points[i + 1] - points[i]);
}

namespace
{
// The indices at which a closed polyline of n + 1 points (the last repeats the first) is
// cut into three pieces of about equal length: 0 and n at the ends, two strictly between.
std::array<std::size_t, 4> loopCuts(const std::vector<double>& arc)
{
    const std::size_t n = arc.size() - 1;
    std::array<std::size_t, 4> cut{0, 0, 0, n};
    for (int k = 1; k <= 2; ++k)
    {
        const double want = arc.back() * k / 3.0;
        std::size_t best = cut[k - 1] + 1;
        for (std::size_t i = best; i + (3 - k) <= n; ++i)
            if (std::abs(arc[i] - want) < std::abs(arc[best] - want)) best = i;
        cut[k] = best;
    }
    return cut;
}
} // namespace

FeatureCurves featureCurves(const TriSurface& s, const std::vector<std::vector<label>>& chains,
                            const std::vector<signed char>& outwardSign)
{
    FeatureCurves fc;
    // Triangles of each edge of the chains (ascending), for the convexity of the curves:
    // of the chains' edges only (a map of every edge of the surface was 90 bytes an edge,
    // half a gigabyte and most of the feature stage's time on a 5-million-triangle surface).
    std::vector<std::pair<label, label>> chainEdges;
    for (const std::vector<label>& sp : chains)
        for (std::size_t i = 1; i < sp.size(); ++i)
            chainEdges.push_back(std::minmax(sp[i - 1], sp[i]));
    std::sort(chainEdges.begin(), chainEdges.end());
    chainEdges.erase(std::unique(chainEdges.begin(), chainEdges.end()), chainEdges.end());
    auto chainEdge = [&](label a, label b) -> label
    {
        const std::pair<label, label> e(std::min(a, b), std::max(a, b));
        const auto it = std::lower_bound(chainEdges.begin(), chainEdges.end(), e);
        return it != chainEdges.end() && *it == e ? static_cast<label>(it - chainEdges.begin())
                                                  : noLabel;
    };
    std::vector<std::vector<label>> edgeTris(chainEdges.size());
    if (!chainEdges.empty())
    {
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            const auto& tr = s.triangles[t];
            for (int k = 0; k < 3; ++k)
            {
                const label e = chainEdge(tr[k], tr[(k + 1) % 3]);
                if (e != noLabel) edgeTris[e].push_back(t);
            }
        }
    }
    auto normal = [&](label t)
    {
        const auto& tr = s.triangles[t];
        return Vector((s.points[tr[1]] - s.points[tr[0]]).cross(s.points[tr[2]] - s.points[tr[0]]));
    };
    auto centre = [&](label t)
    {
        const auto& tr = s.triangles[t];
        return Point((s.points[tr[0]] + s.points[tr[1]] + s.points[tr[2]]) / 3.0);
    };
    std::map<label, label> nodeOf; // surface point -> node
    auto node = [&](label sp)
    {
        auto it = nodeOf.find(sp);
        if (it != nodeOf.end()) return it->second;
        fc.nodes.push_back(s.points[sp]);
        fc.nodeSurfacePoint.push_back(sp);
        const label n = static_cast<label>(fc.nodes.size()) - 1;
        nodeOf[sp] = n;
        return n;
    };
    auto addCurve = [&](const std::vector<label>& sp, std::size_t from, std::size_t to)
    {
        FeatureCurve c;
        int nConcave = 0, nConvex = 0;
        for (std::size_t i = from; i <= to; ++i)
        {
            c.points.push_back(s.points[sp[i]]);
            c.arcLength.push_back(i == from ? 0.0
                                            : c.arcLength.back() +
                                                  (s.points[sp[i]] - s.points[sp[i - 1]]).norm());
            if (i == from) continue;
            const std::vector<label>& tris = edgeTris[chainEdge(sp[i - 1], sp[i])];
            if (tris.size() != 2) continue;
            label t1 = tris[0], t2 = tris[1];
            auto sign = [&](label t) { return outwardSign.empty() ? 1 : int(outwardSign[t]); };
            if (sign(t1) == 0) std::swap(t1, t2);
            // Outward normals: the meshed side is behind them; the edge is concave from
            // there when each triangle lies in front of the other's plane.
            const double side =
                (centre(t2) - centre(t1)).dot(normal(t1)) * (sign(t1) == 0 ? 1 : sign(t1));
            if (side > 0)
                ++nConcave;
            else if (side < 0)
                ++nConvex;
        }
        c.concave = nConcave > nConvex;
        c.startNode = node(sp[from]);
        c.endNode = node(sp[to]);
        fc.nConcave += c.concave;
        fc.curves.push_back(std::move(c));
    };
    for (const std::vector<label>& sp : chains)
    {
        if (sp.size() < 2) continue;
        const bool closed = sp.front() == sp.back();
        if (!closed)
        {
            addCurve(sp, 0, sp.size() - 1);
            continue;
        }
        // A closed loop is cut at three points spread along it (a loop needs at least
        // three mesh edges; each piece then runs between two distinct nodes).
        std::vector<double> arc{0.0};
        for (std::size_t i = 1; i < sp.size(); ++i)
            arc.push_back(arc.back() + (s.points[sp[i]] - s.points[sp[i - 1]]).norm());
        if (sp.size() - 1 < 3) continue;
        const auto cut = loopCuts(arc);
        for (int k = 0; k < 3; ++k) addCurve(sp, cut[k], cut[k + 1]);
    }
    return fc;
}

std::size_t appendCrossingCurves(FeatureCurves& fc, const std::vector<IntersectionCurve>& crossings,
                                 const std::vector<char>& concave)
{
    const std::size_t first = fc.curves.size();
    // Ends of crossing curves are crossing points computed once each, so equal coordinates
    // are the same point.
    auto less = [](const Point& a, const Point& b)
    { return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]); };
    std::map<Point, label, decltype(less)> nodeAt(less);
    auto node = [&](const Point& p)
    {
        const auto [it, added] = nodeAt.emplace(p, static_cast<label>(fc.nodes.size()));
        if (added) fc.nodes.push_back(p);
        return it->second;
    };
    bool isConcave = false; // of the crossing curve being cut
    auto addCurve = [&](const std::vector<Point>& pts, const std::vector<double>& arc,
                        std::size_t from, std::size_t to)
    {
        FeatureCurve c;
        c.concave = isConcave;
        fc.nConcave += isConcave;
        c.points.assign(pts.begin() + from, pts.begin() + to + 1);
        for (std::size_t i = from; i <= to; ++i) c.arcLength.push_back(arc[i] - arc[from]);
        c.startNode = node(pts[from]);
        c.endNode = node(pts[to]);
        fc.curves.push_back(std::move(c));
    };
    for (std::size_t xi = 0; xi < crossings.size(); ++xi)
    {
        const IntersectionCurve& x = crossings[xi];
        isConcave = !concave.empty() && concave[xi];
        std::vector<Point> pts = x.points;
        if (pts.size() < 2) continue;
        const std::size_t n = pts.size() - 1; // segments
        // Where the crossing turns sharply (a corner of the crease: a part's edge pierces
        // the other part there) it is cut, so the corner becomes a node.
        auto turns = [&](std::size_t i) // at pts[i], between its two segments
        {
            const Vector a = pts[i] - pts[i == 0 ? n - 1 : i - 1];
            const Vector b = pts[i == n ? 1 : i + 1] - pts[i];
            return a.dot(b) < std::cos(45.0 * M_PI / 180.0) * a.norm() * b.norm();
        };
        std::vector<std::size_t> cuts;
        for (std::size_t i = x.closed ? 0 : 1; i < n; ++i)
            if (turns(i)) cuts.push_back(i);
        if (x.closed)
        {
            if (n < 3) continue; // a loop needs three pieces
            // Start the loop at a corner if it has one.
            if (!cuts.empty() && cuts.front() != 0)
            {
                const std::size_t r = cuts.front();
                std::vector<Point> rotated(pts.begin() + r, pts.end() - 1);
                rotated.insert(rotated.end(), pts.begin(), pts.begin() + r + 1);
                pts.swap(rotated);
                for (std::size_t& c : cuts) c = (c + n - r) % n;
                std::sort(cuts.begin(), cuts.end());
            }
            if (cuts.empty() || cuts.front() != 0) cuts.insert(cuts.begin(), 0);
        }
        else
            cuts.insert(cuts.begin(), 0);
        cuts.push_back(n);
        std::vector<double> arc{0.0};
        for (std::size_t i = 1; i < pts.size(); ++i)
            arc.push_back(arc.back() + (pts[i] - pts[i - 1]).norm());
        // A loop in fewer than three pieces: the longest piece is halved until it has three.
        while (x.closed && cuts.size() < 4)
        {
            std::size_t longest = 0;
            for (std::size_t k = 1; k + 1 < cuts.size(); ++k)
                if (arc[cuts[k + 1]] - arc[cuts[k]] > arc[cuts[longest + 1]] - arc[cuts[longest]])
                    longest = k;
            const std::size_t lo = cuts[longest], hi = cuts[longest + 1];
            if (hi - lo < 2) break;
            const double want = 0.5 * (arc[lo] + arc[hi]);
            std::size_t mid = lo + 1;
            for (std::size_t i = lo + 1; i < hi; ++i)
                if (std::abs(arc[i] - want) < std::abs(arc[mid] - want)) mid = i;
            cuts.insert(cuts.begin() + longest + 1, mid);
        }
        if (x.closed && cuts.size() < 4) continue;
        for (std::size_t k = 0; k + 1 < cuts.size(); ++k) addCurve(pts, arc, cuts[k], cuts[k + 1]);
    }
    return first;
}

std::size_t cutCurvesAtNodes(FeatureCurves& fc, std::size_t nCurves, std::size_t firstNode,
                             double tol)
{
    std::vector<FeatureCurve> out;
    std::size_t nOut = 0;
    for (std::size_t c = 0; c < fc.curves.size(); ++c)
    {
        if (c >= nCurves)
        {
            out.push_back(std::move(fc.curves[c]));
            continue;
        }
        FeatureCurve& curve = fc.curves[c];
        BoundBox box;
        for (const Point& p : curve.points) box.add(p);
        box = box.inflated(tol);
        // (arc length, node) of the nodes on the curve, in order along it.
        std::vector<std::pair<double, label>> at;
        for (std::size_t n = firstNode; n < fc.nodes.size(); ++n)
        {
            const Point& x = fc.nodes[n];
            if (!box.contains(x)) continue;
            double d;
            const double sx = curve.nearestParameter(x, d);
            if (d > tol || sx <= tol || sx >= curve.length() - tol) continue;
            at.emplace_back(sx, static_cast<label>(n));
        }
        if (at.empty())
        {
            out.push_back(std::move(curve));
            ++nOut;
            continue;
        }
        std::sort(at.begin(), at.end());
        // The pieces between consecutive cuts, each from its own polyline points.
        double from = 0.0;
        label fromNode = curve.startNode;
        at.emplace_back(curve.length(), curve.endNode);
        for (const auto& [to, toNode] : at)
        {
            if (to - from <= tol) continue;
            FeatureCurve piece;
            piece.concave = curve.concave;
            piece.startNode = fromNode;
            piece.endNode = toNode;
            piece.points.push_back(fromNode == curve.startNode ? curve.points.front()
                                                               : fc.nodes[fromNode]);
            piece.arcLength.push_back(0.0);
            for (std::size_t i = 0; i < curve.points.size(); ++i)
            {
                const double si = curve.arcLength[i];
                if (si <= from + tol || si >= to - tol) continue;
                piece.points.push_back(curve.points[i]);
                piece.arcLength.push_back(si - from);
            }
            piece.points.push_back(toNode == curve.endNode ? curve.points.back()
                                                           : fc.nodes[toNode]);
            piece.arcLength.push_back(to - from);
            out.push_back(std::move(piece));
            ++nOut;
            from = to;
            fromNode = toNode;
        }
    }
    fc.curves.swap(out);
    return nOut;
}

std::size_t dropCurves(FeatureCurves& fc, const std::vector<char>& drop)
{
    const std::size_t nN = fc.nodes.size();
    std::vector<char> used(nN, 0), ended(nN, 0);
    for (std::size_t c = 0; c < fc.curves.size(); ++c)
        for (label n : {fc.curves[c].startNode, fc.curves[c].endNode})
            if (n != noLabel) (drop[c] ? ended : used)[n] = 1;
    std::vector<label> newNode(nN, noLabel);
    std::vector<Point> nodes;
    std::vector<label> onSurface;
    for (std::size_t n = 0; n < nN; ++n)
    {
        if (ended[n] && !used[n]) continue;
        newNode[n] = static_cast<label>(nodes.size());
        nodes.push_back(fc.nodes[n]);
        if (n < fc.nodeSurfacePoint.size()) onSurface.push_back(fc.nodeSurfacePoint[n]);
    }
    std::vector<FeatureCurve> kept;
    for (std::size_t c = 0; c < fc.curves.size(); ++c)
    {
        if (drop[c]) continue;
        FeatureCurve& curve = fc.curves[c];
        if (curve.startNode != noLabel) curve.startNode = newNode[curve.startNode];
        if (curve.endNode != noLabel) curve.endNode = newNode[curve.endNode];
        kept.push_back(std::move(curve));
    }
    const std::size_t nDropped = fc.curves.size() - kept.size();
    fc.curves.swap(kept);
    fc.nodes.swap(nodes);
    fc.nodeSurfacePoint.swap(onSurface);
    fc.nConcave = 0;
    for (const FeatureCurve& c : fc.curves) fc.nConcave += c.concave;
    return nDropped;
}

MeshFeatureChains findMeshChains(const PolyMesh& mesh, const MeshAddressing& addr,
                                 const FeatureCurves& fc, const std::vector<double>& size,
                                 const std::vector<unsigned char>& pointRegions,
                                 const FeatureChainOptions& options)
{
    MeshFeatureChains res;
    const label nN = static_cast<label>(fc.nodes.size());
    const label nP = mesh.nPoints();
    res.nodePoint.assign(nN, noLabel);
    res.chains.resize(fc.curves.size());

    // Nodes: globally nearest pairs first, one mesh point per node. Where three or
    // more curves meet, a corner of a cell with three or more boundary faces there
    // comes first (any other point would leave that cell with faces on one side only,
    // flattened), and a point whose faces lie on fewer than three surface regions is
    // taken as half a cell farther.
    std::vector<int> nodeDegree(nN, 0);
    for (const FeatureCurve& c : fc.curves) ++nodeDegree[c.startNode], ++nodeDegree[c.endNode];
    std::vector<char> cellCorner(nP, 0);
    for (label p : addr.boundaryPoints)
    {
        const auto bf = addr.pointBoundaryFaces[p];
        for (std::size_t i = 0; i < bf.size() && !cellCorner[p]; ++i)
        {
            int k = 0;
            for (label f : bf) k += mesh.owner[f] == mesh.owner[bf[i]];
            cellCorner[p] = k >= 3;
        }
    }
    std::vector<std::tuple<int, double, label, label>> pairs; // tier, rank, node, point
    // The nodes binned on grids whose spacing 2^e is the power of two above a point's
    // snap radius, one grid per e, built when first needed: a point looks at the 27
    // grid cells around it, not at every node (motorBike: 37 k nodes, 160 k points).
    // Keys are hashed, so a collision only adds candidates the distance test drops.
    std::map<int, std::unordered_map<std::uint64_t, std::vector<label>>> grids;
    auto cellKey = [](std::int64_t i, std::int64_t j, std::int64_t k)
    {
        return static_cast<std::uint64_t>(i) * 73856093u ^
               static_cast<std::uint64_t>(j) * 19349663u ^
               static_cast<std::uint64_t>(k) * 83492791u;
    };
    for (label p : addr.boundaryPoints)
    {
        const double r = options.maxSnapDistance * size[p];
        if (!(r > 0.0)) continue;
        int e = 0;
        std::frexp(r, &e);
        const double h = std::ldexp(1.0, e);
        auto [grid, fresh] = grids.try_emplace(e);
        if (fresh)
        {
            for (label n = 0; n < nN; ++n)
            {
                const Point& x = fc.nodes[n];
                grid->second[cellKey(static_cast<std::int64_t>(std::floor(x[0] / h)),
                                     static_cast<std::int64_t>(std::floor(x[1] / h)),
                                     static_cast<std::int64_t>(std::floor(x[2] / h)))]
                    .push_back(n);
            }
        }
        const Point& x = mesh.points[p];
        const std::int64_t ci = static_cast<std::int64_t>(std::floor(x[0] / h));
        const std::int64_t cj = static_cast<std::int64_t>(std::floor(x[1] / h));
        const std::int64_t ck = static_cast<std::int64_t>(std::floor(x[2] / h));
        for (std::int64_t di = -1; di <= 1; ++di)
            for (std::int64_t dj = -1; dj <= 1; ++dj)
                for (std::int64_t dk = -1; dk <= 1; ++dk)
                {
                    const auto cell = grid->second.find(cellKey(ci + di, cj + dj, ck + dk));
                    if (cell == grid->second.end()) continue;
                    for (label n : cell->second)
                    {
                        const double d = (x - fc.nodes[n]).norm();
                        if (d > r) continue;
                        const bool few =
                            !pointRegions.empty() && pointRegions[p] < 3 && nodeDegree[n] >= 3;
                        const int tier = nodeDegree[n] >= 3 && cellCorner[p] ? 0 : 1;
                        pairs.emplace_back(tier, d + (few ? 0.5 * size[p] : 0.0), n, p);
                    }
                }
    }
    // A node may sit in several colliding cells: each (node, point) once.
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    // Curves shorter than the cell size around their ends are below what the mesh can
    // resolve (slivers and small chamfers of CAD exports): not followed, and a node left
    // with no followed curve takes no point. The size at a node is that of its nearest
    // mesh point within reach.
    std::vector<double> nodeSize(nN, 0.0), nodeDistance(nN, GREAT);
    for (const auto& [tier, d, n, p] : pairs)
    {
        const double dn = (mesh.points[p] - fc.nodes[n]).norm();
        if (dn < nodeDistance[n]) nodeDistance[n] = dn, nodeSize[n] = size[p];
    }
    std::vector<char> followed(fc.curves.size(), 1);
    std::vector<int> nodeFollowed(nN, 0);
    for (std::size_t ci = 0; ci < fc.curves.size(); ++ci)
    {
        const FeatureCurve& c = fc.curves[ci];
        const double local = std::max(nodeSize[c.startNode], nodeSize[c.endNode]);
        if (c.length() < options.minCurveLength * local)
        {
            followed[ci] = 0;
            ++res.nShortCurves;
            continue;
        }
        ++nodeFollowed[c.startNode];
        ++nodeFollowed[c.endNode];
    }
    std::vector<char> taken(nP, 0);
    for (const auto& [tier, d, n, p] : pairs)
    {
        if (nodeFollowed[n] == 0) continue;
        if (res.nodePoint[n] != noLabel || taken[p]) continue;
        res.nodePoint[n] = p;
        taken[p] = 1;
        ++res.nCapturedNodes;
    }

    // Curves: shortest paths, the longest curves first (they have the most to lose).
    std::vector<label> order(fc.curves.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<label>(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](label a, label b)
                     { return fc.curves[a].length() > fc.curves[b].length(); });
    std::vector<char> used(nP, 0); // points of chains found so far, and node points
    for (label n = 0; n < nN; ++n)
        if (res.nodePoint[n] != noLabel) used[res.nodePoint[n]] = 1;
    auto edgeOfOneCell = [&](label p, label q)
    {
        label owners[4];
        int k = 0;
        for (label f : addr.pointBoundaryFaces[p])
        {
            const auto qf = addr.pointBoundaryFaces[q];
            if (!std::binary_search(qf.begin(), qf.end(), f)) continue;
            if (k < 4) owners[k++] = mesh.owner[f];
        }
        return k == 2 && owners[0] == owners[1];
    };
    // A turn p-q-r of a chain round a boundary face of at most four corners would leave
    // that face with three points on the curve (flat or folded once snapped).
    auto turnsRoundSmallFace = [&](label p, label q, label r)
    {
        const auto fp = addr.pointBoundaryFaces[p], fr = addr.pointBoundaryFaces[r];
        for (label f : addr.pointBoundaryFaces[q])
        {
            if (mesh.face(f).size() > 4) continue;
            if (std::binary_search(fp.begin(), fp.end(), f) &&
                std::binary_search(fr.begin(), fr.end(), f))
                return true;
        }
        return false;
    };
    // Dijkstra over directed boundary edges (state e: the edge p -> q at position e of
    // boundaryPointPoints), so the cost of a turn can depend on the edge before.
    const SparseCsrList& bpp = addr.boundaryPointPoints;
    const std::size_t nE = bpp.byRow.list.size();
    std::vector<double> cost(nE, GREAT), dist(nP, -1.0);
    std::vector<label> from(nE, noLabel);
    std::vector<label> rowOf(nE);
    for (std::size_t s = 0; s < bpp.rows.size(); ++s)
        for (label e = bpp.byRow.offsets[s]; e < bpp.byRow.offsets[s + 1]; ++e)
            rowOf[e] = bpp.rows[s];
    std::vector<label> touchedPoints, touchedEdges;
    // Rounds: the curves that found no path (their way blocked by chains found before)
    // go first in the next round; the round with the most chains is kept.
    MeshFeatureChains bestRes;
    for (int round = 0; round < 3; ++round)
    {
        res.chains.assign(fc.curves.size(), {});
        res.nCapturedCurves = 0;
        std::fill(used.begin(), used.end(), 0);
        for (label n = 0; n < nN; ++n)
            if (res.nodePoint[n] != noLabel) used[res.nodePoint[n]] = 1;
        for (label ci : order)
        {
            if (!followed[ci]) continue;
            const FeatureCurve& curve = fc.curves[ci];
            // Directions of the curve at its two ends, for the first and last edges.
            const Vector startDir =
                (curve.at(
                     std::min(curve.length(),
                              1e-3 * curve.length() + size[res.nodePoint[curve.startNode] == noLabel
                                                               ? 0
                                                               : res.nodePoint[curve.startNode]])) -
                 curve.points.front())
                    .normalized();
            const Vector endDir =
                (curve.at(
                     std::max(0.0, curve.length() - size[res.nodePoint[curve.endNode] == noLabel
                                                             ? 0
                                                             : res.nodePoint[curve.endNode]])) -
                 curve.points.back())
                    .normalized();
            const label a = res.nodePoint[curve.startNode], b = res.nodePoint[curve.endNode];
            if (a == noLabel || b == noLabel || a == b) continue;
            // Wider corridors when a narrow one holds no path (rounded corners put the node
            // points far from the curve), up to the node reach: a chain never wanders off.
            for (double corridor :
                 {options.corridor, 2.0 * options.corridor, options.maxSnapDistance})
            {
                auto distanceOf = [&](label p)
                {
                    if (dist[p] < 0.0)
                    {
                        double d;
                        curve.nearestParameter(mesh.points[p], d);
                        dist[p] = d;
                        touchedPoints.push_back(p);
                    }
                    return dist[p];
                };
                // Cost of the edge p -> q alone, or GREAT when it may not be used.
                auto edgeCost = [&](label p, label q)
                {
                    if (q != b && used[q]) return GREAT;
                    const double dq = distanceOf(q);
                    if (dq > corridor * size[q] && q != b) return GREAT;
                    const double h = std::max(0.5 * (size[p] + size[q]), VSMALL);
                    const double dm = 0.5 * (distanceOf(p) + dq) / h;
                    double w = (mesh.points[q] - mesh.points[p]).norm() *
                               (1.0 + options.distanceWeight * dm * dm);
                    // An edge between two boundary faces of one cell: along a convex curve
                    // that cell is the corner cell and wants it; along a concave one the
                    // cell would be pinched round the curve.
                    if (edgeOfOneCell(p, q)) w *= curve.concave ? 4.0 : 0.25;
                    // Leaving or reaching a node, an edge along the curve (so it does not take
                    // the way of another curve of that node).
                    const Vector e = (mesh.points[q] - mesh.points[p]).normalized();
                    if (p == a) w *= 2.0 - e.dot(startDir);
                    if (q == b) w *= 2.0 + e.dot(endDir);
                    return w;
                };
                using Item = std::pair<double, label>;
                std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
                auto relax = [&](label e, double c, label prev)
                {
                    if (c >= cost[e]) return;
                    if (cost[e] == GREAT) touchedEdges.push_back(e);
                    cost[e] = c;
                    from[e] = prev;
                    queue.push({c, e});
                };
                for (auto [e, eEnd] = bpp.range(a); e < eEnd; ++e)
                {
                    const double w = edgeCost(a, bpp.byRow.list[e]);
                    if (w < GREAT) relax(e, w, noLabel);
                }
                label last = noLabel;
                while (!queue.empty())
                {
                    const auto [c, e] = queue.top();
                    queue.pop();
                    if (c > cost[e]) continue;
                    const label p = rowOf[e], q = bpp.byRow.list[e];
                    if (q == b)
                    {
                        last = e;
                        break;
                    }
                    const double h = std::max(size[q], VSMALL);
                    for (auto [e2, e2End] = bpp.range(q); e2 < e2End; ++e2)
                    {
                        const label r = bpp.byRow.list[e2];
                        if (r == p) continue;
                        double w = edgeCost(q, r);
                        if (w == GREAT) continue;
                        // Not along a concave curve: there the detour costs more of the
                        // curve than the flat face (cut cube: 28 -> 20 of 117 samples missed).
                        if (!curve.concave && turnsRoundSmallFace(p, q, r)) w += 10.0 * h;
                        relax(e2, c + w, e);
                    }
                }
                if (last != noLabel)
                {
                    std::vector<label> path{b};
                    for (label e = last; e != noLabel; e = from[e]) path.push_back(rowOf[e]);
                    std::reverse(path.begin(), path.end());
                    // A path may pass a point twice only through a loop, which is never
                    // cheaper; kept simple by construction of the costs.
                    for (label p : path) used[p] = 1;
                    res.chains[ci] = std::move(path);
                    ++res.nCapturedCurves;
                }
                for (label p : touchedPoints) dist[p] = -1.0;
                for (label e : touchedEdges)
                {
                    cost[e] = GREAT;
                    from[e] = noLabel;
                }
                touchedPoints.clear();
                touchedEdges.clear();
                if (last != noLabel) break;
            }
        }
        if (round == 0 || res.nCapturedCurves > bestRes.nCapturedCurves) bestRes = res;
        if (bestRes.nCapturedCurves == static_cast<label>(fc.curves.size()) - res.nShortCurves)
            break;
        std::stable_partition(order.begin(), order.end(),
                              [&](label ci) { return followed[ci] && res.chains[ci].empty(); });
    }
    return bestRes;
}

namespace
{
// Whether the corners of face f from `from` round to `to` (both excluded) hold one at
// least minDistance from the line through the two.
bool arcLeavesChord(const PolyMesh& mesh, std::span<const label> f, label from, label to,
                    double minDistance)
{
    const Point& a = mesh.points[from];
    const Vector ab = mesh.points[to] - a;
    const double l2 = std::max(ab.squaredNorm(), VSMALL);
    const std::size_t n = f.size();
    std::size_t k = std::find(f.begin(), f.end(), from) - f.begin();
    for (k = (k + 1) % n; f[k] != to; k = (k + 1) % n)
    {
        const Vector ap = mesh.points[f[k]] - a;
        if ((ap - (ap.dot(ab) / l2) * ab).norm() >= minDistance) return true;
    }
    return false;
}

// The sum of the curve's turns (radians) at its polyline corners between arc lengths s0
// and s1.
double turningAngle(const FeatureCurve& curve, double s0, double s1)
{
    double sum = 0.0;
    for (std::size_t k = 1; k + 1 < curve.points.size(); ++k)
    {
        if (curve.arcLength[k] <= s0 || curve.arcLength[k] >= s1) continue;
        const Vector u = curve.points[k] - curve.points[k - 1];
        const Vector v = curve.points[k + 1] - curve.points[k];
        const double nu = u.norm(), nv = v.norm();
        if (nu <= VSMALL || nv <= VSMALL) continue;
        sum += std::acos(std::clamp(u.dot(v) / (nu * nv), -1.0, 1.0));
    }
    return sum;
}

// 3 degrees over the chord and a chord either side of it: a circle of 60 chords' radius.
constexpr double maxStraightTurn = 3.0 * M_PI / 180.0;

// Whether the mesh is clearly concave at the curve where face f (split at p-q, detour the
// points cut out of the chain) wraps round it: seen along the curve, the cell's centre lies
// outside the angle between the detour's side and the other half's side (inside it where the
// mesh is convex; unclear where the face is flat). Where one part touches another the curve's own
// flag can be wrong: a box's edge on another box's face is convex for the box and concave
// for their union (on a T-block with a box standing on it, 692 faces split there and the
// quality guard moved 32 points off the surface).
bool concaveAtFace(const PolyMesh& mesh, const MeshAddressing& addr, label f, label p, label q,
                   std::span<const label> detour, const FeatureCurve& curve)
{
    const Point mid = 0.5 * (mesh.points[p] + mesh.points[q]);
    double d;
    const Point o = curve.at(curve.nearestParameter(mid, d));
    Vector t = mesh.points[q] - mesh.points[p];
    if (t.norm() <= VSMALL) return false;
    t.normalize();
    auto across = [&](const Point& x)
    {
        Vector v = x - o;
        return Vector(v - v.dot(t) * t);
    };
    Point side = Point::Zero();
    for (label k : detour) side += mesh.points[k];
    side /= static_cast<double>(detour.size());
    Point other = Point::Zero();
    label nOther = 0;
    const auto fv = mesh.face(f);
    for (label k : fv)
        if (k != p && k != q && std::find(detour.begin(), detour.end(), k) == detour.end())
            other += mesh.points[k], ++nOther;
    if (nOther == 0) return false;
    other /= static_cast<double>(nOther);
    // The cell's centre: the mean of its faces' corners (only its side of the curve counts).
    const label cell = mesh.owner[f];
    Point centre = Point::Zero();
    label nCorners = 0;
    for (label g : addr.cellFaces[cell])
        for (label k : mesh.face(g)) centre += mesh.points[k], ++nCorners;
    centre /= static_cast<double>(std::max<label>(nCorners, 1));
    const Vector u = across(side), v = across(other), w = across(centre);
    const double uv = u.cross(v).dot(t);
    if (std::abs(uv) <= 0.1 * u.norm() * v.norm()) return false; // nearly flat: unclear
    return u.cross(w).dot(t) * uv < 0.0 || w.cross(v).dot(t) * uv < 0.0;
}
} // namespace

WrappedFaceSplits shortcutWrappedFaces(const PolyMesh& mesh, const MeshAddressing& addr,
                                       const FeatureCurves& curves, MeshFeatureChains& mc,
                                       const std::vector<label>& keepWhole, std::size_t nCurves)
{
    WrappedFaceSplits out;
    std::unordered_set<label> splitFaces; // each face is split once
    for (std::size_t c = 0; c < std::min(nCurves, mc.chains.size()); ++c)
    {
        std::vector<label>& chain = mc.chains[c];
        if (chain.size() < 3) continue;
        const FeatureCurve& curve = curves.curves[c];
        std::vector<label> shortened{chain.front()};
        std::size_t i = 0;
        while (i + 1 < chain.size())
        {
            // The longest run of the chain along one face's edges from chain[i].
            std::size_t bestJ = i + 1;
            label bestFace = noLabel;
            const label p = chain[i];
            for (label f : addr.pointBoundaryFaces[p])
            {
                if (f >= addr.boundaryEnd ||
                    std::binary_search(keepWhole.begin(), keepWhole.end(), f))
                    continue;
                const auto fv = mesh.face(f);
                const std::size_t n = fv.size();
                const std::size_t k = std::find(fv.begin(), fv.end(), p) - fv.begin();
                for (const std::size_t step : {std::size_t(1), n - 1})
                {
                    std::size_t m = 1;
                    while (i + m < chain.size() && m + 1 < n &&
                           chain[i + m] == fv[(k + m * step) % n])
                        ++m;
                    const std::size_t j = i + m - 1; // last chain point on the face
                    if (j >= i + 2 && j > bestJ) bestJ = j, bestFace = f;
                }
            }
            if (bestFace != noLabel)
            {
                const label q = chain[bestJ];
                const auto fv = mesh.face(bestFace);
                const auto around = addr.pointPoints[p];
                const double chord = (mesh.points[q] - mesh.points[p]).norm();
                const bool joined = std::find(around.begin(), around.end(), q) != around.end();
                const bool taken = splitFaces.count(bestFace) > 0;
                // The chain's side goes round the face away from the curve (the face's edges
                // may follow the curve itself: no detour).
                double away = 0.0;
                for (std::size_t k = i + 1; k < bestJ; ++k)
                {
                    double d;
                    curve.nearestParameter(mesh.points[chain[k]], d);
                    away = std::max(away, d);
                }
                // Where the curve turns near the chord (a rim, a fillet), the points cut out
                // held it: only straight stretches are cut short.
                double d;
                const double sp = curve.nearestParameter(mesh.points[p], d);
                const double sq = curve.nearestParameter(mesh.points[q], d);
                const double turn =
                    turningAngle(curve, std::min(sp, sq) - chord, std::max(sp, sq) + chord);
                const bool detour = away >= 0.25 * chord && turn <= maxStraightTurn;
                // The other side keeps the second half a true polygon.
                const bool forward = faceNeighbours(fv, p).second == chain[i + 1];
                const bool flat =
                    !arcLeavesChord(mesh, fv, forward ? q : p, forward ? p : q, 0.2 * chord);
                if (!joined && !taken && detour && !flat)
                {
                    const std::span<const label> cutOut(chain.data() + i + 1, bestJ - i - 1);
                    if (curve.concave || concaveAtFace(mesh, addr, bestFace, p, q, cutOut, curve))
                    {
                        ++out.nConcaveLeft;
                    }
                    else
                    {
                        out.splits.push_back({bestFace, p, q});
                        splitFaces.insert(bestFace);
                        shortened.push_back(q);
                        i = bestJ;
                        continue;
                    }
                }
            }
            shortened.push_back(chain[++i]);
        }
        chain.swap(shortened);
    }
    return out;
}

std::vector<Point> snapTargets(const PolyMesh& mesh, const FeatureCurve& curve,
                               const std::vector<label>& chain)
{
    const std::size_t n = chain.size();
    std::vector<double> s(n);
    const double L = curve.length();
    for (std::size_t i = 0; i < n; ++i)
    {
        double d;
        s[i] = curve.nearestParameter(mesh.points[chain[i]], d);
    }
    s.front() = 0.0;
    s.back() = L;
    // In order along the curve with a least gap; where the projections are out of order
    // (a chain longer than the curve warrants), spacing by the chain's own edge lengths.
    const double gap = 0.25 * L / std::max<std::size_t>(n - 1, 1);
    for (std::size_t i = 1; i + 1 < n; ++i) s[i] = std::max(s[i], s[i - 1] + gap);
    for (std::size_t i = n - 1; i-- > 1;) s[i] = std::min(s[i], s[i + 1] - gap);
    bool ordered = true;
    for (std::size_t i = 1; i < n; ++i) ordered = ordered && s[i] > s[i - 1];
    if (!ordered)
    {
        std::vector<double> cum(n, 0.0);
        for (std::size_t i = 1; i < n; ++i)
            cum[i] = cum[i - 1] + (mesh.points[chain[i]] - mesh.points[chain[i - 1]]).norm();
        for (std::size_t i = 0; i < n; ++i) s[i] = cum.back() > 0 ? L * cum[i] / cum.back() : 0;
    }
    std::vector<Point> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = curve.at(s[i]);
    out.front() = curve.points.front();
    out.back() = curve.points.back();
    return out;
}
} // namespace pm
