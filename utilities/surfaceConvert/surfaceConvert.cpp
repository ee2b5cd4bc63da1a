// surfaceConvert: reads a surface in any supported format and writes it in another
// (by extension), e.g. an FMS for tools that only read STL.
#include "core/ArgList.hpp"
#include "core/Log.hpp"
#include "surface/SurfaceIO.hpp"

using namespace pm;

int main(int argc, char** argv)
{
    ArgList args("surfaceConvert", "Convert a surface between stl, obj, fms and vtk (+ .gz)");
    args.addArgument("input", "surface to read");
    args.addArgument("output", "surface to write; the format follows the extension");
    args.addFlag("binary", "write binary STL (one patch)");
    return runUtility(argc, argv, args,
                      [](const ArgList& a)
                      {
                          const TriSurface surface = readSurface(a.arguments().at(0));
                          SurfaceWriteOptions options;
                          options.binary = a.found("binary");
                          writeSurface(a.arguments().at(1), surface, options);
                          info() << "Wrote " << a.arguments().at(1) << ": " << surface.nTriangles()
                                 << " triangles, " << surface.patches.size() << " patches\n";
                          return 0;
                      });
}
