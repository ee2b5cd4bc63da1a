// TemplateMorph: the polyhedral dual of a tet template with its boundary morphed so that
// every boundary cell has exactly one boundary face. Cells whose boundary cannot merge
// into one face (see MorphableCells) are peeled before the dual is made; cells whose
// merged face comes out too warped or with an inverted decomposition tet (wrapped around
// a thin convex part) are peeled too and the dual and morph are redone, a few rounds at
// most. If cells are still bad after the last round, BoundaryMorph's split-back keeps
// them valid (with several boundary faces) and the count says how many.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "dual/PolyDual.hpp"
#include "morph/BoundaryMorph.hpp"
#include "morph/MorphableCells.hpp"

namespace pm
{
struct TemplateMorphOptions
{
    BoundaryMorphOptions morph;
    bool peel = true;       // false: plain morphBoundary on the full dual (split-back only)
    bool refillPits = true; // see MorphableCells.hpp
    int maxRounds = 4;
};

struct TemplateMorphStats
{
    PolyDualStats dual;        // of the last round
    BoundaryMorphStats morph;  // of the last round
    MorphableCellsStats links; // topological peels (all rounds)
    label nPeeledWarped = 0;   // cells peeled because their merged face was bad
    label nMultiFaceCells = 0; // boundary cells left with more than one boundary face
    int rounds = 0;
    double seconds = 0.0;
};

PolyMesh dualAndMorph(const TetMesh& tm, const PolyDualOptions& dualOptions,
                      const TemplateMorphOptions& options = {},
                      TemplateMorphStats* stats = nullptr);

// The OpenFOAM-like log lines of a dual-and-morph run: peels, merges, boundary faces per
// cell, warp.
void printTemplateMorphStats(const TemplateMorphStats& stats, std::ostream& os);

// "        n : count" lines of a histogram, skipping empty bins.
std::string histogramText(const std::vector<label>& counts);
} // namespace pm
