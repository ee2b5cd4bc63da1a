// octreeBench: builds the octree (and, with -template, the tetrahedral template) of a
// case with 1 and 2 threads and prints leaves per second, tetrahedra per second and
// peak bytes per tetrahedron. Usage: octreeBench <caseDir> [-template]
#include <tbb/global_control.h>

#include <cstring>
#include <filesystem>
#include <iostream>

#include "core/Dictionary.hpp"
#include "core/Log.hpp"
#include "octree/Octree.hpp"
#include "surface/SurfaceIO.hpp"
#ifdef PM_BENCH_TEMPLATE
#include "template/TetTemplate.hpp"
#endif

using namespace pm;

int main(int argc, char** argv)
{
    if (argc < 2)
    {
        std::cerr << "usage: octreeBench <caseDir>\n";
        return 1;
    }
    const std::filesystem::path caseDir = argv[1];
    setInfoQuiet(true);
    const Dictionary dict = Dictionary::readFile(caseDir / "system" / "meshDict");
    const OctreeSettings settings = readOctreeSettings(dict, caseDir, false);
    const TriSurface surface = readSurface(settings.surfaceFile);
    const RefinementGeometry extra = loadRefinementGeometry(settings);
    std::cout << "case " << caseDir.string() << ": " << surface.nTriangles() << " triangles\n"
              << "threads  leaves    kept      octree s  leaves/s"
#ifdef PM_BENCH_TEMPLATE
              << "   tets      template s  tets/s     peak B/tet"
#endif
              << "   peak memory\n";
    for (int threads : {1, 2})
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
        const Timer t;
        Octree octree(surface, settings, extra);
        octree.build();
        const OctreeLeaves leaves = octree.keptLeaves();
        const double s = t.seconds();
        std::cout << threads << "        " << octree.nLeaves() << "  " << leaves.size() << "  " << s
                  << "  " << octree.nLeaves() / s;
#ifdef PM_BENCH_TEMPLATE
        const Timer tt;
        const TetTemplate tets = buildTetTemplate(leaves);
        const double st = tt.seconds();
        std::cout << "  " << tets.nTets() << "  " << st << "  " << tets.nTets() / st << "  "
                  << double(peakMemoryBytes()) / tets.nTets();
#endif
        std::cout << "  " << formatBytes(peakMemoryBytes()) << "\n";
    }
    return 0;
}
