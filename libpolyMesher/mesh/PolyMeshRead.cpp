// Reading constant/polyMesh: each file is read whole into memory (gunzipped when
// compressed), parsed by FoamScanner, and the pieces checked against each other.
#include <charconv>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <string>

#include <tbb/parallel_invoke.h>
#include <zlib.h>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "mesh/FoamScanner.hpp"
#include "mesh/PolyMeshCheck.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace fs = std::filesystem;

namespace pm::polyMeshIO
{
namespace
{
void expectEnd(FoamScanner& s, const std::string& what)
{
    if (!s.atEnd()) s.error("unexpected " + s.describeNext() + " after the " + what);
}

// Reads the "N ( name { ... } ... )" list of boundary/zone dictionaries; calls
// entry(name, scanner) for each name with the scanner after its '{'.
template <class EntryFn>
std::size_t readDictList(FoamScanner& s, const std::string& what, EntryFn&& entry)
{
    label count = -1;
    if (s.peek() != '(') count = s.readLabel("the number of " + what);
    s.expect('(', "to open the list of " + what);
    std::size_t n = 0;
    while (!s.accept(')'))
    {
        if (s.peek() == '\0') s.expect(')', "to close the list of " + what);
        const std::string name = s.readWord("the name of an entry of the " + what);
        s.expect('{', "after '" + name + "'");
        entry(name);
        ++n;
    }
    if (count >= 0 && static_cast<std::size_t>(count) != n)
    {
        s.error("the list of " + what + " says " + std::to_string(count) + " entries but has " +
                std::to_string(n));
    }
    return n;
}
} // namespace

FoamHeader parseHeader(std::string_view content, const std::string& fileName)
{
    FoamScanner s(content, fileName);
    return s.readHeader();
}

std::vector<Point> parsePoints(std::string_view content, const std::string& fileName)
{
    FoamScanner s(content, fileName);
    s.readHeader();
    std::vector<Point> pts = s.readPointList("points");
    expectEnd(s, "list of points");
    return pts;
}

void parseFaces(std::string_view content, const std::string& fileName,
                std::vector<label>& faceOffsets, std::vector<label>& faceVertices)
{
    FoamScanner s(content, fileName);
    const FoamHeader h = s.readHeader();
    faceOffsets.clear();
    faceVertices.clear();
    bool compact = h.className == "faceCompactList";
    if (h.binary && h.className != "faceList")
    {
        compact = true; // OpenFOAM writes binary faces only as faceCompactList
    }
    else if (h.className != "faceCompactList" && h.className != "faceList")
    {
        // No (known) class: a faceList's first entry opens a sub-list, "N(n(" or "N(\nn\n(".
        FoamScanner probe(content, fileName);
        probe.readHeader();
        compact = true;
        if (probe.peek() != '(') probe.readLabel("the number of faces");
        if (probe.accept('('))
        {
            const char c = probe.peek();
            if (c == '(') compact = false;
            if (c >= '0' && c <= '9')
            {
                probe.readLabel("a face size");
                compact = probe.peek() != '(';
            }
            if (c == ')') compact = false;
        }
    }
    if (compact)
    {
        s.readLabelList(faceOffsets, "face offsets");
        s.readLabelList(faceVertices, "face vertices");
        expectEnd(s, "face vertices");
        if (faceOffsets.empty())
        {
            faceOffsets.push_back(0);
            if (!faceVertices.empty())
                s.error("faceCompactList has no offsets but " +
                        std::to_string(faceVertices.size()) + " vertices");
        }
        if (faceOffsets.front() != 0)
        {
            throw FatalError("faceCompactList: offset 0 = " + std::to_string(faceOffsets.front()) +
                                 " (it must be 0)",
                             fileName);
        }
        for (std::size_t f = 0; f + 1 < faceOffsets.size(); ++f)
        {
            if (faceOffsets[f + 1] < faceOffsets[f])
            {
                throw FatalError("faceCompactList: offset " + std::to_string(f + 1) + " = " +
                                     std::to_string(faceOffsets[f + 1]) +
                                     " is smaller than the one before (" +
                                     std::to_string(faceOffsets[f]) + ")",
                                 fileName);
            }
        }
        if (faceOffsets.back() != static_cast<label>(faceVertices.size()))
        {
            throw FatalError("faceCompactList: the last offset is " +
                                 std::to_string(faceOffsets.back()) + " but there are " +
                                 std::to_string(faceVertices.size()) + " vertices",
                             fileName);
        }
        return;
    }
    // faceList: "N ( n(v ...) ... )"; a binary faceList has each face as "n (raw)".
    label count = -1;
    if (s.peek() != '(') count = s.readLabel("the number of faces");
    s.expect('(', "to open the list of faces");
    faceOffsets.push_back(0);
    if (count >= 0)
    {
        if (static_cast<std::size_t>(count) > s.remaining())
        {
            s.error("the list of faces claims " + std::to_string(count) +
                    " entries but the file has only " + std::to_string(s.remaining()) +
                    " bytes left");
        }
        faceOffsets.reserve(static_cast<std::size_t>(count) + 1);
        faceVertices.reserve(static_cast<std::size_t>(count) * 4);
        for (label f = 0; f < count; ++f)
        {
            s.readLabelList(faceVertices, "vertices of face " + std::to_string(f));
            if (faceVertices.size() > static_cast<std::size_t>(std::numeric_limits<label>::max()))
                s.error("too many face vertices for 32-bit labels");
            faceOffsets.push_back(static_cast<label>(faceVertices.size()));
        }
        s.expect(')', "after " + std::to_string(count) + " faces");
    }
    else
    {
        while (!s.accept(')'))
        {
            s.readLabelList(faceVertices,
                            "vertices of face " + std::to_string(faceOffsets.size() - 1));
            if (faceVertices.size() > static_cast<std::size_t>(std::numeric_limits<label>::max()))
                s.error("too many face vertices for 32-bit labels");
            faceOffsets.push_back(static_cast<label>(faceVertices.size()));
        }
    }
    expectEnd(s, "list of faces");
}

std::vector<label> parseLabelList(std::string_view content, const std::string& fileName)
{
    FoamScanner s(content, fileName);
    const FoamHeader h = s.readHeader();
    std::vector<label> out;
    s.readLabelList(out, h.object.empty() ? std::string("labels") : h.object);
    expectEnd(s, "list of labels");
    return out;
}

std::vector<Patch> parseBoundary(std::string_view content, const std::string& fileName)
{
    FoamScanner s(content, fileName);
    s.readHeader();
    std::vector<Patch> patches;
    readDictList(s, "patches",
                 [&](const std::string& name)
                 {
                     Patch p;
                     p.name = name;
                     bool haveSize = false, haveStart = false;
                     const std::string where = "patch '" + name + "'";
                     while (!s.accept('}'))
                     {
                         if (s.peek() == '\0') s.expect('}', "to close " + where);
                         const std::string key = s.readWord("a keyword of " + where);
                         const std::string what = "entry '" + key + "' of " + where;
                         if (key == "type")
                         {
                             p.type = s.readWord(what);
                             s.expect(';', "after " + what);
                         }
                         else if (key == "nFaces")
                         {
                             p.size = s.readLabel(what);
                             s.expect(';', "after " + what);
                             haveSize = true;
                         }
                         else if (key == "startFace")
                         {
                             p.start = s.readLabel(what);
                             s.expect(';', "after " + what);
                             haveStart = true;
                         }
                         else if (key == "inGroups")
                         {
                             s.skipListTypeWord();
                             p.inGroups.clear();
                             label n = -1;
                             if (s.peek() != '(') n = s.readLabel("the size of " + what);
                             s.expect('(', "to open " + what);
                             while (!s.accept(')'))
                             {
                                 if (s.peek() == '\0') s.expect(')', "to close " + what);
                                 p.inGroups.push_back(s.readWord("a group name in " + what));
                             }
                             if (n >= 0 && static_cast<std::size_t>(n) != p.inGroups.size())
                             {
                                 s.error(what + " says " + std::to_string(n) + " groups but has " +
                                         std::to_string(p.inGroups.size()));
                             }
                             s.expect(';', "after " + what);
                         }
                         else
                         {
                             p.extraEntries.emplace_back(key, s.readEntryText(what));
                         }
                     }
                     if (!haveSize) s.error(where + " has no nFaces entry");
                     if (!haveStart) s.error(where + " has no startFace entry");
                     if (p.size < 0) s.error(where + ": nFaces " + std::to_string(p.size) + " < 0");
                     if (p.start < 0)
                         s.error(where + ": startFace " + std::to_string(p.start) + " < 0");
                     patches.push_back(std::move(p));
                 });
    expectEnd(s, "list of patches");
    return patches;
}

std::vector<Zone> parseZones(std::string_view content, const std::string& fileName,
                             std::string_view kind)
{
    FoamScanner s(content, fileName);
    s.readHeader();
    const std::string labelsKey = std::string(kind) + "Labels";
    std::vector<Zone> zones;
    readDictList(s, std::string(kind) + "Zones",
                 [&](const std::string& name)
                 {
                     Zone z;
                     z.name = name;
                     const std::string where = std::string(kind) + "Zone '" + name + "'";
                     bool haveLabels = false;
                     while (!s.accept('}'))
                     {
                         if (s.peek() == '\0') s.expect('}', "to close " + where);
                         const std::string key = s.readWord("a keyword of " + where);
                         const std::string what = "entry '" + key + "' of " + where;
                         if (key == labelsKey)
                         {
                             s.skipListTypeWord();
                             s.readLabelList(z.items, what);
                             s.expect(';', "after " + what);
                             haveLabels = true;
                         }
                         else if (key == "flipMap" && kind == "face")
                         {
                             s.skipListTypeWord();
                             z.flipMap = s.readBoolList(what);
                             s.expect(';', "after " + what);
                         }
                         else
                         {
                             s.readEntryText(what);
                         }
                     }
                     if (!haveLabels) s.error(where + " has no " + labelsKey + " entry");
                     if (!z.flipMap.empty() && z.flipMap.size() != z.items.size())
                     {
                         s.error(where + ": flipMap has " + std::to_string(z.flipMap.size()) +
                                 " entries but " + labelsKey + " has " +
                                 std::to_string(z.items.size()));
                     }
                     zones.push_back(std::move(z));
                 });
    expectEnd(s, "list of zones");
    return zones;
}

std::string maybeGunzip(std::string_view bytes, const std::string& fileName)
{
    if (bytes.size() < 2 || static_cast<unsigned char>(bytes[0]) != 0x1f ||
        static_cast<unsigned char>(bytes[1]) != 0x8b)
    {
        return std::string(bytes);
    }
    z_stream z{};
    if (inflateInit2(&z, 15 + 16) != Z_OK) throw FatalError("zlib initialisation failed", fileName);
    std::string out;
    // The gzip trailer holds the uncompressed size (mod 2^32): a good first guess.
    std::size_t guess = bytes.size() * 4;
    if (bytes.size() >= 18)
    {
        const auto* t = reinterpret_cast<const unsigned char*>(bytes.data() + bytes.size() - 4);
        const std::size_t isize = t[0] | (t[1] << 8) | (t[2] << 16) | (std::size_t(t[3]) << 24);
        guess = std::min(isize, bytes.size() * 1100 + 1024);
    }
    out.resize(std::max<std::size_t>(guess, 1024));
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    std::size_t inLeft = bytes.size();
    std::size_t produced = 0;
    while (true)
    {
        if (produced == out.size()) out.resize(out.size() * 2);
        const std::size_t inChunk = std::min<std::size_t>(inLeft, 1u << 30);
        const std::size_t outChunk = std::min<std::size_t>(out.size() - produced, 1u << 30);
        z.next_in =
            reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + (bytes.size() - inLeft)));
        z.avail_in = static_cast<uInt>(inChunk);
        z.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
        z.avail_out = static_cast<uInt>(outChunk);
        const int rc = inflate(&z, Z_NO_FLUSH);
        inLeft -= inChunk - z.avail_in;
        produced += outChunk - z.avail_out;
        if (rc == Z_STREAM_END)
        {
            // Concatenated gzip members are one file, as gunzip treats them.
            if (inLeft >= 2 && static_cast<unsigned char>(bytes[bytes.size() - inLeft]) == 0x1f)
            {
                inflateReset(&z);
                continue;
            }
            break;
        }
        if (rc != Z_OK && rc != Z_BUF_ERROR)
        {
            const std::string msg = z.msg ? z.msg : "error " + std::to_string(rc);
            inflateEnd(&z);
            throw FatalError("corrupt gzip data: " + msg, fileName);
        }
        if (z.avail_out != 0 && inLeft == 0)
        {
            inflateEnd(&z);
            throw FatalError("truncated gzip data (the compressed file ends early)", fileName);
        }
    }
    inflateEnd(&z);
    out.resize(produced);
    return out;
}

