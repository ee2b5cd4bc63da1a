#include "morph/BoundaryMorph.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "core/Log.hpp"

namespace pm
{
namespace
{
// Fixed-size blocks of cells, so that per-block results concatenate in the same order
// whatever the number of threads.
constexpr label blockSize = 512;

struct FaceGeometry
{
    Point centre;
    Vector area;
};

// OpenFOAM's face centre and area vector: a fan from the average point.
FaceGeometry faceGeometry(const std::vector<Point>& points, const label* fv, label n)
{
    if (n == 3)
    {
        const Point &a = points[fv[0]], &b = points[fv[1]], &c = points[fv[2]];
        return {(a + b + c) / 3.0, 0.5 * (b - a).cross(c - a)};
    }
    Point avg = Point::Zero();
    for (label i = 0; i < n; ++i) avg += points[fv[i]];
    avg /= static_cast<double>(n);
    Vector sumN = Vector::Zero();
    double sumA = 0.0;
    Point sumAc = Point::Zero();
    for (label i = 0; i < n; ++i)
    {
        const Point& a = points[fv[i]];
        const Point& b = points[fv[(i + 1) % n]];
        const Vector nrm = (b - a).cross(avg - a);
        const double mag = nrm.norm();
        sumN += nrm;
        sumA += mag;
        sumAc += mag * (a + b + avg);
    }
    return {sumA > VSMALL ? Point(sumAc / (3.0 * sumA)) : avg, 0.5 * sumN};
}

double warpAngle(const std::vector<Point>& points, const label* fv, label n)
{
    const FaceGeometry g = faceGeometry(points, fv, n);
    const double aMag = g.area.norm();
    if (aMag < VSMALL) return 180.0;
    const Vector nHat = g.area / aMag;
    double worst = 0.0;
    for (label i = 0; i < n; ++i)
    {
        const Vector t = (points[fv[i]] - g.centre).cross(points[fv[(i + 1) % n]] - g.centre);
        const double tMag = t.norm();
        if (tMag < VSMALL * aMag) continue; // a degenerate sliver carries no direction
        const double c = std::clamp(t.dot(nHat) / tMag, -1.0, 1.0);
        worst = std::max(worst, std::acos(c) * 180.0 / pi);
    }
    return worst;
}

struct OutFace
{
    label patch;
    label owner;
    label origFace; // -1 for a merged face
    label vStart;
    label vCount;
};

struct Block
{
    std::vector<OutFace> faces;
    std::vector<label> verts;
    label notDisc = 0, tooFew = 0, allBoundary = 0, mergedFaces = 0, mergedCells = 0;
    label disconnected = 0;
};

struct EdgeRec
{
    label lo, hi, from, face; // face: local index in the cell's face list
    bool operator<(const EdgeRec& o) const
    {
        return lo != o.lo ? lo < o.lo : (hi != o.hi ? hi < o.hi : face < o.face);
    }
};

struct LoopEdge
{
    label from, to, partner;
    bool operator<(const LoopEdge& o) const { return from < o.from; }
};

class CellMerger
{
public:
    CellMerger(const PolyMesh& mesh, const std::vector<label>& cfStart,
               const std::vector<label>& cf, const std::vector<label>& facePatch,
               const std::vector<char>& allowed, bool splitByPatch)
        : mesh_(mesh), cfStart_(cfStart), cf_(cf), facePatch_(facePatch), allowed_(allowed),
          splitByPatch_(splitByPatch)
    {
    }

