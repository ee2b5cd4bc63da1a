// surfaceInsidePoint: prints a point deep inside a closed surface, e.g. as the
// locationInMesh of snappyHexMesh for the same geometry (bench/).
#include <iomanip>
#include <iostream>

#include "core/ArgList.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "surface/InsidePoint.hpp"
#include "surface/SurfaceIO.hpp"

using namespace pm;

int main(int argc, char** argv)
{
    ArgList args("surfaceInsidePoint", "Print a point deep inside a closed surface");
    args.addArgument("surfaceFile", "the surface (stl, obj, fms, vtk; optionally .gz)");
    args.addOption("samples", "n", "candidate lattice points per direction (default 16)");
    return runUtility(argc, argv, args,
                      [](const ArgList& a)
                      {
                          const TriSurface surface = readSurface(a.arguments().at(0));
                          const SurfaceSearch search(surface);
                          const int n = static_cast<int>(a.optionScalar("samples", 16));
                          const auto p = deepInsidePoint(search, n);
                          if (!p)
                          {
                              throw FatalError("no point of a " + std::to_string(n) +
                                                   "^3 lattice is inside the surface",
                                               a.arguments().at(0));
                          }
                          info() << "insidePoint " << std::setprecision(12) << '(' << p->x() << ' '
                                 << p->y() << ' ' << p->z() << ")\n";
                          return 0;
                      });
}
