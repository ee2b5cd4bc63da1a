#include "quality/MeshQualityVtk.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "core/Error.hpp"
#include "mesh/VtkWriter.hpp"
#include "quality/MeshGeometry.hpp"

namespace fs = std::filesystem;

namespace pm
{
namespace
{
bool isFailedSet(const CheckMeshResults& r, const std::string& name)
{
    // Sets of checks that count as failures (severe non-orthogonality, concave faces
    // and warped faces are included too: they are what a user wants to look at).
    static const std::set<std::string> skip = {"oneInternalFaceCells", "twoInternalFacesCells"};
    return !skip.count(name) && r.set(name) && !r.set(name)->items.empty();
}
} // namespace

void writeQualityVtk(const PolyMesh& mesh, const CheckMeshResults& r, const fs::path& vtuFile)
{
    const label nC = mesh.nCells();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();

    // Per-cell worst face figures and failure counts.
    std::vector<double> maxNonOrth(nC, 0.0), maxSkew(nC, 0.0);
    for (label f = 0; f < nF; ++f)
    {
        const double no = r.faceNonOrthogonality.empty() ? 0.0 : r.faceNonOrthogonality[f];
        const double sk = r.faceSkewness.empty() ? 0.0 : r.faceSkewness[f];
        for (label c : {mesh.owner[f], f < nI ? mesh.neighbour[f] : noLabel})
        {
            if (c < 0) continue;
            maxNonOrth[c] = std::max(maxNonOrth[c], no);
            maxSkew[c] = std::max(maxSkew[c], sk);
        }
    }
    std::vector<int> nFailed(nC, 0);
    std::vector<int> faceFailed(nF, 0);
    std::vector<std::string> faceSetNames;
    for (const auto& [name, s] : r.sets)
    {
        if (!isFailedSet(r, name)) continue;
        if (s.kind == MeshSet::Kind::cell)
            for (label c : s.items) ++nFailed[c];
        else if (s.kind == MeshSet::Kind::face)
        {
            faceSetNames.push_back(name);
            for (label f : s.items)
            {
                ++faceFailed[f];
                ++nFailed[mesh.owner[f]];
                if (f < nI) ++nFailed[mesh.neighbour[f]];
            }
        }
    }

    // Cells, with every per-cell field we have.
    std::vector<VtkField> cellFields;
    auto addCellField = [&](const char* name, const std::vector<double>& v)
    {
        if (!v.empty()) cellFields.push_back(VtkField{name, v, 1});
    };
    addCellField("cellVolume", r.cellVolume);
    addCellField("aspectRatio", r.cellAspectRatio);
    addCellField("cellOpenness", r.cellOpenness);
    addCellField("cellDeterminant", r.cellDeterminant);
    addCellField("maxNonOrthogonality", maxNonOrth);
    addCellField("maxSkewness", maxSkew);
    addCellField("nFailedChecks", std::vector<double>(nFailed.begin(), nFailed.end()));
    writeVtkCells(mesh, vtuFile, cellFields);

    // The faces of the failing face sets, with one 0/1 field per set.
    std::vector<label> bad;
    for (label f = 0; f < nF; ++f)
        if (faceFailed[f]) bad.push_back(f);
    std::vector<VtkField> faceFields;
    if (!r.faceNonOrthogonality.empty())
        faceFields.push_back(VtkField{"nonOrthogonality", r.faceNonOrthogonality, 1});
    if (!r.faceSkewness.empty()) faceFields.push_back(VtkField{"skewness", r.faceSkewness, 1});
    faceFields.push_back(
        VtkField{"nFailedChecks", std::vector<double>(faceFailed.begin(), faceFailed.end()), 1});
    for (const std::string& name : faceSetNames)
    {
        std::vector<double> in(nF, 0.0);
        for (label f : r.set(name)->items) in[f] = 1.0;
        faceFields.push_back(VtkField{name, std::move(in), 1});
    }
    fs::path vtp = vtuFile;
    vtp.replace_extension(".vtp");
    writeVtkFaces(mesh, vtp, bad, faceFields);
}
} // namespace pm
