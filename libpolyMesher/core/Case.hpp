// Case: the paths of a case directory (system/meshDict, constant/polyMesh, ...) as
// every utility finds them from -case DIR, and the few OpenFOAM files
// (controlDict, fvSchemes, fvSolution) a case needs before OpenFOAM's own tools,
// checkMesh among them, will open it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/Dictionary.hpp"

namespace pm
{
class ArgList;

class Case
{
public:
    explicit Case(std::filesystem::path root = ".");
    explicit Case(const ArgList& args); // from -case (default ".")

    const std::filesystem::path& root() const { return root_; }
    std::filesystem::path systemDir() const { return root_ / "system"; }
    std::filesystem::path constantDir() const { return root_ / "constant"; }
    std::filesystem::path meshDictFile() const { return systemDir() / "meshDict"; }
    std::filesystem::path controlDictFile() const { return systemDir() / "controlDict"; }
    std::filesystem::path polyMeshDir() const { return constantDir() / "polyMesh"; }
    std::filesystem::path triSurfaceDir() const { return constantDir() / "triSurface"; }

    // system/meshDict; fatal (naming the case) when it is missing.
    Dictionary readMeshDict() const;

    // Where a meshDict's surfaceFile is: an absolute path as it is; a relative one
    // relative to the case directory (cfMesh's rule), else in constant/triSurface.
    // Fatal, naming the places looked at, when none exists.
    std::filesystem::path surfaceFile(const std::string& name) const;

    // Whether constant/polyMesh holds a mesh (faces or faces.gz).
    bool hasPolyMesh() const;

    // Writes system/controlDict, fvSchemes and fvSolution where they are missing, so
    // that OpenFOAM's tools accept the case; existing files are left alone. Returns the
    // files written.
    std::vector<std::filesystem::path> writeOpenFoamFiles() const;

    // The minimal dictionaries writeOpenFoamFiles() writes (FoamFile header included).
    static Dictionary defaultControlDict();
    static Dictionary defaultFvSchemes();
    static Dictionary defaultFvSolution();

private:
    std::filesystem::path root_;
};
} // namespace pm
