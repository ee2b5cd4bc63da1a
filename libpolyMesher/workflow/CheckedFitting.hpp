// CheckedFitting: the boundary fitting held to checkMesh, as both polyMesher and the
// fitBoundary utility run it. The fitted mesh must pass every check; where it does not and
// faces were split along feature chains, the fitting runs again without splits; where that
// fails too, the unfitted morphed template is kept (with the user's patch names), and the
// log says so. Also the options both take from meshDict.
#pragma once

#include <string>
#include <vector>

#include "core/Dictionary.hpp"
#include "fitting/BoundaryFitter.hpp"
#include "mesh/PolyMesh.hpp"
#include "workflow/MeshVerdict.hpp"

namespace pm
{
// The fitting's options from meshDict: featureAngle, followSurfaceCrossings,
// meshQualitySettings; and where boundaryLayers asks some patch for layers (layersToCome:
// they will be inserted after the fitting), the options that prepare the fitted mesh for
// them (the boundary edges weighed by the orthogonaliser, no final polish, the layered
// patches' faces kept whole).
BoundaryFitterOptions fittingOptions(const Dictionary& meshDict, const std::vector<Patch>& patches,
                                     bool layersToCome);

struct CheckedFitting
{
    BoundaryFitterResult result;
    MeshVerdict verdict;       // on the mesh left in place
    bool refitted = false;     // fitted again without face splits
    bool templateKept = false; // the fitted mesh failed checkMesh: the template is left
};

// Fits mesh (a morphed template) to the surface, checked as above; renameDict: meshDict's
// renameBoundary (may be null).
CheckedFitting fitBoundaryChecked(PolyMesh& mesh, const SearchNearest& nearest,
                                  BoundaryFitterOptions options, const Dictionary* renameDict);

// The checks a verdict failed, as "a b c".
std::string failedChecksText(const MeshVerdict& v);
} // namespace pm