    void process(label c, Block& out)
    {
        const label nI = mesh_.nInternalFaces();
        const label first = cfStart_[c], n = cfStart_[c + 1] - first;
        const label* faces = cf_.data() + first;
        // Faces are sorted, so the boundary ones come last.
        label nInt = 0;
        while (nInt < n && faces[nInt] < nI) ++nInt;
        const label nb = n - nInt;
        if (nb == 0) return;
        auto keepAll = [&]()
        {
            for (label k = nInt; k < n; ++k) emitOriginal(c, faces[k], out);
        };
        if (nb == 1 || !allowed_[c])
        {
            keepAll();
            return;
        }
        if (nInt == 0)
        {
            ++out.allBoundary;
            keepAll();
            return;
        }

        // Every edge of the cell, outward, paired with the other face using it.
        edges_.clear();
        for (label k = 0; k < n; ++k)
        {
            const label f = faces[k];
            auto fv = mesh_.face(f);
            const label m = static_cast<label>(fv.size());
            const bool out = mesh_.owner[f] == c;
            for (label i = 0; i < m; ++i)
            {
                label u = fv[i], w = fv[(i + 1) % m];
                if (!out) std::swap(u, w);
                edges_.push_back({std::min(u, w), std::max(u, w), u, k});
            }
        }
        std::sort(edges_.begin(), edges_.end());
        const label nE = static_cast<label>(edges_.size());
        bool closed = nE % 2 == 0;
        for (label i = 0; closed && i < nE; i += 2)
        {
            const EdgeRec &a = edges_[i], &b = edges_[i + 1];
            closed = a.lo == b.lo && a.hi == b.hi && a.from != b.from && a.face != b.face &&
                     (i + 2 >= nE || edges_[i + 2].lo != a.lo || edges_[i + 2].hi != a.hi);
        }
        if (!closed)
        {
            keepAll(); // not a closed cell: nothing sensible to merge
            return;
        }

        // Groups of boundary faces joined by shared edges (and by patch if asked). The
        // patch-blind pass only counts cells whose boundary is in several pieces.
        for (int byPatch = 0; byPatch < (splitByPatch_ ? 2 : 1); ++byPatch)
        {
            parent_.resize(n);
            std::iota(parent_.begin(), parent_.end(), 0);
            for (label i = 0; i < nE; i += 2)
            {
                const label a = edges_[i].face, b = edges_[i + 1].face;
                if (a < nInt || b < nInt) continue;
                if (byPatch && facePatch_[faces[a] - nI] != facePatch_[faces[b] - nI]) continue;
                const label ra = root(a), rb = root(b);
                if (ra != rb) parent_[std::max(ra, rb)] = std::min(ra, rb);
            }
            if (byPatch == 0)
            {
                label pieces = 0;
                for (label k = nInt; k < n; ++k) pieces += root(k) == k;
                if (pieces > 1) ++out.disconnected;
            }
        }
        bool mergedAny = false;
        for (label g = nInt; g < n; ++g)
        {
            if (root(g) != g) continue;
            label members = 0;
            for (label k = g; k < n; ++k) members += root(k) == g;
            if (members == 1)
            {
                emitOriginal(c, faces[g], out);
                continue;
            }
            // The group's outer edges: those whose partner face is outside the group.
            loop_.clear();
            for (label i = 0; i < nE; i += 2)
            {
                for (int s = 0; s < 2; ++s)
                {
                    const EdgeRec& e = edges_[i + s];
                    const EdgeRec& partner = edges_[i + 1 - s];
                    if (e.face < nInt || root(e.face) != g) continue;
                    if (partner.face >= nInt && root(partner.face) == g) continue;
                    loop_.push_back({e.from, e.from == e.lo ? e.hi : e.lo, partner.face});
                }
            }
            std::sort(loop_.begin(), loop_.end());
            const label nL = static_cast<label>(loop_.size());
            bool simple = nL >= 3;
            for (label i = 1; simple && i < nL; ++i) simple = loop_[i].from != loop_[i - 1].from;
            // Walk the loop; it must visit every outer edge once (one simple cycle).
            label walked = 0;
            loopVerts_.clear();
            if (simple)
            {
                label i = 0;
                do
                {
                    loopVerts_.push_back(loop_[i].from);
                    const label to = loop_[i].to;
                    auto it = std::lower_bound(loop_.begin(), loop_.end(), LoopEdge{to, 0, 0});
                    if (it == loop_.end() || it->from != to)
                    {
                        simple = false;
                        break;
                    }
                    i = static_cast<label>(it - loop_.begin());
                    ++walked;
                } while (i != 0 && walked <= nL);
                simple = simple && walked == nL;
            }
            if (!simple)
            {
                ++out.notDisc;
                for (label k = g; k < n; ++k)
                {
                    if (root(k) == g) emitOriginal(c, faces[k], out);
                }
                continue;
            }
            partners_.clear();
            for (const auto& e : loop_) partners_.push_back(e.partner);
            std::sort(partners_.begin(), partners_.end());
            const label nPartners = static_cast<label>(
                std::unique(partners_.begin(), partners_.end()) - partners_.begin());
            if (nPartners < 3)
            {
                ++out.tooFew;
                for (label k = g; k < n; ++k)
                {
                    if (root(k) == g) emitOriginal(c, faces[k], out);
                }
                continue;
            }
            // Majority patch by area (ties: lower patch).
            patchArea_.clear();
            for (label k = g; k < n; ++k)
            {
                if (root(k) != g) continue;
                const label f = faces[k];
                const double a =
                    faceGeometry(mesh_.points, mesh_.faceVertices.data() + mesh_.faceOffsets[f],
                                 mesh_.faceSize(f))
                        .area.norm();
                patchArea_.push_back({facePatch_[f - nI], a});
            }
            std::sort(patchArea_.begin(), patchArea_.end());
            label bestPatch = -1;
            double bestArea = -1.0;
            for (std::size_t i = 0; i < patchArea_.size();)
            {
                std::size_t j = i;
                double sum = 0.0;
                while (j < patchArea_.size() && patchArea_[j].first == patchArea_[i].first)
                {
                    sum += patchArea_[j++].second;
                }
                if (sum > bestArea)
                {
                    bestArea = sum;
                    bestPatch = patchArea_[i].first;
                }
                i = j;
            }
            out.faces.push_back({bestPatch, c, -1, static_cast<label>(out.verts.size()),
                                 static_cast<label>(loopVerts_.size())});
            out.verts.insert(out.verts.end(), loopVerts_.begin(), loopVerts_.end());
            ++out.mergedFaces;
            mergedAny = true;
        }
        if (mergedAny) ++out.mergedCells;
    }

private:
    label root(label k)
    {
        while (parent_[k] != k) k = parent_[k] = parent_[parent_[k]];
        return k;
    }

