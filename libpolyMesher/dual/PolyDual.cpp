#include "dual/PolyDual.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "core/Error.hpp"
#include "core/Log.hpp"

namespace pm
{
namespace
{
// The 6 edges of a tetrahedron (i,j) with the other two vertices (k,l) ordered so that
// (i,j,k,l) is an even permutation: for a positive tet, k -> l turns counterclockwise
// around the axis i -> j.
constexpr int tetEdge[6][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2},
                               {1, 2, 0, 3}, {1, 3, 2, 0}, {2, 3, 0, 1}};

double orient(const Point& a, const Point& b, const Point& c, const Point& d)
{
    return (b - a).cross(c - a).dot(d - a);
}

// Patch of each peeled vertex (internal, without a cell) for the default patch rule: that
// of the nearest boundary vertex in edge hops (the lowest patch on ties), spread from the
// boundary in rounds so the answer does not depend on the order of the tets.
std::vector<label> peeledVertexPatches(const TetMesh& tm, const std::vector<char>& onBoundary,
                                       const std::vector<char>& noCell)
{
    const label nP = tm.nPoints();
    std::vector<label> patch(nP, -1);
    for (std::size_t i = 0; i < tm.boundaryTriangles.size(); ++i)
    {
        for (label v : tm.boundaryTriangles[i])
        {
            const label p = tm.boundaryPatch[i];
            if (patch[v] < 0 || p < patch[v]) patch[v] = p;
        }
    }
    std::vector<label> next = patch;
    bool changed = true;
    while (changed)
    {
        changed = false;
        for (const auto& t : tm.tets)
        {
            for (label a : t)
            {
                if (patch[a] >= 0 || onBoundary[a] || !noCell[a]) continue;
                for (label b : t)
                {
                    if (patch[b] >= 0 && (next[a] < 0 || patch[b] < next[a])) next[a] = patch[b];
                }
            }
        }
        for (label v = 0; v < nP; ++v)
        {
            if (patch[v] < 0 && next[v] >= 0)
            {
                patch[v] = next[v];
                changed = true;
            }
        }
    }
    return patch;
}

std::string pointText(const Point& p)
{
    std::ostringstream os;
    os << '(' << p.x() << ' ' << p.y() << ' ' << p.z() << ')';
    return os.str();
}

template <class F> void parallelRange(label n, F&& body, label grain = 4096)
{
    tbb::parallel_for(tbb::blocked_range<label>(0, n, grain),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          for (label i = r.begin(); i < r.end(); ++i) body(i);
                      });
}
} // namespace

