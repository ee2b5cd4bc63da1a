// BoundaryLayers: inserts sheets of prism cells along chosen boundary patches of a fitted
// mesh (cfMesh's boundaryLayers dictionary). Each boundary face of a layered patch is
// extruded inwards into a stack of nLayers prisms: its points stay on the surface as
// new points, the original points move inwards along the point normal by the layer
// thickness, so the cells behind keep their topology and the prisms fill the gap.
// The point normal is area-weighted, or angle-weighted where the faces turn (edges,
// corners). Layer thicknesses grow geometrically from the wall by thicknessRatio; the
// first layer is at most maxFirstLayerThickness. Where a layered patch meets one without
// layers, the border points slide in the plane of the unlayered patch, whose faces then
// take the prisms' side faces. A face whose prisms come out invalid (a face folded over a
// sharp edge, a side face the surface mesh makes too non-orthogonal) is left without
// layers and the layer ends there the same way; where the move would invert a cell behind
// the layer, or make one of its faces too skewed or non-orthogonal, the thickness there is
// halved, a few times at most, then the layer ends there too. If that is not enough the
// layers are not inserted and the result says why. Every layered patch gets the same
// number of layers (the largest asked for), because stacks of different heights would
// need hanging points. Then the inward move is spread over a few rings of interior points
// behind the layer (kept where the cells' checks pass and only if it lowers the changed
// faces' non-orthogonality in all). Last, the cells behind the layer are orthogonalised (the
// fitting's Orthogonaliser, prism points fixed); a face that comes out of it beyond the bound and
// worse than before has the moved points of its cells put back. Then the prisms' points below the
// surface (normal to their stacks) and the interior points near the layer move to lower the sum
// of 1 - cos itself (fitting/OrthogonalityPolish), each move checked on the faces it changes.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "core/Dictionary.hpp"
#include "core/Types.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
struct PatchLayerSettings
{
    label nLayers = 0;
    double thicknessRatio = 1.0;
    double maxFirstLayerThickness = 1e300;
};

struct BoundaryLayerSettings
{
    std::vector<PatchLayerSettings> patches; // one per mesh patch
    // Total thickness of the stack as a fraction of the local boundary face size.
    double thicknessFraction = 0.3;
    int maxShrinkRounds = 8;
    // Prisms, and the faces behind the layer, may not exceed this (meshQualitySettings).
    double maxNonOrthogonality = 65.0;
    // Skewness bound for the prisms and the faces behind them (meshQualitySettings
    // maxSkewness): the fitting's quality guard holds the mesh to it, so the layers do too.
    double maxSkewness = 3.0;
    // The layers' own bound, when below the user's: the prisms' faces, and the faces the
    // layer changes behind it, may not exceed it (a face that was beyond it before gets no
    // worse), so the layers do not raise the maximum above this or the fitted mesh's own,
    // whichever is larger. 50, not the mesh's 60 to 65: checkMesh's average is the angle
    // of the mean cosine, in which one face at 55 degrees weighs as much as 60 faces at 7;
    // on the shared cases 50 gave lower averages than 60 at about the same coverage.
    double targetNonOrthogonality = 50.0;
    // Neighbouring stacks (along a boundary edge) stay within this factor of each other's
    // thickness. Smaller spreads a thinning over more points in smaller steps: fewer faces
    // lose their layers and the average non-orthogonality falls, but the stacks get
    // thinner where the face size changes (measured on elbow, socket, sBend, session 8:
    // 1.5 -> 1.4 -> 1.2 took elbow's average 7.40 -> 7.32 -> 7.12 and its mean stack
    // thickness 0.303 -> 0.291 -> 0.236). 1.4: every case kept at least main's coverage
    // (1.5 lost 21 faces on elbow with the fitting's boundary edge term), for stacks 1 to 4 %
    // thinner on average.
    double maxStackRatio = 1.4;
    // The inward move of the layered points is spread over this many rings of interior points
    // behind them (by mesh edges), fading with the distance: the cells behind are squeezed a
    // little each instead of the first ring alone, and a face's 1 - cos grows about with the
    // square of the squeeze. Measured (session 12, average non-orthogonality, 0 -> 3 -> 4 -> 6
    // rings): elbow 6.03 -> 5.69 -> 5.63 -> 5.58, socket 6.15 -> 5.95 -> 5.90 -> 5.88, sBend
    // 5.52 -> 5.37 -> 5.34 -> 5.32; coverage the same, 4 for the time of more.
    int spreadRings = 4;
    // Lower the non-orthogonality of the cells behind the layer after the insertion.
    bool orthogonaliseBehind = true;
    // Last, the points of the prisms below the surface and the interior points within this
    // many edges of the layer move to lower the sum of 1 - cos (fitting/OrthogonalityPolish);
    // -1: not at all.
    int polishRings = 3;
    // Slide the layered boundary points within the surface first, for a surface mesh whose
    // edges are more orthogonal to their faces' centre lines (layers/SurfaceOrthogonaliser).
    bool orthogonaliseSurface = true;

