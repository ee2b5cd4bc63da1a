#include "morph/OutsidePeel.hpp"

#include <tbb/parallel_for.h>

namespace pm
{
OutsidePeelStats peelOutsideVertices(const TetMesh& tm, std::vector<char>& cellVertex,
                                     const BeyondSurface& beyondSurface,
                                     const OutsidePeelOptions& options)
{
    OutsidePeelStats st;
    const label nP = tm.nPoints();
    if (cellVertex.empty()) cellVertex.assign(nP, 1);
    // Without a cell: the template's boundary points, and the peeled vertices.
    std::vector<char> noCell(nP, 0);
    for (const auto& t : tm.boundaryTriangles)
        for (label v : t) noCell[v] = 1;
    for (label v = 0; v < nP; ++v)
        if (!cellVertex[v]) noCell[v] = 1;

    std::vector<Vector> outward(nP);
    std::vector<double> edgeSum(nP);
    std::vector<label> nEdges(nP);
    std::vector<char> judged(nP, 0);
    for (int ring = 0; ring < options.maxRings; ++ring)
    {
        // Outward direction of each vertex with a cell next to one without: the sum of
        // its edges towards them (over the tets, so an edge counts once per tet).
        std::fill(outward.begin(), outward.end(), Vector::Zero());
        std::fill(edgeSum.begin(), edgeSum.end(), 0.0);
        std::fill(nEdges.begin(), nEdges.end(), 0);
        for (const auto& t : tm.tets)
        {
            bool any = false;
            for (label v : t) any = any || noCell[v];
            if (!any) continue;
            for (int i = 0; i < 4; ++i)
            {
                const label v = t[i];
                if (noCell[v]) continue;
                for (int j = 0; j < 4; ++j)
                {
                    const label b = t[j];
                    if (!noCell[b]) continue;
                    const Vector e = tm.points[b] - tm.points[v];
                    outward[v] += e;
                    edgeSum[v] += e.norm();
                    ++nEdges[v];
                }
            }
        }
        std::vector<label> candidates;
        for (label v = 0; v < nP; ++v)
            if (nEdges[v] > 0 && !judged[v]) candidates.push_back(v);
        if (candidates.empty()) break;
        st.rings = ring + 1;
        std::vector<char> peel(candidates.size(), 0);
        tbb::parallel_for(std::size_t(0), candidates.size(),
                          [&](std::size_t i)
                          {
                              const label v = candidates[i];
                              const double len = outward[v].norm();
                              if (len <= VSMALL) return;
                              peel[i] = beyondSurface(tm.points[v], outward[v] / len,
                                                      edgeSum[v] / nEdges[v]);
                          });
        label nNew = 0;
        for (std::size_t i = 0; i < candidates.size(); ++i)
        {
            const label v = candidates[i];
            judged[v] = 1;
            ++st.nJudged;
            if (!peel[i]) continue;
            cellVertex[v] = 0;
            noCell[v] = 1;
            ++nNew;
        }
        st.nPeeled += nNew;
        if (nNew == 0) break;
    }
    return st;
}
} // namespace pm
