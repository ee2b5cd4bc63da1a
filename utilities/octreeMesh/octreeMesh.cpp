// octreeMesh: the first half of the mesher. Reads <case>/system/meshDict and its
// surface, builds the refined, balanced octree, cuts the BCC tetrahedral template from
// the kept leaves and writes it as constant/polyMesh (one cell per tetrahedron).
#include <filesystem>

#include "core/ArgList.hpp"
#include "core/Dictionary.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "octree/Octree.hpp"
#include "surface/SurfaceIO.hpp"
#include "template/TetTemplate.hpp"

using namespace pm;
namespace fs = std::filesystem;

int main(int argc, char** argv)
{
    restartWithHugePages(argv);
    ArgList args(
        "octreeMesh",
        "Build the octree of system/meshDict (maxCellSize, boundaryCellSize,\n"
        "localRefinement, objectRefinements, surfaceMeshRefinement, edgeMeshRefinement,\n"
        "automatic curvature/proximity refinement, 2:1 balance, inside/outside) and write\n"
        "its tetrahedral template as constant/polyMesh. See etc/meshDict.");
    args.addFlag("writeOctree", "also write the kept leaves as VTK/octreeLeaves.vtk");
    args.addFlag("noTemplate", "stop after the octree (nothing is written to constant/polyMesh)");
    args.addFlag("ascii", "write the polyMesh in ascii instead of binary");
    return runUtility(
        argc, argv, args,
        [](const ArgList& a)
        {
            const Timer total;
            Timer step;
            const fs::path dictFile = a.caseDir() / "system" / "meshDict";
            const Dictionary dict = Dictionary::readFile(dictFile);
            const OctreeSettings settings = readOctreeSettings(dict, a.caseDir());
            for (const std::string& k : laterStageMeshDictKeywords())
            {
                if (dict.found(k))
                    info() << "meshDict: '" << k
                           << "' is for a later stage, not used by octreeMesh\n";
            }
            const TriSurface surface = readMeshSurface(settings);
            const RefinementGeometry extra = loadRefinementGeometry(settings);
            info() << "Read " << settings.surfaceFile.string() << ": " << surface.nTriangles()
                   << " triangles, " << surface.nPatches() << " patches in " << step.seconds()
                   << " s\n\n";

            step.reset();
            Octree octree(surface, settings, extra);
            octree.build();
            const OctreeLeaves leaves = octree.keptLeaves();
            const double octreeTime = step.seconds();
            const auto all = octree.leavesPerLevel(false), kept = octree.leavesPerLevel(true);
            info() << "\n    level   cell size      leaves        kept\n";
            for (std::size_t l = 0; l < all.size(); ++l)
            {
                if (!all[l]) continue;
                info() << "    " << l << "\t" << octree.leafSize(int(l)) << "\t" << all[l] << "\t"
                       << kept[l] << "\n";
            }
            info() << "    kept leaves " << leaves.size() << " of " << octree.nLeaves()
                   << "; octree " << octreeTime << " s, "
                   << (octreeTime > 0 ? octree.nLeaves() / octreeTime : 0.0)
                   << " leaves/s, peak memory " << formatBytes(peakMemoryBytes()) << "\n\n";

            if (a.found("writeOctree"))
            {
                step.reset();
                const fs::path vtk = a.caseDir() / "VTK" / "octreeLeaves.vtk";
                fs::create_directories(vtk.parent_path());
                writeOctreeVTK(leaves, vtk);
                info() << "Wrote " << vtk.string() << " in " << step.seconds() << " s\n\n";
            }
            if (a.found("noTemplate"))
            {
                info() << "-noTemplate: stopping after the octree\nEnd\n";
                return 0;
            }

            step.reset();
            const TetTemplate tets = buildTetTemplate(leaves);
            const double templateTime = step.seconds();
            const TetTemplateQuality quality = tetTemplateQuality(tets);
            info() << "Tetrahedral template: " << tets.nTets() << " tetrahedra, " << tets.nPoints()
                   << " points in " << templateTime << " s ("
                   << (templateTime > 0 ? tets.nTets() / templateTime : 0.0) << " tets/s)\n";
            printTetTemplateQuality(tets, quality, info());
            info() << "    dihedral angles min " << quality.minDihedral << " max "
                   << quality.maxDihedral << " degrees\n\n";

            step.reset();
            const PolyMesh mesh = toPolyMesh(tets);
            const double convertTime = step.seconds();
            step.reset();
            PolyMeshWriteOptions options;
            options.binary = !a.found("ascii");
            const fs::path out = a.caseDir() / "constant" / "polyMesh";
            writePolyMesh(mesh, out, options);
            info() << "Wrote " << out.string() << " (polyMesh " << convertTime << " s, write "
                   << step.seconds() << " s)\n\n"
                   << "octreeMesh: " << leaves.size() << " kept leaves, " << tets.nTets()
                   << " tetrahedra, " << tets.nPoints() << " points in " << total.seconds()
                   << " s, peak memory " << formatBytes(peakMemoryBytes()) << " ("
                   << (tets.nTets() > 0 ? double(peakMemoryBytes()) / tets.nTets() : 0.0)
                   << " bytes per tetrahedron)\nEnd\n";
            return 0;
        });
}