std::string readFileContent(const fs::path& file)
{
    std::FILE* f = std::fopen(file.c_str(), "rb");
    if (!f) throw FatalError("cannot open file for reading", file.string());
    std::string raw;
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    // Read straight into the final buffer (one copy), then read on in case the
    // file grew.
    std::size_t have = 0;
    if (!ec && size > 0)
    {
        raw.resize(static_cast<std::size_t>(size));
        have = std::fread(raw.data(), 1, raw.size(), f);
    }
    raw.resize(have);
    char buf[1 << 16];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) raw.append(buf, n);
    const bool bad = std::ferror(f);
    std::fclose(f);
    if (bad) throw FatalError("read error", file.string());
    if (raw.size() >= 2 && static_cast<unsigned char>(raw[0]) == 0x1f &&
        static_cast<unsigned char>(raw[1]) == 0x8b)
    {
        return maybeGunzip(raw, file.string());
    }
    return raw;
}
} // namespace pm::polyMeshIO

namespace pm
{
namespace
{
// The file of a polyMesh entry, compressed or not; empty if absent.
fs::path findMeshFile(const fs::path& dir, const std::string& name)
{
    fs::path p = dir / name;
    if (fs::is_regular_file(p)) return p;
    fs::path gz = dir / (name + ".gz");
    if (fs::is_regular_file(gz)) return gz;
    return {};
}

fs::path requireMeshFile(const fs::path& dir, const std::string& name)
{
    fs::path p = findMeshFile(dir, name);
    if (p.empty())
    {
        throw FatalError("missing polyMesh file: neither " + name + " nor " + name +
                             ".gz exists in " + dir.string(),
                         (dir / name).string());
    }
    return p;
}

// nCells from OpenFOAM's note "nPoints:.. nCells:.. ..." in owner's header, or -1.
label nCellsFromNote(const std::string& note)
{
    const std::size_t k = note.find("nCells:");
    if (k == std::string::npos) return -1;
    std::size_t i = k + 7;
    while (i < note.size() && note[i] == ' ') ++i;
    label v = 0;
    const auto [p, ec] = std::from_chars(note.data() + i, note.data() + note.size(), v);
    if (ec != std::errc() || p == note.data() + i || v < 0) return -1;
    return v;
}
} // namespace

PolyMesh readPolyMesh(const fs::path& dir)
{
    Timer timer;
    if (!fs::is_directory(dir)) throw FatalError("polyMesh directory does not exist", dir.string());
    const fs::path pointsFile = requireMeshFile(dir, "points");
    const fs::path facesFile = requireMeshFile(dir, "faces");
    const fs::path ownerFile = requireMeshFile(dir, "owner");
    const fs::path neighbourFile = requireMeshFile(dir, "neighbour");
    const fs::path boundaryFile = requireMeshFile(dir, "boundary");

    PolyMesh mesh;
    std::vector<label> neighbourAll;
    polyMeshIO::FoamHeader ownerHeader;
    // Each file on its own task; errors kept per file and rethrown in a fixed order
    // so the message does not depend on scheduling.
    std::exception_ptr errors[5];
    auto guarded = [&](int i, auto&& fn)
    {
        return [&, i, fn]
        {
            try
            {
                fn();
            }
            catch (...)
            {
                errors[i] = std::current_exception();
            }
        };
    };
    tbb::parallel_invoke(
        guarded(0,
                [&]
                {
                    mesh.points = polyMeshIO::parsePoints(polyMeshIO::readFileContent(pointsFile),
                                                          pointsFile.string());
                }),
        guarded(1,
                [&]
                {
                    polyMeshIO::parseFaces(polyMeshIO::readFileContent(facesFile),
                                           facesFile.string(), mesh.faceOffsets, mesh.faceVertices);
                }),
        guarded(2,
                [&]
                {
                    const std::string c = polyMeshIO::readFileContent(ownerFile);
                    ownerHeader = polyMeshIO::parseHeader(c, ownerFile.string());
                    mesh.owner = polyMeshIO::parseLabelList(c, ownerFile.string());
                }),
        guarded(3,
                [&]
                {
                    neighbourAll = polyMeshIO::parseLabelList(
                        polyMeshIO::readFileContent(neighbourFile), neighbourFile.string());
                }),
        guarded(4,
                [&]
                {
                    mesh.patches = polyMeshIO::parseBoundary(
                        polyMeshIO::readFileContent(boundaryFile), boundaryFile.string());
                }));
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);

