// surfaceFeatureEdges: finds the feature edges, corners and chains of the surface named
// by surfaceFile in <case>/system/meshDict and writes constant/triSurface/<name>.eMesh
// (OpenFOAM edgeMesh format) and <name>_features.vtk.
#include <filesystem>

#include "core/ArgList.hpp"
#include "core/Case.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "surface/FeatureEdges.hpp"
#include "surface/SurfaceDiagnostics.hpp"
#include "surface/SurfaceIO.hpp"

using namespace pm;
namespace fs = std::filesystem;

int main(int argc, char** argv)
{
    ArgList args(
        "surfaceFeatureEdges",
        "Extract feature edges, corners and chains from surfaceFile of system/meshDict.\n"
        "An edge is a feature when the angle between its two triangles' normals is\n"
        "larger than the feature angle (-angle, else featureAngle in meshDict, else 45\n"
        "degrees). In OpenFOAM's surfaceFeatureExtract terms: includedAngle = 180 -\n"
        "featureAngle (45 -> includedAngle 135). Patch borders, open edges, non-manifold\n"
        "edges and feature edges given by an FMS file are always features. Corners: 3 or\n"
        "more feature edges meet, or a chain ends. Writes constant/triSurface/<name>.eMesh\n"
        "and constant/triSurface/<name>_features.vtk.");
    args.addOption("angle", "degrees",
                   "feature angle between face normals (includedAngle = 180 - angle)");
    args.addFlag("check", "also print the surfaceCheck report");
    return runUtility(
        argc, argv, args,
        [](const ArgList& a)
        {
            const Case c(a);
            const Dictionary dict = c.readMeshDict();
            const fs::path surfaceFile = c.surfaceFile(dict.get<std::string>("surfaceFile"));
            FeatureEdgeOptions options;
            options.featureAngle =
                a.optionScalar("angle", dict.getOrDefault<double>("featureAngle", 45.0));
            if (!(options.featureAngle >= 0.0 && options.featureAngle <= 180.0))
                fatal("feature angle " + std::to_string(options.featureAngle) +
                      " is outside 0..180 degrees");

            Timer timer;
            const TriSurface s = readSurface(surfaceFile);
            if (a.found("check"))
            {
                info() << '\n';
                printDiagnostics(info(), diagnoseSurface(s));
                info() << '\n';
            }
            const FeatureEdges f = findFeatureEdges(s, options);
            info() << "Feature angle " << options.featureAngle << " deg (includedAngle "
                   << 180.0 - options.featureAngle << ")\n"
                   << "    feature edges : " << f.nEdges() << '\n'
                   << "      sharp         : " << f.count(FeatureEdges::sharp) << '\n'
                   << "      patch borders : " << f.count(FeatureEdges::patchBorder) << '\n'
                   << "      open          : " << f.count(FeatureEdges::open) << '\n'
                   << "      non-manifold  : " << f.count(FeatureEdges::nonManifold) << '\n'
                   << "      from the file : " << f.count(FeatureEdges::given) << '\n'
                   << "    chains        : " << f.chains.size() << '\n'
                   << "    corners       : " << f.corners.size() << '\n';

            const std::string name = surfaceStem(surfaceFile);
            const fs::path dir = c.triSurfaceDir();
            fs::create_directories(dir);
            const fs::path eMesh = dir / (name + ".eMesh");
            const fs::path vtk = dir / (name + "_features.vtk");
            writeFileAtomically(eMesh, formatEdgeMesh(s, f, name + ".eMesh"));
            writeFileAtomically(vtk, formatFeaturesVtk(s, f));
            info() << "Wrote " << eMesh.string() << " and " << vtk.string() << '\n'
                   << "Done in " << timer.seconds() << " s, peak memory "
                   << formatBytes(peakMemoryBytes()) << "\n";
            return 0;
        });
}
