// VTK XML output of a PolyMesh for ParaView: cells as an unstructured grid (.vtu)
// of VTK_POLYHEDRON cells (faces/faceoffsets arrays) with named cell fields such as
// nonOrthogonality, and a subset of faces as polygonal data (.vtp) with face fields
// (checkMesh -writeVTK writes the cells and faces that fail a check this way).
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm
{
// A named field on cells or faces: nComponents values per item, either one tuple per
// mesh cell/face (indexed by cell/face id) or one per written item (in the order of
// the subset).
struct VtkField
{
    std::string name;
    std::vector<double> values;
    int nComponents = 1;
};

struct VtkWriteOptions
{
    // Inline base64 binary (compact, exact); false writes readable ascii.
    bool binary = true;
};

// Cells as polyhedra; `cells` empty means every cell. An integer cell field "cellID"
// (the mesh cell index) is always added. Written atomically (temporary + rename).
void writeVtkCells(const PolyMesh& mesh, const std::filesystem::path& file,
                   const std::vector<VtkField>& cellFields = {}, std::span<const label> cells = {},
                   const VtkWriteOptions& options = {});

// Faces as polygons (points renumbered to those used); adds "faceID" and "patchID"
// (-1 for internal faces). `faces` empty means every face.
void writeVtkFaces(const PolyMesh& mesh, const std::filesystem::path& file,
                   std::span<const label> faces, const std::vector<VtkField>& faceFields = {},
                   const VtkWriteOptions& options = {});
} // namespace pm
