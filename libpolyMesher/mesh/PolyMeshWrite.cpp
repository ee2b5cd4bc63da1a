// Writing constant/polyMesh as OpenFOAM v1912 does, into a temporary sibling
// directory that then replaces the target in one rename.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>

#include <fcntl.h>
#include <unistd.h>

#include <tbb/parallel_invoke.h>
#include <zlib.h>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshCheck.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace fs = std::filesystem;

namespace pm
{
namespace
{
// A buffered output file, plain or gzip; errors are fatal and name the file.
class OutFile
{
public:
    OutFile(const fs::path& path, bool gzip, int level) : path_(path)
    {
        if (gzip)
        {
            const std::string mode = "wb" + std::to_string(std::clamp(level, 1, 9));
            gz_ = gzopen(path.c_str(), mode.c_str());
            if (!gz_) fail("cannot open file for writing");
            gzbuffer(gz_, 1 << 18);
        }
        else
        {
            file_ = std::fopen(path.c_str(), "wb");
            if (!file_) fail("cannot open file for writing");
        }
        buf_.reserve(chunk + 4096);
    }
    ~OutFile()
    {
        if (gz_) gzclose(gz_);
        if (file_) std::fclose(file_);
    }
    OutFile(const OutFile&) = delete;
    OutFile& operator=(const OutFile&) = delete;

    void write(std::string_view s)
    {
        buf_.append(s);
        if (buf_.size() >= chunk) flush();
    }
    void write(const void* data, std::size_t bytes)
    {
        flush();
        const char* p = static_cast<const char*>(data);
        while (bytes > 0)
        {
            const std::size_t n = std::min<std::size_t>(bytes, 1u << 26);
            put(p, n);
            p += n;
            bytes -= n;
        }
    }
    OutFile& operator<<(std::string_view s)
    {
        write(s);
        return *this;
    }
    OutFile& operator<<(char c)
    {
        buf_ += c;
        return *this;
    }
    OutFile& operator<<(std::int64_t v)
    {
        char tmp[24];
        const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
        buf_.append(tmp, r.ptr);
        if (buf_.size() >= chunk) flush();
        return *this;
    }
    void scalar(double v, int precision)
    {
        char tmp[64];
        const auto r = precision > 0 ? std::to_chars(tmp, tmp + sizeof tmp, v,
                                                     std::chars_format::general, precision)
                                     : std::to_chars(tmp, tmp + sizeof tmp, v);
        buf_.append(tmp, r.ptr);
    }
    void close()
    {
        flush();
        if (gz_)
        {
            const int rc = gzclose(gz_);
            gz_ = nullptr;
            if (rc != Z_OK) fail("error finishing compressed file");
        }
        if (file_)
        {
            const bool bad = std::fflush(file_) != 0 || std::ferror(file_);
            const int rc = std::fclose(file_);
            file_ = nullptr;
            if (bad || rc != 0) fail(std::string("write error: ") + std::strerror(errno));
        }
    }

private:
    static constexpr std::size_t chunk = 1 << 20;
    void flush()
    {
        if (!buf_.empty()) put(buf_.data(), buf_.size());
        buf_.clear();
    }
    void put(const char* p, std::size_t n)
    {
        if (gz_)
        {
            if (gzwrite(gz_, p, static_cast<unsigned>(n)) != static_cast<int>(n))
                fail("write error (compressed)");
        }
        else if (std::fwrite(p, 1, n, file_) != n)
        {
            fail(std::string("write error: ") + std::strerror(errno));
        }
    }
    [[noreturn]] void fail(const std::string& msg) const { throw FatalError(msg, path_.string()); }

    fs::path path_;
    std::FILE* file_ = nullptr;
    gzFile gz_ = nullptr;
    std::string buf_;
};

struct FileWriter
{
    fs::path dir;
    std::string location;
    PolyMeshWriteOptions opt;

    fs::path pathOf(const std::string& name) const
    {
        return dir / (opt.compress ? name + ".gz" : name);
    }

    void header(OutFile& os, const std::string& className, const std::string& object,
                const std::string& note = {}) const
    {
        os << "/*--------------------------------*- C++ -*----------------------------------*\\\n"
              "|  polyMesher: inside-out polyhedral meshes for OpenFOAM                      |\n"
              "\\*---------------------------------------------------------------------------*/\n"
              "FoamFile\n{\n"
              "    version     2.0;\n"
              "    format      "
           << (opt.binary ? "binary" : "ascii") << ";\n";
        if (opt.binary) os << "    arch        \"LSB;label=32;scalar=64\";\n";
        os << "    class       " << className << ";\n";
        if (!note.empty()) os << "    note        \"" << note << "\";\n";
        os << "    location    \"" << location << "\";\n"
           << "    object      " << object << ";\n}\n"
           << "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n";
    }
    static void footer(OutFile& os)
    {
        os << "\n\n// ************************************************************************* "
              "//\n";
    }

