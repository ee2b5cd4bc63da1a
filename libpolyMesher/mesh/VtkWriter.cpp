#include "mesh/VtkWriter.hpp"

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include <unistd.h>

#include "core/Error.hpp"
#include "core/Log.hpp"

namespace fs = std::filesystem;

namespace pm
{
namespace
{
constexpr std::uint8_t vtkPolyhedron = 42;

// Collects the XML text; written to a temporary file and renamed at the end.
class VtkStream
{
public:
    explicit VtkStream(bool binary) : binary_(binary) {}

    std::string& text() { return out_; }

    template <class T> static const char* typeName()
    {
        if constexpr (std::is_same_v<T, double>) return "Float64";
        if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
        if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
        if constexpr (std::is_same_v<T, std::uint8_t>) return "UInt8";
    }

    template <class T>
    void dataArray(const std::string& name, int nComponents, const std::vector<T>& data)
    {
        out_ += "        <DataArray type=\"";
        out_ += typeName<T>();
        out_ += "\"";
        if (!name.empty()) out_ += " Name=\"" + xmlEscape(name) + "\"";
        if (nComponents != 1) out_ += " NumberOfComponents=\"" + std::to_string(nComponents) + "\"";
        out_ += binary_ ? " format=\"binary\">\n" : " format=\"ascii\">\n";
        if (binary_)
        {
            // One base64 stream of [UInt64 byte count][raw little-endian data].
            const std::uint64_t bytes = data.size() * sizeof(T);
            std::string raw(sizeof bytes + bytes, '\0');
            std::memcpy(raw.data(), &bytes, sizeof bytes);
            if (bytes) std::memcpy(raw.data() + sizeof bytes, data.data(), bytes);
            base64(raw);
            out_ += '\n';
        }
        else
        {
            char tmp[40];
            for (std::size_t i = 0; i < data.size(); ++i)
            {
                std::to_chars_result r;
                if constexpr (std::is_same_v<T, std::uint8_t>)
                    r = std::to_chars(tmp, tmp + sizeof tmp, int(data[i]));
                else
                    r = std::to_chars(tmp, tmp + sizeof tmp, data[i]);
                out_.append(tmp, r.ptr);
                out_ += (i % 9 == 8 || i + 1 == data.size()) ? '\n' : ' ';
            }
        }
        out_ += "        </DataArray>\n";
    }

    static std::string xmlEscape(const std::string& s)
    {
        std::string r;
        for (char c : s)
        {
            if (c == '&')
                r += "&amp;";
            else if (c == '<')
                r += "&lt;";
            else if (c == '>')
                r += "&gt;";
            else if (c == '"')
                r += "&quot;";
            else
                r += c;
        }
        return r;
    }

private:
    void base64(const std::string& raw)
    {
        static const char* table =
            "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        const auto* p = reinterpret_cast<const unsigned char*>(raw.data());
        const std::size_t n = raw.size();
        out_.reserve(out_.size() + 4 * (n / 3 + 1) + 16);
        std::size_t i = 0;
        for (; i + 3 <= n; i += 3)
        {
            const std::uint32_t v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
            out_ += table[v >> 18];
            out_ += table[(v >> 12) & 63];
            out_ += table[(v >> 6) & 63];
            out_ += table[v & 63];
        }
        if (i < n)
        {
            std::uint32_t v = p[i] << 16;
            if (i + 1 < n) v |= p[i + 1] << 8;
            out_ += table[v >> 18];
            out_ += table[(v >> 12) & 63];
            out_ += i + 1 < n ? table[(v >> 6) & 63] : '=';
            out_ += '=';
        }
    }