    void emitOriginal(label c, label f, Block& out)
    {
        out.faces.push_back({facePatch_[f - mesh_.nInternalFaces()], c, f,
                             static_cast<label>(out.verts.size()), mesh_.faceSize(f)});
        auto fv = mesh_.face(f);
        out.verts.insert(out.verts.end(), fv.begin(), fv.end());
    }

    const PolyMesh& mesh_;
    const std::vector<label>& cfStart_;
    const std::vector<label>& cf_;
    const std::vector<label>& facePatch_;
    const std::vector<char>& allowed_;
    bool splitByPatch_;
    std::vector<EdgeRec> edges_;
    std::vector<label> parent_;
    std::vector<LoopEdge> loop_;
    std::vector<label> loopVerts_, partners_;
    std::vector<std::pair<label, double>> patchArea_;
};

struct PassResult
{
    PolyMesh mesh;
    std::vector<char> merged; // per face of mesh
    label notDisc = 0, tooFew = 0, allBoundary = 0, mergedFaces = 0, mergedCells = 0;
    label disconnected = 0, edgePoints = 0;
};

// Removes the points left with exactly two edges: each lies on a chain shared by the
// same faces, so dropping it from all of them keeps every cell closed and conforming.
// A face never goes below 3 points. Returns how many were removed.
label mergeEdges(PolyMesh& m, const std::vector<char>& mergedFace)
{
    const label nP = m.nPoints(), nF = m.nFaces();
    std::vector<char> candidate(nP, 0);
    for (label f = m.nInternalFaces(); f < nF; ++f)
    {
        if (!mergedFace[f]) continue;
        for (label v : m.face(f)) candidate[v] = 1;
    }
    // Faces of each candidate point (CSR).
    std::vector<label> pfStart(nP + 1, 0);
    for (label v : m.faceVertices)
    {
        if (candidate[v]) ++pfStart[v + 1];
    }
    for (label p = 0; p < nP; ++p) pfStart[p + 1] += pfStart[p];
    std::vector<label> pf(pfStart[nP]);
    {
        std::vector<label> fill(pfStart.begin(), pfStart.end() - 1);
        for (label f = 0; f < nF; ++f)
        {
            for (label v : m.face(f))
            {
                if (candidate[v]) pf[fill[v]++] = f;
            }
        }
    }
    std::vector<char> twoEdges(nP, 0);
    tbb::parallel_for(tbb::blocked_range<label>(0, nP, 4096),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          for (label p = r.begin(); p < r.end(); ++p)
                          {
                              if (!candidate[p]) continue;
                              label nbr[2] = {-1, -1};
                              bool ok = true;
                              for (label j = pfStart[p]; ok && j < pfStart[p + 1]; ++j)
                              {
                                  auto fv = m.face(pf[j]);
                                  const label s = static_cast<label>(fv.size());
                                  label i = 0;
                                  while (fv[i] != p) ++i;
                                  for (label q : {fv[(i + 1) % s], fv[(i + s - 1) % s]})
                                  {
                                      if (q == nbr[0] || q == nbr[1]) continue;
                                      if (nbr[0] < 0)
                                          nbr[0] = q;
                                      else if (nbr[1] < 0)
                                          nbr[1] = q;
                                      else
                                          ok = false;
                                  }
                              }
                              twoEdges[p] = ok && nbr[1] >= 0;
                          }
                      });
    // In point order, keeping every face at 3 points or more.
    std::vector<label> size(nF);
    for (label f = 0; f < nF; ++f) size[f] = m.faceSize(f);
    std::vector<char> removed(nP, 0);
    label nRemoved = 0;
    for (label p = 0; p < nP; ++p)
    {
        if (!twoEdges[p]) continue;
        bool ok = true;
        for (label j = pfStart[p]; ok && j < pfStart[p + 1]; ++j) ok = size[pf[j]] > 3;
        if (!ok) continue;
        for (label j = pfStart[p]; j < pfStart[p + 1]; ++j) --size[pf[j]];
        removed[p] = 1;
        ++nRemoved;
    }
    if (nRemoved == 0) return 0;
    for (auto* v : {&pfStart, &pf, &size}) std::vector<label>().swap(*v);
    // In place, in face order: a face's vertices move down only, never past one not read
    // yet, so no second copy of the face arrays is needed.
    label o = 0;
    for (label f = 0; f < nF; ++f)
    {
        const label first = m.faceOffsets[f], last = m.faceOffsets[f + 1];
        m.faceOffsets[f] = o;
        for (label i = first; i < last; ++i)
        {
            const label v = m.faceVertices[i];
            if (!removed[v]) m.faceVertices[o++] = v;
        }
    }
    m.faceOffsets[nF] = o;
    m.faceVertices.resize(o);
    return nRemoved;
}

// Drops points no face uses, keeping the order of the others.
label compactPoints(PolyMesh& m)
{
    const label nP = m.nPoints();
    std::vector<label> newIndex(nP, -1);
    for (label v : m.faceVertices) newIndex[v] = 0;
    label n = 0;
    for (label p = 0; p < nP; ++p)
    {
        if (newIndex[p] == 0)
        {
            m.points[n] = m.points[p];
            newIndex[p] = n++;
        }
    }
    m.points.resize(n);
    for (label& v : m.faceVertices) v = newIndex[v];
    return nP - n;
}

PassResult runPass(const PolyMesh& in, const std::vector<label>& cfStart,
                   const std::vector<label>& cf, const std::vector<label>& facePatch,
                   const std::vector<label>& boundaryCells, const std::vector<char>& allowed,
                   const BoundaryMorphOptions& options)
{
    const label nBC = static_cast<label>(boundaryCells.size());
    const label nBlocks = (nBC + blockSize - 1) / blockSize;
    std::vector<Block> blocks(nBlocks);
    tbb::parallel_for(tbb::blocked_range<label>(0, nBlocks, 1),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          CellMerger merger(in, cfStart, cf, facePatch, allowed,
                                            options.splitByPatch);
                          for (label b = r.begin(); b < r.end(); ++b)
                          {
                              const label last = std::min(nBC, (b + 1) * blockSize);
                              for (label i = b * blockSize; i < last; ++i)
                              {
                                  merger.process(boundaryCells[i], blocks[b]);
                              }
                          }
                      });
    PassResult res;
    struct Ref
    {
        label patch, owner, block, index;
        bool operator<(const Ref& o) const
        {
            if (patch != o.patch) return patch < o.patch;
            if (owner != o.owner) return owner < o.owner;
            return block != o.block ? block < o.block : index < o.index;
        }
    };
    std::vector<Ref> refs;
    for (label b = 0; b < nBlocks; ++b)
    {
        const Block& blk = blocks[b];
        res.notDisc += blk.notDisc;
        res.tooFew += blk.tooFew;
        res.allBoundary += blk.allBoundary;
        res.mergedFaces += blk.mergedFaces;
        res.mergedCells += blk.mergedCells;
        res.disconnected += blk.disconnected;
        for (label i = 0; i < static_cast<label>(blk.faces.size()); ++i)
        {
            refs.push_back({blk.faces[i].patch, blk.faces[i].owner, b, i});
        }
    }
    tbb::parallel_sort(refs.begin(), refs.end());

