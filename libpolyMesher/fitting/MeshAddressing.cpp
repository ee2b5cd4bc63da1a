#include "fitting/MeshAddressing.hpp"

#include <algorithm>

#include <tbb/parallel_for.h>

namespace pm
{
namespace
{
// Builds a CSR list from the (row, value) pairs forEachPair(emit) emits, by a counting
// sort in two passes over them (no list of pairs is kept), then sorts and deduplicates
// each row. The result does not depend on the order the pairs come in.
template <class ForEachPair>
void buildCsr(label nRows, const ForEachPair& forEachPair, CsrList& out)
{
    std::vector<label> next(nRows + 1, 0);
    forEachPair([&](label r, label) { ++next[r + 1]; });
    for (label r = 0; r < nRows; ++r) next[r + 1] += next[r];
    std::vector<label> raw(next[nRows]);
    // next[r] runs from the start of row r to its end, which is the start of row r + 1.
    forEachPair([&](label r, label v) { raw[next[r]++] = v; });
    for (label r = nRows; r > 0; --r) next[r] = next[r - 1];
    next[0] = 0;
    std::vector<label> uniqueCount(nRows, 0);
    tbb::parallel_for(label(0), nRows,
                      [&](label r)
                      {
                          auto b = raw.begin() + next[r];
                          auto e = raw.begin() + next[r + 1];
                          std::sort(b, e);
                          uniqueCount[r] = static_cast<label>(std::unique(b, e) - b);
                      });
    out.offsets.assign(nRows + 1, 0);
    for (label r = 0; r < nRows; ++r) out.offsets[r + 1] = out.offsets[r] + uniqueCount[r];
    uniqueCount = std::vector<label>();
    out.list.resize(out.offsets[nRows]);
    tbb::parallel_for(label(0), nRows,
                      [&](label r)
                      {
                          std::copy_n(raw.begin() + next[r], out.offsets[r + 1] - out.offsets[r],
                                      out.list.begin() + out.offsets[r]);
                      });
}
} // namespace

MeshAddressing::MeshAddressing(const PolyMesh& mesh, label fittedEnd)
{
    build(mesh, fittedEnd);
}

void MeshAddressing::rebuild(const PolyMesh& mesh)
{
    const label end = boundaryEnd;
    cellFaces = CsrList{};
    pointCells = CsrList{};
    pointPoints = PointNeighbours{};
    pointBoundaryFaces = SparseCsrList{};
    boundaryPointPoints = SparseCsrList{};
    isBoundaryPoint.clear();
    boundaryPoints.clear();
    build(mesh, end);
}

void MeshAddressing::build(const PolyMesh& mesh, label fittedEnd)
{
    mesh.cellFaces(cellFaces.offsets, cellFaces.list);
    const label nP = mesh.nPoints();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    boundaryEnd = fittedEnd < 0 ? nF : fittedEnd;
    const label nB = boundaryEnd; // end of the fitted boundary faces

    buildCsr(
        nP,
        [&](const auto& emit)
        {
            for (label f = 0; f < nF; ++f)
            {
                for (label v : mesh.face(f))
                {
                    emit(v, mesh.owner[f]);
                    if (f < nI) emit(v, mesh.neighbour[f]);
                }
            }
        },
        pointCells);

    // Both directions of every face edge, over the faces in [fBegin, fEnd).
    auto edgePairs = [&](label fBegin, label fEnd)
    {
        return [&mesh, fBegin, fEnd](const auto& emit)
        {
            for (label f = fBegin; f < fEnd; ++f)
            {
                auto fv = mesh.face(f);
                const std::size_t n = fv.size();
                for (std::size_t i = 0; i < n; ++i)
                {
                    const label a = fv[i];
                    const label b = fv[i + 1 == n ? 0 : i + 1];
                    emit(a, b);
                    emit(b, a);
                }
            }
        };
    };
    {
        // The full table for the time it takes to find the points near the boundary.
        CsrList all;
        buildCsr(nP, edgePairs(0, nF), all);
        std::vector<char> near(nP, 0);
        std::vector<label> front, next;
        for (label f = nI; f < nB; ++f)
        {
            for (label v : mesh.face(f))
            {
                if (near[v]) continue;
                near[v] = 1;
                front.push_back(v);
            }
        }
        for (int depth = 1; depth <= PointNeighbours::nearDepth; ++depth)
        {
            next.clear();
            for (label p : front)
            {
                for (label q : all[p])
                {
                    if (near[q]) continue;
                    near[q] = 1;
                    next.push_back(q);
                }
            }
            front.swap(next);
        }
        SparseCsrList& rows = pointPoints.near;
        rows.rows.clear();
        for (label p = 0; p < nP; ++p)
        {
            if (near[p]) rows.rows.push_back(p);
        }
        rows.byRow.offsets.assign(rows.rows.size() + 1, 0);
        for (std::size_t s = 0; s < rows.rows.size(); ++s)
        {
            const label p = rows.rows[s];
            rows.byRow.offsets[s + 1] = rows.byRow.offsets[s] + all.offsets[p + 1] - all.offsets[p];
        }
        rows.byRow.list.resize(rows.byRow.offsets.back());
        for (std::size_t s = 0; s < rows.rows.size(); ++s)
        {
            const auto row = all[rows.rows[s]];
            std::copy(row.begin(), row.end(), rows.byRow.list.begin() + rows.byRow.offsets[s]);
        }
        rows.rows.shrink_to_fit();
    }
    pointPoints.mesh = &mesh;
    pointPoints.pointCells = &pointCells;
    pointPoints.cellFaces = &cellFaces;

    isBoundaryPoint.assign(nP, 0);
    CsrList full;
    buildCsr(
        nP,
        [&](const auto& emit)
        {
            for (label f = nI; f < nB; ++f)
            {
                for (label v : mesh.face(f)) emit(v, f);
            }
        },
        full);

    label nBoundaryPoints = 0;
    for (label p = 0; p < nP; ++p)
    {
        isBoundaryPoint[p] = full.offsets[p + 1] > full.offsets[p];
        nBoundaryPoints += isBoundaryPoint[p];
    }
    boundaryPoints.clear();
    boundaryPoints.reserve(nBoundaryPoints);
    for (label p = 0; p < nP; ++p)
    {
        if (isBoundaryPoint[p]) boundaryPoints.push_back(p);
    }
    // Only boundary points have rows: the list stays, the offsets shrink to theirs.
    auto keepBoundaryRows = [&](CsrList& from, SparseCsrList& to)
    {
        to.rows = boundaryPoints;
        to.byRow.offsets.assign(boundaryPoints.size() + 1, 0);
        for (std::size_t s = 0; s < boundaryPoints.size(); ++s)
            to.byRow.offsets[s + 1] = from.offsets[boundaryPoints[s] + 1];
        to.byRow.list = std::move(from.list);
        from = CsrList();
    };
    keepBoundaryRows(full, pointBoundaryFaces);
    buildCsr(nP, edgePairs(nI, nB), full);
    keepBoundaryRows(full, boundaryPointPoints);
}

std::vector<label> PointNeighbours::compute(label p) const
{
    std::vector<label> row;
    for (label c : (*pointCells)[p])
    {
        for (label f : (*cellFaces)[c])
        {
            if (mesh->owner[f] != c) continue;
            const auto fv = mesh->face(f);
            const std::size_t n = fv.size();
            for (std::size_t i = 0; i < n; ++i)
            {
                if (fv[i] != p) continue;
                row.push_back(fv[i == 0 ? n - 1 : i - 1]);
                row.push_back(fv[i + 1 == n ? 0 : i + 1]);
            }
        }
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    return row;
}
} // namespace pm