TetMesh tetMeshFromPolyMesh(const PolyMesh& mesh, label* nInverted)
{
    const label nC = mesh.nCells();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    std::vector<label> nCellFaces(nC, 0), baseFace(nC, -1), otherFace(nC, -1);
    for (label f = 0; f < nF; ++f)
    {
        if (mesh.faceSize(f) != 3)
        {
            fatal("polyDual needs a tetrahedral mesh: face " + std::to_string(f) + " of cell " +
                  std::to_string(mesh.owner[f]) + " has " + std::to_string(mesh.faceSize(f)) +
                  " vertices, expected 3");
        }
        const label cells[2] = {mesh.owner[f], f < nI ? mesh.neighbour[f] : -1};
        for (label c : cells)
        {
            if (c < 0) continue;
            ++nCellFaces[c];
            if (baseFace[c] < 0)
                baseFace[c] = f;
            else if (otherFace[c] < 0)
                otherFace[c] = f;
        }
    }

    TetMesh out;
    out.points = mesh.points;
    out.tets.resize(nC);
    std::vector<label> bad(nC, 0);
    std::vector<char> inverted(nC, 0);
    parallelRange(nC,
                  [&](label c)
                  {
                      if (nCellFaces[c] != 4)
                      {
                          bad[c] = 1;
                          return;
                      }
                      const label f = baseFace[c];
                      auto base = mesh.face(f);
                      label d = -1;
                      for (label v : mesh.face(otherFace[c]))
                      {
                          if (v != base[0] && v != base[1] && v != base[2]) d = v;
                      }
                      if (d < 0)
                      {
                          bad[c] = 2;
                          return;
                      }
                      // The owner's faces point out of it, so the fourth vertex lies
                      // behind the base face; reverse the base to make the tet positive.
                      std::array<label, 4> t =
                          mesh.owner[f] == c ? std::array<label, 4>{base[0], base[2], base[1], d}
                                             : std::array<label, 4>{base[0], base[1], base[2], d};
                      out.tets[c] = t;
                      const auto& p = mesh.points;
                      inverted[c] = orient(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) <= 0;
                  });
    for (label c = 0; c < nC; ++c)
    {
        if (bad[c])
        {
            fatal("polyDual needs a tetrahedral mesh: cell " + std::to_string(c) + " has " +
                  std::to_string(nCellFaces[c]) + " faces" +
                  (bad[c] == 2 ? " on fewer than 4 points" : "") + ", expected 4 triangles");
        }
    }
    if (nInverted) *nInverted = static_cast<label>(std::count(inverted.begin(), inverted.end(), 1));

    const label nB = mesh.nBoundaryFaces();
    out.boundaryTriangles.resize(nB);
    out.boundaryPatch.assign(nB, -1);
    for (label b = 0; b < nB; ++b)
    {
        auto fv = mesh.face(nI + b);
        out.boundaryTriangles[b] = {fv[0], fv[1], fv[2]};
    }
    for (label p = 0; p < static_cast<label>(mesh.patches.size()); ++p)
    {
        const Patch& patch = mesh.patches[p];
        for (label f = patch.start; f < patch.start + patch.size; ++f)
        {
            if (f >= nI && f < nF) out.boundaryPatch[f - nI] = p;
        }
        Patch copy = patch;
        copy.start = copy.size = 0;
        out.patches.push_back(copy);
    }
    for (label b = 0; b < nB; ++b)
    {
        if (out.boundaryPatch[b] < 0)
        {
            fatal("boundary face " + std::to_string(nI + b) + " is in no patch");
        }
    }
    return out;
}

