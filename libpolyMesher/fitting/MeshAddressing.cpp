#include "fitting/MeshAddressing.hpp"

#include <algorithm>

#include <tbb/parallel_for.h>

namespace pm
{
namespace
{
// Counting-sort pairs (row, value) into a CSR list, then sort and deduplicate each row.
// The result does not depend on the order pairs were added in.
void buildCsr(label nRows, const std::vector<std::pair<label, label>>& pairs, CsrList& out)
{
    std::vector<label> counts(nRows + 1, 0);
    for (const auto& pr : pairs) ++counts[pr.first + 1];
    for (label r = 0; r < nRows; ++r) counts[r + 1] += counts[r];
    std::vector<label> raw(pairs.size());
    std::vector<label> fill(counts.begin(), counts.end() - 1);
    for (const auto& pr : pairs) raw[fill[pr.first]++] = pr.second;
    std::vector<label> uniqueCount(nRows, 0);
    tbb::parallel_for(label(0), nRows,
                      [&](label r)
                      {
                          auto b = raw.begin() + counts[r];
                          auto e = raw.begin() + counts[r + 1];
                          std::sort(b, e);
                          uniqueCount[r] = static_cast<label>(std::unique(b, e) - b);
                      });
    out.offsets.assign(nRows + 1, 0);
    for (label r = 0; r < nRows; ++r) out.offsets[r + 1] = out.offsets[r] + uniqueCount[r];
    out.list.resize(out.offsets[nRows]);
    tbb::parallel_for(label(0), nRows,
                      [&](label r) {
                          std::copy_n(raw.begin() + counts[r], uniqueCount[r],
                                      out.list.begin() + out.offsets[r]);
                      });
}
} // namespace

MeshAddressing::MeshAddressing(const PolyMesh& mesh)
{
    mesh.cellFaces(cellFaces.offsets, cellFaces.list);
    const label nP = mesh.nPoints();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();

    std::vector<std::pair<label, label>> pairs;
    pairs.reserve(mesh.faceVertices.size() * 2);
    for (label f = 0; f < nF; ++f)
    {
        for (label v : mesh.face(f))
        {
            pairs.emplace_back(v, mesh.owner[f]);
            if (f < nI) pairs.emplace_back(v, mesh.neighbour[f]);
        }
    }
    buildCsr(nP, pairs, pointCells);

    pairs.clear();
    for (label f = 0; f < nF; ++f)
    {
        auto fv = mesh.face(f);
        const std::size_t n = fv.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            const label a = fv[i];
            const label b = fv[(i + 1) % n];
            pairs.emplace_back(a, b);
            pairs.emplace_back(b, a);
        }
    }
    buildCsr(nP, pairs, pointPoints);

    pairs.clear();
    isBoundaryPoint.assign(nP, 0);
    for (label f = nI; f < nF; ++f)
    {
        for (label v : mesh.face(f))
        {
            pairs.emplace_back(v, f);
            isBoundaryPoint[v] = 1;
        }
    }
    buildCsr(nP, pairs, pointBoundaryFaces);

    pairs.clear();
    for (label f = nI; f < nF; ++f)
    {
        auto fv = mesh.face(f);
        const std::size_t n = fv.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            const label a = fv[i];
            const label b = fv[(i + 1) % n];
            pairs.emplace_back(a, b);
            pairs.emplace_back(b, a);
        }
    }
    buildCsr(nP, pairs, boundaryPointPoints);

    boundaryPoints.clear();
    for (label p = 0; p < nP; ++p)
    {
        if (isBoundaryPoint[p]) boundaryPoints.push_back(p);
    }
}
} // namespace pm
