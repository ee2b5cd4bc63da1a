// MeshAddressing: the derived connectivity the boundary fitting walks (cells of a
// point, edge neighbours of a point, boundary faces and boundary neighbours of a
// point), built once from a PolyMesh in flat CSR arrays. It depends on topology only,
// so it stays valid while points move.
#pragma once

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm
{
// Compressed rows: row r is list[offsets[r] .. offsets[r+1]).
struct CsrList
{
    std::vector<label> offsets{0};
    std::vector<label> list;
    label size() const { return static_cast<label>(offsets.size()) - 1; }
    std::span<const label> operator[](label r) const
    {
        return {list.data() + offsets[r], static_cast<std::size_t>(offsets[r + 1] - offsets[r])};
    }
};

// Rows of a CSR list of which only the listed rows (ascending) can be non-empty: the
// offsets are kept for those rows only (boundary rows of a mesh's points), the others
// read as empty. Row rows[s] is byRow[s]; list positions are those of the full list.
struct SparseCsrList
{
    std::vector<label> rows;
    CsrList byRow;
    // Slot of row r in rows, noLabel if r is not listed.
    label slot(label r) const
    {
        const auto it = std::lower_bound(rows.begin(), rows.end(), r);
        return it != rows.end() && *it == r ? static_cast<label>(it - rows.begin()) : noLabel;
    }
    std::span<const label> operator[](label r) const
    {
        const label s = slot(r);
        return s == noLabel ? std::span<const label>() : byRow[s];
    }
    // Positions [first, second) of row r in byRow.list.
    std::pair<label, label> range(label r) const
    {
        const label s = slot(r);
        return s == noLabel ? std::pair<label, label>(0, 0)
                            : std::pair<label, label>(byRow.offsets[s], byRow.offsets[s + 1]);
    }
};

// One row of PointNeighbours: a view of a stored row, or a row computed for the call.
class NeighbourRow
{
public:
    explicit NeighbourRow(std::span<const label> stored) : view_(stored) {}
    explicit NeighbourRow(std::vector<label>&& computed)
        : own_(std::move(computed)), view_(own_.data(), own_.size())
    {
    }
    NeighbourRow(const NeighbourRow&) = delete;
    NeighbourRow& operator=(const NeighbourRow&) = delete;
    const label* begin() const { return view_.data(); }
    const label* end() const { return view_.data() + view_.size(); }
    std::size_t size() const { return view_.size(); }
    bool empty() const { return view_.empty(); }
    label operator[](std::size_t i) const { return view_[i]; }

private:
    std::vector<label> own_;
    std::span<const label> view_;
};

// The points joined to each point by a face edge, ascending. Rows are stored only for the
// points within nearDepth edges of the boundary (the projection's displacement layers and
// feature capture walk there); any other row is worked out from the faces of the point's
// cells when asked for (the untangler's few bad cells). A full table was a tenth of the
// fitting's memory on a sphere in a large box.
struct PointNeighbours
{
    static constexpr int nearDepth = 3;
    SparseCsrList near;
    const PolyMesh* mesh = nullptr;
    const CsrList* pointCells = nullptr;
    const CsrList* cellFaces = nullptr;

    NeighbourRow operator[](label p) const
    {
        const label s = near.slot(p);
        if (s != noLabel) return NeighbourRow(near.byRow[s]);
        return NeighbourRow(compute(p));
    }
    // Row p from the faces (each once, from its owner, which holds p too).
    std::vector<label> compute(label p) const;
    // The same into row (its room kept for the next).
    void computeInto(label p, std::vector<label>& row) const;
};

struct MeshAddressing
{
    CsrList cellFaces;           // faces of each cell, ascending
    CsrList pointCells;          // cells around each point, ascending
    PointNeighbours pointPoints; // points joined to each point by a face edge, ascending
    // Boundary faces using each point, ascending; rows kept for boundary points only.
    SparseCsrList pointBoundaryFaces;
    // For boundary points: neighbours along boundary-face edges, ascending.
    SparseCsrList boundaryPointPoints;
    std::vector<char> isBoundaryPoint;
    std::vector<label> boundaryPoints; // ascending
    // Faces [nInternalFaces, boundaryEnd) are the boundary the fitting fits; faces after it
    // close a band cut out of a larger mesh (FittingBand): they and their points stay put.
    label boundaryEnd = 0;

    // boundaryEnd < 0: every boundary face of the mesh is fitted.
    explicit MeshAddressing(const PolyMesh& mesh, label boundaryEnd = -1);
    // Built again from mesh after an edit of its faces (ReflexNodes), same boundaryEnd.
    void rebuild(const PolyMesh& mesh);
    // The stored rows of pointPoints given up (every row is then worked out when asked
    // for, the same numbers): once the projection and the feature capture, which walk them,
    // are done, they were 43 MB of the saw's peak (the smoothing and the orthogonaliser).
    void releaseNearRows()
    {
        pointPoints.near = SparseCsrList{};
        nearAside_ = std::vector<label>();
        nearSetAside_ = false;
    }
    // The stored rows of pointPoints given up for a while (asked for meanwhile, a row is
    // worked out from the faces: the same numbers), the points they are stored for kept:
    // the projection's steps do not read them, and they were 43 MB of its peak on the saw.
    // restoreNearRows builds the same rows again from the faces (nothing when none were set
    // aside).
    void setNearRowsAside();
    void restoreNearRows();
    // Index of p in boundaryPoints, noLabel if p is not a boundary point.
    label boundarySlot(label p) const { return pointBoundaryFaces.slot(p); }
    // pointPoints refers to the members above.
    MeshAddressing(const MeshAddressing&) = delete;
    MeshAddressing& operator=(const MeshAddressing&) = delete;

private:
    void build(const PolyMesh& mesh, label fittedEnd);
    std::vector<label> nearAside_; // the rows' points while they are set aside
    bool nearSetAside_ = false;
};
} // namespace pm
