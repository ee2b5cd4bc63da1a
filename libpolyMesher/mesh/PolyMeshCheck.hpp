// The consistency rules of a PolyMesh, shared by the reader (which names the file an
// inconsistency is in), the writer (which refuses to write what it could not read
// back) and checkPolyMeshConsistency (the strict form, for stage outputs).
#pragma once

#include <optional>
#include <string>

#include "mesh/PolyMesh.hpp"

namespace pm::polyMeshIO
{
struct MeshIssue
{
    std::string file; // points, faces, owner, neighbour, boundary, cellZones, ...
    std::string message;
};

// The first inconsistency, or nothing. The basic rules are what a reader needs to be
// safe (sizes agree, every index in range, faces with >= 3 vertices, patches inside
// the face range); strict adds OpenFOAM's layout rules (owner < neighbour, patches
// contiguous and covering exactly the boundary faces).
std::optional<MeshIssue> findInconsistency(const PolyMesh& mesh, bool strict);
} // namespace pm::polyMeshIO