    // A list of labels as an OpenFOAM labelList body ("N\n(\n...\n)" or binary).
    void labelList(OutFile& os, const label* v, std::size_t n) const
    {
        os << '\n' << std::int64_t(n) << '\n' << '(';
        if (opt.binary)
        {
            os.write(v, n * sizeof(label));
        }
        else
        {
            os << '\n';
            for (std::size_t i = 0; i < n; ++i) os << std::int64_t(v[i]) << '\n';
        }
        os << ')';
    }

    void points(const PolyMesh& mesh) const
    {
        OutFile os(pathOf("points"), opt.compress, opt.compressionLevel);
        header(os, "vectorField", "points");
        const std::size_t n = mesh.points.size();
        os << '\n' << std::int64_t(n) << '\n' << '(';
        if (opt.binary)
        {
            static_assert(sizeof(Point) == 3 * sizeof(double));
            os.write(mesh.points.data(), n * sizeof(Point));
        }
        else
        {
            os << '\n';
            for (const Point& p : mesh.points)
            {
                os << '(';
                os.scalar(p.x(), opt.precision);
                os << ' ';
                os.scalar(p.y(), opt.precision);
                os << ' ';
                os.scalar(p.z(), opt.precision);
                os << ")\n";
            }
        }
        os << ')';
        footer(os);
        os.close();
    }

    void faces(const PolyMesh& mesh) const
    {
        OutFile os(pathOf("faces"), opt.compress, opt.compressionLevel);
        if (opt.binary)
        {
            header(os, "faceCompactList", "faces");
            labelList(os, mesh.faceOffsets.data(), mesh.faceOffsets.size());
            os << '\n';
            labelList(os, mesh.faceVertices.data(), mesh.faceVertices.size());
        }
        else
        {
            header(os, "faceList", "faces");
            const label nF = mesh.nFaces();
            os << '\n' << std::int64_t(nF) << "\n(\n";
            for (label f = 0; f < nF; ++f)
            {
                os << std::int64_t(mesh.faceSize(f)) << '(';
                bool first = true;
                for (label v : mesh.face(f))
                {
                    if (!first) os << ' ';
                    first = false;
                    os << std::int64_t(v);
                }
                os << ")\n";
            }
            os << ')';
        }
        footer(os);
        os.close();
    }

    void cellList(const std::string& object, const std::vector<label>& list,
                  const std::string& note) const
    {
        OutFile os(pathOf(object), opt.compress, opt.compressionLevel);
        header(os, "labelList", object, note);
        labelList(os, list.data(), list.size());
        footer(os);
        os.close();
    }

    static std::string padded(const std::string& key)
    {
        return key.size() < 16 ? key + std::string(16 - key.size(), ' ') : key + ' ';
    }

    void boundary(const PolyMesh& mesh) const
    {
        OutFile os(pathOf("boundary"), opt.compress, opt.compressionLevel);
        header(os, "polyBoundaryMesh", "boundary");
        os << '\n' << std::int64_t(mesh.patches.size()) << "\n(\n";
        for (const Patch& p : mesh.patches)
        {
            os << "    " << p.name << "\n    {\n";
            os << "        " << padded("type") << p.type << ";\n";
            if (!p.inGroups.empty())
            {
                os << "        " << padded("inGroups") << std::int64_t(p.inGroups.size()) << '(';
                for (std::size_t i = 0; i < p.inGroups.size(); ++i)
                    os << (i ? " " : "") << p.inGroups[i];
                os << ");\n";
            }
            os << "        " << padded("nFaces") << std::int64_t(p.size) << ";\n";
            os << "        " << padded("startFace") << std::int64_t(p.start) << ";\n";
            for (const auto& [key, value] : p.extraEntries)
            {
                os << "        " << padded(key) << value;
                if (value.empty() || value.front() != '{') os << ';';
                os << '\n';
            }
            os << "    }\n";
        }
        os << ')';
        footer(os);
        os.close();
    }