    PolyMesh& m = res.mesh;
    const label nI = in.nInternalFaces();
    const label nB = static_cast<label>(refs.size());
    m.points = in.points;
    // Sized once: growing the face arrays face by face would hold two copies of them at
    // every reallocation (the morph's memory peak on large meshes).
    std::size_t nBoundaryVertices = 0;
    for (const Ref& r : refs) nBoundaryVertices += blocks[r.block].faces[r.index].vCount;
    m.owner.reserve(nI + nB);
    m.owner.assign(in.owner.begin(), in.owner.begin() + nI);
    m.neighbour = in.neighbour;
    m.faceOffsets.reserve(nI + nB + 1);
    m.faceOffsets.assign(in.faceOffsets.begin(), in.faceOffsets.begin() + nI + 1);
    m.faceVertices.reserve(in.faceOffsets[nI] + nBoundaryVertices);
    m.faceVertices.assign(in.faceVertices.begin(), in.faceVertices.begin() + in.faceOffsets[nI]);
    res.merged.assign(nI + nB, 0);
    for (label i = 0; i < nB; ++i)
    {
        const OutFace& of = blocks[refs[i].block].faces[refs[i].index];
        const label* v = blocks[refs[i].block].verts.data() + of.vStart;
        m.faceVertices.insert(m.faceVertices.end(), v, v + of.vCount);
        m.faceOffsets.push_back(static_cast<label>(m.faceVertices.size()));
        m.owner.push_back(of.owner);
        res.merged[nI + i] = of.origFace < 0;
    }
    m.setNCells(in.nCells());
    const label nPatches = static_cast<label>(in.patches.size());
    std::vector<label> patchSize(nPatches, 0);
    for (const auto& r : refs) ++patchSize[r.patch];
    label start = nI;
    for (label p = 0; p < nPatches; ++p)
    {
        Patch patch = in.patches[p];
        patch.start = start;
        patch.size = patchSize[p];
        start += patch.size;
        m.patches.push_back(patch);
    }
    if (options.mergeEdges) res.edgePoints = mergeEdges(m, res.merged);
    compactPoints(m);
    return res;
}

