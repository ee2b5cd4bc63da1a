// MeshEdit: topology edits of a PolyMesh that keep every cell a closed polyhedron:
// merging the two points of an edge (the faces that held both lose a corner, the others
// take the kept point in place of the removed one), splitting a boundary face in two
// along a chord (its cell gets a second boundary face), and dropping the points no face
// uses any more. Each merge returns what it changed, so it can be undone.
#pragma once

#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm
{
// A face's vertex list before an edit.
struct FaceEdit
{
    label face = noLabel;
    std::vector<label> vertices;
};

// The two points next to p in face f (before it, after it), noLabel if f does not hold p.
std::pair<label, label> faceNeighbours(std::span<const label> f, label p);

// Merges point `removed` into point `kept` (the two ends of an edge of the mesh), given
// candidateFaces: a superset of the faces that hold either point (any order, repeats
// allowed). Refused (nullopt, mesh untouched) where the merge would not leave a valid
// polyhedral mesh: a face holding both points but not as an edge, a face left with fewer
// than three corners, the two points joined to a common third point (two edges would
// become one, shared by too many faces), or a cell holding both points away from their
// edge (it would be pinched). Otherwise the faces before the merge; `removed` is then
// used by no face (removeUnusedPoints drops it).
std::optional<std::vector<FaceEdit>>
mergeEdgePoints(PolyMesh& mesh, std::span<const label> candidateFaces, label kept, label removed);

// A boundary face cut along the chord between two of its corners that are not next to
// each other: the face keeps its corners from a round to b, a new face takes those from b
// round to a (both keep the face's orientation and owner).
struct FaceSplit
{
    label face = noLabel, a = noLabel, b = noLabel;
};

// Splits the boundary faces listed (each at most once), in one pass: each new face goes
// right after the face it was cut from, in its patch, and the faces after it move on (the
// patches' starts and the face zones follow). Returns the new index of every old face.
// A split that is not a boundary face's chord is a programming error (fatal).
std::vector<label> splitBoundaryFaces(PolyMesh& mesh, std::vector<FaceSplit> splits);

// Sets the faces listed to the vertex lists given, in one pass over the face arrays.
void replaceFaces(PolyMesh& mesh, const std::vector<FaceEdit>& faces);

// The points removeUnusedPoints dropped: enough to put them back.
struct PointRemoval
{
    std::vector<label> newIndex; // per old point, noLabel if dropped; empty: none dropped
    std::vector<label> removed;  // old indices, ascending
    std::vector<Point> removedPositions;
    bool empty() const { return removed.empty(); }
};

// Drops the points no face uses, keeping the others in their order (and the point zones
// on the kept points).
PointRemoval removeUnusedPoints(PolyMesh& mesh);

// The inverse: the old numbering back, the dropped points where they were (point zones
// are not given their dropped points back).
void reinsertPoints(PolyMesh& mesh, const PointRemoval& removal);
} // namespace pm
