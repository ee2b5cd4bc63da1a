// TetTemplate: the conforming BCC tetrahedral mesh cut from the kept octree leaves
// (leaf centres and leaf corners as vertices; transition templates where leaf sizes
// change). Every tetrahedron is positively oriented: (b-a).cross(c-a).dot(d-a) > 0.
//
// The scheme. Each kept leaf A (centre cA) is the union of six pyramids, apex cA, base
// one face F of A. The boundary of F is a polyline: its 4 corners plus the midpoint of
// each edge of F that is a corner of some kept leaf (a leaf one level finer touching
// that edge; 2:1 vertex balance allows nothing finer). The lateral triangles
// (cA, a, b) of every pyramid use that polyline, so neighbouring pyramids of A agree.
// What happens on F depends on what lies across it:
//  - a kept leaf B of the same size: the two pyramids form an octahedron, cut along
//    cA-cB into one tetrahedron (cA, cB, a, b) per polyline segment: the BCC lattice
//    (4 tetrahedra per face in a uniform region; 12 per leaf).
//  - kept leaves one level finer, or no kept leaf at all (the boundary of the kept
//    region, or finer leaves only partly kept): a fan from the face centre fc,
//    one tetrahedron (cA, fc, a, b) per segment. Each of the 4 finer leaves sees, in
//    its quarter of F, the two fan triangles (fc, m, q), (fc, q, m') that meet at the
//    corner q of F.
//  - a kept leaf one level coarser: F is a quarter of the coarse face; F is split along
//    its diagonal from the coarse face centre to the opposite corner, matching the
//    coarse side's fan: two tetrahedra. F's edges carry no midpoints (2:1 balance).
// Every vertex is a leaf centre, a fan face centre or a corner of a kept leaf, and no
// vertex lies inside another leaf's face or edge except those the polylines hold, so the
// mesh is conforming: each interior triangle in exactly two tetrahedra, the boundary
// triangles tile the boundary of the union of the kept leaves. Each local case has a
// fixed shape (16 edge-midpoint patterns per octahedron or fan, 4 diagonals per fine
// face), all with positive volume; tests enumerate them.
//
// Points are de-duplicated by integer keys (Morton code of coordinates in units of half
// the finest leaf size), numbered in Morton order. Tetrahedra come leaf by leaf in leaf
// order, each leaf's in a fixed local order; the same for any number of threads.
#pragma once

#include <array>
#include <iosfwd>
#include <string>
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
    // The leaf whose pyramids each tetrahedron lies in (for an octahedron across a face,
    // the leaf on the lower side); indices into OctreeLeaves::leaves.
    std::vector<label> tetLeaf;

    // The triangles of the template's boundary, oriented outwards (normal out of the
    // kept region), each once; in leaf order.
    std::vector<std::array<label, 3>> boundaryTriangles;

    // How many tetrahedra came from each kind of template.
    label nBccTets = 0;        // octahedra between two leaves of the same size
    label nTransitionTets = 0; // fans and diagonal splits on faces where the size changes
    label nBoundaryTets = 0;   // fans on faces with no kept leaf across

    label nPoints() const { return static_cast<label>(points.size()); }
    label nTets() const { return static_cast<label>(tets.size()); }
    label nBoundaryTriangles() const { return static_cast<label>(boundaryTriangles.size()); }
};

// The template of the kept leaves; the same result for any number of threads.
// Leaves need not be sorted. Throws a FatalError naming the leaves if they overlap, lie
// outside the root box, are deeper than maxTemplateLevel, or if two touching kept leaves
// differ by more than one level (checked completely: 26 neighbours per leaf).
TetTemplate buildTetTemplate(const OctreeLeaves& leaves);

// Deepest octree level the template supports (point keys are 3 x 21 bits).
inline constexpr int maxTemplateLevel = 20;

// As an OpenFOAM polyMesh: one cell per tetrahedron, triangular faces in
// upper-triangular order, the boundary triangles in one patch named patchName.
// Throws a FatalError if a triangle is shared by more than two tetrahedra.
PolyMesh toPolyMesh(const TetTemplate& tets, const std::string& patchName = "templateBoundary");

// Quality figures of a template, for the octreeMesh log.
struct TetTemplateQuality
{
    label nPoints = 0;
    label nTets = 0;
    double minDihedral = 0; // degrees
    double maxDihedral = 0; // degrees
    double minVolume = 0;
    double maxVolume = 0;
    double totalVolume = 0;
    label nNonPositive = 0; // tetrahedra with volume <= 0 (must be 0)
    // Tetrahedra by their smallest dihedral angle, 10-degree bins [0,10), [10,20), ...
    std::array<label, 9> minDihedralHistogram{};
};

TetTemplateQuality tetTemplateQuality(const TetTemplate& tets);

// OpenFOAM-like lines with the counts, angles and histogram.
void printTetTemplateQuality(const TetTemplate& tets, const TetTemplateQuality& quality,
                             std::ostream& os);
} // namespace pm
