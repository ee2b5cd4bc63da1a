// ConcaveCornerPeel: the test that decides which template vertices next to the
// template's boundary lie in the solid's side of a concave feature edge (see
// morph/OutsidePeel). The template keeps every leaf the surface cuts, so at a concave
// edge its cells fill the corner of the solid and the fitted boundary stays about a cell
// short of the edge, where pulling it in folds those cells. A vertex is judged beyond the
// surface when it lies beyond the nearest triangle by more than a margin and also beyond
// a nearby triangle whose plane turns by more than the corner angle. Beyond a flat face,
// or next to a convex edge, the vertex keeps its cell: those are the cells the convex
// feature capture works with. Where parts of an assembly overlap, a vertex beyond one part's
// wall but inside another part that encloses fluid keeps its cell (surface/SurfaceParts):
// that wall is buried in the union.
#pragma once

#include "morph/OutsidePeel.hpp"
#include "surface/SurfaceSearch.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
struct ConcaveCornerPeelOptions
{
    double margin = 0.3;       // beyond each plane by more than this, times the edge size
    double cornerAngle = 30.0; // degrees between the two planes of a corner
    double reach = 3.0;        // the second plane within this many edge sizes
};

// The test for peelOutsideVertices. surface and search must outlive it; thread-safe.
BeyondSurface concaveCornerTest(const TriSurface& surface, const SurfaceSearch& search,
                                const ConcaveCornerPeelOptions& options = {});
} // namespace pm
