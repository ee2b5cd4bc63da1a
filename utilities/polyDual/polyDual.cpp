// polyDual: turns the tetrahedral template in constant/polyMesh into its polyhedral dual
// (one cell per internal vertex), merges each boundary cell's boundary faces into one
// (unless -noMorph) and writes the result back to constant/polyMesh. Boundary patches
// come from the nearest triangle of the meshDict's surface when there is one, else
// from the tet mesh's own patches.
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>

#include "core/ArgList.hpp"
#include "core/Case.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "dual/PolyDual.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "morph/TemplateMorph.hpp"
#include "octree/Octree.hpp"
#include "octree/OctreeSettings.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfaceSearch.hpp"
#include "workflow/ConcaveCornerPeel.hpp"

namespace fs = std::filesystem;

namespace
{
std::string memoryText()
{
    return pm::formatBytes(pm::peakMemoryBytes());
}

void printDualStats(const pm::PolyMesh& mesh, const pm::PolyDualStats& ds)
{
    pm::info() << "Dual: " << mesh.nCells() << " cells (internal vertices), " << ds.nInternalFaces
               << " internal and " << ds.nBoundaryFaces << " boundary faces, " << ds.nDualPoints
               << " points; " << ds.nBoundaryVertices << " boundary vertices, "
               << ds.nPeeledVertices << " peeled, " << ds.nDroppedTets
               << " all-boundary tets give nothing; " << ds.seconds << " s" << std::endl;
}
} // namespace

int main(int argc, char** argv)
{
    pm::restartWithHugePages(argv);
    pm::ArgList args("polyDual",
                     "Polyhedral dual of the tetrahedral mesh in constant/polyMesh, with "
                     "the boundary faces of each cell merged into one");
    args.addFlag("noMorph", "write the plain dual (no merging of boundary faces)");
    args.addFlag("noSurface", "take patches from the tet mesh even if meshDict names a surface");
    args.addFlag("noPeel", "do not peel cells whose boundary cannot merge into one face");
    args.addFlag("splitByPatch", "keep one merged boundary face per patch a cell touches");
    args.addFlag("noMergeEdges", "merge boundary faces but keep the points on their edges");
    args.addOption("maxWarp", "degrees",
                   "split merged faces back where a fan triangle tilts more than this "
                   "(default 95)");
    args.addFlag("ascii", "write ascii instead of binary");

    return pm::runUtility(
        argc, argv, args,
        [&](const pm::ArgList& a)
        {
            const pm::Case theCase(a);
            pm::Timer total;

            pm::Timer t;
            const pm::PolyMesh tetPoly = pm::readPolyMesh(theCase.polyMeshDir());
            pm::label nInverted = 0;
            const pm::TetMesh tets = pm::tetMeshFromPolyMesh(tetPoly, &nInverted);
            pm::info() << "Read tet mesh: " << tets.nTets() << " tets, " << tets.nPoints()
                       << " points, " << tets.boundaryTriangles.size() << " boundary triangles in "
                       << t.seconds() << " s" << std::endl;
            if (nInverted > 0)
            {
                pm::warning(std::to_string(nInverted) +
                            " tets are inverted or flat: their dual cells will be invalid");
            }

            // Patches from the surface of the meshDict, when there is one.
            std::unique_ptr<pm::TriSurface> surface;
            std::unique_ptr<pm::SurfaceSearch> search;
            pm::PolyDualOptions dualOptions;
            if (!a.found("noSurface") && fs::exists(theCase.meshDictFile()))
            {
                const pm::Dictionary meshDict = theCase.readMeshDict();
                if (meshDict.found("surfaceFile"))
                {
                    // The surface as the octree stage read it (its seams welded alike).
                    const pm::OctreeSettings settings =
                        pm::readOctreeSettings(meshDict, theCase.root(), false);
                    surface = std::make_unique<pm::TriSurface>(pm::readMeshSurface(settings));
                    search = std::make_unique<pm::SurfaceSearch>(*surface);
                    for (const auto& sp : surface->patches)
                    {
                        pm::Patch patch;
                        patch.name = sp.name;
                        patch.type = sp.type;
                        // The template boundary is stair-stepped until fitBoundary, so a
                        // constraint type (symmetryPlane needs a plane) cannot hold yet.
                        if (patch.type == "symmetryPlane" || patch.type == "symmetry" ||
                            patch.type == "wedge" || patch.type == "empty" ||
                            patch.type.rfind("cyclic", 0) == 0)
                        {
                            pm::info()
                                << "    patch " << patch.name << ": type " << patch.type
                                << " written as patch until the boundary is fitted" << std::endl;
                            patch.type = "patch";
                        }
                        dualOptions.patches.push_back(patch);
                    }
                    const pm::SurfaceSearch* s = search.get();
                    dualOptions.patchOfFace = [s](const pm::Point& c)
                    { return s->nearest(c).patch; };
                    pm::info() << "Patches from surface " << settings.surfaceFile.string() << ": "
                               << dualOptions.patches.size() << " patches" << std::endl;
                }
            }

            pm::PolyMesh mesh;
            if (a.found("noMorph"))
            {
                pm::PolyDualStats ds;
                mesh = pm::polyDual(tets, dualOptions, &ds);
                printDualStats(mesh, ds);
                pm::info() << "    Boundary faces per cell:\n"
                           << pm::histogramText(pm::boundaryFacesPerCellHistogram(mesh));
            }
            else
            {
                pm::TemplateMorphOptions mo;
                mo.peel = !a.found("noPeel");
                mo.morph.splitByPatch = a.found("splitByPatch");
                mo.morph.mergeEdges = !a.found("noMergeEdges");
                mo.morph.maxWarpAngle = a.optionScalar("maxWarp", mo.morph.maxWarpAngle);
                if (search && mo.peel)
                {
                    // As polyMesher does: no cells in the solid's corners at concave edges.
                    const pm::OutsidePeelStats ps = pm::peelOutsideVertices(
                        tets, dualOptions.cellVertex, pm::concaveCornerTest(*surface, *search));
                    pm::info() << "    template vertices in concave corners of the solid: "
                               << ps.nPeeled << " of " << ps.nJudged
                               << " next to the boundary left without a cell" << std::endl;
                }
                pm::TemplateMorphStats ms;
                mesh = pm::dualAndMorph(tets, dualOptions, mo, &ms);
                printDualStats(mesh, ms.dual);
                pm::info() << "Morph: peak memory " << memoryText() << std::endl;
                pm::printTemplateMorphStats(ms, pm::info());
                if (ms.nMultiFaceCells > 0 && !mo.morph.splitByPatch)
                {
                    pm::warning(std::to_string(ms.nMultiFaceCells) +
                                " boundary cells keep more than one boundary face");
                }
            }

            pm::info() << "Mesh: " << mesh.nCells() << " cells, " << mesh.nFaces() << " faces ("
                       << mesh.nInternalFaces() << " internal), " << mesh.nPoints() << " points"
                       << std::endl;
            pm::info() << "    Vertices per face:\n"
                       << pm::histogramText(pm::faceSizeHistogram(mesh));
            for (const auto& p : mesh.patches)
            {
                pm::info() << "    patch " << p.name << " (" << p.type << "): " << p.size
                           << " faces" << std::endl;
            }

            pm::PolyMeshWriteOptions wo;
            wo.binary = !a.found("ascii");
            pm::writePolyMesh(mesh, theCase.polyMeshDir(), wo);
            theCase.writeOpenFoamFiles();
            pm::info() << "polyDual: " << total.seconds() << " s, peak memory " << memoryText()
                       << std::endl;
            return 0;
        });
}
