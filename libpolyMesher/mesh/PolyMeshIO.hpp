// Reading and writing constant/polyMesh as OpenFOAM v1912 does: ascii or binary
// (faces as faceCompactList), optionally gzip-compressed (.gz), with the FoamFile
// header. Reading checks consistency (sizes, index ranges, truncation) and fails with
// a FatalError naming the file and the first bad entry. Writing is atomic: a
// temporary directory beside the target is filled, then renamed over it.
#pragma once

#include <filesystem>

#include "mesh/PolyMesh.hpp"

namespace pm
{
struct PolyMeshWriteOptions
{
    bool binary = true;
    bool compress = false;
    int precision = 12; // ascii significant digits
};

// dir is the polyMesh directory itself (e.g. case/constant/polyMesh).
PolyMesh readPolyMesh(const std::filesystem::path& polyMeshDir);
void writePolyMesh(const PolyMesh& mesh, const std::filesystem::path& polyMeshDir,
                   const PolyMeshWriteOptions& options = {});

// Throws a FatalError naming the first inconsistency (face vertex out of range, owner
// or neighbour out of range, patches not contiguous or not covering the boundary...).
void checkPolyMeshConsistency(const PolyMesh& mesh, const std::string& what);
} // namespace pm
