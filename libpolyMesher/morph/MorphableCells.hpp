// MorphableCells: chooses which internal vertices of a tetrahedral template become cells
// of its polyhedral dual, so that boundary morphing can give every boundary cell exactly
// one boundary face. A dual cell's boundary faces are the edges from its vertex v to
// vertices without a cell (set B); on the link of v (the triangulated sphere of the
// faces opposite v) they merge into one disc-shaped face when
//  - the B vertices of the link are connected, and so are the others (C, non-empty);
//  - at least 3 C vertices border B (the merged face has 3 or more neighbours).
// Where B is in several pieces and one C vertex of the link touches two or more of them
// (the corner cell of a convex template edge, seen from the cell diagonally inside it),
// that C vertex is peeled: the pieces join through it and the edge is chamfered by one
// cell. Otherwise the failing cell itself is peeled. Peels change the neighbours' links,
// so the test repeats in rounds until every cell passes; parts one or two cells thick,
// where no one-face-per-cell boundary exists, are peeled away.
// Rounds are Jacobi-style (all decisions from the previous round's flags), so the
// result does not depend on the number of threads.
// Peels cascade and can leave pits: a vertex peeled early whose neighbours, after the
// cascade, mostly have cells. Such a pit puts the boundary a cell or more inside the
// surface, further than the fitting can stretch the cells. So a pit vertex (more than
// half of its neighbours with cells) gets its cell back when it and all its cell
// neighbours then pass the test; in point order, one vertex at a time, so the result is
// still independent of the threads.
#pragma once

#include <vector>

#include "core/Types.hpp"
#include "dual/PolyDual.hpp"

namespace pm
{
struct MorphableCellsStats
{
    label nInternal = 0;      // internal vertices of the tet mesh
    label nPeeled = 0;        // of which now without a cell (including given ones)
    label nSeveralPieces = 0; // peels: B or C not connected on the link
    label nTooFew = 0;        // peels: fewer than 3 neighbours, or no internal face
    label nRefilled = 0;      // pit vertices given their cell back after the peels
    int rounds = 0;
};

// cellVertex: one flag per tet point, 1 = the vertex may have a cell (boundary points are
// never cells whatever their flag); flags are cleared where a cell must be peeled. An
// empty vector is taken as all 1. refillPits: give pit vertices their cell back (never
// those whose flag was 0 on entry).
void peelUnmorphableCells(const TetMesh& tm, std::vector<char>& cellVertex,
                          MorphableCellsStats* stats = nullptr, bool refillPits = true);
} // namespace pm
