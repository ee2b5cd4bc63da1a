// fitBoundary: fits the morphed polyhedral template in constant/polyMesh to the surface
// named by system/meshDict (surfaceFile, relative to the case): projection, feature
// capture, untangling, smoothing, patches and renameBoundary, held to checkMesh as
// polyMesher holds it (workflow/CheckedFitting); writes the result back to
// constant/polyMesh and ends with its checkMesh summary.
#include <filesystem>

#include "core/ArgList.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "octree/Octree.hpp"
#include "octree/OctreeSettings.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfaceSearch.hpp"
#include "workflow/CheckedFitting.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv)
{
    pm::restartWithHugePages(argv);
    pm::ArgList args("fitBoundary",
                     "Fits the boundary of the morphed template in constant/polyMesh to the "
                     "surface of system/meshDict and writes the final mesh");
    args.addFlag("noFeatures", "do not capture feature edges and corners");
    args.addFlag("noCrossings", "do not follow the lines where the surface crosses itself "
                                "(meshDict followSurfaceCrossings)");
    args.addFlag("ascii", "write the polyMesh in ascii instead of binary");
    args.addOption("featureAngle", "DEGREES",
                   "angle between triangle normals that makes a feature edge (meshDict "
                   "featureAngle, 45)");
    return pm::runUtility(
        argc, argv, args,
        [&](const pm::ArgList& a)
        {
            pm::Timer total;
            const fs::path caseDir = a.caseDir();
            const fs::path dictFile = caseDir / "system" / "meshDict";
            const pm::Dictionary meshDict = pm::Dictionary::readFile(dictFile);
            // The surface as the octree stage read it (its seams welded alike).
            const pm::OctreeSettings octreeSettings =
                pm::readOctreeSettings(meshDict, caseDir, false);
            const fs::path surfaceFile = octreeSettings.surfaceFile;
            const pm::TriSurface surface = pm::readMeshSurface(octreeSettings);
            pm::info() << "Surface " << surfaceFile.string() << ": " << surface.nTriangles()
                       << " triangles, " << surface.patches.size() << " patches\n";
            const pm::SurfaceSearch search(surface);
            const pm::SearchNearest nearest(search);

            const fs::path polyMeshDir = caseDir / "constant" / "polyMesh";
            pm::PolyMesh mesh = pm::readPolyMesh(polyMeshDir);

            // As polyMesher fits it, layers to come (generateBoundaryLayers) included.
            pm::BoundaryFitterOptions options = pm::fittingOptions(meshDict, mesh.patches, true);
            options.captureFeatures = !a.found("noFeatures");
            options.features.featureAngle =
                a.optionScalar("featureAngle", options.features.featureAngle);
            options.features.followCrossings =
                options.features.followCrossings && !a.found("noCrossings");
            const pm::CheckedFitting fit =
                pm::fitBoundaryChecked(mesh, nearest, options, meshDict.findDict("renameBoundary"));

            pm::PolyMeshWriteOptions wo;
            wo.binary = !a.found("ascii");
            pm::writePolyMesh(mesh, polyMeshDir, wo);
            pm::info() << "Wrote " << polyMeshDir.string() << ": " << mesh.nCells() << " cells, "
                       << mesh.nFaces() << " faces, " << mesh.nPoints() << " points, "
                       << mesh.patches.size() << " patches\n"
                       << "    non-orthogonality max " << fit.verdict.maxNonOrthogonality
                       << " average " << fit.verdict.avgNonOrthogonality << ", max skewness "
                       << fit.verdict.maxSkewness << "\n"
                       << "fitBoundary: " << total.seconds() << " s, peak memory "
                       << pm::formatBytes(pm::peakMemoryBytes()) << "\n";
            if (!fit.verdict.ok())
            {
                pm::info() << "    Failed " << fit.verdict.failedChecks.size()
                           << " mesh checks: " << pm::failedChecksText(fit.verdict) << "\nEnd\n";
                return 1;
            }
            pm::info() << "    Mesh OK.\nEnd\n";
            return 0;
        });
}
