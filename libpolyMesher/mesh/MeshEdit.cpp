#include "mesh/MeshEdit.hpp"

#include <algorithm>
#include <string>

#include "core/Error.hpp"

namespace pm
{
std::pair<label, label> faceNeighbours(std::span<const label> f, label p)
{
    const std::size_t n = f.size();
    for (std::size_t i = 0; i < n; ++i)
        if (f[i] == p) return {f[(i + n - 1) % n], f[(i + 1) % n]};
    return {noLabel, noLabel};
}

namespace
{
// Whether a and b follow each other (either way round) in face f.
bool cyclicNeighbours(std::span<const label> f, label a, label b)
{
    const auto [before, after] = faceNeighbours(f, a);
    return before == b || after == b;
}

// The points next to p in the faces listed that hold it (other than `except`), sorted.
std::vector<label> edgeNeighbours(const PolyMesh& mesh, const std::vector<label>& faces, label p,
                                  label except)
{
    std::vector<label> out;
    for (label f : faces)
    {
        const auto [before, after] = faceNeighbours(mesh.face(f), p);
        for (label q : {before, after})
            if (q != noLabel && q != except) out.push_back(q);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

std::vector<label> cellsOf(const PolyMesh& mesh, const std::vector<label>& faces)
{
    std::vector<label> out;
    for (label f : faces)
    {
        out.push_back(mesh.owner[f]);
        if (f < mesh.nInternalFaces()) out.push_back(mesh.neighbour[f]);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}
} // namespace

std::optional<std::vector<FaceEdit>>
mergeEdgePoints(PolyMesh& mesh, std::span<const label> candidateFaces, label kept, label removed)
{
    if (kept == removed) return std::nullopt;
    std::vector<label> faces(candidateFaces.begin(), candidateFaces.end());
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    std::vector<label> withKept, withRemoved, withBoth;
    for (label f : faces)
    {
        const auto fv = mesh.face(f);
        const bool k = std::find(fv.begin(), fv.end(), kept) != fv.end();
        const bool r = std::find(fv.begin(), fv.end(), removed) != fv.end();
        if (k) withKept.push_back(f);
        if (r) withRemoved.push_back(f);
        if (k && r)
        {
            // The face must hold the edge, and keep three corners without it.
            if (!cyclicNeighbours(fv, kept, removed) || fv.size() < 4) return std::nullopt;
            withBoth.push_back(f);
        }
    }
    if (withBoth.empty()) return std::nullopt; // not an edge of the mesh
    // A point joined to both would have its two edges merged into one.
    const std::vector<label> nk = edgeNeighbours(mesh, withKept, kept, removed);
    const std::vector<label> nr = edgeNeighbours(mesh, withRemoved, removed, kept);
    std::vector<label> common;
    std::set_intersection(nk.begin(), nk.end(), nr.begin(), nr.end(), std::back_inserter(common));
    if (!common.empty()) return std::nullopt;
    // A cell holding both points, but not round their edge, would be pinched at the point.
    const std::vector<label> ck = cellsOf(mesh, withKept), cr = cellsOf(mesh, withRemoved);
    const std::vector<label> ce = cellsOf(mesh, withBoth);
    std::vector<label> cboth;
    std::set_intersection(ck.begin(), ck.end(), cr.begin(), cr.end(), std::back_inserter(cboth));
    if (!std::includes(ce.begin(), ce.end(), cboth.begin(), cboth.end())) return std::nullopt;

    std::vector<FaceEdit> before, after;
    for (label f : withRemoved)
    {
        const auto fv = mesh.face(f);
        before.push_back({f, std::vector<label>(fv.begin(), fv.end())});
        std::vector<label> merged;
        for (label v : fv)
        {
            const label w = v == removed ? kept : v;
            if (merged.empty() || merged.back() != w) merged.push_back(w);
        }
        if (merged.size() > 1 && merged.front() == merged.back()) merged.pop_back();
        after.push_back({f, std::move(merged)});
    }
    replaceFaces(mesh, after);
    return before;
}

std::vector<label> splitBoundaryFaces(PolyMesh& mesh, std::vector<FaceSplit> splits)
{
    const label nI = mesh.nInternalFaces();
    const label nF = mesh.nFaces();
    std::sort(splits.begin(), splits.end(),
              [](const FaceSplit& x, const FaceSplit& y) { return x.face < y.face; });
    for (std::size_t i = 0; i < splits.size(); ++i)
    {
        const FaceSplit& s = splits[i];
        const bool bad = s.face < nI || s.face >= nF || (i > 0 && splits[i - 1].face == s.face);
        const auto f = bad ? std::span<const label>{} : mesh.face(s.face);
        if (bad || std::find(f.begin(), f.end(), s.a) == f.end() ||
            std::find(f.begin(), f.end(), s.b) == f.end() || s.a == s.b ||
            cyclicNeighbours(f, s.a, s.b))
        {
            fatal("splitBoundaryFaces: no chord (" + std::to_string(s.a) + ' ' +
                  std::to_string(s.b) + ") of boundary face " + std::to_string(s.face) +
                  " to split along");
        }
    }
    std::vector<label> oldToNew(nF);
    for (label f = 0; f < nI; ++f) oldToNew[f] = f;
    if (splits.empty())
    {
        for (label f = nI; f < nF; ++f) oldToNew[f] = f;
        return oldToNew;
    }
    // The boundary faces are made again in arrays of their own, then written after the
    // internal faces in place: no copy of the internal faces (most of the mesh) is made.
    const label nIV = mesh.faceOffsets[nI];
    std::vector<label> offsets, vertices, owner;
    offsets.reserve(nF - nI + splits.size());
    vertices.reserve(mesh.faceVertices.size() - nIV + 2 * splits.size());
    owner.reserve(nF - nI + splits.size());
    // Corners of f from `from` round to `to`, both included.
    auto arc = [&](std::span<const label> f, label from, label to)
    {
        const std::size_t n = f.size();
        std::size_t k = std::find(f.begin(), f.end(), from) - f.begin();
        for (;; k = (k + 1) % n)
        {
            vertices.push_back(f[k]);
            if (f[k] == to) break;
        }
        offsets.push_back(nIV + static_cast<label>(vertices.size()));
    };
    std::size_t next = 0;
    for (label f = nI; f < nF; ++f)
    {
        oldToNew[f] = nI + static_cast<label>(owner.size());
        const auto fv = mesh.face(f);
        if (next < splits.size() && splits[next].face == f)
        {
            arc(fv, splits[next].a, splits[next].b);
            arc(fv, splits[next].b, splits[next].a);
            owner.push_back(mesh.owner[f]);
            owner.push_back(mesh.owner[f]);
            ++next;
        }
        else
        {
            vertices.insert(vertices.end(), fv.begin(), fv.end());
            offsets.push_back(nIV + static_cast<label>(vertices.size()));
            owner.push_back(mesh.owner[f]);
        }
    }
    for (Patch& p : mesh.patches)
    {
        const label end = p.start + p.size;
        const label newStart = p.start < nF ? oldToNew[p.start] : p.start + label(splits.size());
        const label newEnd = end < nF ? oldToNew[end] : end + label(splits.size());
        p.start = newStart;
        p.size = newEnd - newStart;
    }
    for (Zone& z : mesh.faceZones)
        for (label& f : z.items) f = oldToNew[f];
    // Exact sizes where the arrays must grow (a vector's own growth would reserve twice).
    auto writeAfter = [](std::vector<label>& to, std::size_t at, const std::vector<label>& from)
    {
        if (to.capacity() < at + from.size()) to.reserve(at + from.size());
        to.resize(at + from.size());
        std::copy(from.begin(), from.end(), to.begin() + at);
    };
    writeAfter(mesh.faceOffsets, std::size_t(nI) + 1, offsets);
    writeAfter(mesh.faceVertices, std::size_t(nIV), vertices);
    writeAfter(mesh.owner, std::size_t(nI), owner);
    return oldToNew;
}

void replaceFaces(PolyMesh& mesh, const std::vector<FaceEdit>& faces)
{
    if (faces.empty()) return;
    std::vector<const FaceEdit*> byFace;
    byFace.reserve(faces.size());
    for (const FaceEdit& e : faces) byFace.push_back(&e);
    std::stable_sort(byFace.begin(), byFace.end(),
                     [](const FaceEdit* a, const FaceEdit* b) { return a->face < b->face; });
    std::vector<label> offsets, vertices;
    offsets.reserve(mesh.faceOffsets.size());
    vertices.reserve(mesh.faceVertices.size() + 16 * faces.size());
    offsets.push_back(0);
    std::size_t next = 0;
    const label nF = mesh.nFaces();
    for (label f = 0; f < nF; ++f)
    {
        // The last edit of a face wins.
        const FaceEdit* e = nullptr;
        while (next < byFace.size() && byFace[next]->face == f) e = byFace[next++];
        if (e)
            vertices.insert(vertices.end(), e->vertices.begin(), e->vertices.end());
        else
        {
            const auto fv = mesh.face(f);
            vertices.insert(vertices.end(), fv.begin(), fv.end());
        }
        offsets.push_back(static_cast<label>(vertices.size()));
    }
    mesh.faceOffsets = std::move(offsets);
    mesh.faceVertices = std::move(vertices);
}

PointRemoval removeUnusedPoints(PolyMesh& mesh)
{
    PointRemoval out;
    std::vector<char> used(mesh.nPoints(), 0);
    for (label v : mesh.faceVertices) used[v] = 1;
    if (std::all_of(used.begin(), used.end(), [](char u) { return u != 0; })) return out;
    out.newIndex.assign(mesh.nPoints(), noLabel);
    label n = 0;
    for (label p = 0; p < mesh.nPoints(); ++p)
    {
        if (!used[p])
        {
            out.removed.push_back(p);
            out.removedPositions.push_back(mesh.points[p]);
            continue;
        }
        out.newIndex[p] = n;
        mesh.points[n++] = mesh.points[p];
    }
    mesh.points.resize(n);
    for (label& v : mesh.faceVertices) v = out.newIndex[v];
    for (Zone& z : mesh.pointZones)
    {
        std::vector<label> items;
        for (label p : z.items)
            if (out.newIndex[p] != noLabel) items.push_back(out.newIndex[p]);
        z.items = std::move(items);
    }
    return out;
}

void reinsertPoints(PolyMesh& mesh, const PointRemoval& removal)
{
    if (removal.empty()) return;
    const label nOld = static_cast<label>(removal.newIndex.size());
    std::vector<label> oldIndex(mesh.nPoints(), noLabel);
    for (label p = 0; p < nOld; ++p)
        if (removal.newIndex[p] != noLabel) oldIndex[removal.newIndex[p]] = p;
    std::vector<Point> points(nOld);
    for (label q = 0; q < mesh.nPoints(); ++q) points[oldIndex[q]] = mesh.points[q];
    for (std::size_t i = 0; i < removal.removed.size(); ++i)
        points[removal.removed[i]] = removal.removedPositions[i];
    mesh.points = std::move(points);
    for (label& v : mesh.faceVertices) v = oldIndex[v];
    for (Zone& z : mesh.pointZones)
        for (label& p : z.items) p = oldIndex[p];
}
} // namespace pm
