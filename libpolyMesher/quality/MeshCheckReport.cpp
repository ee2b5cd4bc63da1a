#include "quality/MeshCheckReport.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "core/Error.hpp"

namespace pm
{
namespace
{
// Number formatting of OpenFOAM's Info stream: general format, `precision` digits.
class Fmt
{
public:
    explicit Fmt(int precision) : precision_(precision) {}
    std::string operator()(scalar v) const
    {
        std::ostringstream os;
        os.precision(precision_);
        os << v;
        return os.str();
    }
    std::string vec(const Vector& v) const
    {
        // Appends rather than a chain of operator+, which trips GCC 12's -Wrestrict.
        std::string out = "(";
        out.append((*this)(v.x())).append(" ").append((*this)(v.y())).append(" ");
        return out.append((*this)(v.z())).append(")");
    }
    std::string box(const BoundBox& b) const { return vec(b.min) + " " + vec(b.max); }

private:
    int precision_;
};

std::string dirs(const std::array<int, 3>& d)
{
    std::string out = "(";
    out.append(std::to_string(d[0])).append(" ").append(std::to_string(d[1])).append(" ");
    return out.append(std::to_string(d[2])).append(")");
}

// "[a, b, c]", appended piecewise (a chain of operator+ trips GCC 12's -Wrestrict).
template <class Triple> std::string jsonIntTriple(const Triple& d)
{
    std::string out = "[";
    out.append(std::to_string(d[0])).append(", ").append(std::to_string(d[1])).append(", ");
    return out.append(std::to_string(d[2])).append("]");
}

label setSize(const CheckMeshResults& r, const std::string& name)
{
    const MeshSet* s = r.set(name);
    return s ? static_cast<label>(s->items.size()) : 0;
}

bool failed(const CheckMeshResults& r, const std::string& id)
{
    for (const auto& f : r.failedChecks)
        if (f == id) return true;
    return false;
}
} // namespace

void writeCheckMeshLog(std::ostream& os, const CheckMeshResults& r, const ReportOptions& opt)
{
    const Fmt f(opt.precision);
    const bool allT = r.options.allTopology;
    const bool allG = r.options.allGeometry;
    auto writing = [&](const std::string& setName, const std::string& what)
    {
        const label n = setSize(r, setName);
        if (n > 0) os << "  <<Writing " << n << " " << what << " to set " << setName << "\n";
    };

    // ---------------------------------------------------------------- stats
    os << "Mesh stats\n";
    os << "    points:           " << r.nPoints << "\n";
    if (r.nInternalPoints >= 0)
    {
        os << "    internal points:  " << r.nInternalPoints << "\n";
        if (allT && r.nEdges >= 0)
        {
            os << "    edges:            " << r.nEdges << "\n";
            os << "    internal edges:   " << r.nInternalEdges << "\n";
            os << "    internal edges using one boundary point:   "
               << r.nInternal1Edges - r.nInternal0Edges << "\n";
            os << "    internal edges using two boundary points:  "
               << r.nInternalEdges - r.nInternal1Edges << "\n";
        }
    }
    os << "    faces:            " << r.nFaces << "\n";
    os << "    internal faces:   " << r.nInternalFaces << "\n";
    os << "    cells:            " << r.nCells << "\n";
    os << "    faces per cell:   " << f(r.facesPerCell) << "\n";
    os << "    boundary patches: " << r.nPatches << "\n";
    os << "    point zones:      " << r.nPointZones << "\n";
    os << "    face zones:       " << r.nFaceZones << "\n";
    os << "    cell zones:       " << r.nCellZones << "\n\n";

    os << "Overall number of cells of each type:\n";
    os << "    hexahedra:     " << r.nHex << "\n";
    os << "    prisms:        " << r.nPrism << "\n";
    os << "    wedges:        " << r.nWedge << "\n";
    os << "    pyramids:      " << r.nPyr << "\n";
    os << "    tet wedges:    " << r.nTetWedge << "\n";
    os << "    tetrahedra:    " << r.nTet << "\n";
    os << "    polyhedra:     " << r.nPoly << "\n";
    // OpenFOAM sets std::ios::right here and later only adds std::ios::left, which
    // leaves the patch table right-aligned: reproduce that.
    const bool rightAligned = r.nPoly > 0;
    if (r.nPoly > 0)
    {
        os << "    Breakdown of polyhedra by number of faces:\n";
        os << "        faces   number of cells\n";
        for (const auto& [nFaces, n] : r.polyhedraByFaces)
            os << std::right << std::setw(13) << nFaces << "   " << n << "\n";
    }
    os << "\n";

    // ---------------------------------------------------------------- topology
    os << "Checking topology...\n";
    if (r.boundaryDefinitionOK)
        os << "    Boundary definition OK.\n";
    else
        for (const auto& m : r.boundaryMessages) os << " ***" << m << "\n";
    if (r.emptyNot1Dor2D)
        os << " ***Total number of faces on empty patches is not divisible by the number of "
              "cells in the mesh. Hence this mesh is not 1D or 2D.\n";
    if (setSize(r, "illegalCells") > 0)
    {
        os << "    Illegal cells (less than 4 faces or out of range faces) found,  number of "
              "cells: "
           << setSize(r, "illegalCells") << "\n";
        writing("illegalCells", "illegal cells");
    }
    else
    {
        os << "    Cell to face addressing OK.\n";
    }
    if (r.nUnusedByFaces || r.nUnusedByCells)
    {
        os << " ***Unused points found in the mesh, number unused by faces: " << r.nUnusedByFaces
           << " number unused by cells: " << r.nUnusedByCells << "\n";
        writing("unusedPoints", "unused points");
    }
    else
    {
        os << "    Point usage OK.\n";
    }
    if (r.nMultipleInbetween > 0)
        os << "  <<Found " << r.nMultipleInbetween
           << " neighbouring cells with multiple inbetween faces.\n";
    if (r.upperTriangularOK)
        os << "    Upper triangular ordering OK.\n";
    else
        os << " ***Faces not in upper triangular order.\n";
    writing("upperTriangularFace", "unordered faces");
    if (r.nFaceVertexErrors)
    {
        os << "    Faces with invalid vertex labels found,  number of faces: "
           << r.nFaceVertexErrors << "\n";
        writing("outOfRangeFaces", "faces with out-of-range or duplicate vertices");
    }
    else
    {
        os << "    Face vertices OK.\n";
    }
    if (allT)
    {
        if (r.nZipUpOpenCells)
        {
            os << " ***Open cells found, number of cells: " << r.nZipUpOpenCells
               << ". This problem may be fixable using the zipUpMesh utility.\n";
            writing("zipUpCells", "cells with over used edges");
        }
        else
        {
            os << "    Topological cell zip-up check OK.\n";
        }
        if (r.nBaffleFaces)
            os << "    Number of identical duplicate faces (baffle faces): " << r.nBaffleFaces
               << "\n";
        if (r.nDuplicateFaces || r.nNonConsecutiveFaces)
        {
            if (r.nDuplicateFaces)
                os << "  <<Number of duplicate (not baffle) faces found: " << r.nDuplicateFaces
                   << ". This might indicate a problem.\n";
            if (r.nNonConsecutiveFaces)
                os << "  <<Number of faces with non-consecutive shared points: "
                   << r.nNonConsecutiveFaces << ". This might indicate a problem.\n";
        }
        else
        {
            os << "    Face-face connectivity OK.\n";
        }
        writing("edgeFaces", "faces with non-standard edge connectivity");
        writing("oneInternalFaceCells", "cells with zero or one non-boundary face");
        writing("twoInternalFacesCells", "cells with two non-boundary faces");
    }
    if (r.nRegions <= 1)
    {
        os << "    Number of regions: " << r.nRegions << " (OK).\n";
    }
    else
    {
        os << "   *Number of regions: " << r.nRegions << "\n";
        os << "    The mesh has multiple regions which are not connected by any face.\n";
        os << "  <<Writing region information to constant/cellToRegion\n";
        for (label i = 0; i < r.nRegions; ++i)
        {
            os << "  <<Writing region " << i;
            if (allT)
                os << (r.regionDisconnected[i] ? " (fully disconnected)" : " (point connected)");
            os << " with " << r.regionSizes[i] << " cells to cellSet region" << i << "\n";
        }
        writing("multiRegionPoints", "points that are in multiple regions");
    }

    os << "\nChecking patch topology for multiply connected surfaces...\n";
    {
        auto align = [&](std::ostream& s) -> std::ostream&
        { return rightAligned ? s << std::right : s << std::left; };
        os << "    ";
        align(os) << std::setw(20) << "Patch" << std::setw(9) << "Faces" << std::setw(9) << "Points"
                  << std::setw(34) << "Surface topology";
        if (allG) os << " Bounding box";
        os << "\n";
        for (const PatchTopology& p : r.patches)
        {
            for (const auto& m : p.messages) os << m << "\n";
            os << "    ";
            align(os) << std::setw(20) << p.name << std::setw(9) << p.nFaces << std::setw(9)
                      << p.nPoints << std::setw(34) << p.topology;
            if (allG && p.hasBox) os << " " << f.box(p.box);
            os << "\n";
        }
        os << std::right;
        writing("nonManifoldPoints", "conflicting points");
    }
    os << "\nChecking faceZone topology for multiply connected surfaces...\n";
    if (r.nFaceZones == 0)
        os << "    No faceZones found.\n";
    else
        os << "    " << r.nFaceZones << " faceZones (topology not checked).\n";
    os << "\nChecking basic cellZone addressing...\n";
    if (r.nCellZones == 0)
        os << "    No cellZones found.\n";
    else
        os << "    " << r.nCellZones << " cellZones (addressing not checked).\n";

    // ---------------------------------------------------------------- geometry
    os << "\nChecking geometry...\n";
    os << "    Overall domain bounding box " << f.box(r.bounds) << "\n";
    os << "    Mesh has " << r.nGeometricD << " geometric (non-empty/wedge) directions "
       << dirs(r.geometricD) << "\n";
    os << "    Mesh has " << r.nSolutionD << " solution (non-empty) directions "
       << dirs(r.solutionD) << "\n";
    if (r.nGeometricD < 3)
    {
        for (const auto& w : r.wedges)
            os << "    Wedge " << w.name << " with angle " << f(w.angleDeg) << " degrees\n";
        if (!r.wedgeError.empty())
        {
            os << r.wedgeError << "\n";
        }
        else if (r.edgeAlignmentChecked)
        {
            if (r.nNonAlignedEdges)
            {
                os << " ***Number of edges not aligned with or perpendicular to non-empty "
                      "directions: "
                   << r.nNonAlignedEdges << "\n";
                writing("nonAlignedEdges", "points on non-aligned edges");
            }
            else
            {
                os << "    All edges aligned with or perpendicular to non-empty directions.\n";
            }
        }
    }
    if (r.boundaryOpennessOK)
        os << "    Boundary openness " << f.vec(r.boundaryOpenness) << " OK.\n";
    else
        os << " ***Boundary openness " << f.vec(r.boundaryOpenness)
           << " possible hole in boundary description.\n";
    if (r.nOpenCells)
    {
        os << " ***Open cells found, max cell openness: " << f(r.maxCellOpenness)
           << ", number of open cells " << r.nOpenCells << "\n";
        writing("nonClosedCells", "non closed cells");
    }
    else if (r.nHighAspectCells)
    {
        os << " ***High aspect ratio cells found, Max aspect ratio: " << f(r.maxAspectRatio)
           << ", number of cells " << r.nHighAspectCells << "\n";
    }
    else
    {
        os << "    Max cell openness = " << f(r.maxCellOpenness) << " OK.\n";
        os << "    Max aspect ratio = " << f(r.maxAspectRatio) << " OK.\n";
    }
    writing("highAspectRatioCells", "cells with high aspect ratio");
    if (failed(r, "faceArea"))
    {
        os << " ***Zero or negative face area detected.  Minimum area: " << f(r.minFaceArea)
           << "\n";
        writing("zeroAreaFaces", "zero area faces");
    }
    else
    {
        os << "    Minimum face area = " << f(r.minFaceArea)
           << ". Maximum face area = " << f(r.maxFaceArea) << ".  Face area magnitudes OK.\n";
    }
    if (failed(r, "cellVolume"))
    {
        os << " ***Zero or negative cell volume detected.  Minimum negative volume: "
           << f(r.minVolume) << ", Number of negative volume cells: " << r.nNegativeVolumeCells
           << "\n";
        writing("zeroVolumeCells", "zero volume cells");
    }
    else
    {
        os << "    Min volume = " << f(r.minVolume) << ". Max volume = " << f(r.maxVolume)
           << ".  Total volume = " << f(r.totalVolume) << ".  Cell volumes OK.\n";
    }
    if (r.haveNonOrth)
        os << "    Mesh non-orthogonality Max: " << f(r.maxNonOrth)
           << " average: " << f(r.avgNonOrth) << "\n";
    if (r.nSevereNonOrth)
        os << "   *Number of severely non-orthogonal (> 70 degrees) faces: " << r.nSevereNonOrth
           << ".\n";
    if (r.nNonOrthErrors)
        os << " ***Number of non-orthogonality errors: " << r.nNonOrthErrors << ".\n";
    else
        os << "    Non-orthogonality check OK.\n";
    writing("nonOrthoFaces", "non-orthogonal faces");
    if (r.nPyramidErrors)
    {
        os << " ***Error in face pyramids: " << r.nPyramidErrors
           << " faces are incorrectly oriented.\n";
        writing("wrongOrientedFaces", "faces with incorrect orientation");
    }
    else
    {
        os << "    Face pyramids OK.\n";
    }
    if (r.nHighSkewFaces)
    {
        os << " ***Max skewness = " << f(r.maxSkewness) << ", " << r.nHighSkewFaces
           << " highly skew faces detected which may impair the quality of the results\n";
        writing("skewFaces", "skew faces");
    }
    else
    {
        os << "    Max skewness = " << f(r.maxSkewness) << " OK.\n";
    }
    if (r.nCoupledPointErrorFaces)
    {
        os << "  **Error in coupled point location: " << r.nCoupledPointErrorFaces
           << " faces have their 0th or consecutive vertex not opposite their coupled "
              "equivalent. Average mismatch "
           << f(r.coupledAvgMismatch) << ".\n";
        writing("coupledFaces", "faces with incorrectly matched 0th (or consecutive) vertex");
    }
    else
    {
        os << "    Coupled point location match (average " << f(r.coupledAvgMismatch) << ") OK.\n";
    }

    if (allG)
    {
        if (r.nFaceTetErrors)
        {
            os << " ***Error in face tets: " << r.nFaceTetErrors
               << " faces with low quality or negative volume decomposition tets.\n";
            writing("lowQualityTetFaces",
                    "faces with low quality or negative volume decomposition tets");
        }
        else
        {
            os << "    Face tets OK.\n";
        }
        if (r.nShortEdgePoints)
        {
            os << "   *Edges too small, min/max edge length = " << f(r.minEdgeLength) << " "
               << f(r.maxEdgeLength) << ", number too small: " << r.nShortEdgePoints << "\n";
            writing("shortEdges", "points on short edges");
        }
        else
        {
            os << "    Min/max edge length = " << f(r.minEdgeLength) << " " << f(r.maxEdgeLength)
               << " OK.\n";
        }
        if (r.nNearPoints)
            os << "  <<Writing " << r.nNearPoints << " near (closer than " << f(r.nearDistance)
               << " apart) points to set nearPoints\n";
        if (r.nConcaveFaces)
        {
            os << "   *There are " << r.nConcaveFaces
               << " faces with concave angles between consecutive edges. Max concave angle = "
               << f(r.maxConcaveAngle) << " degrees.\n";
            writing("concaveFaces", "faces with concave angles");
        }
        else
        {
            os << "    All angles in faces OK.\n";
        }
        if (r.haveFlatness)
            os << "    Face flatness (1 = flat, 0 = butterfly) : min = " << f(r.minFlatness)
               << "  average = " << f(r.avgFlatness) << "\n";
        if (r.nWarpedFaces)
        {
            os << "   *There are " << r.nWarpedFaces
               << " faces with ratio between projected and actual area < 0.8\n";
            os << "    Minimum ratio (minimum flatness, maximum warpage) = " << f(r.minFlatness)
               << "\n";
            writing("warpedFaces", "warped faces");
        }
        else
        {
            os << "    All face flatness OK.\n";
        }
        os << "    Cell determinant (wellposedness) : minimum: " << f(r.minDeterminant)
           << " average: " << f(r.avgDeterminant) << "\n";
        if (r.nUnderdeterminedCells)
        {
            os << " ***Cells with small determinant (< 0.001) found, number of cells: "
               << r.nUnderdeterminedCells << "\n";
            writing("underdeterminedCells", "under-determined cells");
        }
        else
        {
            os << "    Cell determinant check OK.\n";
        }
        if (r.nConcaveCells)
        {
            os << " ***Concave cells (using face planes) found, number of cells: "
               << r.nConcaveCells << "\n";
            writing("concaveCells", "concave cells");
        }
        else
        {
            os << "    Concave cell check OK.\n";
        }
        if (r.haveWeights)
            os << "    Face interpolation weight : minimum: " << f(r.minWeight)
               << " average: " << f(r.avgWeight) << "\n";
        if (r.nLowWeightFaces)
        {
            os << " ***Faces with small interpolation weight (< 0.05) found, number of faces: "
               << r.nLowWeightFaces << "\n";
            writing("lowWeightFaces", "faces with low interpolation weights");
        }
        else
        {
            os << "    Face interpolation weight check OK.\n";
        }
        if (r.haveWeights)
            os << "    Face volume ratio : minimum: " << f(r.minVolRatio)
               << " average: " << f(r.avgVolRatio) << "\n";
        if (r.nLowVolRatioFaces)
        {
            os << " ***Faces with small volume ratio (< 0.01) found, number of faces: "
               << r.nLowVolRatioFaces << "\n";
            writing("lowVolRatioFaces", "faces with low volume ratio cells");
        }
        else
        {
            os << "    Face volume ratio check OK.\n";
        }
    }

    if (r.meshOK())
        os << "\nMesh OK.\n\n";
    else
        os << "\nFailed " << r.failedChecks.size() << " mesh checks.\n\n";
    os.flush();
}

// ------------------------------------------------------------------------- JSON
namespace
{
class Json
{
public:
    std::string str() const { return os_.str(); }
    void raw(const std::string& s) { os_ << s; }
    static std::string num(scalar v)
    {
        if (!std::isfinite(v)) return std::isnan(v) ? "\"nan\"" : (v > 0 ? "\"inf\"" : "\"-inf\"");
        std::ostringstream o;
        o.precision(17);
        o << v;
        std::string s = o.str();
        // JSON needs a digit before an exponent and accepts 1e-05; make integers floats
        // where the schema holds floats so Python reads them back as floats.
        if (s.find_first_of(".eE") == std::string::npos) s += ".0";
        return s;
    }
    static std::string num(label v) { return std::to_string(v); }
    static std::string str(const std::string& s)
    {
        std::string out = "\"";
        for (char c : s)
        {
            if (c == '"' || c == '\\')
                out += '\\', out += c;
            else if (c == '\n')
                out += "\\n";
            else
                out += c;
        }
        return out + "\"";
    }
    static std::string boolean(bool b) { return b ? "true" : "false"; }
    static std::string vec(const Vector& v)
    {
        std::string out = "[";
        out.append(num(v.x())).append(", ").append(num(v.y())).append(", ");
        return out.append(num(v.z())).append("]");
    }
    static std::string box(const BoundBox& b)
    {
        return "{\"min\": " + vec(b.min) + ", \"max\": " + vec(b.max) + "}";
    }

private:
    std::ostringstream os_;
};

// Builds one "key": value list.
class Obj
{
public:
    Obj& add(const std::string& key, const std::string& value)
    {
        items_.push_back(Json::str(key) + ": " + value);
        return *this;
    }
    std::string str(int indent) const
    {
        if (items_.empty()) return "{}";
        const std::string pad(indent + 1, ' ');
        std::string s = "{\n";
        for (std::size_t i = 0; i < items_.size(); ++i)
            s += pad + items_[i] + (i + 1 < items_.size() ? ",\n" : "\n");
        return s + std::string(indent, ' ') + "}";
    }

private:
    std::vector<std::string> items_;
};

std::string nullOr(bool have, const std::string& v)
{
    return have ? v : "null";
}
} // namespace

std::string checkMeshJson(const CheckMeshResults& r)
{
    using J = Json;
    const bool allT = r.options.allTopology;
    const bool allG = r.options.allGeometry;
    Obj top;
    top.add("format", J::str("checkMesh-json/1"));
    top.add("nPoints", J::num(r.nPoints));
    top.add("nInternalPoints", r.nInternalPoints >= 0 ? J::num(r.nInternalPoints) : "null");
    top.add("nFaces", J::num(r.nFaces));
    top.add("nInternalFaces", J::num(r.nInternalFaces));
    top.add("nCells", J::num(r.nCells));
    top.add("facesPerCell", J::num(r.facesPerCell));
    top.add("nPatches", J::num(r.nPatches));
    top.add("nPointZones", J::num(r.nPointZones));
    top.add("nFaceZones", J::num(r.nFaceZones));
    top.add("nCellZones", J::num(r.nCellZones));
    if (r.nEdges >= 0)
    {
        top.add("nEdges", J::num(r.nEdges));
        top.add("nInternalEdges", J::num(r.nInternalEdges));
    }
    Obj types;
    types.add("hexahedra", J::num(r.nHex)).add("prisms", J::num(r.nPrism));
    types.add("wedges", J::num(r.nWedge)).add("pyramids", J::num(r.nPyr));
    types.add("tetWedges", J::num(r.nTetWedge)).add("tetrahedra", J::num(r.nTet));
    types.add("polyhedra", J::num(r.nPoly));
    top.add("cellTypes", types.str(1));
    Obj poly;
    for (const auto& [n, c] : r.polyhedraByFaces) poly.add(std::to_string(n), J::num(c));
    top.add("polyhedraByNumberOfFaces", poly.str(1));

    auto nz = [&](const std::string& set)
    { return static_cast<label>(r.set(set) ? r.set(set)->items.size() : 0); };
    Obj topo;
    topo.add("boundaryDefinitionOK", J::boolean(r.boundaryDefinitionOK));
    topo.add("cellToFaceAddressingOK", J::boolean(nz("illegalCells") == 0));
    topo.add("nIllegalCells", J::num(nz("illegalCells")));
    topo.add("pointUsageOK", J::boolean(r.nUnusedByFaces == 0 && r.nUnusedByCells == 0));
    topo.add("nUnusedPointsByFaces", J::num(r.nUnusedByFaces));
    topo.add("nUnusedPointsByCells", J::num(r.nUnusedByCells));
    topo.add("upperTriangularOK", J::boolean(r.upperTriangularOK));
    topo.add("nCellsWithMultipleInbetweenFaces", J::num(r.nMultipleInbetween));
    topo.add("faceVerticesOK", J::boolean(r.nFaceVertexErrors == 0));
    topo.add("nFacesInvalidVertices", J::num(r.nFaceVertexErrors));
    topo.add("zipUpOK", allT ? J::boolean(r.nZipUpOpenCells == 0) : "null");
    topo.add("nZipUpOpenCells", allT ? J::num(r.nZipUpOpenCells) : "null");
    topo.add("faceFaceConnectivityOK",
             allT ? J::boolean(r.nDuplicateFaces == 0 && r.nNonConsecutiveFaces == 0) : "null");
    topo.add("nOneInternalFaceCells", allT ? J::num(nz("oneInternalFaceCells")) : "null");
    topo.add("nTwoInternalFacesCells", allT ? J::num(nz("twoInternalFacesCells")) : "null");
    topo.add("nRegions", J::num(r.nRegions));
    topo.add("emptyPatchesNot1Dor2D", J::boolean(r.emptyNot1Dor2D));
    top.add("topology", topo.str(1));

    std::string patches = "[";
    for (std::size_t i = 0; i < r.patches.size(); ++i)
    {
        const PatchTopology& p = r.patches[i];
        Obj o;
        o.add("name", J::str(p.name)).add("nFaces", J::num(p.nFaces));
        o.add("nPoints", J::num(p.nPoints)).add("topology", J::str(p.topology));
        if (allG && p.hasBox) o.add("boundingBox", J::box(p.box));
        patches += (i ? ", " : "") + o.str(2);
    }
    top.add("patches", patches + "]");
    top.add("faceZones", "[]");
    top.add("cellZones", "[]");

    Obj g;
    const bool openCells = r.nOpenCells > 0;
    g.add("boundingBox", J::box(r.bounds));
    g.add("nGeometricDirections", J::num(label(r.nGeometricD)));
    g.add("geometricDirections", jsonIntTriple(r.geometricD));
    g.add("nSolutionDirections", J::num(label(r.nSolutionD)));
    g.add("solutionDirections", jsonIntTriple(r.solutionD));
    Obj wedges;
    for (const auto& w : r.wedges) wedges.add(w.name, J::num(w.angleDeg));
    g.add("wedgeAngles", wedges.str(2));
    g.add("edgeAlignmentOK", r.edgeAlignmentChecked ? J::boolean(r.nNonAlignedEdges == 0) : "null");
    g.add("nNonAlignedEdges", J::num(r.nNonAlignedEdges));
    g.add("boundaryOpenness", J::vec(r.boundaryOpenness));
    g.add("boundaryOpennessOK", J::boolean(r.boundaryOpennessOK));
    const bool aspectShown = !openCells;
    // The log shows the openness only when open cells were found or no check failed.
    g.add("maxCellOpenness",
          nullOr(openCells || r.nHighAspectCells == 0, J::num(r.maxCellOpenness)));
    g.add("nOpenCells", J::num(r.nOpenCells));
    g.add("maxAspectRatio", nullOr(aspectShown, J::num(r.maxAspectRatio)));
    g.add("nHighAspectRatioCells", J::num(aspectShown ? r.nHighAspectCells : 0));
    const bool areaOK = r.minFaceArea >= VSMALL;
    g.add("minFaceArea", J::num(r.minFaceArea));
    g.add("maxFaceArea", nullOr(areaOK, J::num(r.maxFaceArea)));
    g.add("faceAreasOK", J::boolean(areaOK));
    const bool volOK = r.minVolume >= VSMALL;
    g.add("minVolume", J::num(r.minVolume));
    g.add("maxVolume", nullOr(volOK, J::num(r.maxVolume)));
    g.add("totalVolume", nullOr(volOK, J::num(r.totalVolume)));
    g.add("nNegativeVolumeCells", J::num(volOK ? 0 : r.nNegativeVolumeCells));
    g.add("cellVolumesOK", J::boolean(volOK));
    g.add("maxNonOrthogonality", nullOr(r.haveNonOrth, J::num(r.maxNonOrth)));
    g.add("avgNonOrthogonality", nullOr(r.haveNonOrth, J::num(r.avgNonOrth)));
    g.add("nSevereNonOrthFaces", J::num(r.nSevereNonOrth));
    g.add("nNonOrthErrors", J::num(r.nNonOrthErrors));
    g.add("nonOrthogonalityOK", J::boolean(r.nNonOrthErrors == 0));
    g.add("nIncorrectlyOrientedFaces", J::num(r.nPyramidErrors));
    g.add("facePyramidsOK", J::boolean(r.nPyramidErrors == 0));
    g.add("maxSkewness", J::num(r.maxSkewness));
    g.add("nHighSkewFaces", J::num(r.nHighSkewFaces));
    g.add("skewnessOK", J::boolean(r.nHighSkewFaces == 0));
    g.add("coupledPointAvgMismatch", J::num(r.coupledAvgMismatch));
    g.add("nCoupledPointErrorFaces", J::num(r.nCoupledPointErrorFaces));
    g.add("coupledPointsOK", J::boolean(r.nCoupledPointErrorFaces == 0));
    top.add("geometry", g.str(1));

    Obj a;
    auto ag = [&](const std::string& k, const std::string& v) { a.add(k, allG ? v : "null"); };
    ag("faceTetsOK", J::boolean(r.nFaceTetErrors == 0));
    ag("nLowQualityTetFaces", J::num(r.nFaceTetErrors));
    ag("minEdgeLength", J::num(r.minEdgeLength));
    ag("maxEdgeLength", J::num(r.maxEdgeLength));
    ag("nShortEdges", J::num(r.nShortEdgePoints));
    ag("nNearPoints", J::num(r.nNearPoints));
    ag("faceAnglesOK", J::boolean(r.nConcaveFaces == 0));
    ag("nConcaveFaces", J::num(r.nConcaveFaces));
    ag("maxConcaveAngle", r.nConcaveFaces ? J::num(r.maxConcaveAngle) : "null");
    ag("minFaceFlatness", nullOr(r.haveFlatness, J::num(r.minFlatness)));
    ag("avgFaceFlatness", nullOr(r.haveFlatness, J::num(r.avgFlatness)));
    ag("nWarpedFaces", J::num(r.nWarpedFaces));
    ag("faceFlatnessOK", J::boolean(r.nWarpedFaces == 0));
    ag("minCellDeterminant", J::num(r.minDeterminant));
    ag("avgCellDeterminant", J::num(r.avgDeterminant));
    ag("nUnderdeterminedCells", J::num(r.nUnderdeterminedCells));
    ag("cellDeterminantOK", J::boolean(r.nUnderdeterminedCells == 0));
    ag("concaveCellsOK", J::boolean(r.nConcaveCells == 0));
    ag("nConcaveCells", J::num(r.nConcaveCells));
    ag("minFaceWeight", nullOr(r.haveWeights, J::num(r.minWeight)));
    ag("avgFaceWeight", nullOr(r.haveWeights, J::num(r.avgWeight)));
    ag("nLowWeightFaces", J::num(r.nLowWeightFaces));
    ag("faceWeightOK", J::boolean(r.nLowWeightFaces == 0));
    ag("minVolRatio", nullOr(r.haveWeights, J::num(r.minVolRatio)));
    ag("avgVolRatio", nullOr(r.haveWeights, J::num(r.avgVolRatio)));
    ag("nLowVolRatioFaces", J::num(r.nLowVolRatioFaces));
    ag("volRatioOK", J::boolean(r.nLowVolRatioFaces == 0));
    top.add("allGeometry", a.str(1));

    Obj sets;
    for (const auto& [name, s] : r.sets)
        if (!s.items.empty()) sets.add(name, J::num(static_cast<label>(s.items.size())));
    top.add("writtenSets", sets.str(1));
    auto list = [](const std::vector<std::string>& v)
    {
        std::string s = "[";
        for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + J::str(v[i]);
        return s + "]";
    };
    top.add("failedChecks", list(r.failedChecks));
    top.add("warnings", list(r.warnings));
    top.add("meshOK", J::boolean(r.meshOK()));
    top.add("nFailedChecks", J::num(static_cast<label>(r.failedChecks.size())));
    top.add("failedChecksConsistent", "true");
    return top.str(0) + "\n";
}

// ------------------------------------------------------------------------- sets
void writeCheckMeshSets(const CheckMeshResults& r, const std::filesystem::path& polyMeshDir)
{
    namespace fs = std::filesystem;
    const fs::path dir = polyMeshDir / "sets";
    for (const auto& [name, s] : r.sets)
    {
        if (s.items.empty()) continue;
        fs::create_directories(dir);
        const char* cls = s.kind == MeshSet::Kind::cell   ? "cellSet"
                          : s.kind == MeshSet::Kind::face ? "faceSet"
                                                          : "pointSet";
        const fs::path target = dir / name;
        const fs::path tmp = dir / (name + ".tmp");
        {
            std::ofstream out(tmp);
            if (!out) throw FatalError("cannot write the set file", tmp.string());
            out << "/*--------------------------------*- C++ "
                   "-*----------------------------------*\\\n"
                   "  polyMesher checkMesh\n"
                   "\\*---------------------------------------------------------------------------*"
                   "/\n"
                   "FoamFile\n{\n    version     2.0;\n    format      ascii;\n"
                   "    class       "
                << cls << ";\n    location    \"constant/polyMesh/sets\";\n    object      " << name
                << ";\n}\n\n"
                << s.items.size() << "\n(\n";
            for (label i : s.items) out << i << "\n";
            out << ")\n";
            if (!out) throw FatalError("failed writing the set file", tmp.string());
        }
        fs::rename(tmp, target);
    }
}
} // namespace pm
