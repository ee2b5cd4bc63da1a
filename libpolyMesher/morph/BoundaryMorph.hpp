// BoundaryMorph: prepares the boundary of a polyhedral (dual) mesh for fitting. The
// boundary faces of each cell are merged into one face (the outer loop of their union),
// then edges are merged: a point left with only two edges (it lies on a chain shared by
// the same faces) is removed from every face that uses it, so that each boundary face
// shares a single edge with each internal face of its cell and the mesh stays conforming
// and every cell closed. Afterwards a boundary cell has one boundary face, except where
// merging was refused or undone (counted):
//  - the cell's boundary faces do not form a disc (their union is an annulus or has a
//    pinch), or the merged face would border fewer than 3 other faces of the cell;
//  - the cell has no internal face at all;
//  - the merged face is too warped (a fan triangle tilted more than maxWarpAngle from
//    the face normal; the default 95 accepts the faces that wrap around a right-angled
//    stair edge of the template, which boundary fitting flattens) or a tet of the cell's
//    decomposition (face centre, edge, cell centre) would be inverted: such cells are split back to
//    their original faces and the morph is redone around them.
// Patches: by default a merged face takes the patch holding most of its area (ties:
// the lower patch index). With splitByPatch a cell keeps one merged face per patch it
// touches (faces of different patches are never merged), so patch borders survive.
// Works on any PolyMesh; the output does not depend on the number of threads.
#pragma once

#include <vector>

#include "core/Types.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
struct BoundaryMorphOptions
{
    double maxWarpAngle = 95.0; // degrees, see above
    bool splitByPatch = false;
    bool mergeEdges = true;
    int maxPasses = 8; // split-back rounds before giving up on still-bad cells
};

struct BoundaryMorphStats
{
    label nBoundaryCells = 0;
    // facesPerCell[n] = boundary cells with n boundary faces, before and after.
    std::vector<label> facesPerCellBefore, facesPerCellAfter;
    label nMergedFaces = 0;      // merged faces made (each from 2 or more faces)
    label nMergedCells = 0;      // cells with at least one merged face
    label nNotDisc = 0;          // groups of faces left unmerged: not a disc
    label nTooFewNeighbours = 0; // groups left unmerged: would border < 3 faces
    label nAllBoundaryCells = 0; // cells with no internal face, left unmerged
    // Cells whose boundary faces are in several pieces (no shared edges between them,
    // e.g. at a concave stair of the template): each piece is merged on its own.
    label nDisconnectedCells = 0;
    label nSplitBack = 0;             // cells split back (warped or inverted after merging)
    label nStillBad = 0;              // cells still warped/inverted after maxPasses (left merged)
    std::vector<label> stillBadCells; // those cells
    label nRemovedPoints = 0;         // points gone: inside merged faces and merged edges
    label nEdgePoints = 0;            // of which: two-edge points removed by edge merging
    // (merged face, other face) pairs sharing more than one edge: where the other
    // face alternates between boundary and inside around its edge (template corners),
    // or where removing the point would leave a face with fewer than 3 points.
    label nMultiEdgeContacts = 0;
    double maxWarpAngle = 0; // worst warp of the merged faces kept (degrees)
    int passes = 0;
    double seconds = 0.0;
};

PolyMesh morphBoundary(const PolyMesh& mesh, const BoundaryMorphOptions& options = {},
                       BoundaryMorphStats* stats = nullptr);

// The warp of face f: the largest angle (degrees) between a triangle of its fan from
// the face centre (OpenFOAM's decomposition) and the face's area vector.
double faceWarpAngle(const PolyMesh& mesh, label f);
} // namespace pm
