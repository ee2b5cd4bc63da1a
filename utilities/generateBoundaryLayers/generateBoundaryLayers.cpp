// generateBoundaryLayers: inserts prism layers along the patches named by the
// boundaryLayers dictionary of system/meshDict (cfMesh's keywords: nLayers,
// thicknessRatio, maxFirstLayerThickness, patchBoundaryLayers) into the fitted mesh in
// constant/polyMesh and writes it back, only if the layered mesh passes every check.
#include <filesystem>

#include "core/ArgList.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "layers/BoundaryLayers.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "mesh/SymmetryPlanes.hpp"
#include "quality/MeshQualityLimits.hpp"
#include "workflow/MeshVerdict.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv)
{
    pm::restartWithHugePages(argv);
    pm::ArgList args("generateBoundaryLayers",
                     "Inserts the prism layers that system/meshDict's boundaryLayers asks for "
                     "into the mesh in constant/polyMesh");
    args.addFlag("ascii", "write the polyMesh in ascii instead of binary");
    return pm::runUtility(
        argc, argv, args,
        [&](const pm::ArgList& a)
        {
            pm::Timer total;
            const fs::path caseDir = a.caseDir();
            const fs::path dictFile = caseDir / "system" / "meshDict";
            const pm::Dictionary meshDict = pm::Dictionary::readFile(dictFile);
            const pm::Dictionary* layerDict = meshDict.findDict("boundaryLayers");
            if (!layerDict) pm::fatal(dictFile.string() + ": no boundaryLayers dictionary");
            const fs::path polyMeshDir = caseDir / "constant" / "polyMesh";
            const pm::PolyMesh mesh = pm::readPolyMesh(polyMeshDir);
            pm::BoundaryLayerSettings settings =
                pm::readBoundaryLayerSettings(*layerDict, mesh.patches);
            const pm::MeshQualityLimits limits = pm::readMeshQualityLimits(meshDict);
            settings.maxNonOrthogonality = limits.maxNonOrthogonality;
            settings.maxSkewness = limits.maxSkewness;
            for (std::size_t p = 0; p < mesh.patches.size(); ++p)
            {
                pm::info() << "    patch " << mesh.patches[p].name << ": "
                           << settings.patches[p].nLayers << " layers\n";
            }
            pm::BoundaryLayerStats stats;
            pm::PolyMesh layered = pm::insertBoundaryLayers(mesh, settings, &stats);
            pm::demoteNonPlanarSymmetryPlanesWithWarning(layered);
            pm::printBoundaryLayerStats(stats, pm::info());
            if (!stats.inserted) pm::fatal("no boundary layers inserted: " + stats.reason);
            const pm::MeshVerdict verdict = pm::meshVerdict(layered);
            if (!verdict.ok())
            {
                std::string failed;
                for (const auto& c : verdict.failedChecks) failed += " " + c;
                pm::fatal("the mesh with boundary layers fails checkMesh (" + failed.substr(1) +
                          "); constant/polyMesh is left as it was");
            }
            pm::PolyMeshWriteOptions wo;
            wo.binary = !a.found("ascii");
            pm::writePolyMesh(layered, polyMeshDir, wo);
            pm::info() << "Wrote " << polyMeshDir.string() << ": " << layered.nCells() << " cells, "
                       << layered.nFaces() << " faces, " << layered.nPoints()
                       << " points; max non-orthogonality " << verdict.maxNonOrthogonality
                       << ", max skewness " << verdict.maxSkewness << "\n"
                       << "generateBoundaryLayers: " << total.seconds() << " s, peak memory "
                       << pm::formatBytes(pm::peakMemoryBytes()) << "\nEnd\n";
            return 0;
        });
}
