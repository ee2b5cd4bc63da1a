// polyMesher: the whole chain in one process (surface and features, octree, template,
// dual, morph, fitting), honouring workflowControls/stopAfter, then the checkMesh
// summary of what it wrote to constant/polyMesh.
#include "core/ArgList.hpp"
#include "core/Case.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "workflow/MeshWorkflow.hpp"

using namespace pm;

int main(int argc, char** argv)
{
    restartWithHugePages(argv);
    ArgList args("polyMesher", "Mesh a case: system/meshDict and its surface to constant/polyMesh");
    args.addFlag("ascii", "write the mesh in ascii instead of binary");
    return runUtility(
        argc, argv, args,
        [](const ArgList& a)
        {
            const Case foamCase(a);
            const Dictionary meshDict = foamCase.readMeshDict();
            WorkflowSummary summary;
            const PolyMesh mesh = runMeshWorkflow(foamCase.root(), meshDict, &summary);

            PolyMeshWriteOptions writeOptions;
            writeOptions.binary = !a.found("ascii");
            writePolyMesh(mesh, foamCase.polyMeshDir(), writeOptions);
            foamCase.writeOpenFoamFiles();

            const MeshVerdict& quality = summary.verdict;
            info() << "\nMesh after " << summary.lastStage << ": " << mesh.nCells() << " cells, "
                   << mesh.nFaces() << " faces, " << mesh.nPoints() << " points\n"
                   << "    non-orthogonality max " << quality.maxNonOrthogonality << " average "
                   << quality.avgNonOrthogonality << ", max skewness " << quality.maxSkewness
                   << "\n"
                   << "    " << summary.seconds << " s ("
                   << mesh.nCells() / std::max(summary.seconds, 1e-9) * 60.0
                   << " cells per minute), peak memory " << formatBytes(summary.peakMemoryBytes)
                   << " (" << double(summary.peakMemoryBytes) / std::max<label>(mesh.nCells(), 1)
                   << " bytes per cell)\n";
            if (quality.ok())
            {
                info() << "    Mesh OK.\n";
                return 0;
            }
            info() << "    Failed " << quality.failedChecks.size() << " mesh checks:";
            for (const auto& c : quality.failedChecks) info() << ' ' << c;
            info() << "\n";
            return 1;
        });
}
