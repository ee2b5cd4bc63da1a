// TetTemplate: the conforming BCC tetrahedral mesh cut from the kept octree leaves
// (leaf centres and leaf corners as vertices; transition templates where leaf sizes
// change). Every tetrahedron is positively oriented: (b-a).cross(c-a).dot(d-a) > 0.
#pragma once

#include <array>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "mesh/PolyMesh.hpp"
#include "octree/OctreeLeaves.hpp"

namespace pm
{
struct TetTemplate
{
    std::vector<Point> points;
    std::vector<std::array<label, 4>> tets;

    label nPoints() const { return static_cast<label>(points.size()); }
    label nTets() const { return static_cast<label>(tets.size()); }
};

// The template of the kept leaves; the same result for any number of threads.
TetTemplate buildTetTemplate(const OctreeLeaves& leaves);

// As an OpenFOAM polyMesh: one cell per tetrahedron, triangular faces in
// upper-triangular order, the boundary triangles in one patch named patchName.
PolyMesh toPolyMesh(const TetTemplate& tets, const std::string& patchName = "templateBoundary");
} // namespace pm
