#include "core/Case.hpp"

#include "core/ArgList.hpp"
#include "core/Error.hpp"

namespace pm
{
namespace
{
Dictionary withHeader(const std::string& object)
{
    Dictionary d;
    Dictionary& header = d.addDict("FoamFile");
    header.add("version", "2.0");
    header.add("format", "ascii");
    header.add("class", "dictionary");
    header.add("location", "\"system\"");
    header.add("object", object);
    return d;
}

bool pathExists(const std::filesystem::path& p)
{
    std::error_code ec;
    return std::filesystem::exists(p, ec);
}
} // namespace

Case::Case(std::filesystem::path root) : root_(std::move(root)) {}

Case::Case(const ArgList& args) : root_(args.caseDir()) {}

Dictionary Case::readMeshDict() const
{
    const std::filesystem::path file = meshDictFile();
    if (!pathExists(file))
        fatal("cannot find system/meshDict in case '" + root_.string() + "' (looked for " +
              file.string() + ")");
    return Dictionary::readFile(file);
}

std::filesystem::path Case::surfaceFile(const std::string& name) const
{
    const std::filesystem::path given(name);
    if (name.empty()) fatal("empty surfaceFile name in case '" + root_.string() + "'");
    if (given.is_absolute())
    {
        if (!pathExists(given)) fatal("surface file '" + name + "' does not exist");
        return given;
    }
    const std::filesystem::path inCase = root_ / given;
    if (pathExists(inCase)) return inCase;
    const std::filesystem::path inTriSurface = triSurfaceDir() / given;
    if (pathExists(inTriSurface)) return inTriSurface;
    fatal("surface file '" + name + "' not found: looked for " + inCase.string() + " and " +
          inTriSurface.string());
}

bool Case::hasPolyMesh() const
{
    return pathExists(polyMeshDir() / "faces") || pathExists(polyMeshDir() / "faces.gz");
}

Dictionary Case::defaultControlDict()
{
    Dictionary d = withHeader("controlDict");
    d.add("application", "polyMesher");
    d.add("startFrom", "latestTime");
    d.add("startTime", label(0));
    d.add("stopAt", "endTime");
    d.add("endTime", label(1));
    d.add("deltaT", label(1));
    d.add("writeControl", "timeStep");
    d.add("writeInterval", label(1));
    d.add("purgeWrite", label(0));
    d.add("writeFormat", "binary");
    d.add("writePrecision", label(12));
    d.add("writeCompression", "off");
    d.add("timeFormat", "general");
    d.add("timePrecision", label(6));
    d.add("runTimeModifiable", "false");
    return d;
}

Dictionary Case::defaultFvSchemes()
{
    Dictionary d = withHeader("fvSchemes");
    d.addDict("ddtSchemes").add("default", "steadyState");
    d.addDict("gradSchemes").add("default", "Gauss linear");
    d.addDict("divSchemes").add("default", "none");
    d.addDict("laplacianSchemes").add("default", "Gauss linear corrected");
    d.addDict("interpolationSchemes").add("default", "linear");
    d.addDict("snGradSchemes").add("default", "corrected");
    return d;
}

Dictionary Case::defaultFvSolution()
{
    Dictionary d = withHeader("fvSolution");
    d.addDict("solvers");
    d.addDict("SIMPLE").add("nNonOrthogonalCorrectors", label(0));
    return d;
}

std::vector<std::filesystem::path> Case::writeOpenFoamFiles() const
{
    std::vector<std::filesystem::path> written;
    const std::pair<const char*, Dictionary (*)()> files[] = {
        {"controlDict", &Case::defaultControlDict},
        {"fvSchemes", &Case::defaultFvSchemes},
        {"fvSolution", &Case::defaultFvSolution},
    };
    for (const auto& [name, make] : files)
    {
        const std::filesystem::path file = systemDir() / name;
        if (pathExists(file)) continue;
        make().writeFile(file);
        written.push_back(file);
    }
    return written;
}
} // namespace pm
