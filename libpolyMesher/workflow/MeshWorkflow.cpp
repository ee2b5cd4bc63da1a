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
#include "workflow/CheckedFitting.hpp"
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
        const bool layersToCome = layerDict && lastStage >= stageIndex("boundaryLayerGeneration");
        BoundaryFitterOptions fitOptions = fittingOptions(meshDict, mesh.patches, layersToCome);
        fitOptions.assignPatches = lastStage >= stageIndex("patchAssignment");
        fitOptions.captureFeatures = lastStage >= stageIndex("edgeExtraction");
        if (lastStage < stageIndex("meshOptimisation")) fitOptions.nOptimisationCycles = 0;
        const SearchNearest nearest(search);
        CheckedFitting fit =
            fitBoundaryChecked(mesh, nearest, fitOptions, meshDict.findDict("renameBoundary"));
        if (summary) summary->fittingRejected = fit.templateKept;
        verdict = std::move(fit.verdict);
        stageFooter(timer);
        done = stopAfter.empty() ? "meshOptimisation" : stopAfter;

        if (layersToCome && !fit.templateKept)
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
