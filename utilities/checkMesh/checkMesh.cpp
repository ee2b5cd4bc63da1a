// checkMesh: checks constant/polyMesh with OpenFOAM v1912 checkMesh's checks,
// figures and messages (libpolyMesher/quality), writes the sets of failing cells and
// faces, and optionally the figures as JSON and a VTK file with the quality fields.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "core/ArgList.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "quality/MeshCheckReport.hpp"
#include "quality/MeshQuality.hpp"
#include "quality/MeshQualityVtk.hpp"

#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
// OpenFOAM prints its Info figures with controlDict's writePrecision (default 6).
int infoPrecision(const fs::path& caseDir)
{
    const fs::path controlDict = caseDir / "system" / "controlDict";
    if (!fs::exists(controlDict)) return 6;
    const pm::Dictionary dict = pm::Dictionary::readFile(controlDict);
    return static_cast<int>(dict.getOrDefault<pm::label>("writePrecision", 6));
}

} // namespace

int main(int argc, char** argv)
{
    pm::restartWithHugePages(argv);
    pm::ArgList args("checkMesh",
                     "Checks the mesh in constant/polyMesh: topology, geometry and quality, "
                     "with OpenFOAM's definitions");
    args.addFlag("allGeometry", "include bounding box, face tets, edge lengths, face angles, "
                                "flatness, cell determinant, concave cells, face weights, "
                                "volume ratios");
    args.addFlag("allTopology", "include the cell zip-up, face-face connectivity and "
                                "one/two internal face cells checks");
    args.addFlag("writeVTK", "write the failing cells and faces and the quality fields to "
                             "VTK/checkMesh_quality.vtu");
    args.addFlag("noWriteSets", "do not write the sets of failing cells, faces and points");
    args.addOption("json", "FILE", "write every figure as JSON (the reference.json schema)");

    return pm::runUtility(
        argc, argv, args,
        [&](const pm::ArgList& a)
        {
            const fs::path caseDir = a.caseDir();
            const fs::path polyMeshDir = caseDir / "constant" / "polyMesh";
            pm::ReportOptions report;
            report.precision = infoPrecision(caseDir);
            std::ostream& os = pm::info();

            pm::CheckMeshOptions options;
            options.allGeometry = a.found("allGeometry");
            options.allTopology = a.found("allTopology");
            options.keepFields = a.found("writeVTK");

            os << "Create time\n\n";
            pm::Timer readTimer;
            const pm::PolyMesh mesh = pm::readPolyMesh(polyMeshDir);
            const double readSeconds = readTimer.seconds();
            os << "Create mesh for time = constant\n\n";
            const auto oldPrecision = os.precision(report.precision);
            if (options.allTopology)
                os << "Enabling all (cell, face, edge, point) topology checks.\n\n";
            if (options.allGeometry) os << "Enabling all geometry checks.\n\n";
            os << "Time = constant\n\n";

            pm::Timer checkTimer;
            const pm::CheckMeshResults results = pm::checkMeshQuality(mesh, options);
            const double checkSeconds = checkTimer.seconds();
            pm::writeCheckMeshLog(os, results, report);

            if (!a.found("noWriteSets")) pm::writeCheckMeshSets(results, polyMeshDir);
            if (auto jsonFile = a.option("json"))
            {
                const fs::path target = *jsonFile;
                const fs::path tmp = target.string() + ".tmp";
                {
                    std::ofstream out(tmp);
                    if (!out) throw pm::FatalError("cannot write the JSON file", tmp.string());
                    out << pm::checkMeshJson(results);
                    if (!out) throw pm::FatalError("failed writing the JSON file", tmp.string());
                }
                fs::rename(tmp, target);
                os << "Wrote the figures to " << target.string() << "\n\n";
            }
            if (options.keepFields)
            {
                const fs::path vtk = caseDir / "VTK" / "checkMesh_quality.vtu";
                pm::writeQualityVtk(mesh, results, vtk);
                os << "Wrote the quality fields and failing cells/faces to " << vtk.string()
                   << "\n\n";
            }
            os << "Mesh read in " << readSeconds << " s, checked in " << checkSeconds << " s\n";
            os.precision(oldPrecision);
            return results.meshOK() ? 0 : 1;
        });
}
