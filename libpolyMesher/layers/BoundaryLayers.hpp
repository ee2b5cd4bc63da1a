// BoundaryLayers: inserts sheets of prism cells along chosen boundary patches of a fitted
// mesh (cfMesh's boundaryLayers dictionary). Each boundary face of a layered patch is
// extruded inwards into a stack of nLayers prisms: its points stay on the surface as
// new points, the original points move inwards along the point normal by the layer
// thickness, so the cells behind keep their topology and the prisms fill the gap.
// Layer thicknesses grow geometrically from the wall by thicknessRatio; the first layer
// is at most maxFirstLayerThickness. Where a layered patch meets one without layers, the
// border points slide in the plane of the unlayered patch, whose faces then take the
// prisms' side faces. A face whose prisms come out invalid (a face folded over a sharp
// edge) is left without layers and the layer ends around it the same way; where the
// move would invert a cell behind the layer, the thickness there is halved, a few times
// at most. If that is not enough the layers are not inserted and the result says why. Every layered
// patch gets the same number of layers (the largest asked for), because stacks of different heights
// would need hanging points. Last, the cells behind the layer are orthogonalised (the
// fitting's Orthogonaliser, prism points fixed).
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
    // Lower the non-orthogonality of the cells behind the layer after the insertion.
    bool orthogonaliseBehind = true;

    bool any() const;
};

// From meshDict's boundaryLayers { nLayers; thicknessRatio; maxFirstLayerThickness;
// thicknessFraction; patchBoundaryLayers { <patch name or regex> { ... } } } for the
// patches of mesh. Bad values are fatal errors naming the file and line.
BoundaryLayerSettings readBoundaryLayerSettings(const Dictionary& boundaryLayers,
                                                const std::vector<Patch>& patches);

struct BoundaryLayerStats
{
    bool inserted = false;
    std::string reason; // why not, if not inserted
    label nLayers = 0;
    label nLayeredFaces = 0;
    label nPrismCells = 0;
    label nBorderPoints = 0;   // on both a layered and an unlayered patch
    label nShrunkPoints = 0;   // points whose thickness had to be reduced
    label nDroppedFaces = 0;   // faces left without layers (their prisms were invalid)
    double minThickness = 0.0; // of the stack, over the layered points
    double maxThickness = 0.0;
    int shrinkRounds = 0;           // geometry checks that failed (thinning or dropping followed)
    int attempts = 0;               // topology rebuilds after dropping faces
    label nOrthogonalisedMoves = 0; // point moves behind the layer (Orthogonaliser)
    double seconds = 0.0;
};

PolyMesh insertBoundaryLayers(const PolyMesh& mesh, const BoundaryLayerSettings& settings,
                              BoundaryLayerStats* stats = nullptr);

// OpenFOAM-like log lines of an insertion.
void printBoundaryLayerStats(const BoundaryLayerStats& stats, std::ostream& os);
} // namespace pm