// Cells with a merged face that is too warped, or with an inverted tet in their
// decomposition; also counts merged faces sharing more than one edge with one face.
void findBadCells(const PolyMesh& m, const std::vector<char>& merged, double maxWarp,
                  std::vector<label>& bad, label& multiContacts, double& worstKept)
{
    std::vector<label> cells;
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f)
    {
        if (merged[f] && (cells.empty() || cells.back() != m.owner[f])) cells.push_back(m.owner[f]);
    }
    // Faces of the cells with a merged face only: this runs while the dual and the morphed
    // mesh are both held, the morph's memory peak.
    std::vector<label> cfStart, cf;
    {
        std::vector<char> selected(m.nCells(), 0);
        for (label c : cells) selected[c] = 1;
        m.cellFaces(cfStart, cf, selected);
    }
    const label nC = static_cast<label>(cells.size());
    std::vector<char> isBad(nC, 0);
    std::vector<label> contacts(nC, 0);
    std::vector<double> warp(nC, 0.0);
    tbb::parallel_for(
        tbb::blocked_range<label>(0, nC, 256),
        [&](const tbb::blocked_range<label>& r)
        {
            std::vector<FaceGeometry> geom;
            std::vector<std::pair<std::pair<label, label>, label>> edges;
            std::vector<std::pair<label, label>> pairs; // (merged face local, partner)
            for (label i = r.begin(); i < r.end(); ++i)
            {
                const label c = cells[i];
                const label first = cfStart[c], n = cfStart[c + 1] - first;
                geom.resize(n);
                Point est = Point::Zero();
                for (label k = 0; k < n; ++k)
                {
                    const label f = cf[first + k];
                    geom[k] = faceGeometry(m.points, m.faceVertices.data() + m.faceOffsets[f],
                                           m.faceSize(f));
                    if (m.owner[f] != c) geom[k].area = -geom[k].area;
                    est += geom[k].centre;
                }
                est /= static_cast<double>(n);
                double vol = 0.0;
                Point vc = Point::Zero();
                for (label k = 0; k < n; ++k)
                {
                    const double pyr = geom[k].area.dot(geom[k].centre - est);
                    vol += pyr;
                    vc += pyr * (0.75 * geom[k].centre + 0.25 * est);
                }
                const Point cc = std::abs(vol) > VSMALL ? Point(vc / vol) : est;
                bool b = vol <= 0;
                edges.clear();
                for (label k = 0; k < n; ++k)
                {
                    const label f = cf[first + k];
                    auto fv = m.face(f);
                    const label s = static_cast<label>(fv.size());
                    const double sign = m.owner[f] == c ? 1.0 : -1.0;
                    for (label j = 0; j < s; ++j)
                    {
                        const Point& a = m.points[fv[j]];
                        const Point& q = m.points[fv[(j + 1) % s]];
                        const double t =
                            sign *
                            (a - geom[k].centre).cross(q - geom[k].centre).dot(geom[k].centre - cc);
                        if (t <= 0) b = true;
                        edges.push_back(
                            {{std::min(fv[j], fv[(j + 1) % s]), std::max(fv[j], fv[(j + 1) % s])},
                             k});
                    }
                    if (merged[f])
                    {
                        const double w =
                            warpAngle(m.points, m.faceVertices.data() + m.faceOffsets[f], s);
                        warp[i] = std::max(warp[i], w);
                        if (w > maxWarp) b = true;
                    }
                }
                // Partner faces of each merged face's edges: a face met twice is a
                // second shared edge.
                std::sort(edges.begin(), edges.end());
                pairs.clear();
                for (std::size_t j = 0; j + 1 < edges.size(); j += 2)
                {
                    const label a = edges[j].second, q = edges[j + 1].second;
                    if (merged[cf[first + a]]) pairs.push_back({a, q});
                    if (merged[cf[first + q]]) pairs.push_back({q, a});
                }
                std::sort(pairs.begin(), pairs.end());
                for (std::size_t j = 1; j < pairs.size(); ++j)
                {
                    if (pairs[j] == pairs[j - 1] && (j < 2 || pairs[j - 2] != pairs[j]))
                    {
                        ++contacts[i];
                    }
                }
                isBad[i] = b;
            }
        });
    bad.clear();
    multiContacts = 0;
    worstKept = 0.0;
    for (label i = 0; i < nC; ++i)
    {
        if (isBad[i])
            bad.push_back(cells[i]);
        else
            worstKept = std::max(worstKept, warp[i]);
        multiContacts += contacts[i];
    }
}
} // namespace

