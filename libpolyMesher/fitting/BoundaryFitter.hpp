// BoundaryFitter: the whole boundary-fitting stage on a morphed polyhedral template:
// stair smoothing and projection onto the surface, feature capture, untangling,
// quality smoothing, patch assignment and renameBoundary. Each step logs its counts,
// quality figures (non-orthogonality, skewness, inverted decomposition tets), time and
// peak memory. Deterministic: the output does not depend on the thread count.
#pragma once

#include <optional>

#include "fitting/CellGeometry.hpp"
#include "fitting/FeatureCapture.hpp"
#include "fitting/NearestSurface.hpp"
#include "fitting/Orthogonaliser.hpp"
#include "fitting/OrthogonalityPolish.hpp"
#include "fitting/Projection.hpp"
#include "fitting/QualityGuard.hpp"
#include "fitting/Reprojection.hpp"
#include "fitting/Smoother.hpp"
#include "fitting/Untangler.hpp"
#include "fitting/WorstFaces.hpp"

namespace pm
{
class Dictionary;

// The last smoothing: boundary points too, and no face may get worse.
inline SmootherOptions finalSmoothing()
{
    SmootherOptions s;
    s.nIterations = 10;
    s.relax = 0.5;
    s.smoothBoundary = true;
    s.qualityGuardAngle = 0.0;
    return s;
}

// The fitting's polish: points with a face above 10 degrees around them, a point done when
// a move gains less than 1 % of its sum, the decomposition tets kept positive. Elbow without
// layers at 3x (single thread, loaded machine): average 3.62 -> 2.65, 10 % more time
// (minAngle 15: 2.70, 5 %; 10 with convergedFraction 0.003: 2.56, 20 %).
inline OrthogonalityPolishSettings fittingPolishSettings()
{
    OrthogonalityPolishSettings s;
    s.minAngle = 10.0;
    s.convergedFraction = 0.01;
    s.positiveTets = true;
    return s;
}

struct BoundaryFitterOptions
{
    ProjectionOptions projection;
    bool captureFeatures = true;
    FeatureCaptureOptions features;
    UntanglerOptions untangling;
    SmootherOptions smoothing = finalSmoothing(); // no face may get worse
    int nOptimisationCycles = 1;                  // smoothing + untangling rounds at the end
    // Non-orthogonality lowered after the cycles (boundary points slide on the surface).
    bool orthogonalise = true;
    OrthogonaliserOptions orthogonaliser;
    // Then the faces still above a threshold have the points of their cells moved to lower
    // the worst angle (boundary points slide on the surface).
    bool lowerWorstFaces = true;
    WorstFacesOptions worstFaces;
    // Then the boundary points still off the surface are put on it (Reprojection), with the
    // worst-face step's options for the cells around them.
    bool reproject = true;
    ReprojectionOptions reprojection;
    bool assignPatches = true;
    bool guardQuality = true; // last: faces above the bound move back towards the template
    QualityGuardOptions guard;
    // Then, on the whole mesh, the points within polishRings edges of the boundary (and the
    // boundary points, with polishBoundary) move down the gradient of the sum of 1 - cos that
    // checkMesh averages (OrthogonalityPolish, within the guard's bounds and the mesh's worst). The
    // fitted mesh's internal faces at the boundary cells carry most of that sum (elbow: 70 %),
    // which the orthogonaliser's ideal planes leave. Off when layers follow: they polish
    // the mesh they make.
    bool polish = true;
    int polishRings = 3;
    // The boundary points it may move too, sliding on the surface (not those the fitting
    // holds: captured features; nor those off the surface).
    bool polishBoundary = true;
    OrthogonalityPolishSettings polishSettings = fittingPolishSettings();
    // Where the caller wants the positions before fitting of the points fitting moves (a
    // journal of as many points as the mesh, empty on entry; every move is recorded in it,
    // and it is the last quality guard's reference); else fitBoundary keeps its own.
    PointJournal* templateJournal = nullptr;
    // Only points within this many face edges of the boundary move (0: any point may), and
    // the fitting works on the band of cells around them (FittingBand), when the template
    // beyond it is orthogonal (else the orthogonaliser would work there: whole mesh). The
    // fitting's moves die out within about 20 edges (a sphere in a large box: none beyond
    // 20 of its 41+).
    int bandDepth = 20;
};

struct BoundaryFitterResult
{
    ProjectionResult distance; // after fitting
    MeshStats stats; // of the cells the fitting worked on (the band, if one), before the polish
    OrthogonalityPolishStats polish;
    std::vector<label> heldPoints; // boundary points the fitting held (captured features)
    label nBandCells = 0;          // cells the fitting worked on
    FeatureCaptureResult features;
    label nReleasedBoundaryPoints = 0; // by the untangler and the quality guard
    QualityGuardResult guard;
    // Topology edits: the edge merges at reflex nodes (in the full mesh's point numbering
    // before the merged points were dropped; features.merges holds them in the fitted
    // mesh's), and the points dropped after them. The template journal stays in the old
    // numbering: reinsertPoints, then undoEdgeMerges, give the template's topology back.
    std::vector<EdgeMerge> merges;
    PointRemoval removedPoints;
};

// Fits mesh to the surface. renameDict: the meshDict's renameBoundary (may be null).
BoundaryFitterResult fitBoundary(PolyMesh& mesh, const NearestSurface& surface,
                                 const BoundaryFitterOptions& options,
                                 const Dictionary* renameDict = nullptr);

// Reads the fitting settings a meshDict may hold (meshQualitySettings, etc.) into
// options; keywords polyMesher does not implement are left to the caller to report.
void logMeshStats(const char* step, const MeshStats& st);
} // namespace pm
