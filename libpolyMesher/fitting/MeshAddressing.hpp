// MeshAddressing: the derived connectivity the boundary fitting walks (cells of a
// point, edge neighbours of a point, boundary faces and boundary neighbours of a
// point), built once from a PolyMesh in flat CSR arrays. It depends on topology only,
// so it stays valid while points move.
#pragma once

#include <span>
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

struct MeshAddressing
{
    CsrList cellFaces;           // faces of each cell, ascending
    CsrList pointCells;          // cells around each point, ascending
    CsrList pointPoints;         // points joined to each point by a face edge, ascending
    CsrList pointBoundaryFaces;  // boundary faces using each point, ascending
    CsrList boundaryPointPoints; // for boundary points: neighbours along boundary-face edges
    std::vector<char> isBoundaryPoint;
    std::vector<label> boundaryPoints; // ascending

    explicit MeshAddressing(const PolyMesh& mesh);
};
} // namespace pm
