// MeshQuality: every figure of OpenFOAM v1912's checkMesh (mesh stats, cell types,
// topology, patch topology, geometry, and the -allGeometry / -allTopology extras),
// computed with OpenFOAM's definitions and thresholds. checkMeshQuality() only
// computes; MeshCheckReport prints the results as OpenFOAM's log or as JSON.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "mesh/PolyMesh.hpp"
#include "quality/MeshGeometry.hpp"

namespace pm
{
struct CheckMeshOptions
{
    bool allGeometry = false;
    bool allTopology = false;
    bool keepFields = false; // keep the per-face / per-cell quality fields (for -writeVTK)
};

// A cellSet / faceSet / pointSet as checkMesh writes them (sorted labels).
struct MeshSet
{
    enum class Kind
    {
        cell,
        face,
        point
    };
    Kind kind = Kind::cell;
    std::vector<label> items;
};

struct PatchTopology
{
    std::string name;
    std::string type;
    label nFaces = 0;
    label nPoints = 0;
    std::string topology;              // "ok (non-closed singly connected)", "ok (empty)", ...
    std::vector<std::string> messages; // printed before the row (non-manifold points)
    bool hasBox = false;
    BoundBox box;
};

struct CheckMeshResults
{
    CheckMeshOptions options;

    // Mesh stats
    label nPoints = 0;
    label nInternalPoints = -1; // -1: internal and boundary points are mixed
    label nEdges = -1;          // only with allTopology on point-ordered meshes
    label nInternalEdges = 0;
    label nInternal0Edges = 0; // internal edges with no boundary point
    label nInternal1Edges = 0; // ... with one
    label nFaces = 0;
    label nInternalFaces = 0;
    label nCells = 0;
    scalar facesPerCell = 0;
    label nPatches = 0;
    label nPointZones = 0;
    label nFaceZones = 0;
    label nCellZones = 0;

    // Cell types
    label nHex = 0, nPrism = 0, nWedge = 0, nPyr = 0, nTetWedge = 0, nTet = 0, nPoly = 0;
    std::map<label, label> polyhedraByFaces;

    // Topology
    bool boundaryDefinitionOK = true;
    std::vector<std::string> boundaryMessages;
    bool emptyNot1Dor2D = false;
    label nUnusedByFaces = 0;
    label nUnusedByCells = 0;
    bool upperTriangularOK = true;
    label nMultipleInbetween = 0;
    label nFaceVertexErrors = 0;
    label nZipUpOpenCells = 0;
    label nBaffleFaces = 0;
    label nDuplicateFaces = 0;
    label nNonConsecutiveFaces = 0;
    label nRegions = 0;
    std::vector<label> cellToRegion;
    std::vector<char> regionDisconnected;
    std::vector<label> regionSizes;
    std::vector<PatchTopology> patches;

    // Geometry
    BoundBox bounds;
    std::array<int, 3> geometricD{1, 1, 1}; // 1 = geometric direction, 0 = empty/wedge
    std::array<int, 3> solutionD{1, 1, 1};
    int nGeometricD = 3;
    int nSolutionD = 3;
    struct WedgeInfo
    {
        std::string name;
        scalar angleDeg = 0;
    };
    std::vector<WedgeInfo> wedges;
    std::string wedgeError; // empty when the wedges are fine
    bool edgeAlignmentChecked = false;
    label nNonAlignedEdges = 0;
    Vector boundaryOpenness = Vector::Zero();
    bool boundaryOpennessOK = true;
    scalar maxCellOpenness = 0;
    label nOpenCells = 0;
    scalar maxAspectRatio = 0;
    label nHighAspectCells = 0;
    scalar minFaceArea = 0, maxFaceArea = 0;
    scalar minVolume = 0, maxVolume = 0, totalVolume = 0;
    label nNegativeVolumeCells = 0;
    bool haveNonOrth = false;
    scalar maxNonOrth = 0, avgNonOrth = 0;
    label nSevereNonOrth = 0;
    label nNonOrthErrors = 0;
    label nPyramidErrors = 0;
    scalar maxSkewness = 0;
    label nHighSkewFaces = 0;
    scalar coupledAvgMismatch = 0;
    label nCoupledPointErrorFaces = 0;

    // -allGeometry
    label nFaceTetErrors = 0;
    scalar minEdgeLength = 0, maxEdgeLength = 0;
    label nShortEdgePoints = 0;
    label nNearPoints = 0; // points in the shortEdges set after the nearness check
    scalar nearDistance = 0;
    label nConcaveFaces = 0;
    scalar maxConcaveAngle = 0;
    bool haveFlatness = false;
    scalar minFlatness = 0, avgFlatness = 0;
    label nWarpedFaces = 0;
    scalar minDeterminant = 0, avgDeterminant = 0;
    label nUnderdeterminedCells = 0;
    label nConcaveCells = 0;
    bool haveWeights = false;
    scalar minWeight = 0, avgWeight = 0;
    label nLowWeightFaces = 0;
    scalar minVolRatio = 0, avgVolRatio = 0;
    label nLowVolRatioFaces = 0;

    // Verdict: ids of the counted failures (parse_checkmesh.py names) and warnings.
    std::vector<std::string> failedChecks;
    std::vector<std::string> warnings;
    bool meshOK() const { return failedChecks.empty(); }

    // The sets checkMesh writes, by name (nonOrthoFaces, skewFaces, ...).
    std::map<std::string, MeshSet> sets;
    const MeshSet* set(const std::string& name) const;

    // Quality fields (options.keepFields): per face and per cell.
    std::vector<scalar> faceNonOrthogonality; // degrees, 0 on uncoupled boundary faces
    std::vector<scalar> faceSkewness;
    std::vector<scalar> cellVolume;
    std::vector<scalar> cellAspectRatio;
    std::vector<scalar> cellOpenness;
    std::vector<scalar> cellDeterminant; // allGeometry only
};

// OpenFOAM's cell shape recognition (hex, prism, wedge, pyramid, tetWedge, tet) by
// face count, face sizes and number of distinct vertices.
enum class CellShape
{
    hex,
    prism,
    wedge,
    pyramid,
    tetWedge,
    tet,
    polyhedron
};
CellShape cellShape(const PolyMesh& mesh, const CellFaceAddressing& cells, label c,
                    std::vector<label>& work);

// Tetrahedron quality as OpenFOAM's tetrahedron::quality(): signed volume over the
// volume of the regular tetrahedron with the same circumradius.
scalar tetQuality(const Point& a, const Point& b, const Point& c, const Point& d);

// Runs every check. The mesh must be consistent (as readPolyMesh guarantees).
CheckMeshResults checkMeshQuality(const PolyMesh& mesh, const CheckMeshOptions& options = {});
} // namespace pm