TetMesh tetMeshFromTets(std::vector<Point> points, std::vector<std::array<label, 4>> tets,
                        const std::string& patchName)
{
    TetMesh out;
    out.points = std::move(points);
    out.tets = std::move(tets);
    const label nT = out.nTets();
    parallelRange(nT,
                  [&](label t)
                  {
                      auto& v = out.tets[t];
                      const auto& p = out.points;
                      if (orient(p[v[0]], p[v[1]], p[v[2]], p[v[3]]) < 0) std::swap(v[1], v[2]);
                  });
    // Faces of each tet, outward for a positive tet; a face used once is boundary.
    constexpr int outward[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    struct FaceKey
    {
        std::array<label, 3> sorted;
        label tet;
        int local;
        bool operator<(const FaceKey& o) const
        {
            return sorted != o.sorted ? sorted < o.sorted
                                      : (tet != o.tet ? tet < o.tet : local < o.local);
        }
    };
    std::vector<FaceKey> keys(4 * static_cast<std::size_t>(nT));
    parallelRange(nT,
                  [&](label t)
                  {
                      for (int k = 0; k < 4; ++k)
                      {
                          std::array<label, 3> s = {out.tets[t][outward[k][0]],
                                                    out.tets[t][outward[k][1]],
                                                    out.tets[t][outward[k][2]]};
                          std::sort(s.begin(), s.end());
                          keys[4 * static_cast<std::size_t>(t) + k] = {s, t, k};
                      }
                  });
    tbb::parallel_sort(keys.begin(), keys.end());
    for (std::size_t i = 0; i < keys.size();)
    {
        std::size_t j = i + 1;
        while (j < keys.size() && keys[j].sorted == keys[i].sorted) ++j;
        if (j - i == 1)
        {
            const auto& v = out.tets[keys[i].tet];
            const int* o = outward[keys[i].local];
            out.boundaryTriangles.push_back({v[o[0]], v[o[1]], v[o[2]]});
        }
        else if (j - i > 2)
        {
            fatal("tet face (" + std::to_string(keys[i].sorted[0]) + ' ' +
                  std::to_string(keys[i].sorted[1]) + ' ' + std::to_string(keys[i].sorted[2]) +
                  ") is shared by " + std::to_string(j - i) + " tets, expected at most 2");
        }
        i = j;
    }
    out.boundaryPatch.assign(out.boundaryTriangles.size(), 0);
    Patch patch;
    patch.name = patchName;
    out.patches.push_back(patch);
    return out;
}

PolyMesh polyDual(const TetMesh& tm, const PolyDualOptions& options, PolyDualStats* stats)
{
    Timer timer;
    const label nP = tm.nPoints();
    const label nT = tm.nTets();
    const auto& tets = tm.tets;

    // Boundary vertices, and a cell per internal vertex in vertex order (so cell order
    // follows vertex order and the (lower, higher) edge order is upper-triangular).
    // isBoundary: no cell at this vertex (on the boundary, or peeled by cellVertex).
    std::vector<char> isBoundary = pointsWithoutCell(tm);
    const std::vector<char> onBoundary = isBoundary;
    const bool masked = !options.cellVertex.empty();
    if (masked && static_cast<label>(options.cellVertex.size()) != nP)
    {
        fatal("polyDual: cellVertex has " + std::to_string(options.cellVertex.size()) +
              " flags for a tet mesh of " + std::to_string(nP) + " points");
    }
    label nPeeled = 0;
    if (masked)
    {
        for (label v = 0; v < nP; ++v)
        {
            if (!isBoundary[v] && !options.cellVertex[v])
            {
                isBoundary[v] = 1;
                ++nPeeled;
            }
        }
    }
    std::vector<label> cellOf(nP, -1);
    label nCells = 0;
    for (label v = 0; v < nP; ++v)
    {
        if (!isBoundary[v]) cellOf[v] = nCells++;
    }

    // Edge table: (higher vertex, tet) entries bucketed by lower vertex; sorting each
    // bucket makes every edge's ring of tets a contiguous slice.
    std::vector<label> bucketStart(nP + 1, 0);
    for (label t = 0; t < nT; ++t)
    {
        const auto& v = tets[t];
        for (const auto& e : tetEdge)
        {
            const label a = v[e[0]], b = v[e[1]];
            if (isBoundary[a] && isBoundary[b]) continue;
            ++bucketStart[std::min(a, b) + 1];
        }
    }
    for (label v = 0; v < nP; ++v) bucketStart[v + 1] += bucketStart[v];
    std::vector<std::uint64_t> entries(bucketStart[nP]);
    {
        std::vector<label> fill(bucketStart.begin(), bucketStart.end() - 1);
        for (label t = 0; t < nT; ++t)
        {
            const auto& v = tets[t];
            for (const auto& e : tetEdge)
            {
                const label a = v[e[0]], b = v[e[1]];
                if (isBoundary[a] && isBoundary[b]) continue;
                entries[fill[std::min(a, b)]++] =
                    (static_cast<std::uint64_t>(std::max(a, b)) << 32) |
                    static_cast<std::uint32_t>(t);
            }
        }
    }
    std::vector<label> edgesOfVertex(nP + 1, 0);
    parallelRange(
        nP,
        [&](label a)
        {
            auto first = entries.begin() + bucketStart[a];
            auto last = entries.begin() + bucketStart[a + 1];
            std::sort(first, last);
            label n = 0;
            for (auto it = first; it != last; ++it)
            {
                if (it == first || (*it >> 32) != (*(it - 1) >> 32)) ++n;
            }
            edgesOfVertex[a + 1] = n;
        },
        1024);
    for (label v = 0; v < nP; ++v) edgesOfVertex[v + 1] += edgesOfVertex[v];
    const label nEdges = edgesOfVertex[nP];
    std::vector<label> edgeA(nEdges), edgeB(nEdges), ringStart(nEdges + 1);
    ringStart[nEdges] = static_cast<label>(entries.size());
    parallelRange(
        nP,
        [&](label a)
        {
            label e = edgesOfVertex[a];
            for (label i = bucketStart[a]; i < bucketStart[a + 1]; ++i)
            {
                const label b = static_cast<label>(entries[i] >> 32);
                if (i == bucketStart[a] || b != static_cast<label>(entries[i - 1] >> 32))
                {
                    edgeA[e] = a;
                    edgeB[e] = b;
                    ringStart[e] = i;
                    ++e;
                }
            }
        },
        1024);

    // From here on the rings need their tets only: 4 bytes per entry, not 8 (the edge table
    // was the largest array of the dual's memory peak, while the faces are made).
    std::vector<std::uint32_t> ringTet(entries.size());
    tbb::parallel_for(std::size_t(0), entries.size(),
                      [&](std::size_t i)
                      { ringTet[i] = static_cast<std::uint32_t>(entries[i] & 0xffffffffu); });
    std::vector<std::uint64_t>().swap(entries);
    std::vector<label>().swap(bucketStart);

    // Dual points: centroids of the tets with at least one internal vertex.
    std::vector<label> dualPointOf(nT, -1);
    label nDualPoints = 0;
    for (label t = 0; t < nT; ++t)
    {
        const auto& v = tets[t];
        if (!(isBoundary[v[0]] && isBoundary[v[1]] && isBoundary[v[2]] && isBoundary[v[3]]))
        {
            dualPointOf[t] = nDualPoints++;
        }
    }
    PolyMesh mesh;
    mesh.points.resize(nDualPoints);
    parallelRange(nT,
                  [&](label t)
                  {
                      if (dualPointOf[t] < 0) return;
                      // Summed in the order of the points' numbers, not the tet's own order
                      // (a tet mesh read back from constant/polyMesh lists its corners in
                      // another): polyDual then makes polyMesher's points to the last bit.
                      auto v = tets[t];
                      std::sort(v.begin(), v.end());
                      mesh.points[dualPointOf[t]] = 0.25 * (tm.points[v[0]] + tm.points[v[1]] +
                                                            tm.points[v[2]] + tm.points[v[3]]);
                  });

    // Internal faces in edge order; boundary faces sorted by (patch, owner, edge).
    std::vector<label> internalEdges, boundaryEdges;
    for (label e = 0; e < nEdges; ++e)
    {
        const bool ia = !isBoundary[edgeA[e]], ib = !isBoundary[edgeB[e]];
        if (ia && ib)
            internalEdges.push_back(e);
        else
            boundaryEdges.push_back(e);
    }
    const label nInternal = static_cast<label>(internalEdges.size());
    const label nBoundary = static_cast<label>(boundaryEdges.size());

    // Writes the ring of edge e into out, oriented from vertex `from` to the other end.
    auto walkRing = [&](label e, label* out)
    {
        const label a = edgeA[e], b = edgeB[e];
        const label first = ringStart[e], n = ringStart[e + 1] - first;
        // Up to 64 tets around an edge on the stack; larger rings are very rare.
        label cBuf[64], dBuf[64], tBuf[64];
        std::vector<label> cVec, dVec, tVec;
        label *cs = cBuf, *ds = dBuf, *ts = tBuf;
        if (n > 64)
        {
            cVec.resize(n);
            dVec.resize(n);
            tVec.resize(n);
            cs = cVec.data();
            ds = dVec.data();
            ts = tVec.data();
        }
        for (label k = 0; k < n; ++k)
        {
            const label t = static_cast<label>(ringTet[first + k]);
            const auto& v = tets[t];
            ts[k] = t;
            cs[k] = ds[k] = -1;
            for (const auto& le : tetEdge)
            {
                if (v[le[0]] == a && v[le[1]] == b)
                {
                    cs[k] = v[le[2]];
                    ds[k] = v[le[3]];
                }
                else if (v[le[0]] == b && v[le[1]] == a)
                {
                    cs[k] = v[le[3]];
                    ds[k] = v[le[2]];
                }
            }
        }
        // Walk counterclockwise around a -> b: the next tet shares face (a, b, d).
        label k = 0;
        for (label step = 0; step < n; ++step)
        {
            out[step] = dualPointOf[ts[k]];
            const label d = ds[k];
            label next = -1;
            for (label m = 0; m < n; ++m)
            {
                if (cs[m] == d)
                {
                    next = m;
                    break;
                }
            }
            if (next < 0 || (next == 0 && step != n - 1) || (step == n - 1 && next != 0))
            {
                fatal("the ring of " + std::to_string(n) + " tets around edge (" +
                      std::to_string(a) + ' ' + std::to_string(b) + ") from " +
                      pointText(tm.points[a]) + " to " + pointText(tm.points[b]) +
                      " is not closed: the tet mesh is not a valid manifold there");
            }
            k = next;
        }
        const label from = !isBoundary[a] ? a : b;
        if (from == b) std::reverse(out + 1, out + n);
    };

    // Patches of the boundary faces.
    std::vector<label> boundaryPatchOf(nBoundary, -1);
    const bool byCallback = static_cast<bool>(options.patchOfFace);
    const std::vector<Patch>& patchList = byCallback ? options.patches : tm.patches;
    const label nPatches = static_cast<label>(patchList.size());
    {
        // Boundary triangles at each boundary vertex (CSR), for the default rule.
        std::vector<label> triStart, triList;
        std::vector<Point> triCentre;
        std::vector<label> peeledPatch; // patch of each peeled vertex (default rule)
        if (!byCallback)
        {
            triStart.assign(nP + 1, 0);
            for (const auto& tri : tm.boundaryTriangles)
            {
                for (label v : tri) ++triStart[v + 1];
            }
            for (label v = 0; v < nP; ++v) triStart[v + 1] += triStart[v];
            triList.resize(triStart[nP]);
            std::vector<label> fill(triStart.begin(), triStart.end() - 1);
            const label nTri = static_cast<label>(tm.boundaryTriangles.size());
            triCentre.resize(nTri);
            for (label i = 0; i < nTri; ++i)
            {
                const auto& tri = tm.boundaryTriangles[i];
                for (label v : tri) triList[fill[v]++] = i;
                triCentre[i] = (tm.points[tri[0]] + tm.points[tri[1]] + tm.points[tri[2]]) / 3.0;
            }
            if (nPeeled > 0) peeledPatch = peeledVertexPatches(tm, onBoundary, isBoundary);
        }
        parallelRange(
            nBoundary,
            [&](label i)
            {
                const label e = boundaryEdges[i];
                const label first = ringStart[e], n = ringStart[e + 1] - first;
                Point centre = Point::Zero();
                for (label k = 0; k < n; ++k)
                {
                    centre += mesh.points[dualPointOf[ringTet[first + k]]];
                }
                centre /= static_cast<double>(n);
                label patch = -1;
                if (byCallback)
                {
                    patch = options.patchOfFace(centre);
                }
                else
                {
                    const label bv = isBoundary[edgeA[e]] ? edgeA[e] : edgeB[e];
                    if (!onBoundary[bv]) patch = peeledPatch[bv];
                    double best = GREAT;
                    for (label j = triStart[bv]; j < triStart[bv + 1]; ++j)
                    {
                        const label tri = triList[j];
                        const double d2 = (triCentre[tri] - centre).squaredNorm();
                        if (d2 < best)
                        {
                            best = d2;
                            patch = tm.boundaryPatch[tri];
                        }
                    }
                }
                boundaryPatchOf[i] = patch;
            },
            1024);
        for (label i = 0; i < nBoundary; ++i)
        {
            if (boundaryPatchOf[i] < 0 || boundaryPatchOf[i] >= nPatches)
            {
                fatal("boundary dual face of edge (" + std::to_string(edgeA[boundaryEdges[i]]) +
                      ' ' + std::to_string(edgeB[boundaryEdges[i]]) + ") was given patch " +
                      std::to_string(boundaryPatchOf[i]) + ", expected 0.." +
                      std::to_string(nPatches - 1));
            }
        }
    }
    struct BoundaryKey
    {
        label patch, owner, edge;
        bool operator<(const BoundaryKey& o) const
        {
            return patch != o.patch ? patch < o.patch
                                    : (owner != o.owner ? owner < o.owner : edge < o.edge);
        }
    };
    std::vector<BoundaryKey> bkeys(nBoundary);
    parallelRange(nBoundary,
                  [&](label i)
                  {
                      const label e = boundaryEdges[i];
                      const label from = !isBoundary[edgeA[e]] ? edgeA[e] : edgeB[e];
                      bkeys[i] = {boundaryPatchOf[i], cellOf[from], e};
                  });
    tbb::parallel_sort(bkeys.begin(), bkeys.end());

    // Face edges in output order, then sizes, offsets and the walks in parallel.
    const label nFaces = nInternal + nBoundary;
    std::vector<label> faceEdge(nFaces);
    std::copy(internalEdges.begin(), internalEdges.end(), faceEdge.begin());
    for (label i = 0; i < nBoundary; ++i) faceEdge[nInternal + i] = bkeys[i].edge;
    mesh.faceOffsets.assign(nFaces + 1, 0);
    for (label f = 0; f < nFaces; ++f)
    {
        const label e = faceEdge[f];
        mesh.faceOffsets[f + 1] = mesh.faceOffsets[f] + ringStart[e + 1] - ringStart[e];
    }
    mesh.faceVertices.resize(mesh.faceOffsets[nFaces]);
    mesh.owner.resize(nFaces);
    mesh.neighbour.resize(nInternal);
    {
        Progress progress("dual faces", nFaces);
        tbb::parallel_for(tbb::blocked_range<label>(0, nFaces, 4096),
                          [&](const tbb::blocked_range<label>& r)
                          {
                              for (label f = r.begin(); f < r.end(); ++f)
                              {
                                  const label e = faceEdge[f];
                                  walkRing(e, mesh.faceVertices.data() + mesh.faceOffsets[f]);
                                  if (f < nInternal)
                                  {
                                      mesh.owner[f] = cellOf[edgeA[e]];
                                      mesh.neighbour[f] = cellOf[edgeB[e]];
                                  }
                                  else
                                  {
                                      mesh.owner[f] =
                                          cellOf[!isBoundary[edgeA[e]] ? edgeA[e] : edgeB[e]];
                                  }
                              }
                              progress.advance(r.size());
                          });
    }
    mesh.setNCells(nCells);

    // Patches as contiguous ranges.
    std::vector<label> patchSize(nPatches, 0);
    for (const auto& k : bkeys) ++patchSize[k.patch];
    label start = nInternal;
    for (label p = 0; p < nPatches; ++p)
    {
        if (!options.keepEmptyPatches && patchSize[p] == 0) continue;
        Patch patch = patchList[p];
        patch.start = start;
        patch.size = patchSize[p];
        start += patch.size;
        mesh.patches.push_back(patch);
    }

    if (stats)
    {
        stats->nTets = nT;
        stats->nTetPoints = nP;
        stats->nInternalVertices = nCells;
        stats->nBoundaryVertices = nP - nCells - nPeeled;
        stats->nPeeledVertices = nPeeled;
        stats->nEdges = nEdges;
        stats->nInternalFaces = nInternal;
        stats->nBoundaryFaces = nBoundary;
        stats->nDualPoints = nDualPoints;
        stats->nDroppedTets = nT - nDualPoints;
        stats->seconds = timer.seconds();
    }
    return mesh;
}

std::vector<label> faceSizeHistogram(const PolyMesh& mesh)
{
    std::vector<label> counts;
    for (label f = 0; f < mesh.nFaces(); ++f)
    {
        const label n = mesh.faceSize(f);
        if (n >= static_cast<label>(counts.size())) counts.resize(n + 1, 0);
        ++counts[n];
    }
    return counts;
}

std::vector<label> boundaryFacesPerCellHistogram(const PolyMesh& mesh)
{
    std::vector<label> perCell(mesh.nCells(), 0);
    for (label f = mesh.nInternalFaces(); f < mesh.nFaces(); ++f) ++perCell[mesh.owner[f]];
    std::vector<label> counts;
    for (label n : perCell)
    {
        if (n == 0) continue;
        if (n >= static_cast<label>(counts.size())) counts.resize(n + 1, 0);
        ++counts[n];
    }
    return counts;
}
std::vector<char> pointsWithoutCell(const TetMesh& tm)
{
    std::vector<char> noCell(tm.nPoints(), 1);
    for (const auto& t : tm.tets)
    {
        for (label v : t) noCell[v] = 0;
    }
    for (const auto& tri : tm.boundaryTriangles)
    {
        for (label v : tri) noCell[v] = 1;
    }
    return noCell;
}

std::vector<label> dualCellVertices(const TetMesh& tm, const std::vector<char>& cellVertex)
{
    const std::vector<char> onBoundary = pointsWithoutCell(tm);
    std::vector<label> vertices;
    for (label v = 0; v < tm.nPoints(); ++v)
    {
        if (!onBoundary[v] && (cellVertex.empty() || cellVertex[v])) vertices.push_back(v);
    }
    return vertices;
}
} // namespace pm