    bool any() const;
};

// From meshDict's boundaryLayers { nLayers; thicknessRatio; maxFirstLayerThickness;
// thicknessFraction; targetNonOrthogonality; patchBoundaryLayers { <patch name or regex>
// { ... } } } for the patches of mesh. Bad values are fatal errors naming the file and line.
BoundaryLayerSettings readBoundaryLayerSettings(const Dictionary& boundaryLayers,
                                                const std::vector<Patch>& patches);

// True if the boundaryLayers dictionary asks some patch for layers (nLayers above 0,
// globally or in patchBoundaryLayers), whatever the patches turn out to be.
bool asksForLayers(const Dictionary& boundaryLayers);

struct BoundaryLayerStats
{
    bool inserted = false;
    std::string reason; // why not, if not inserted
    label nLayers = 0;
    label nLayeredFaces = 0;
    label nPrismCells = 0;
    label nBorderPoints = 0;       // on both a layered and an unlayered patch
    label nShrunkPoints = 0;       // points whose thickness had to be reduced
    label nDroppedFaces = 0;       // faces left without layers (their prisms were invalid)
    label nDroppedNoDirection = 0; // of them: no clear inward direction at a point
    label nDroppedBadPrisms = 0;   // a prism next to them failed a check
    label nDroppedThin = 0;        // a cell behind them failed even with a quarter stack
    double minThickness = 0.0;     // of the stack, over the layered points
    double maxThickness = 0.0;
    int shrinkRounds = 0;            // geometry checks that failed (thinning or dropping followed)
    int attempts = 0;                // topology rebuilds after dropping faces
    label nOrthogonalisedMoves = 0;  // point moves behind the layer (Orthogonaliser)
    label nOrthogonalisedUndone = 0; // points put back: a face got worse beyond the bound
    label nSpreadMoved = 0;          // interior points that take part of the layer's move
    label nSpreadUndone = 0;         // of them, put back by the cells' checks
    label nSurfaceMoved = 0;         // boundary points slid within the surface first
    label nSurfaceUndone = 0;        // of the slides, put back by the cells' checks
    label nPolishPoints = 0;         // points the last orthogonality pass may move
    label nPolishMoves = 0;          // moves it kept
    double polishSumBefore = 0.0;    // 1 - cos summed over the internal faces
    double polishSumAfter = 0.0;
    double polishSeconds = 0.0;
    double surfaceNonOrthBefore = 0.0; // 2D average over the layered edges, degrees
    double surfaceNonOrthAfter = 0.0;
    double seconds = 0.0;
};

PolyMesh insertBoundaryLayers(const PolyMesh& mesh, const BoundaryLayerSettings& settings,
                              BoundaryLayerStats* stats = nullptr);

// OpenFOAM-like log lines of an insertion.
void printBoundaryLayerStats(const BoundaryLayerStats& stats, std::ostream& os);
} // namespace pm
