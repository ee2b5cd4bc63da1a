// surfaceCheck: reads a surface (the argument, or surfaceFile of system/meshDict) and
// reports what is wrong with it: open and non-manifold edges, duplicate and degenerate
// triangles, orientation disagreements, connected parts, self-intersections.
#include <algorithm>
#include <filesystem>

#include "core/ArgList.hpp"
#include "core/Case.hpp"
#include "core/Dictionary.hpp"
#include "core/Log.hpp"
#include "surface/SurfaceDiagnostics.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfaceParts.hpp"
#include "surface/SurfaceSearch.hpp"

using namespace pm;
namespace fs = std::filesystem;

int main(int argc, char** argv)
{
    ArgList args("surfaceCheck",
                 "Check a surface triangulation: topology (open, non-manifold edges, orientation,\n"
                 "parts), degenerate and duplicate triangles, self-intersections. Without an\n"
                 "argument the surface is surfaceFile of <case>/system/meshDict.");
    args.addArgument("surface", "surface file (.stl .stlb .obj .fms .vtk, optionally .gz)");
    args.addFlag("noSelfIntersection", "skip the self-intersection test");
    args.addOption("writeProblems", "file",
                   "write the problem triangles to this surface file (e.g. problems.vtk)");
    return runUtility(argc, argv, args,
                      [](const ArgList& a)
                      {
                          fs::path file;
                          if (!a.arguments().empty())
                              file = a.arguments().front();
                          else
                          {
                              const Case c(a);
                              file =
                                  c.surfaceFile(c.readMeshDict().get<std::string>("surfaceFile"));
                          }
                          Timer timer;
                          const TriSurface s = readSurface(file);
                          SurfaceDiagnosticsOptions options;
                          options.selfIntersections = !a.found("noSelfIntersection");
                          const SurfaceDiagnostics d = diagnoseSurface(s, options);
                          info() << '\n';
                          printDiagnostics(info(), d);
                          if (d.connectedParts > 1)
                          {
                              // An assembly: which parts overlap, and how much of the surface
                              // is buried inside the union (not boundary of the mesh).
                              const SurfaceSearch search(s);
                              const SurfaceParts parts(s, search);
                              label nClosed = 0, nFluid = 0;
                              for (label p = 0; p < parts.nParts(); ++p)
                                  if (parts.closed(p)) ++nClosed, nFluid += parts.enclosesFluid(p);
                              const std::vector<char> buried = parts.buriedTriangles();
                              info() << "    closed parts                       : " << nClosed
                                     << " (" << nFluid << " enclose fluid, " << nClosed - nFluid
                                     << " nested solid)\n"
                                     << "    triangles buried in other parts    : "
                                     << std::count(buried.begin(), buried.end(), 1) << '\n';
                          }
                          if (const auto out = a.option("writeProblems"))
                          {
                              TriSurface problems;
                              problems.points = s.points;
                              problems.patches = s.patches;
                              for (label t : d.problemTriangles)
                              {
                                  problems.triangles.push_back(s.triangles[t]);
                                  problems.trianglePatch.push_back(s.trianglePatch[t]);
                              }
                              writeSurface(*out, problems);
                          }
                          info() << "\nChecked in " << timer.seconds() << " s, peak memory "
                                 << formatBytes(peakMemoryBytes()) << "\n";
                          return 0;
                      });
}
