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

struct MeshAddressing
{
    CsrList cellFaces;   // faces of each cell, ascending
    CsrList pointCells;  // cells around each point, ascending
    CsrList pointPoints; // points joined to each point by a face edge, ascending
    // Boundary faces using each point, ascending; rows kept for boundary points only.
    SparseCsrList pointBoundaryFaces;
    // For boundary points: neighbours along boundary-face edges, ascending.
    SparseCsrList boundaryPointPoints;
    std::vector<char> isBoundaryPoint;
    std::vector<label> boundaryPoints; // ascending

    explicit MeshAddressing(const PolyMesh& mesh);
};
} // namespace pm
