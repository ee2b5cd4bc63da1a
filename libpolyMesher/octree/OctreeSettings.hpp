// OctreeSettings: the meshDict keywords that shape the octree (sizes, refinement
// sources, automatic refinement, locationInMesh), read and checked before any work so
// that bad settings stop with a FatalError naming the file and line. Keywords keep
// cfMesh's names and meaning; etc/meshDict documents every one with its default.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"

namespace pm
{
class Dictionary;

// How fine a refinement source wants the leaves it touches: either a cell size or a
// number of levels below the maxCellSize level (cfMesh: additionalRefinementLevels
// wins when both are given), within refinementThickness of the source.
struct SizeRequest
{
    double cellSize = -1.0;    // > 0 when given
    int additionalLevels = -1; // >= 0 when given
    double thickness = 0.0;    // refinementThickness (0: only leaves touching the source)
};

// localRefinement entry: a patch-name (or face-subset) regular expression.
struct PatchRefinement
{
    std::string pattern;
    SizeRequest size;
    std::string file;
    int line = 0;
};

// objectRefinements entry (cfMesh types; a cylinder is a cone with radius0 == radius1).
struct ObjectRefinement
{
    enum class Type
    {
        box,
        sphere,
        cone,
        line,
        hollowCone
    };
    std::string name;
    Type type = Type::box;
    Point centre = Point::Zero();                  // box, sphere
    Vector lengths = Vector::Zero();               // box: lengthX lengthY lengthZ
    double radius = 0.0;                           // sphere
    Point p0 = Point::Zero(), p1 = Point::Zero();  // cone, line, hollowCone
    double radius0 = 0.0, radius1 = 0.0;           // cone; hollowCone outer radii
    double radius0Inner = 0.0, radius1Inner = 0.0; // hollowCone inner radii
    SizeRequest size;
};

// surfaceMeshRefinement / edgeMeshRefinement entry: another geometry file.
struct FileRefinement
{
    std::string name;
    std::filesystem::path file; // resolved against the case directory
    SizeRequest size;
};

// Automatic refinement (polyMesher keywords, see etc/meshDict). As in cfMesh, giving
// minCellSize switches both on with their defaults; each dictionary may switch its
// kind off or tune it.
struct AutomaticRefinement
{
    bool curvature = false;
    double cellsPerRadius = 2.0;         // leaf size <= radius of curvature / cellsPerRadius
    double curvatureFeatureAngle = 45.0; // degrees; sharper edges are features, not curvature
    bool proximity = false;
    double cellsAcrossGap = 3.0; // thin gap or wall gets at least this many leaves across
    double minCellSize = 0.0;    // the floor of automatic refinement
};

struct OctreeSettings
{
    std::filesystem::path surfaceFile; // resolved against the case directory
    double maxCellSize = 0.0;
    std::optional<double> minCellSize;
    std::optional<double> boundaryCellSize;
    double boundaryThickness = 0.0;               // boundaryCellSizeRefinementThickness
    std::vector<PatchRefinement> localRefinement; // also patchCellSize/subsetCellSize
    std::vector<ObjectRefinement> objects;
    std::vector<FileRefinement> surfaceRefinement;
    std::vector<FileRefinement> edgeRefinement;
    AutomaticRefinement automatic;
    std::optional<Point> locationInMesh;
    std::string source = "meshDict"; // the file the settings came from, for messages

    // Fatal for impossible settings (non-positive sizes, minCellSize above
    // maxCellSize, negative radii or thickness, ...). Called by readOctreeSettings.
    void check() const;
};

// Reads the octree keywords of a meshDict; relative file names are taken from caseDir
// (as cfMesh does). Checks everything (including that the files exist) before
// returning. With warnUnknown, every top-level keyword that is neither an octree
// keyword nor a known keyword of a later stage gets a pm::warning, and known but
// unimplemented keywords (anisotropicSources, ...) get one too.
OctreeSettings readOctreeSettings(const Dictionary& meshDict, const std::filesystem::path& caseDir,
                                  bool warnUnknown = true);

// Top-level meshDict keywords used by the stages after the octree (boundary fitting,
// boundary layers, renaming, workflow). octreeMesh lists them as "not used here".
const std::vector<std::string>& laterStageMeshDictKeywords();
// Top-level keywords the octree reads.
const std::vector<std::string>& octreeMeshDictKeywords();
} // namespace pm
