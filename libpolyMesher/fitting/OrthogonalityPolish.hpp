// OrthogonalityPolish: lowers checkMesh's average non-orthogonality (the angle of the mean
// cosine over the internal faces) by moving chosen points one at a time, each towards a lower
// sum of 1 - cos over the faces of its cells, figured as checkMesh does (cell centres from the
// faces' pyramids). The fitting's Orthogonaliser moves a point onto the ideal planes of the
// faces holding it; this one also sees the faces a point changes only through its cells'
// centres (the face between a layer's innermost prism and the cell behind: none of its points
// may move far, but the cell's other points move its centre). A move is kept only if every
// face of the point's cells keeps positive pyramids and stays within the bounds (or no worse
// than it was, and not beyond the worst face it reads either, so the maxima do not rise).
// It reads and keeps the geometry of the listed points' cells and their face neighbours
// only: its memory follows the points, not the mesh.
// Points whose moves cannot touch each other's figures are tried at the same time, in groups
// fixed by the point order: the result does not depend on the thread count.
#pragma once

#include <functional>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
struct OrthogonalityPolishSettings
{
    int nSweeps = 4;
    // A point whose move lowered its cells' sum by less than this fraction, or that found no
    // move, is not tried again. Measured on elbow (4 sweeps, checkMesh's average, 1.0582e3 of
    // 1 - cos summed before): 0 -> 4.22 (595), 0.003 -> 4.36 (636), 0.01 -> 4.51 (678); the
    // polish's time 0.003 : 0 about 0.7 (single thread, loaded machine).
    double convergedFraction = 0.003;
    // A face may not go beyond these bounds, unless it was beyond them already and gets
    // no worse.
    double maxNonOrthogonality = 50.0;
    double maxSkewness = 3.0;
    // Only points with a cell that has a face above this angle (degrees) are tried (0: all):
    // the faces below it carry little of the sum, and trying a point is what the polish
    // costs.
    double minAngle = 0.0;
    // A move must leave every tet of its cells' decomposition (centre, face centre, face
    // edge) positive, as the fitting keeps them (a cell with one not positive then keeps its
    // points). Off for the layers: their prisms already have some, and checkMesh does not
    // count them.
    bool positiveTets = false;
};

struct OrthogonalityPolishStats
{
    label nPoints = 0;                      // that may move
    label nTried = 0;                       // of them, above minAngle
    label nMoves = 0;                       // moves kept, over all sweeps
    label nFaces = 0;                       // internal faces of the listed points' cells
    double sumBefore = 0.0, sumAfter = 0.0; // of 1 - cos over those faces
    double seconds = 0.0;
};

// Where a listed point may go: puts point p's trial position x where p may be (onto the
// surface, for a boundary point sliding on it), or returns false. Empty: anywhere.
using PlacePoint = std::function<bool(label p, Point& x)>;

// points: ascending, the points that may move. keepNormal: per listed point, a unit vector
// the move must stay normal to (a prism point keeps its depth in the stack), or zero.
OrthogonalityPolishStats polishOrthogonality(PolyMesh& mesh, const std::vector<label>& points,
                                             const std::vector<Vector>& keepNormal,
                                             const OrthogonalityPolishSettings& settings = {},
                                             const PlacePoint& place = {});

// Per point, its distance in mesh edges from the seed points (0 for a seed) up to nRings, -1
// farther; a blocked point that is not a seed is never reached, nor passed through.
std::vector<signed char> edgeRings(const PolyMesh& m, const std::vector<char>& seed,
                                   const std::vector<char>& blocked, int nRings);
} // namespace pm
