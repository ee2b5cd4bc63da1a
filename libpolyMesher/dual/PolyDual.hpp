// PolyDual: the polyhedral dual of a tetrahedral mesh. One cell per internal vertex
// (a vertex on no boundary face), one dual point per tetrahedron (its centroid), one
// face per tet edge that has at least one internal end, its vertices ordered by walking
// the ring of tetrahedra around the edge. Edges joining two internal vertices give the
// internal faces (upper-triangular order, owner = lower cell); edges joining an internal
// and a boundary vertex give the boundary faces, pointing away from the internal vertex.
// Flat arrays throughout: edges come from a counting sort by lower vertex, so each
// edge's ring of tetrahedra is a contiguous slice. The result does not depend on the
// number of threads.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
// A tetrahedral mesh as the dual needs it: positively oriented tetrahedra and the
// boundary triangles with the patch each lies in.
struct TetMesh
{
    std::vector<Point> points;
    std::vector<std::array<label, 4>> tets; // (b-a).cross(c-a).dot(d-a) > 0
    std::vector<std::array<label, 3>> boundaryTriangles;
    std::vector<label> boundaryPatch; // one per boundary triangle, into patches
    std::vector<Patch> patches;       // names and types only; start/size are not used

    label nPoints() const { return static_cast<label>(points.size()); }
    label nTets() const { return static_cast<label>(tets.size()); }
};

// The tetrahedra of a polyMesh whose every cell is a tetrahedron (4 triangular faces
// on 4 points). Orientation comes from the face order (OpenFOAM: owner's faces point
// out), so the tets are positive exactly when the mesh is valid. Any other cell is a
// FatalError naming the cell and what it found; inverted tets are counted in nInverted.
TetMesh tetMeshFromPolyMesh(const PolyMesh& mesh, label* nInverted = nullptr);

// A TetMesh from bare tetrahedra (e.g. the tet template): the boundary triangles are
// the faces used by one tet only, all in one patch. Tets are reoriented where negative.
TetMesh tetMeshFromTets(std::vector<Point> points, std::vector<std::array<label, 4>> tets,
                        const std::string& patchName = "templateBoundary");

struct PolyDualOptions
{
    // Patch of a boundary dual face from its centre (the average of its points; e.g. the nearest
    // surface triangle's patch, via SurfaceSearch). Must be thread-safe. If empty, each face takes
    // the patch of the tet mesh's boundary triangle at its boundary vertex that is nearest to the
    // face centre.
    std::function<label(const Point& faceCentre)> patchOfFace;
    // The patches patchOfFace answers into (required with patchOfFace).
    std::vector<Patch> patches;
    // Keep patches that receive no face (OpenFOAM allows 0-size patches).
    bool keepEmptyPatches = true;
    // Which internal vertices become cells (one flag per tet mesh point); empty = all.
    // An internal vertex without a cell is "peeled": the edges from cells to it give
    // boundary faces (closed rings around the edge), so the domain shrinks there by one
    // dual cell. Boundary morphing uses this to drop cells whose boundary cannot be merged.
    std::vector<char> cellVertex;
};

struct PolyDualStats
{
    label nTets = 0;
    label nTetPoints = 0;
    label nInternalVertices = 0; // = cells
    label nBoundaryVertices = 0;
    label nPeeledVertices = 0; // internal vertices without a cell (cellVertex)
    label nEdges = 0;          // edges with at least one internal end
    label nInternalFaces = 0;
    label nBoundaryFaces = 0;
    label nDualPoints = 0;
    label nDroppedTets = 0; // tets with only boundary vertices: no dual point
    double seconds = 0.0;
};

PolyMesh polyDual(const TetMesh& tets, const PolyDualOptions& options = {},
                  PolyDualStats* stats = nullptr);

// Vertices-per-face histogram: counts[n] = faces with n vertices (n < counts.size()).
std::vector<label> faceSizeHistogram(const PolyMesh& mesh);
// Boundary faces per cell histogram over the cells with at least one boundary face.
std::vector<label> boundaryFacesPerCellHistogram(const PolyMesh& mesh);

// The tet mesh point of each cell of polyDual(tm, options): the cell vertices in point
// order (the internal vertices allowed by options.cellVertex).
std::vector<label> dualCellVertices(const TetMesh& tm, const std::vector<char>& cellVertex = {});

// Per point: 1 where the point can have no dual cell: it lies on a boundary triangle of
// the tet mesh, or no tet uses it.
std::vector<char> pointsWithoutCell(const TetMesh& tm);
} // namespace pm