double faceWarpAngle(const PolyMesh& mesh, label f)
{
    return warpAngle(mesh.points, mesh.faceVertices.data() + mesh.faceOffsets[f], mesh.faceSize(f));
}

PolyMesh morphBoundary(const PolyMesh& mesh, const BoundaryMorphOptions& options,
                       BoundaryMorphStats* stats)
{
    Timer timer;
    const label nI = mesh.nInternalFaces();
    const label nB = mesh.nBoundaryFaces();
    std::vector<label> facePatch(nB, -1);
    for (label p = 0; p < static_cast<label>(mesh.patches.size()); ++p)
    {
        const Patch& patch = mesh.patches[p];
        for (label f = patch.start; f < patch.start + patch.size; ++f)
        {
            if (f >= nI && f < mesh.nFaces()) facePatch[f - nI] = p;
        }
    }
    std::vector<label> boundaryCells;
    for (label f = nI; f < mesh.nFaces(); ++f) boundaryCells.push_back(mesh.owner[f]);
    std::sort(boundaryCells.begin(), boundaryCells.end());
    boundaryCells.erase(std::unique(boundaryCells.begin(), boundaryCells.end()),
                        boundaryCells.end());
    // The merger reads the faces of boundary cells only.
    std::vector<label> cfStart, cf;
    {
        std::vector<char> selected(mesh.nCells(), 0);
        for (label c : boundaryCells) selected[c] = 1;
        mesh.cellFaces(cfStart, cf, selected);
    }

    std::vector<char> allowed(mesh.nCells(), 1);
    PassResult res;
    label splitBack = 0, stillBad = 0, contacts = 0;
    std::vector<label> stillBadCells;
    double worst = 0.0;
    int pass = 0;
    while (true)
    {
        ++pass;
        res = PassResult(); // the last pass's mesh goes before the next is made
        res = runPass(mesh, cfStart, cf, facePatch, boundaryCells, allowed, options);
        std::vector<label> bad;
        findBadCells(res.mesh, res.merged, options.maxWarpAngle, bad, contacts, worst);
        if (bad.empty()) break;
        if (pass >= options.maxPasses)
        {
            stillBad = static_cast<label>(bad.size());
            stillBadCells = std::move(bad);
            break;
        }
        for (label c : bad) allowed[c] = 0;
        splitBack += static_cast<label>(bad.size());
    }

    if (stats)
    {
        stats->nBoundaryCells = static_cast<label>(boundaryCells.size());
        auto histogram = [](const PolyMesh& m)
        {
            std::vector<label> perCell(m.nCells(), 0), counts;
            for (label f = m.nInternalFaces(); f < m.nFaces(); ++f) ++perCell[m.owner[f]];
            for (label n : perCell)
            {
                if (n == 0) continue;
                if (n >= static_cast<label>(counts.size())) counts.resize(n + 1, 0);
                ++counts[n];
            }
            return counts;
        };
        stats->facesPerCellBefore = histogram(mesh);
        stats->facesPerCellAfter = histogram(res.mesh);
        stats->nMergedFaces = res.mergedFaces;
        stats->nMergedCells = res.mergedCells;
        stats->nNotDisc = res.notDisc;
        stats->nTooFewNeighbours = res.tooFew;
        stats->nAllBoundaryCells = res.allBoundary;
        stats->nDisconnectedCells = res.disconnected;
        stats->nSplitBack = splitBack;
        stats->nStillBad = stillBad;
        stats->stillBadCells = std::move(stillBadCells);
        stats->nRemovedPoints = mesh.nPoints() - res.mesh.nPoints();
        stats->nEdgePoints = res.edgePoints;
        stats->nMultiEdgeContacts = contacts;
        stats->maxWarpAngle = worst;
        stats->passes = pass;
        stats->seconds = timer.seconds();
    }
    return std::move(res.mesh);
}
} // namespace pm