    const label nF = static_cast<label>(mesh.faceOffsets.size()) - 1;
    if (static_cast<label>(mesh.owner.size()) != nF)
    {
        throw FatalError("owner has " + std::to_string(mesh.owner.size()) + " entries but " +
                             facesFile.filename().string() + " has " + std::to_string(nF) +
                             " faces",
                         ownerFile.string());
    }
    // neighbour: one entry per internal face, or (older layout) one per face with -1
    // for the boundary faces.
    if (neighbourAll.size() > mesh.owner.size())
    {
        throw FatalError("neighbour has " + std::to_string(neighbourAll.size()) +
                             " entries but there are only " + std::to_string(nF) + " faces",
                         neighbourFile.string());
    }
    std::size_t nInternal = neighbourAll.size();
    if (neighbourAll.size() == mesh.owner.size())
    {
        for (std::size_t f = 0; f < neighbourAll.size(); ++f)
        {
            if (neighbourAll[f] < 0)
            {
                nInternal = f;
                break;
            }
        }
        for (std::size_t f = nInternal; f < neighbourAll.size(); ++f)
        {
            if (neighbourAll[f] >= 0)
            {
                throw FatalError(
                    "entry " + std::to_string(f) + " = " + std::to_string(neighbourAll[f]) +
                        " follows the boundary marker -1 at entry " + std::to_string(nInternal) +
                        " (internal faces must come first)",
                    neighbourFile.string());
            }
        }
    }
    neighbourAll.resize(nInternal);
    mesh.neighbour = std::move(neighbourAll);

