// Small meshes built in code: a block of hexahedra in OpenFOAM's layout (internal
// faces in upper-triangular order, one patch per box side). For tests and examples
// whose answers are known on paper.
#pragma once

#include "geometry/Vector.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
// nx*ny*nz hexahedra filling box; cell (i,j,k) = i + nx*(j + ny*k); patches xMin,
// xMax, yMin, yMax, zMin, zMax (type patch), in that order.
PolyMesh makeBoxMesh(label nx, label ny, label nz,
                     const BoundBox& box = BoundBox(Point(0, 0, 0), Point(1, 1, 1)));
} // namespace pm
