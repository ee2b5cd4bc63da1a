// fitBoundary end to end on a case built here: a hex block template, a sphere and a
// rounded box surface in STL; checks fidelity, validity, thread independence and
// OpenFOAM's checkMesh verdict.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../fitting/TestMeshes.hpp"
#include "TestScratch.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/Projection.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace fs = std::filesystem;
using namespace pm;

namespace
{
void writeText(const fs::path& file, const std::string& text)
{
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
}

std::string foamHeader(const std::string& cls, const std::string& object)
{
    return "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class " + cls + ";\n    object " +
           object + ";\n}\n";
}

void writeStl(const TriSurface& s, const fs::path& file)
{
    std::ostringstream os;
    os.precision(17);
    for (std::size_t p = 0; p < s.patches.size(); ++p)
    {
        os << "solid " << s.patches[p].name << '\n';
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            if (s.trianglePatch[t] != static_cast<label>(p)) continue;
            const auto& tr = s.triangles[t];
            const Vector n = (s.points[tr[1]] - s.points[tr[0]])
                                 .cross(s.points[tr[2]] - s.points[tr[0]])
                                 .normalized();
            os << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
            for (label v : tr)
                os << "   vertex " << s.points[v].x() << ' ' << s.points[v].y() << ' '
                   << s.points[v].z() << '\n';
            os << "  endloop\n endfacet\n";
        }
        os << "endsolid " << s.patches[p].name << '\n';
    }
    writeText(file, os.str());
}

fs::path makeCase(const std::string& name, const TriSurface& surf,
                  const std::string& renameBoundary)
{
    const fs::path dir = pm::test::scratchPath("fitBoundary_" + name);
    fs::remove_all(dir);
    writeText(dir / "system/controlDict",
              foamHeader("dictionary", "controlDict") +
                  "application simpleFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt "
                  "endTime;\nendTime 1;\n"
                  "deltaT 1;\nwriteControl timeStep;\nwriteInterval 1;\n");
    writeText(
        dir / "system/fvSchemes",
        foamHeader("dictionary", "fvSchemes") +
            "ddtSchemes { default steadyState; }\ngradSchemes { default Gauss linear; }\n"
            "divSchemes { default none; }\nlaplacianSchemes { default Gauss linear corrected; }\n"
            "interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n");
    writeText(dir / "system/fvSolution", foamHeader("dictionary", "fvSolution"));
    writeText(dir / "system/meshDict",
              foamHeader("dictionary", "meshDict") +
                  "surfaceFile \"constant/triSurface/geom.stl\";\nmaxCellSize 0.2;\n" +
                  renameBoundary);
    writeStl(surf, dir / "constant/triSurface/geom.stl");
    writePolyMesh(test::hexBlock(10, -1.0, 1.0), dir / "constant/polyMesh");
    return dir;
}

int run(const std::string& cmd)
{
    return std::system((cmd + " > log 2>&1").c_str());
}

std::string readAll(const fs::path& f)
{
    std::ifstream in(f, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

// Fidelity and validity of the written mesh.
void checkFitted(const fs::path& dir, const TriSurface& surf)
{
    const PolyMesh m = readPolyMesh(dir / "constant/polyMesh");
    MeshAddressing addr(m);
    BruteForceNearest nearest(surf);
    const ProjectionResult d = measureBoundaryDistance(m, addr, nearest);
    EXPECT_LT(d.maxRelativeDistance, 0.05);
    const MeshStats st = meshStats(m, addr);
    EXPECT_EQ(st.nInvertedTets, 0);
    std::cout << dir.filename() << ": max distance " << d.maxRelativeDistance
              << " of local size, non-ortho max " << st.maxNonOrtho << " avg " << st.avgNonOrtho
              << ", skewness " << st.maxSkewness << '\n';
}

void checkMeshOk(const fs::path& dir)
{
    if (!fs::exists("/usr/bin/checkMesh"))
        GTEST_SKIP() << "OpenFOAM's /usr/bin/checkMesh is not installed";
    const fs::path log = dir / "log.checkMesh";
    const std::string cmd = "cd " + dir.string() +
                            " && WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh > " +
                            log.string() + " 2>&1";
    std::system(cmd.c_str());
    const std::string text = readAll(log);
    EXPECT_NE(text.find("Mesh OK."), std::string::npos) << text;
}
} // namespace

TEST(FitBoundary, SphereCaseThreadsAndCheckMesh)
{
    const TriSurface sphere = test::icosphere(3, 1.25);
    const fs::path a =
        makeCase("sphereA", sphere, "renameBoundary { defaultName wall; defaultType wall; }\n");
    const fs::path b =
        makeCase("sphereB", sphere, "renameBoundary { defaultName wall; defaultType wall; }\n");
    const std::string bin = PM_BIN_DIR "/fitBoundary";
    ASSERT_EQ(run("cd " + a.string() + " && " + bin + " -threads 1"), 0) << readAll(a / "log");
    ASSERT_EQ(run("cd " + b.string() + " && " + bin + " -threads 2"), 0) << readAll(b / "log");
    for (const char* f : {"points", "faces", "owner", "neighbour", "boundary"})
    {
        EXPECT_EQ(readAll(a / "constant/polyMesh" / f), readAll(b / "constant/polyMesh" / f)) << f;
    }
    const std::string boundary = readAll(a / "constant/polyMesh/boundary");
    EXPECT_NE(boundary.find("wall"), std::string::npos);
    // It ends, as polyMesher does, with the checkMesh summary of what it wrote.
    const std::string log = readAll(a / "log");
    EXPECT_NE(log.find("non-orthogonality max "), std::string::npos) << log;
    EXPECT_NE(log.find("    Mesh OK.\nEnd"), std::string::npos) << log;
    std::cout << log;
    checkFitted(a, sphere);
    checkMeshOk(a);
    fs::remove_all(b);
    fs::remove_all(a);
}

TEST(FitBoundary, RoundedBoxWithRenamedPatches)
{
    const TriSurface box = test::boxSurface(12, 1.15, true);
    const fs::path dir =
        makeCase("roundedBox", box,
                 "renameBoundary\n{\n    defaultName walls;\n    defaultType wall;\n"
                 "    newPatchNames\n    {\n        \"x.*\" { newName inOut; type patch; }\n"
                 "        zMax { type symmetry; }\n    }\n}\n");
    ASSERT_EQ(run("cd " + dir.string() + " && " PM_BIN_DIR "/fitBoundary"), 0)
        << readAll(dir / "log");
    const PolyMesh m = readPolyMesh(dir / "constant/polyMesh");
    ASSERT_EQ(m.patches.size(), 3u);
    EXPECT_EQ(m.patches[0].name, "inOut");
    EXPECT_EQ(m.patches[0].type, "patch");
    EXPECT_EQ(m.patches[1].name, "walls");
    EXPECT_EQ(m.patches[1].type, "wall");
    EXPECT_EQ(m.patches[2].name, "zMax");
    EXPECT_EQ(m.patches[2].type, "symmetry");
    checkFitted(dir, box);
    checkMeshOk(dir);
    fs::remove_all(dir);
}