    // nCells: from the note when present (so a stray large index is caught), else
    // one more than the largest cell index.
    const label noteCells = nCellsFromNote(ownerHeader.note);
    mesh.updateNCells();
    if (noteCells >= 0)
    {
        const std::string range = "0.." + std::to_string(noteCells - 1);
        auto checkAgainstNote = [&](const std::vector<label>& list, const fs::path& file)
        {
            for (std::size_t f = 0; f < list.size(); ++f)
            {
                if (list[f] >= noteCells)
                {
                    throw FatalError("entry " + std::to_string(f) + " = " +
                                         std::to_string(list[f]) + " is out of range " + range +
                                         " (nCells:" + std::to_string(noteCells) +
                                         " in the note of owner's header)",
                                     file.string());
                }
            }
        };
        checkAgainstNote(mesh.owner, ownerFile);
        checkAgainstNote(mesh.neighbour, neighbourFile);
        if (mesh.nCells() < noteCells)
        {
            warning(ownerFile.string() + ": the note says nCells:" + std::to_string(noteCells) +
                    " but the largest cell index is " + std::to_string(mesh.nCells() - 1));
        }
    }

    // Optional zones.
    auto readZones = [&](const char* name, const char* kind, std::vector<Zone>& zones)
    {
        const fs::path f = findMeshFile(dir, name);
        if (f.empty()) return;
        zones = polyMeshIO::parseZones(polyMeshIO::readFileContent(f), f.string(), kind);
    };
    readZones("cellZones", "cell", mesh.cellZones);
    readZones("faceZones", "face", mesh.faceZones);
    readZones("pointZones", "point", mesh.pointZones);

    if (auto issue = polyMeshIO::findInconsistency(mesh, false))
    {
        fs::path file = findMeshFile(dir, issue->file);
        if (file.empty()) file = dir / issue->file;
        throw FatalError(issue->message, file.string());
    }
    info() << "Read polyMesh " << dir.string() << ": " << mesh.nPoints() << " points, "
           << mesh.nFaces() << " faces (" << mesh.nInternalFaces() << " internal), "
           << mesh.nCells() << " cells, " << mesh.patches.size() << " patches in "
           << timer.seconds() << " s\n";
    return mesh;
}
} // namespace pm