    void zones(const std::vector<Zone>& zones, const std::string& kind) const
    {
        const std::string object = kind + "Zones";
        OutFile os(pathOf(object), opt.compress, opt.compressionLevel);
        header(os, "regIOobject", object);
        os << '\n' << std::int64_t(zones.size()) << "\n(\n";
        for (const Zone& z : zones)
        {
            os << z.name << "\n{\n    type " << kind << "Zone;\n";
            os << kind << "Labels      List<label> ";
            labelList(os, z.items.data(), z.items.size());
            os << "\n;\n";
            if (kind == "face")
            {
                os << "flipMap         List<bool> ";
                const std::size_t n = z.items.size();
                os << '\n' << std::int64_t(n) << '\n' << '(';
                if (opt.binary)
                {
                    std::vector<unsigned char> bytes(n, 0);
                    for (std::size_t i = 0; i < n && i < z.flipMap.size(); ++i)
                        bytes[i] = z.flipMap[i] ? 1 : 0;
                    os.write(bytes.data(), n);
                }
                else
                {
                    os << '\n';
                    for (std::size_t i = 0; i < n; ++i)
                        os << (i < z.flipMap.size() && z.flipMap[i] ? "1\n" : "0\n");
                }
                os << ")\n;\n";
            }
            os << "}\n\n";
        }
        os << ')';
        footer(os);
        os.close();
    }
};

std::string noteOf(const PolyMesh& mesh)
{
    return "nPoints:" + std::to_string(mesh.nPoints()) +
           "  nCells:" + std::to_string(mesh.nCells()) +
           "  nFaces:" + std::to_string(mesh.nFaces()) +
           "  nInternalFaces:" + std::to_string(mesh.nInternalFaces());
}

// A fresh sibling name for the temporary (or retired) directory.
fs::path siblingName(const fs::path& target, const char* tag)
{
    static std::atomic<int> counter{0};
    for (int attempt = 0;; ++attempt)
    {
        fs::path p = target;
        p += std::string(".") + tag + "-" + std::to_string(::getpid()) + "-" +
             std::to_string(counter++);
        if (!fs::exists(p)) return p;
        if (attempt > 1000) throw FatalError("cannot find a free temporary name", target.string());
    }
}

// Puts the completed directory tmp in place of target (which may exist).
void replaceDirectory(const fs::path& tmp, const fs::path& target)
{
    std::error_code ec;
    if (!fs::exists(target))
    {
        fs::rename(tmp, target, ec);
        if (ec)
            throw FatalError("cannot rename " + tmp.string() + ": " + ec.message(),
                             target.string());
        return;
    }
    if (!fs::is_directory(target))
        throw FatalError("exists and is not a directory", target.string());
#ifdef RENAME_EXCHANGE
    // Swap both names in one step, so target never disappears, then drop the old one.
    if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0)
    {
        fs::remove_all(tmp, ec);
        return;
    }
#endif
    const fs::path old = siblingName(target, "old");
    fs::rename(target, old, ec);
    if (ec) throw FatalError("cannot move the old mesh aside: " + ec.message(), target.string());
    fs::rename(tmp, target, ec);
    if (ec)
    {
        std::error_code ec2;
        fs::rename(old, target, ec2);
        throw FatalError("cannot rename " + tmp.string() + ": " + ec.message(), target.string());
    }
    fs::remove_all(old, ec);
}
} // namespace

void writePolyMesh(const PolyMesh& mesh, const fs::path& polyMeshDir,
                   const PolyMeshWriteOptions& options)
{
    Timer timer;
    if (auto issue = polyMeshIO::findInconsistency(mesh, false))
    {
        throw FatalError("refusing to write an inconsistent mesh (" + issue->file +
                             "): " + issue->message,
                         polyMeshDir.string());
    }
    fs::path target = polyMeshDir;
    if (target.filename().empty()) target = target.parent_path(); // trailing slash
    fs::path parent = target.parent_path();
    std::error_code ec;
    if (!parent.empty())
    {
        fs::create_directories(parent, ec);
        if (ec) throw FatalError("cannot create directory: " + ec.message(), parent.string());
    }

    FileWriter w;
    w.opt = options;
    w.location =
        (parent.filename().empty() ? std::string("constant") : parent.filename().string()) + "/" +
        target.filename().string();
    w.dir = siblingName(target, "tmp");
    fs::create_directory(w.dir, ec);
    if (ec) throw FatalError("cannot create directory: " + ec.message(), w.dir.string());

    try
    {
        const std::string note = noteOf(mesh);
        std::exception_ptr errors[5];
        auto guarded = [&](int i, auto fn)
        {
            return [&errors, i, fn]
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
        tbb::parallel_invoke(guarded(0, [&] { w.points(mesh); }),
                             guarded(1, [&] { w.faces(mesh); }),
                             guarded(2, [&] { w.cellList("owner", mesh.owner, note); }),
                             guarded(3, [&] { w.cellList("neighbour", mesh.neighbour, note); }),
                             guarded(4,
                                     [&]
                                     {
                                         w.boundary(mesh);
                                         if (!mesh.cellZones.empty())
                                             w.zones(mesh.cellZones, "cell");
                                         if (!mesh.faceZones.empty())
                                             w.zones(mesh.faceZones, "face");
                                         if (!mesh.pointZones.empty())
                                             w.zones(mesh.pointZones, "point");
                                     }));
        for (auto& e : errors)
            if (e) std::rethrow_exception(e);
        replaceDirectory(w.dir, target);
    }
    catch (...)
    {
        fs::remove_all(w.dir, ec);
        throw;
    }
    info() << "Wrote polyMesh " << target.string() << " (" << (options.binary ? "binary" : "ascii")
           << (options.compress ? ", compressed" : "") << "): " << mesh.nCells() << " cells, "
           << mesh.nFaces() << " faces, " << mesh.nPoints() << " points in " << timer.seconds()
           << " s\n";
}
} // namespace pm
