// SymmetryPlanes: OpenFOAM refuses to read a mesh whose symmetryPlane patch is not
// exactly planar (every face normal within round-off of the patch's average normal).
// Where a fitted boundary is not (faces across a feature edge, points the fitting could
// not put on the plane), the patch becomes type symmetry, which OpenFOAM accepts on any
// shape, and the caller warns.
#pragma once

#include <string>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm
{
struct NonPlanarPatch
{
    std::string name;
    label worstFace = -1;   // mesh face index
    double deviation = 0.0; // |average normal - face normal|, as OpenFOAM reports it
};

// Changes every non-planar symmetryPlane patch to symmetry; returns what it changed.
std::vector<NonPlanarPatch> demoteNonPlanarSymmetryPlanes(PolyMesh& mesh);

// The same, with a warning naming each patch, its worst face and the deviation.
void demoteNonPlanarSymmetryPlanesWithWarning(PolyMesh& mesh);
} // namespace pm
