#include "workflow/CheckedFitting.hpp"

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "fitting/PatchAssignment.hpp"
#include "fitting/ReflexNodes.hpp"
#include "layers/BoundaryLayers.hpp"
#include "quality/MeshQualityLimits.hpp"

namespace pm
{
namespace
{
// What boundary fitting may change in a mesh: the point positions and the boundary faces
// (regrouped into patches), the patches and the face zones. The internal faces, the
// cells and the number of points stay, so they are not copied.
struct MorphedTemplate
{
    // The template positions of the points fitting moved (filled by fitBoundary).
    PointJournal points;
    label nInternalFaces = 0;
    label nInternalVertices = 0;        // faceOffsets[nInternalFaces]
    std::vector<label> boundaryOffsets; // of the boundary faces, from nInternalVertices
    std::vector<label> boundaryVertices;
    std::vector<label> boundaryOwner;
    std::vector<Patch> patches;
    std::vector<Zone> faceZones;

    explicit MorphedTemplate(const PolyMesh& mesh)
        : points(mesh.nPoints()), nInternalFaces(mesh.nInternalFaces()),
          nInternalVertices(mesh.faceOffsets[mesh.nInternalFaces()]),
          boundaryOffsets(mesh.faceOffsets.begin() + mesh.nInternalFaces(), mesh.faceOffsets.end()),
          boundaryVertices(mesh.faceVertices.begin() + nInternalVertices, mesh.faceVertices.end()),
          boundaryOwner(mesh.owner.begin() + mesh.nInternalFaces(), mesh.owner.end()),
          patches(mesh.patches), faceZones(mesh.faceZones)
    {
    }

    // Puts the template back into mesh, the fitted version of it (fit: what the fitting
    // changed of its topology, undone first).
    void restore(PolyMesh& mesh, const BoundaryFitterResult& fit)
    {
        reinsertPoints(mesh, fit.removedPoints);
        if (!undoEdgeMerges(mesh, fit.merges))
            fatal("boundary fitting: a face the boundary fitting merged at a reflex node is not "
                  "in the fitted mesh; the morphed template cannot be restored");
        if (mesh.nPoints() != static_cast<label>(points.recorded.size()) ||
            mesh.nInternalFaces() != nInternalFaces ||
            mesh.faceOffsets[nInternalFaces] != nInternalVertices)
        {
            fatal("boundary fitting changed the internal faces or the points "
                  "of the mesh; the morphed template cannot be restored");
        }
        points.restore(mesh.points);
        points = PointJournal(0);
        mesh.faceOffsets.resize(nInternalFaces);
        mesh.faceOffsets.insert(mesh.faceOffsets.end(), boundaryOffsets.begin(),
                                boundaryOffsets.end());
        mesh.faceVertices.resize(nInternalVertices);
        mesh.faceVertices.insert(mesh.faceVertices.end(), boundaryVertices.begin(),
                                 boundaryVertices.end());
        mesh.owner.resize(nInternalFaces);
        mesh.owner.insert(mesh.owner.end(), boundaryOwner.begin(), boundaryOwner.end());
        mesh.patches = patches; // copies: the fitting may be tried again from here
        mesh.faceZones = faceZones;
    }
};
} // namespace

std::string failedChecksText(const MeshVerdict& v)
{
    std::string failed;
    for (const auto& c : v.failedChecks) failed += (failed.empty() ? "" : " ") + c;
    return failed;
}

BoundaryFitterOptions fittingOptions(const Dictionary& meshDict, const std::vector<Patch>& patches,
                                     bool layersToCome)
{
    BoundaryFitterOptions options;
    options.features.featureAngle = meshDict.getOrDefault<double>("featureAngle", 45.0);
    options.features.followCrossings = meshDict.getOrDefault<bool>("followSurfaceCrossings", true);
    const MeshQualityLimits limits = readMeshQualityLimits(meshDict);
    options.guard.maxNonOrtho = limits.maxNonOrthogonality;
    options.guard.maxSkewness = limits.maxSkewness;
    const Dictionary* layerDict = meshDict.findDict("boundaryLayers");
    if (layersToCome && layerDict && asksForLayers(*layerDict))
    {
        // Layers to come repeat the surface mesh's non-orthogonality on every side face: the
        // orthogonaliser then weighs the boundary edges too (not without layers: there it
        // only costs the cells at the wall).
        options.orthogonaliser.boundaryEdgeWeight = layeredBoundaryEdgeWeight;
        options.polish = false; // the layers polish the mesh they make
        // The faces of the patches to get layers stay whole (FeatureCaptureOptions).
        const BoundaryLayerSettings toLayer = readBoundaryLayerSettings(*layerDict, patches);
        for (const PatchLayerSettings& p : toLayer.patches)
            options.features.keepWholePatch.push_back(p.nLayers > 0);
    }
    return options;
}

CheckedFitting fitBoundaryChecked(PolyMesh& mesh, const SearchNearest& nearest,
                                  BoundaryFitterOptions options, const Dictionary* renameDict)
{
    // The morphed template passes every check; the fitted mesh must too. Fitting moves points
    // and regroups boundary faces only, so the template positions of the points it moves and
    // the boundary part are all of the morphed template that need keeping.
    MorphedTemplate morphed(mesh);
    options.templateJournal = &morphed.points;
    CheckedFitting out;
    out.result = fitBoundary(mesh, nearest, options, renameDict);
    out.verdict = meshVerdict(mesh);
    if (!out.verdict.ok() && out.result.features.nSplitFaces > 0)
    {
        // The split faces' cells turn the edge with two boundary faces; on a dirty surface
        // the fitting may not make them valid. The fitting without those splits first,
        // then the template.
        warning("boundary fitting left a mesh that fails checkMesh (" +
                failedChecksText(out.verdict) + "; max skewness " +
                std::to_string(out.verdict.maxSkewness) + ") with " +
                std::to_string(out.result.features.nSplitFaces) +
                " boundary faces split along feature chains: fitting again without splits");
        morphed.restore(mesh, out.result);
        morphed.points = PointJournal(mesh.nPoints());
        options.features.splitWrappedFaces = false;
        out.result = fitBoundary(mesh, nearest, options, renameDict);
        out.verdict = meshVerdict(mesh);
        out.refitted = true;
    }
    if (!out.verdict.ok())
    {
        warning("boundary fitting left a mesh that fails checkMesh (" +
                failedChecksText(out.verdict) + "; max skewness " +
                std::to_string(out.verdict.maxSkewness) +
                "): keeping the unfitted, morphed template instead");
        morphed.restore(mesh, out.result);
        if (renameDict) renameBoundary(mesh, *renameDict);
        out.templateKept = true;
        out.verdict = meshVerdict(mesh);
    }
    return out;
}
} // namespace pm