    bool binary_;
    std::string out_;
};

void writeAtomically(const fs::path& file, const std::string& text)
{
    if (file.has_parent_path())
    {
        std::error_code ec;
        fs::create_directories(file.parent_path(), ec);
        if (ec)
            throw FatalError("cannot create directory: " + ec.message(),
                             file.parent_path().string());
    }
    fs::path tmp = file;
    tmp += ".tmp-" + std::to_string(::getpid());
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw FatalError("cannot open file for writing", tmp.string());
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const bool closed = std::fclose(f) == 0;
    std::error_code ec;
    if (!ok || !closed)
    {
        fs::remove(tmp, ec);
        throw FatalError("write error", file.string());
    }
    fs::rename(tmp, file, ec);
    if (ec)
    {
        fs::remove(tmp, ec);
        throw FatalError("cannot rename the temporary file: " + ec.message(), file.string());
    }
}

// The values of a field for the written items, in their order.
std::vector<double> selectField(const VtkField& field, std::span<const label> items,
                                label nMeshItems, const char* kind, const fs::path& file)
{
    const std::size_t nc = static_cast<std::size_t>(std::max(1, field.nComponents));
    if (field.values.size() == items.size() * nc) return field.values;
    if (field.values.size() == static_cast<std::size_t>(nMeshItems) * nc)
    {
        std::vector<double> v;
        v.reserve(items.size() * nc);
        for (label i : items)
            for (std::size_t k = 0; k < nc; ++k) v.push_back(field.values[i * nc + k]);
        return v;
    }
    throw FatalError(std::string(kind) + " field '" + field.name + "' has " +
                         std::to_string(field.values.size()) + " values; expected " +
                         std::to_string(items.size() * nc) + " (one per written " + kind + ") or " +
                         std::to_string(static_cast<std::size_t>(nMeshItems) * nc) +
                         " (one per mesh " + kind + ")",
                     file.string());
}

std::vector<label> allItems(label n)
{
    std::vector<label> v(n);
    for (label i = 0; i < n; ++i) v[i] = i;
    return v;
}

// Points used by the given faces, numbered in increasing mesh order.
std::vector<std::int64_t> compactPoints(const PolyMesh& mesh, std::span<const label> faces,
                                        std::vector<label>& used)
{
    std::vector<std::int64_t> newId(mesh.nPoints(), -1);
    for (label f : faces)
        for (label v : mesh.face(f)) newId[v] = 0;
    used.clear();
    for (label p = 0; p < mesh.nPoints(); ++p)
    {
        if (newId[p] == 0)
        {
            newId[p] = static_cast<std::int64_t>(used.size());
            used.push_back(p);
        }
    }
    return newId;
}

void pointsArray(VtkStream& vs, const PolyMesh& mesh, const std::vector<label>& used)
{
    std::vector<double> xyz;
    xyz.reserve(3 * used.size());
    for (label p : used)
        for (int k = 0; k < 3; ++k) xyz.push_back(mesh.points[p][k]);
    vs.text() += "      <Points>\n";
    vs.dataArray("Points", 3, xyz);
    vs.text() += "      </Points>\n";
}

void checkItems(std::span<const label> items, label n, const char* kind, const fs::path& file)
{
    for (std::size_t i = 0; i < items.size(); ++i)
    {
        if (items[i] < 0 || items[i] >= n)
        {
            throw FatalError(std::string(kind) + " " + std::to_string(items[i]) + " (entry " +
                                 std::to_string(i) + " of the subset) is out of range 0.." +
                                 std::to_string(n - 1),
                             file.string());
        }
    }
}
} // namespace

void writeVtkCells(const PolyMesh& mesh, const fs::path& file,
                   const std::vector<VtkField>& cellFields, std::span<const label> cellsIn,
                   const VtkWriteOptions& options)
{
    Timer timer;
    const std::vector<label> all = cellsIn.empty() ? allItems(mesh.nCells()) : std::vector<label>();
    const std::span<const label> cells = cellsIn.empty() ? std::span<const label>(all) : cellsIn;
    checkItems(cells, mesh.nCells(), "cell", file);

    std::vector<label> cellFaceOffsets, cellFaceList;
    mesh.cellFaces(cellFaceOffsets, cellFaceList);

    // The faces of the written cells, for point compaction.
    std::vector<label> usedFaces;
    for (label c : cells)
        for (label k = cellFaceOffsets[c]; k < cellFaceOffsets[c + 1]; ++k)
            usedFaces.push_back(cellFaceList[k]);
    std::vector<label> usedPoints;
    const std::vector<std::int64_t> newId = compactPoints(mesh, usedFaces, usedPoints);

    // 32-bit indices when they fit (half the size), else 64-bit.
    std::size_t streamSize = 0;
    for (label c : cells)
    {
        streamSize += 1;
        for (label k = cellFaceOffsets[c]; k < cellFaceOffsets[c + 1]; ++k)
            streamSize += 1 + mesh.faceSize(cellFaceList[k]);
    }
    VtkStream vs(options.binary);
    vs.text() = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
                "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n";
    vs.text() += "    <Piece NumberOfPoints=\"" + std::to_string(usedPoints.size()) +
                 "\" NumberOfCells=\"" + std::to_string(cells.size()) + "\">\n";
    pointsArray(vs, mesh, usedPoints);
    vs.text() += "      <Cells>\n";
    auto cellArrays = [&](auto indexTag)
    {
        using Index = decltype(indexTag);
        std::vector<Index> connectivity, offsets, faceStream, faceOffsets;
        std::vector<std::int64_t> mark(mesh.nPoints(), -1);
        faceStream.reserve(streamSize);
        offsets.reserve(cells.size());
        faceOffsets.reserve(cells.size());
        for (std::size_t i = 0; i < cells.size(); ++i)
        {
            const label c = cells[i];
            faceStream.push_back(static_cast<Index>(cellFaceOffsets[c + 1] - cellFaceOffsets[c]));
            for (label k = cellFaceOffsets[c]; k < cellFaceOffsets[c + 1]; ++k)
            {
                const label f = cellFaceList[k];
                const auto v = mesh.face(f);
                faceStream.push_back(static_cast<Index>(v.size()));
                // VTK wants outward normals: owner's faces as stored, the neighbour's
                // reversed.
                if (mesh.owner[f] == c)
                    for (label p : v) faceStream.push_back(static_cast<Index>(newId[p]));
                else
                    for (auto it = v.rbegin(); it != v.rend(); ++it)
                        faceStream.push_back(static_cast<Index>(newId[*it]));
                for (label p : v)
                {
                    if (mark[p] != static_cast<std::int64_t>(i))
                    {
                        mark[p] = static_cast<std::int64_t>(i);
                        connectivity.push_back(static_cast<Index>(newId[p]));
                    }
                }
            }
            offsets.push_back(static_cast<Index>(connectivity.size()));
            faceOffsets.push_back(static_cast<Index>(faceStream.size()));
        }
        vs.dataArray("connectivity", 1, connectivity);
        vs.dataArray("offsets", 1, offsets);
        vs.dataArray("types", 1, std::vector<std::uint8_t>(cells.size(), vtkPolyhedron));
        vs.dataArray("faces", 1, faceStream);
        vs.dataArray("faceoffsets", 1, faceOffsets);
    };
    if (streamSize < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
        cellArrays(std::int32_t{});
    else
        cellArrays(std::int64_t{});
    std::vector<std::int32_t> cellId(cells.begin(), cells.end());
    vs.text() += "      </Cells>\n      <CellData>\n";
    vs.dataArray("cellID", 1, cellId);
    for (const VtkField& fld : cellFields)
    {
        vs.dataArray(fld.name, std::max(1, fld.nComponents),
                     selectField(fld, cells, mesh.nCells(), "cell", file));
    }
    vs.text() += "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    writeAtomically(file, vs.text());
    info() << "Wrote " << file.string() << ": " << cells.size() << " cells, " << usedPoints.size()
           << " points, " << cellFields.size() + 1 << " cell fields in " << timer.seconds()
           << " s\n";
}

void writeVtkFaces(const PolyMesh& mesh, const fs::path& file, std::span<const label> facesIn,
                   const std::vector<VtkField>& faceFields, const VtkWriteOptions& options)
{
    const std::vector<label> all = facesIn.empty() ? allItems(mesh.nFaces()) : std::vector<label>();
    const std::span<const label> faces = facesIn.empty() ? std::span<const label>(all) : facesIn;
    checkItems(faces, mesh.nFaces(), "face", file);
    std::vector<label> usedPoints;
    const std::vector<std::int64_t> newId = compactPoints(mesh, faces, usedPoints);

    std::vector<std::int64_t> connectivity, offsets;
    std::vector<std::int32_t> faceId(faces.begin(), faces.end()), patchId;
    patchId.reserve(faces.size());
    for (label f : faces)
    {
        for (label p : mesh.face(f)) connectivity.push_back(newId[p]);
        offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
        patchId.push_back(f < mesh.nInternalFaces() ? -1 : mesh.whichPatch(f));
    }

    VtkStream vs(options.binary);
    vs.text() = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
                "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n";
    vs.text() += "    <Piece NumberOfPoints=\"" + std::to_string(usedPoints.size()) +
                 "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                 "NumberOfPolys=\"" +
                 std::to_string(faces.size()) + "\">\n";
    pointsArray(vs, mesh, usedPoints);
    vs.text() += "      <Polys>\n";
    vs.dataArray("connectivity", 1, connectivity);
    vs.dataArray("offsets", 1, offsets);
    vs.text() += "      </Polys>\n      <CellData>\n";
    vs.dataArray("faceID", 1, faceId);
    vs.dataArray("patchID", 1, patchId);
    for (const VtkField& fld : faceFields)
    {
        vs.dataArray(fld.name, std::max(1, fld.nComponents),
                     selectField(fld, faces, mesh.nFaces(), "face", file));
    }
    vs.text() += "      </CellData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    writeAtomically(file, vs.text());
    info() << "Wrote " << file.string() << ": " << faces.size() << " faces, " << usedPoints.size()
           << " points\n";
}
} // namespace pm
