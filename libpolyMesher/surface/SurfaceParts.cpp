#include "surface/SurfaceParts.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include <tbb/parallel_for.h>

#include "core/DisjointSets.hpp"
#include "surface/SurfaceEdges.hpp"

namespace pm
{

SurfaceParts::SurfaceParts(const TriSurface& surface, const SurfaceSearch& search)
    : SurfaceParts(surface, search, SurfaceEdges(surface))
{
}

SurfaceParts::SurfaceParts(const TriSurface& surface, const SurfaceSearch& search,
                           const SurfaceEdges& edges)
    : search_(search), surface_(surface)
{
    const label nT = surface.nTriangles();
    {
        DisjointSets parts(nT);
        for (label e = 0; e < edges.nEdges(); ++e)
            for (const label* f = edges.facesBegin(e) + 1; f < edges.facesEnd(e); ++f)
                parts.join(*edges.facesBegin(e), *f);
        trianglePart_ = std::move(parts).numbers(nParts_);
    }

    std::vector<label> nEdges(nParts_, 0), nOpen(nParts_, 0), nTriangles(nParts_, 0);
    for (label e = 0; e < edges.nEdges(); ++e)
    {
        const label p = trianglePart_[*edges.facesBegin(e)];
        ++nEdges[p];
        nOpen[p] += edges.nFaces(e) == 1;
    }
    for (label t = 0; t < nT; ++t) ++nTriangles[trianglePart_[t]];
    closed_.assign(nParts_, 0);
    fluid_.assign(nParts_, 1);
    label nClosed = 0;
    for (label p = 0; p < nParts_; ++p)
    {
        closed_[p] = nTriangles[p] >= 4 && nOpen[p] * 50 <= nEdges[p];
        nClosed += closed_[p];
    }
    const BoundBox box = search.bounds();
    reach_ = 2.0 * box.mag();
    touchTolerance_ = 1e-6 * box.mag();
    if (nClosed < 2) return;

    // Up to sixteen corners of each closed part's triangles, spread over its list: the part is
    // inside another when most of them are. A corner on the other part's surface (a door
    // flush with the room's wall, a block standing on the floor) tells nothing about it.
    constexpr int nSamples = 16;
    std::vector<std::vector<label>> partTriangles(nParts_);
    for (label t = 0; t < nT; ++t) partTriangles[trianglePart_[t]].push_back(t);
    std::vector<std::vector<label>> containers(nParts_);
    tbb::parallel_for(label(0), nParts_,
                      [&](label p)
                      {
                          if (!closed_[p]) return;
                          const std::vector<label>& tris = partTriangles[p];
                          const int n =
                              static_cast<int>(std::min<std::size_t>(nSamples, tris.size()));
                          std::vector<label> inside, near;
                          std::vector<std::pair<label, int>> votes; // (part, +1 in, -1 on it)
                          for (int k = 0; k < n; ++k)
                          {
                              const label t = tris[(tris.size() * k) / n];
                              const Point& x = surface.points[surface.triangles[t][k % 3]];
                              inside.clear();
                              partsContaining(x, inside);
                              near.clear();
                              search.trianglesWithinRadius(x, touchTolerance_, near);
                              for (label& tn : near) tn = trianglePart_[tn];
                              std::sort(near.begin(), near.end());
                              near.erase(std::unique(near.begin(), near.end()), near.end());
                              for (label q : near)
                                  if (q != p) votes.emplace_back(q, -1);
                              for (label q : inside)
                                  if (q != p && !std::binary_search(near.begin(), near.end(), q))
                                      votes.emplace_back(q, 1);
                          }
                          std::sort(votes.begin(), votes.end());
                          for (std::size_t i = 0; i < votes.size();)
                          {
                              std::size_t j = i;
                              int in = 0, on = 0;
                              for (; j < votes.size() && votes[j].first == votes[i].first; ++j)
                                  (votes[j].second > 0 ? in : on) += 1;
                              if (2 * in > n - on) containers[p].push_back(votes[i].first);
                              i = j;
                          }
                      });
    // Two parts each mostly inside the other are one part exported twice: neither contains.
    std::vector<std::vector<label>> strict(nParts_);
    for (label p = 0; p < nParts_; ++p)
        for (label q : containers[p])
            if (!std::binary_search(containers[q].begin(), containers[q].end(), p))
                strict[p].push_back(q);
    // Outermost first: a part inside a fluid one is solid (a body in the far-field box, and
    // a body mostly inside another body, as a hub in its housing); one inside solid parts
    // only encloses fluid.
    std::vector<label> order(nParts_);
    std::iota(order.begin(), order.end(), label(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](label a, label b) { return strict[a].size() < strict[b].size(); });
    for (label p : order)
    {
        fluid_[p] = std::none_of(strict[p].begin(), strict[p].end(),
                                 [&](label q) { return fluid_[q] != 0; });
        if (closed_[p] && !containers[p].empty()) anyOverlap_ = true;
    }
    // Partial overlaps (most corners outside, some inside) count too.
    if (!anyOverlap_)
    {
        for (label t = 0; t < nT && !anyOverlap_; t += std::max<label>(1, nT / 4096))
        {
            if (!closed_[trianglePart_[t]]) continue;
            std::vector<label> inside;
            partsContaining(surface.points[surface.triangles[t][0]], inside);
            for (label q : inside) anyOverlap_ = anyOverlap_ || q != trianglePart_[t];
        }
    }
}

void SurfaceParts::partsContaining(const Point& p, std::vector<label>& out) const
{
    // Slightly skewed directions, so that rays rarely run along faces of axis-aligned parts.
    static const std::array<Vector, 3> directions = {Vector(1, 0.0123, 0.0071).normalized(),
                                                     Vector(0.0093, 1, 0.0157).normalized(),
                                                     Vector(0.0111, 0.0067, 1).normalized()};
    std::vector<SegmentHit> hits;
    std::vector<std::pair<label, double>> crossings; // (part, t)
    std::vector<label> odd;
    for (const Vector& d : directions)
    {
        hits.clear();
        search_.allIntersections(p, p + reach_ * d, hits);
        crossings.clear();
        for (const SegmentHit& h : hits)
        {
            const label part = trianglePart_[h.triangle];
            if (closed_[part]) crossings.emplace_back(part, h.t);
        }
        std::sort(crossings.begin(), crossings.end());
        // A ray through an edge or a corner hits each triangle there: one crossing.
        for (std::size_t i = 0; i < crossings.size();)
        {
            std::size_t j = i + 1;
            int n = 1;
            while (j < crossings.size() && crossings[j].first == crossings[i].first)
            {
                n += crossings[j].second - crossings[j - 1].second > 1e-9;
                ++j;
            }
            if (n % 2 == 1) odd.push_back(crossings[i].first);
            i = j;
        }
    }
    std::sort(odd.begin(), odd.end());
    for (std::size_t i = 0; i < odd.size();)
    {
        std::size_t j = i;
        while (j < odd.size() && odd[j] == odd[i]) ++j;
        if (j - i >= 2) out.push_back(odd[i]);
        i = j;
    }
}

bool SurfaceParts::inFluidOfOthers(const Point& p, label near) const
{
    if (!anyOverlap_) return false;
    std::vector<label> inside;
    partsContaining(p, inside);
    bool inFluidPart = false;
    for (label q : inside)
    {
        if (!fluid_[q]) return false;
        inFluidPart = inFluidPart || q != near;
    }
    return inFluidPart;
}

bool SurfaceParts::buried(const Point& x, label own, double minDepth) const
{
    if (!anyOverlap_) return false;
    std::vector<label> inside;
    partsContaining(x, inside);
    std::vector<label> touching; // parts whose surface x lies on: x is not inside them
    bool looked = false;
    for (label q : inside)
    {
        if (q == own) continue;
        if (fluid_[q] && !(closed_[own] && fluid_[q] == fluid_[own])) continue;
        if (!looked)
        {
            // Parts touching face to face (a tower standing on a block): the tower's bottom
            // edges lie on the block's top, where the ray parity says either.
            search_.trianglesWithinRadius(x, std::max(minDepth, touchTolerance_), touching);
            for (label& t : touching) t = trianglePart_[t];
            looked = true;
        }
        if (std::find(touching.begin(), touching.end(), q) == touching.end()) return true;
    }
    return false;
}

std::vector<char> SurfaceParts::buriedTriangles() const
{
    std::vector<char> out(surface_.nTriangles(), 0);
    if (!anyOverlap_) return out;
    tbb::parallel_for(
        label(0), surface_.nTriangles(),
        [&](label t)
        {
            const auto& tr = surface_.triangles[t];
            const Point c =
                (surface_.points[tr[0]] + surface_.points[tr[1]] + surface_.points[tr[2]]) / 3.0;
            out[t] = buried(c, trianglePart_[t]);
        });
    return out;
}
} // namespace pm
