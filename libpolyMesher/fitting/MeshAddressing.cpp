#include "fitting/MeshAddressing.hpp"

#include <algorithm>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace pm
{
namespace
{
// Builds a CSR list from the (row, value) pairs forEachPair(emit) emits, by a counting
// sort over them (no list of pairs is kept), then sorts and deduplicates each row. The
// result does not depend on the order the pairs come in. The pairs are gathered a block of
// rows at a time, each block from a pass of its own over the pairs: the rows before
// deduplication (three times the final list for the cells and the edges of a point) were
// the top of the fitting's memory when the feature capture builds the addressing again.
// exactCapacity: the list is given back its spare room (it was reserved for every pair).
template <class ForEachPair>
void buildCsr(label nRows, const ForEachPair& forEachPair, CsrList& out, bool exactCapacity = true)
{
    // start[r]: where row r begins among all the pairs, repeats included.
    std::vector<label> start(nRows + 1, 0);
    forEachPair([&](label r, label) { ++start[r + 1]; });
    for (label r = 0; r < nRows; ++r) start[r + 1] += start[r];
    const std::size_t total = std::size_t(start[nRows]);
    out.offsets.assign(nRows + 1, 0);
    out.list.clear();
    out.list.reserve(total);
    // About a quarter of the pairs per block, and no block smaller than 4 Mi pairs (a pass
    // over the pairs is then cheap beside the sorts).
    const std::size_t blockPairs = std::max<std::size_t>(total / 4 + 1, std::size_t(1) << 22);
    std::vector<label> raw;
    for (label r0 = 0; r0 < nRows;)
    {
        label r1 = r0 + 1;
        while (r1 < nRows && std::size_t(start[r1 + 1] - start[r0]) <= blockPairs) ++r1;
        const label first = start[r0];
        raw.resize(std::size_t(start[r1] - first));
        // start[r] runs from the start of row r to its end, then is put back.
        forEachPair(
            [&](label r, label v)
            {
                if (r >= r0 && r < r1) raw[start[r]++ - first] = v;
            });
        for (label r = r1 - 1; r > r0; --r) start[r] = start[r - 1];
        start[r0] = first;
        tbb::parallel_for(r0, r1,
                          [&](label r)
                          {
                              auto b = raw.begin() + (start[r] - first);
                              auto e = raw.begin() + (start[r + 1] - first);
                              std::sort(b, e);
                              out.offsets[r + 1] = static_cast<label>(std::unique(b, e) - b);
                          });
        for (label r = r0; r < r1; ++r) out.offsets[r + 1] += out.offsets[r];
        out.list.resize(std::size_t(out.offsets[r1]));
        tbb::parallel_for(r0, r1,
                          [&](label r)
                          {
                              std::copy_n(raw.begin() + (start[r] - first),
                                          out.offsets[r + 1] - out.offsets[r],
                                          out.list.begin() + out.offsets[r]);
                          });
        r0 = r1;
    }
    raw = std::vector<label>();
    start = std::vector<label>();
    if (exactCapacity) out.list.shrink_to_fit();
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
    nearAside_ = std::vector<label>();
    nearSetAside_ = false;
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
        buildCsr(nP, edgePairs(0, nF), all, false);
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

void MeshAddressing::setNearRowsAside()
{
    nearAside_ = std::move(pointPoints.near.rows);
    pointPoints.near = SparseCsrList{};
    nearSetAside_ = true;
}

void MeshAddressing::restoreNearRows()
{
    if (!nearSetAside_) return;
    nearSetAside_ = false;
    SparseCsrList& near = pointPoints.near;
    near.rows = std::move(nearAside_);
    nearAside_ = std::vector<label>();
    const std::size_t n = near.rows.size();
    // Each row worked out twice, for its length, then into its place: no copy of the rows is
    // held beside the list, and a buffer per thread, not a vector per row (the freed heap of
    // either stayed resident through the feature capture, its peak on small cases).
    CsrList& rows = near.byRow;
    rows.offsets.assign(n + 1, 0);
    tbb::enumerable_thread_specific<std::vector<label>> buffers;
    tbb::parallel_for(std::size_t(0), n,
                      [&](std::size_t s)
                      {
                          std::vector<label>& row = buffers.local();
                          pointPoints.computeInto(near.rows[s], row);
                          rows.offsets[s + 1] = static_cast<label>(row.size());
                      });
    for (std::size_t s = 0; s < n; ++s) rows.offsets[s + 1] += rows.offsets[s];
    rows.list.resize(std::size_t(rows.offsets[n]));
    tbb::parallel_for(std::size_t(0), n,
                      [&](std::size_t s)
                      {
                          std::vector<label>& row = buffers.local();
                          pointPoints.computeInto(near.rows[s], row);
                          std::copy(row.begin(), row.end(), rows.list.begin() + rows.offsets[s]);
                      });
}

std::vector<label> PointNeighbours::compute(label p) const
{
    std::vector<label> row;
    computeInto(p, row);
    return row;
}

void PointNeighbours::computeInto(label p, std::vector<label>& row) const
{
    row.clear();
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
}
} // namespace pm
