#include "workflow/MeshWorkflow.hpp"

#include <algorithm>
#include <optional>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "dual/PolyDual.hpp"
#include "fitting/BoundaryFitter.hpp"
#include "fitting/PatchAssignment.hpp"
#include "layers/BoundaryLayers.hpp"
#include "mesh/SymmetryPlanes.hpp"
#include "morph/TemplateMorph.hpp"
#include "octree/Octree.hpp"
#include "octree/OctreeSettings.hpp"
#include "quality/MeshQualityLimits.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfaceSearch.hpp"
#include "template/TetTemplate.hpp"
#include "workflow/ConcaveCornerPeel.hpp"
#include "workflow/MeshVerdict.hpp"

namespace pm
{
const std::vector<std::string>& workflowStageNames()
{
    static const std::vector<std::string> names = {"templateGeneration", "surfaceTopology",
                                                   "surfaceProjection",  "patchAssignment",
                                                   "edgeExtraction",     "boundaryLayerGeneration",
                                                   "meshOptimisation",   "boundaryLayerRefinement"};
    return names;
}

std::string stopAfterStage(const Dictionary& meshDict)
{
    const Dictionary* controls = meshDict.findDict("workflowControls");
    if (!controls || !controls->found("stopAfter")) return {};
    const std::string stage = controls->get<std::string>("stopAfter");
    const auto& names = workflowStageNames();
    if (std::find(names.begin(), names.end(), stage) == names.end())
    {
        std::string valid;
        for (const auto& n : names) valid += " " + n;
        const Entry& e = controls->lookup("stopAfter");
        throw FatalError("workflowControls/stopAfter: unknown stage '" + stage +
                             "'; valid stages:" + valid,
                         e.file(), e.line());
    }
    return stage;
}

namespace
{
int stageIndex(const std::string& stage)
{
    const auto& names = workflowStageNames();
    if (stage.empty()) return static_cast<int>(names.size());
    return static_cast<int>(std::find(names.begin(), names.end(), stage) - names.begin());
}

void stageHeader(const std::string& what)
{
    info() << "\n" << what << "\n" << std::string(what.size(), '~') << "\n";
}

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
            fatal("runMeshWorkflow: a face the boundary fitting merged at a reflex node is not "
                  "in the fitted mesh; the morphed template cannot be restored");
        if (mesh.nPoints() != static_cast<label>(points.recorded.size()) ||
            mesh.nInternalFaces() != nInternalFaces ||
            mesh.faceOffsets[nInternalFaces] != nInternalVertices)
        {
            fatal("runMeshWorkflow: boundary fitting changed the internal faces or the points "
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

// The checks a verdict failed, as "a b c".
std::string failedChecksText(const MeshVerdict& v)
{
    std::string failed;
    for (const auto& c : v.failedChecks) failed += (failed.empty() ? "" : " ") + c;
    return failed;
}

void stageFooter(const Timer& timer)
{
    info() << "    time " << timer.seconds() << " s, peak memory " << formatBytes(peakMemoryBytes())
           << "\n";
}
} // namespace

PolyMesh runMeshWorkflow(const std::filesystem::path& caseDir, const Dictionary& meshDict,
                         WorkflowSummary* summary)
{
    const Timer total;
    // Every setting is read and checked before any work.
    const std::string stopAfter = stopAfterStage(meshDict);
    const int lastStage = stageIndex(stopAfter);
    const OctreeSettings settings = readOctreeSettings(meshDict, caseDir);
    const Dictionary* layerDict = meshDict.findDict("boundaryLayers");
    if (meshDict.found("boundaryLayers") && !layerDict)
    {
        fatal("meshDict: boundaryLayers must be a dictionary");
    }
    if (layerDict) readBoundaryLayerSettings(*layerDict, {}); // checks the values now
    const MeshQualityLimits qualityLimits = readMeshQualityLimits(meshDict);
    const bool followCrossings = meshDict.getOrDefault<bool>("followSurfaceCrossings", true);

    Timer timer;
    stageHeader("Surface");
    const TriSurface surface = readMeshSurface(settings);
    const SurfaceSearch search(surface);
    info() << "    " << surface.nTriangles() << " triangles, " << surface.nPoints() << " points, "
           << surface.patches.size() << " patches\n";
    stageFooter(timer);

    TetTemplate tets;
    {
        // The octree and its leaves are needed for the template only.
        stageHeader("Octree");
        timer.reset();
        const RefinementGeometry extra = loadRefinementGeometry(settings);
        Octree octree(surface, settings, extra);
        octree.build();
        const OctreeLeaves leaves = octree.keptLeaves();
        stageFooter(timer);

        stageHeader("Tetrahedral template");
        timer.reset();
        tets = buildTetTemplate(leaves);
    }
    printTetTemplateQuality(tets, tetTemplateQuality(tets), info());
    stageFooter(timer);

    stageHeader("Polyhedral dual and boundary morph");
    timer.reset();
    PolyDualOptions dualOptions;
    for (const SurfacePatch& p : surface.patches)
    {
        Patch patch;
        patch.name = p.name;
        patch.type = p.type;
        dualOptions.patches.push_back(patch);
    }
    dualOptions.patchOfFace = [&search](const Point& c) { return search.nearest(c).patch; };
    dualOptions.keepEmptyPatches = false;
    PolyMesh mesh;
    std::string done = "templateGeneration";
    std::optional<MeshVerdict> verdict; // of the mesh as it stands, once computed
    {
        const TetMesh tetMesh = tetMeshFromTets(std::move(tets.points), std::move(tets.tets));
        tets = TetTemplate(); // the template is not needed any more
        // Template vertices in the solid's corner at concave feature edges get no cell
        // (workflow/ConcaveCornerPeel): the fitted boundary can then reach those edges.
        {
            const OutsidePeelStats ps = peelOutsideVertices(tetMesh, dualOptions.cellVertex,
                                                            concaveCornerTest(surface, search));
            info() << "    template vertices in concave corners of the solid: " << ps.nPeeled
                   << " of " << ps.nJudged << " next to the boundary left without a cell\n";
        }
        if (lastStage < stageIndex("surfaceTopology"))
        {
            PolyDualStats dualStats;
            mesh = polyDual(tetMesh, dualOptions, &dualStats);
            info() << "    cells " << mesh.nCells() << ", faces " << mesh.nFaces() << ", points "
                   << mesh.nPoints() << "\n";
            stageFooter(timer);
        }
        else
        {
            // The dual and the boundary morph are one stage: cells whose boundary cannot
            // merge into one face are peeled before the dual is made.
            TemplateMorphStats morphStats;
            mesh = dualAndMorph(tetMesh, dualOptions, {}, &morphStats);
            info() << "    cells " << mesh.nCells() << ", faces " << mesh.nFaces() << ", points "
                   << mesh.nPoints() << "\n";
            printTemplateMorphStats(morphStats, info());
            if (morphStats.nMultiFaceCells > 0)
            {
                warning(std::to_string(morphStats.nMultiFaceCells) +
                        " boundary cells keep more than one boundary face");
            }
            stageFooter(timer);
            done = "surfaceTopology";
        }
    }

    if (lastStage >= stageIndex("surfaceProjection"))
    {
        stageHeader("Boundary fitting");
        timer.reset();
        BoundaryFitterOptions fitOptions;
        fitOptions.assignPatches = lastStage >= stageIndex("patchAssignment");
        fitOptions.captureFeatures = lastStage >= stageIndex("edgeExtraction");
        if (lastStage < stageIndex("meshOptimisation")) fitOptions.nOptimisationCycles = 0;
        fitOptions.features.featureAngle = meshDict.getOrDefault<double>("featureAngle", 45.0);
        fitOptions.features.followCrossings = followCrossings;
        fitOptions.guard.maxNonOrtho = qualityLimits.maxNonOrthogonality;
        fitOptions.guard.maxSkewness = qualityLimits.maxSkewness;
        // Layers to come repeat the surface mesh's non-orthogonality on every side face: the
        // orthogonaliser then weighs the boundary edges too (not without layers: there it
        // only costs the cells at the wall).
        if (layerDict && lastStage >= stageIndex("boundaryLayerGeneration") &&
            asksForLayers(*layerDict))
        {
            fitOptions.orthogonaliser.boundaryEdgeWeight = layeredBoundaryEdgeWeight;
            fitOptions.polish = false; // the layers polish the mesh they make
            // The faces of the patches to get layers stay whole (FeatureCaptureOptions).
            const BoundaryLayerSettings toLayer =
                readBoundaryLayerSettings(*layerDict, mesh.patches);
            for (const PatchLayerSettings& p : toLayer.patches)
                fitOptions.features.keepWholePatch.push_back(p.nLayers > 0);
        }
        const SearchNearest nearest(search);
        // The morphed template passes every check; the fitted mesh must too, or the
        // template is what gets written (with the user's patch names), and the log says so.
        // Fitting moves points and regroups boundary faces only, so the template positions
        // of the points it moves and the boundary part are all of the morphed template that
        // need keeping.
        MorphedTemplate morphed(mesh);
        fitOptions.templateJournal = &morphed.points;
        const Dictionary* renameDict = meshDict.findDict("renameBoundary");
        BoundaryFitterResult fitResult = fitBoundary(mesh, nearest, fitOptions, renameDict);
        MeshVerdict fitted = meshVerdict(mesh);
        if (!fitted.ok() && fitResult.features.nSplitFaces > 0)
        {
            // The split faces' cells turn the edge with two boundary faces; on a dirty surface
            // the fitting may not make them valid. The fitting without those splits first,
            // then the template.
            warning("boundary fitting left a mesh that fails checkMesh (" +
                    failedChecksText(fitted) + "; max skewness " +
                    std::to_string(fitted.maxSkewness) + ") with " +
                    std::to_string(fitResult.features.nSplitFaces) +
                    " boundary faces split along feature chains: fitting again without splits");
            morphed.restore(mesh, fitResult);
            morphed.points = PointJournal(mesh.nPoints());
            fitOptions.features.splitWrappedFaces = false;
            fitResult = fitBoundary(mesh, nearest, fitOptions, renameDict);
            fitted = meshVerdict(mesh);
        }
        if (!fitted.ok())
        {
            warning("boundary fitting left a mesh that fails checkMesh (" +
                    failedChecksText(fitted) + "; max skewness " +
                    std::to_string(fitted.maxSkewness) +
                    "): keeping the unfitted, morphed template instead");
            morphed.restore(mesh, fitResult);
            if (renameDict) renameBoundary(mesh, *renameDict);
            if (summary) summary->fittingRejected = true;
            fitted = meshVerdict(mesh);
        }
        verdict = std::move(fitted);
        stageFooter(timer);
        done = stopAfter.empty() ? "meshOptimisation" : stopAfter;

        const bool fittedOk = !(summary && summary->fittingRejected);
        if (layerDict && lastStage >= stageIndex("boundaryLayerGeneration") && fittedOk)
        {
            stageHeader("Boundary layers");
            timer.reset();
            BoundaryLayerSettings layerSettings =
                readBoundaryLayerSettings(*layerDict, mesh.patches);
            layerSettings.maxNonOrthogonality = qualityLimits.maxNonOrthogonality;
            layerSettings.maxSkewness = qualityLimits.maxSkewness;
            if (layerSettings.any())
            {
                BoundaryLayerStats layerStats;
                PolyMesh layeredMesh = insertBoundaryLayers(mesh, layerSettings, &layerStats);
                printBoundaryLayerStats(layerStats, info());
                if (layerStats.inserted)
                {
                    MeshVerdict layered = meshVerdict(layeredMesh);
                    if (layered.ok())
                    {
                        mesh = std::move(layeredMesh);
                        verdict = std::move(layered);
                    }
                    else
                    {
                        warning("the mesh with boundary layers fails checkMesh (" +
                                failedChecksText(layered) + "): written without layers");
                    }
                }
                else
                {
                    warning("boundary layers not inserted: " + layerStats.reason);
                }
            }
            else
            {
                info() << "    no patch asks for layers (nLayers 0)\n";
            }
            stageFooter(timer);
        }
    }

    // Whatever path the mesh took (fitted, template fallback, layers), OpenFOAM must
    // be able to read its symmetry planes.
    if (lastStage >= stageIndex("patchAssignment")) demoteNonPlanarSymmetryPlanesWithWarning(mesh);
    if (!verdict) verdict = meshVerdict(mesh);
    if (summary)
    {
        summary->verdict = *verdict;
        summary->lastStage = done;
        summary->seconds = total.seconds();
        summary->peakMemoryBytes = peakMemoryBytes();
    }
    return mesh;
}
} // namespace pm
