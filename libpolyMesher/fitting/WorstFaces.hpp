// WorstFaces: lowers the maximum non-orthogonality after the orthogonaliser, which works on
// the average. The internal faces above a threshold are collected; each free point of their
// cells (interior points, and boundary points on the surface away from feature edges, sliding
// on it within their patch) moves, one at a time, down the gradient of a soft maximum of the
// angles of the faces of its cells. A move is kept only when the worst angle over those faces
// falls, the sum of 1 - cos over them rises by no more than a budget, no face's skewness rises
// above the bound (or above its own figure, if that is higher) and no cell's decomposition tets
// fall below SafeMove's quality. Those moves raise the faces next to the worst: the points of the
// moved points' cells then move down the sum of 1 - cos (the average) without the worst face around
// them passing the threshold. With layers to come, the boundary edges (the prisms' side faces)
// count in the average and are held to a bound as well. Gauss-Seidel over the points in ascending
// order, the points that cannot touch each other's figures run at once: the moves of the serial
// sweep, whatever the thread count. The figures of a trial move are worked out for the point's
// cells only.
#pragma once

#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/NearestSurface.hpp"

namespace pm
{
struct WorstFacesOptions
{
    // Faces above this non-orthogonality (degrees) have the points of their cells moved.
    double threshold = 40.0;
    // Sweeps over those points; each point takes at most nSteps moves per sweep.
    int nSweeps = 4;
    int nSteps = 6;
    // A move of those sweeps may raise the sum of 1 - cos over the faces around the point by
    // at most this many times the worst face's gain in 1 - cos. Measured (cutCube, elbow,
    // asmo, NACA0012, propellerTip): without the budget, the average rose on elbow and
    // NACA0012 (7.32 -> 7.41, 1.8 -> 2.1); 0 and 1 left cutCube's and asmo's maximum higher
    // (45.6, 49.5 at 0) than 3 (40.2, 40.5), at about the same averages.
    double sumBudget = 3.0;
    // Then sweeps over the points of the moved points' cells that lower the average; a move
    // may raise the worst face around the point only while it stays below this (degrees)
    // and the threshold. One sweep, not two: the second was half of the step's time
    // (elbow 4.4 -> 1.9 s, socket 3.2 -> 1.2 s under load) for averages 0.03 to 0.1
    // degrees lower (elbow 7.39 against 7.29, socket 6.33 against 6.26, asmo 3.35 / 3.27).
    int nAverageSweeps = 1;
    double allowedWorstAngle = 25.0;
    // A move may not raise a face's skewness above this (nor above its own, if higher).
    double maxSkewness = 2.5;
    // Cells keep their decomposition-tet quality at least min(this, before).
    double minTetQuality = 0.02;
    // Width of the soft maximum (degrees): the faces within about this of the worst steer.
    double softness = 1.0;
    // First trial step, as a fraction of the local cell size.
    double initialStep = 0.1;
    bool slideBoundary = false; // boundary points on the surface slide along it
    // ... unless their boundary faces turn by more than this (degrees) around them: on or
    // by a feature edge, sliding would round it off.
    double featureAngle = 30.0;
    // With sliding boundary points and layers to come (as OrthogonaliserOptions): weight of a
    // boundary edge, as the side faces of the prisms that will stand on it, in the average,
    // and no move turns the worst edge around the point past max(its angle,
    // allowedEdgeAngle). 0: edges do not count. Measured on elbow, socket (layers' coverage
    // and average): without the edges, elbow lost 3.5 % of its coverage; 40 degrees gave
    // lower averages than 25 or 30, weight 0.5 lower than 0 (no edge term), 1 or 2.
    double boundaryEdgeWeight = 0.0;
    double allowedEdgeAngle = 40.0;
    // Every point on its own, in ascending order: the serial sweep, which the points run at
    // once must give bit for bit (for the tests).
    bool oneAtATime = false;
};

struct WorstFacesResult
{
    label nBadFacesBefore = 0; // internal faces above the threshold
    label nBadFacesAfter = 0;  // internal faces above the threshold after
    label nPoints = 0;         // free points of their cells
    label nMoved = 0;          // accepted moves
    label nAveragePoints = 0;  // points around the moved ones
    label nAverageMoved = 0;   // their accepted moves
    double worstBefore = 0.0;  // degrees, over the mesh
    double worstAfter = 0.0;
};

// fixed: per point, non-zero for points that must not move (may be empty). surface may be
// null (then boundary points stay).
WorstFacesResult lowerWorstFaces(PolyMesh& mesh, const MeshAddressing& addr,
                                 const std::vector<char>& fixed, const WorstFacesOptions& options,
                                 const NearestSurface* surface, FittingGeometry& geom);
} // namespace pm
