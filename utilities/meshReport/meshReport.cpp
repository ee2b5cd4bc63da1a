// meshReport: the quality of constant/polyMesh as pictures in <case>/report/:
// histograms of non-orthogonality, skewness, cell size, vertices per face and faces
// per cell, a planar cut coloured by a cell field, and index.html with the headline
// figures. Open report/index.html in a browser.
#include <filesystem>
#include <iostream>

#include "core/ArgList.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshIO.hpp"
#include "quality/MeshQuality.hpp"
#include "quality/QualityReport.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv)
{
    pm::restartWithHugePages(argv);
    pm::ArgList args("meshReport", "Writes a picture report of the mesh quality (SVG "
                                   "histograms, a planar cut, index.html) into <case>/report");
    args.addOption("cut", "x|y|z", "normal of the cut plane (default z)");
    args.addOption("at", "value", "position of the cut plane (default: bounding-box centre)");
    args.addOption("field", "name",
                   "colour of the cut: nonOrthogonality (default), skewness or size");
    args.addOption("dir", "DIR", "write the report here instead of <case>/report");

    return pm::runUtility(
        argc, argv, args,
        [&](const pm::ArgList& a)
        {
            const fs::path caseDir = a.caseDir();
            const fs::path polyMeshDir = caseDir / "constant" / "polyMesh";
            std::ostream& os = pm::info();

            pm::QualityReportOptions options;
            options.cutAxis = pm::axisFromName(a.option("cut").value_or("z"));
            if (a.found("at")) options.cutAt = a.optionScalar("at", 0);
            options.field = a.option("field").value_or("nonOrthogonality");
            options.title = fs::absolute(caseDir).lexically_normal().filename().string();
            if (options.title.empty()) options.title = caseDir.string();
            const fs::path reportDir =
                a.option("dir") ? fs::path(*a.option("dir")) : caseDir / "report";

            const pm::PolyMesh mesh = pm::readPolyMesh(polyMeshDir);
            pm::requireReportableMesh(mesh, polyMeshDir.string());

            pm::Timer timer;
            pm::CheckMeshOptions check;
            check.keepFields = true;
            const pm::CheckMeshResults results = pm::checkMeshQuality(mesh, check);
            os << "Checked in " << timer.seconds() << " s: max non-orthogonality "
               << results.maxNonOrth << ", average " << results.avgNonOrth << ", max skewness "
               << results.maxSkewness << ", "
               << (results.meshOK() ? "Mesh OK" : "mesh checks failed") << "\n";

            timer.reset();
            const pm::QualityReportSummary summary =
                pm::writeQualityReport(mesh, results, reportDir, options);
            os << "Cut "
               << "xyz"[options.cutAxis] << " = " << summary.cutAt << ": " << summary.nCutCells
               << " cells, " << summary.nCutSegments << " face segments\n";
            os << "Wrote the report in " << timer.seconds() << " s (peak memory "
               << pm::formatBytes(pm::peakMemoryBytes()) << "):\n";
            for (const fs::path& f : summary.files)
                os << "    " << f.string() << " (" << pm::formatBytes(fs::file_size(f)) << ")\n";
            os << "Open " << summary.files.front().string() << " in a browser.\n\n";
            return 0;
        });
}
