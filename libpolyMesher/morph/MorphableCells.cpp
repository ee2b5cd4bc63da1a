#include "morph/MorphableCells.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/DisjointSets.hpp"
#include "core/Error.hpp"

namespace pm
{
namespace
{
enum class Verdict : char
{
    ok,
    severalPieces,
    tooFew
};

// Tests one cell vertex against the link conditions of the header. Buffers are reused.
class LinkTester
{
public:
    LinkTester(const TetMesh& tm, const std::vector<label>& vtStart, const std::vector<label>& vt,
               const std::vector<char>& noCell)
        : tm_(tm), vtStart_(vtStart), vt_(vt), noCell_(noCell)
    {
    }

    // bridge: set for severalPieces when peeling that vertex (not v) joins the pieces.
    Verdict test(label v, label& bridge)
    {
        bridge = -1;
        const label first = vtStart_[v], nT = vtStart_[v + 1] - first;
        nbrs_.clear();
        tris_.resize(nT);
        bool anyB = false;
        for (label k = 0; k < nT; ++k)
        {
            const auto& t = tm_.tets[vt_[first + k]];
            label n = 0;
            for (label x : t)
            {
                if (x == v) continue;
                tris_[k][n++] = x;
                nbrs_.push_back(x);
                anyB = anyB || noCell_[x];
            }
        }
        if (!anyB) return Verdict::ok;
        std::sort(nbrs_.begin(), nbrs_.end());
        nbrs_.erase(std::unique(nbrs_.begin(), nbrs_.end()), nbrs_.end());
        const label nN = static_cast<label>(nbrs_.size());
        auto local = [&](label x) {
            return static_cast<label>(std::lower_bound(nbrs_.begin(), nbrs_.end(), x) -
                                      nbrs_.begin());
        };
        isB_.resize(nN);
        label nB = 0;
        for (label i = 0; i < nN; ++i)
        {
            isB_[i] = noCell_[nbrs_[i]];
            nB += isB_[i];
        }
        if (nB == nN) return Verdict::tooFew; // no internal face at all
        sets_.reset(nN);
        touchesB_.assign(nN, 0);
        for (auto& tri : tris_)
        {
            const label a = local(tri[0]), b = local(tri[1]), c = local(tri[2]);
            tri = {a, b, c};
            const label e[3][2] = {{a, b}, {b, c}, {c, a}};
            for (const auto& ed : e)
            {
                const label x = ed[0], y = ed[1];
                if (isB_[x] == isB_[y])
                {
                    sets_.join(x, y);
                }
                else
                {
                    touchesB_[isB_[x] ? y : x] = 1;
                }
            }
        }
        label rootsB = 0, rootsC = 0, partners = 0;
        for (label i = 0; i < nN; ++i)
        {
            if (sets_.find(i) == i) (isB_[i] ? rootsB : rootsC) += 1;
            if (!isB_[i] && touchesB_[i]) ++partners;
        }
        if (rootsC > 1) return Verdict::severalPieces;
        if (rootsB > 1)
        {
            // A cell vertex next to several B pieces joins them when it is peeled (the
            // corner cell of a convex template edge): peel it instead of this one.
            label best = -1, bestPieces = 1;
            for (label i = 0; i < nN; ++i)
            {
                if (isB_[i] || !touchesB_[i]) continue;
                pieces_.clear();
                for (const auto& tri : tris_)
                {
                    if (tri[0] != i && tri[1] != i && tri[2] != i) continue;
                    for (label x : tri)
                    {
                        if (isB_[x]) pieces_.push_back(sets_.find(x));
                    }
                }
                std::sort(pieces_.begin(), pieces_.end());
                const label n = static_cast<label>(std::unique(pieces_.begin(), pieces_.end()) -
                                                   pieces_.begin());
                if (n > bestPieces)
                {
                    bestPieces = n;
                    best = i;
                }
            }
            bridge = best >= 0 ? nbrs_[best] : -1;
            return Verdict::severalPieces;
        }
        if (partners < 3) return Verdict::tooFew;
        return Verdict::ok;
    }

private:
    const TetMesh& tm_;
    const std::vector<label>& vtStart_;
    const std::vector<label>& vt_;
    const std::vector<char>& noCell_;
    std::vector<label> nbrs_, pieces_;
    DisjointSets sets_; // the link's vertices joined by its triangles' edges
    std::vector<char> isB_, touchesB_;
    std::vector<std::array<label, 3>> tris_;
};

// Gives pit vertices (peeled here, not given, more than half of their neighbours with
// cells) their cell back when it and every cell neighbour then pass the link test.
// Sequential in point order and repeated while anything changes: deterministic, and
// every cell passes afterwards because each change re-tests all the links it touches.
label refillPitVertices(const TetMesh& tm, const std::vector<label>& vtStart,
                        const std::vector<label>& vt, const std::vector<char>& given,
                        std::vector<char>& noCell)
{
    LinkTester tester(tm, vtStart, vt, noCell);
    std::vector<label> pits, nbrs;
    for (label v = 0; v < tm.nPoints(); ++v)
    {
        if (noCell[v] && !given[v]) pits.push_back(v);
    }
    label nRefilled = 0;
    const int maxRounds = 10;
    for (int round = 0; round < maxRounds; ++round)
    {
        bool changed = false;
        for (label v : pits)
        {
            if (!noCell[v]) continue;
            nbrs.clear();
            for (label k = vtStart[v]; k < vtStart[v + 1]; ++k)
            {
                for (label x : tm.tets[vt[k]])
                {
                    if (x != v) nbrs.push_back(x);
                }
            }
            std::sort(nbrs.begin(), nbrs.end());
            nbrs.erase(std::unique(nbrs.begin(), nbrs.end()), nbrs.end());
            std::size_t nWithCell = 0;
            for (label x : nbrs) nWithCell += !noCell[x];
            if (2 * nWithCell <= nbrs.size()) continue;
            noCell[v] = 0;
            label bridge = -1;
            bool ok = tester.test(v, bridge) == Verdict::ok;
            for (std::size_t i = 0; ok && i < nbrs.size(); ++i)
            {
                if (!noCell[nbrs[i]]) ok = tester.test(nbrs[i], bridge) == Verdict::ok;
            }
            if (!ok)
            {
                noCell[v] = 1;
                continue;
            }
            ++nRefilled;
            changed = true;
        }
        if (!changed) break;
    }
    return nRefilled;
}
} // namespace

void peelUnmorphableCells(const TetMesh& tm, std::vector<char>& cellVertex,
                          MorphableCellsStats* stats, bool refillPits)
{
    const label nP = tm.nPoints();
    if (cellVertex.empty()) cellVertex.assign(nP, 1);
    if (static_cast<label>(cellVertex.size()) != nP)
    {
        fatal("peelUnmorphableCells: " + std::to_string(cellVertex.size()) +
              " cell flags for a tet mesh of " + std::to_string(nP) + " points");
    }
    std::vector<char> noCell = pointsWithoutCell(tm);
    label nInternal = 0;
    for (label v = 0; v < nP; ++v)
    {
        nInternal += !noCell[v];
        if (!cellVertex[v]) noCell[v] = 1;
    }
    const std::vector<char> given = refillPits ? noCell : std::vector<char>();
    // Tets of each point (CSR).
    std::vector<label> vtStart(nP + 1, 0);
    for (const auto& t : tm.tets)
    {
        for (label x : t) ++vtStart[x + 1];
    }
    for (label v = 0; v < nP; ++v) vtStart[v + 1] += vtStart[v];
    std::vector<label> vt(vtStart[nP]);
    {
        std::vector<label> fill(vtStart.begin(), vtStart.end() - 1);
        for (label t = 0; t < tm.nTets(); ++t)
        {
            for (label x : tm.tets[t]) vt[fill[x]++] = t;
        }
    }

    MorphableCellsStats s;
    s.nInternal = nInternal;
    // Only cells next to B can fail; after the first round, only the neighbours of
    // what was just peeled can change their verdict.
    std::vector<label> candidates;
    for (label v = 0; v < nP; ++v)
    {
        if (!noCell[v]) candidates.push_back(v);
    }
    std::vector<Verdict> verdict;
    std::vector<label> bridge;
    std::vector<char> mark(nP, 0);
    while (!candidates.empty())
    {
        ++s.rounds;
        const label nC = static_cast<label>(candidates.size());
        verdict.assign(nC, Verdict::ok);
        bridge.assign(nC, -1);
        tbb::parallel_for(tbb::blocked_range<label>(0, nC, 1024),
                          [&](const tbb::blocked_range<label>& r)
                          {
                              LinkTester tester(tm, vtStart, vt, noCell);
                              for (label i = r.begin(); i < r.end(); ++i)
                              {
                                  verdict[i] = tester.test(candidates[i], bridge[i]);
                              }
                          });
        std::vector<label> peeled;
        for (label i = 0; i < nC; ++i)
        {
            switch (verdict[i])
            {
            case Verdict::ok:
                continue;
            case Verdict::severalPieces:
                ++s.nSeveralPieces;
                break;
            case Verdict::tooFew:
                ++s.nTooFew;
                break;
            }
            peeled.push_back(bridge[i] >= 0 ? bridge[i] : candidates[i]);
        }
        std::sort(peeled.begin(), peeled.end());
        peeled.erase(std::unique(peeled.begin(), peeled.end()), peeled.end());
        for (label v : peeled) noCell[v] = 1;
        // Next candidates: the cell neighbours of the peeled vertices, in point order.
        candidates.clear();
        for (label v : peeled)
        {
            for (label k = vtStart[v]; k < vtStart[v + 1]; ++k)
            {
                for (label x : tm.tets[vt[k]])
                {
                    if (!noCell[x] && !mark[x])
                    {
                        mark[x] = 1;
                        candidates.push_back(x);
                    }
                }
            }
        }
        std::sort(candidates.begin(), candidates.end());
        for (label x : candidates) mark[x] = 0;
    }
    if (refillPits) s.nRefilled = refillPitVertices(tm, vtStart, vt, given, noCell);
    label nPeeled = 0;
    for (label v = 0; v < nP; ++v)
    {
        cellVertex[v] = !noCell[v];
        nPeeled += !cellVertex[v];
    }
    s.nPeeled = nPeeled - (nP - nInternal);
    if (stats) *stats = s;
}
} // namespace pm
