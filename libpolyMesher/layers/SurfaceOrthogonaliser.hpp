// SurfaceOrthogonaliser: before the layers, slides boundary points within the surface so
// that each boundary edge is more nearly orthogonal to the line between the centres of its
// two faces. Every layer repeats that 2D non-orthogonality on its side face across the
// edge, and along feature edges (two layered patches meeting) the faces of the two sides are
// staggered: their centres apart along the edge. A point moves in its tangent plane where
// its faces are flat (within a few degrees), along its feature line (on the chords to its
// two neighbours on the line) where exactly one line passes it, and not at all elsewhere
// (corners, points of unlayered faces). Moves are short (0.4 of the local edge length at
// most, less where the surface curves: see surfaceTolerance). The cells around the moved
// points are checked as checkMesh would (pyramids, non-orthogonality, skewness): a face
// that comes out worse than before and beyond the bounds has its moved points put back.
#pragma once

#include <vector>

#include "core/Types.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
struct SurfaceOrthogonaliserSettings
{
    int nSweeps = 12;
    // Largest distance a point may move from where it was, as a fraction of the mean length
    // of its boundary edges.
    double maxMoveFraction = 0.4;
    // How far from the surface a move may take a point, by the curvature that its
    // neighbours show, as a fraction of the mean length of its edges (the fitting's
    // fidelity bar is 0.05).
    double surfaceTolerance = 0.005;
    // A face of the cells around a moved point may get worse only up to these bounds.
    double maxNonOrthogonality = 40.0;
    double maxSkewness = 2.5;
};

struct SurfaceOrthogonaliserStats
{
    label nMovable = 0;
    label nMoved = 0;  // points that kept a move
    label nUndone = 0; // points put back by the 3D checks
    // Checkmesh-style average (angle of the mean cosine) of the 2D non-orthogonality of the
    // boundary edges between two layered faces, before and after.
    double averageBefore = 0.0;
    double averageAfter = 0.0;
};

// Slides the boundary points whose boundary faces are all layered (layered: one flag per
// boundary face), in place. Deterministic: one serial sweep order, whatever the threads.
SurfaceOrthogonaliserStats orthogonaliseLayerSurface(PolyMesh& mesh,
                                                     const std::vector<char>& layered,
                                                     const SurfaceOrthogonaliserSettings& s = {});
} // namespace pm
