// QualityGuard: the last word of the fitting on mesh quality. Every face whose
// skewness, non-orthogonality or face pyramids (OpenFOAM's checkMesh definitions) are
// worse than the bound and than in the reference mesh (the template before fitting),
// or one of whose cells got an inverted decomposition tet, has the points of its two cells blended
// back towards their reference positions, step by step, until it passes. Boundary points blended
// back give up the surface constraint; they are counted and the log says where. Deterministic: the
// result does not depend on the thread count. Only the faces of cells with a point away from
// its reference position are examined (the others are their reference shape).
#pragma once

#include <string>
#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/MeshAddressing.hpp"

namespace pm
{
struct QualityGuardOptions
{
    double maxNonOrtho = 65.0; // degrees
    double maxSkewness = 3.0;
    int maxRounds = 200;
};

struct QualityGuardResult
{
    label nBadFacesBefore = 0;
    label nBadFacesAfter = 0; // still above the bound (also bad in the reference)
    label nBlendedPoints = 0; // points moved back, all or part of the way
    label nReleasedBoundaryPoints = 0;
    int nRounds = 0;
    std::vector<std::string> releaseLog; // a summary and the first few points
};

// Skewness of face f (OpenFOAM v1912 definition) given the cell centres.
double faceSkewness(const PolyMesh& mesh, const std::vector<Point>& points,
                    const std::vector<Point>& cellCentres, label f);

// reference: a position for every point in which the mesh was acceptable.
QualityGuardResult guardQuality(PolyMesh& mesh, const MeshAddressing& addr,
                                const std::vector<Point>& reference,
                                const QualityGuardOptions& options = {});
// The same with a geometry up to date with mesh.points, kept up to date.
QualityGuardResult guardQuality(PolyMesh& mesh, const MeshAddressing& addr,
                                const std::vector<Point>& reference,
                                const QualityGuardOptions& options, FittingGeometry& geom);
// The same with the reference given as the points that moved since journal was opened and
// their positions then (every other point is at its reference position); the same result
// as with a full copy of the points then. The journal's start positions are swapped into
// mesh.points for a while (no copy of them is made) and are as before on return.
QualityGuardResult guardQuality(PolyMesh& mesh, const MeshAddressing& addr, PointJournal& reference,
                                const QualityGuardOptions& options, FittingGeometry& geom);
} // namespace pm
