// VTK output of checkMesh's quality fields for ParaView: every cell (as a VTK
// polyhedron) with its volume, aspect ratio, openness, determinant, worst face
// non-orthogonality and skewness and the number of failed checks it is in; and the
// faces of the failing face sets as polygons with their own figures.
#pragma once

#include <filesystem>

#include "mesh/PolyMesh.hpp"
#include "quality/MeshQuality.hpp"

namespace pm
{
// Writes <vtuFile> (cells) and the same name with .vtp (failing faces). The results
// must come from checkMeshQuality with options.keepFields. Atomic per file.
void writeQualityVtk(const PolyMesh& mesh, const CheckMeshResults& results,
                     const std::filesystem::path& vtuFile);
} // namespace pm
