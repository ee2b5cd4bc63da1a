#include "surface/SurfaceIO.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unistd.h>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "core/NumberText.hpp"

namespace pm
{
namespace fs = std::filesystem;

namespace
{
std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

bool isSpace(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

// Parses a whole token as a double; false if it is not a number. "+1.5" is accepted.
bool toDouble(std::string_view tok, double& v)
{
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    if (tok.empty()) return false;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

bool toLong(std::string_view tok, long long& v)
{
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    if (tok.empty()) return false;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

std::string shown(std::string_view s)
{
    std::string out = "'";
    for (char c : s.substr(0, 40))
        out +=
            (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) ? '?' : c;
    if (s.size() > 40) out += "...";
    return out + "'";
}

// Splits text into lines, yielding (line number, line without the newline).
class LineReader
{
public:
    explicit LineReader(std::string_view text) : text_(text) {}
    bool next(std::string_view& line)
    {
        if (pos_ >= text_.size()) return false;
        const size_t end = text_.find('\n', pos_);
        const size_t stop = end == std::string_view::npos ? text_.size() : end;
        line = text_.substr(pos_, stop - pos_);
        pos_ = stop + 1;
        ++lineNo_;
        return true;
    }
    int lineNo() const { return lineNo_; }

private:
    std::string_view text_;
    size_t pos_ = 0;
    int lineNo_ = 0;
};

// Lines of a file read a block at a time, so a large ascii surface is never held whole (a
// 1.7 GB STL of 5 million triangles was most of the reader's peak). A line stays valid until
// the next call; one longer than the block grows the block.
class FileLineReader
{
public:
    FileLineReader(const fs::path& file, const std::string& src) : in_(file, std::ios::binary)
    {
        if (!in_) fatalIn(src, 0, "cannot open surface file for reading");
        buf_.resize(std::size_t(1) << 22);
    }
    bool next(std::string_view& line)
    {
        for (;;)
        {
            const char* from = buf_.data() + pos_;
            if (const void* nl = std::memchr(from, '\n', end_ - pos_))
            {
                const char* stop = static_cast<const char*>(nl);
                line = std::string_view(from, static_cast<std::size_t>(stop - from));
                pos_ = static_cast<std::size_t>(stop - buf_.data()) + 1;
                ++lineNo_;
                return true;
            }
            if (eof_)
            {
                if (pos_ >= end_) return false;
                line = std::string_view(from, end_ - pos_);
                pos_ = end_;
                ++lineNo_;
                return true;
            }
            // The partial line to the front, then the next block behind it.
            std::memmove(buf_.data(), from, end_ - pos_);
            end_ -= pos_;
            pos_ = 0;
            if (end_ == buf_.size()) buf_.resize(2 * buf_.size());
            in_.read(buf_.data() + end_, static_cast<std::streamsize>(buf_.size() - end_));
            const std::size_t got = static_cast<std::size_t>(in_.gcount());
            end_ += got;
            eof_ = got == 0 || !in_;
        }
    }
    int lineNo() const { return lineNo_; }

private:
    std::ifstream in_;
    std::string buf_;
    std::size_t pos_ = 0, end_ = 0;
    bool eof_ = false;
    int lineNo_ = 0;
};

// Points of a surface being read, each distinct position once: STL repeats a vertex's
// coordinates in every triangle round it (six times on a closed surface), and the repeats
// are bit for bit equal, so they are joined as they are read (open addressing on the
// coordinates) instead of held until the tolerance merge. The merge after it finds what it
// found before: a repeat always joins the point its first occurrence joined.
class ExactPointWelder
{
public:
    explicit ExactPointWelder(std::vector<Point>& points) : points_(points) { rehash(1u << 16); }
    label add(const Point& p)
    {
        if (2 * (points_.size() + 1) > slots_.size()) rehash(2 * slots_.size());
        std::size_t i = hash(p) & (slots_.size() - 1);
        for (; slots_[i] != noLabel; i = (i + 1) & (slots_.size() - 1))
        {
            if (points_[slots_[i]] == p) return slots_[i];
        }
        slots_[i] = static_cast<label>(points_.size());
        points_.push_back(p);
        return slots_[i];
    }

private:
    static std::size_t hash(const Point& p)
    {
        std::uint64_t h = 0x9E3779B97F4A7C15ull;
        for (int d = 0; d < 3; ++d)
        {
            // +0.0 for -0.0: they compare equal, so they must meet in one slot.
            const double x = p[d] == 0.0 ? 0.0 : p[d];
            std::uint64_t b;
            std::memcpy(&b, &x, sizeof b);
            h = (h ^ b) * 0xBF58476D1CE4E5B9ull;
            h ^= h >> 31;
        }
        return static_cast<std::size_t>(h);
    }
    void rehash(std::size_t n)
    {
        slots_.assign(n, noLabel);
        for (std::size_t k = 0; k < points_.size(); ++k)
        {
            std::size_t i = hash(points_[k]) & (n - 1);
            while (slots_[i] != noLabel) i = (i + 1) & (n - 1);
            slots_[i] = static_cast<label>(k);
        }
    }
    std::vector<Point>& points_;
    std::vector<label> slots_;
};

// Whitespace-separated words of one line.
class Words
{
public:
    explicit Words(std::string_view line) : line_(line) {}
    bool next(std::string_view& w)
    {
        while (pos_ < line_.size() && isSpace(line_[pos_])) ++pos_;
        if (pos_ >= line_.size()) return false;
        const size_t start = pos_;
        while (pos_ < line_.size() && !isSpace(line_[pos_])) ++pos_;
        w = line_.substr(start, pos_ - start);
        return true;
    }
    std::string_view rest()
    {
        while (pos_ < line_.size() && isSpace(line_[pos_])) ++pos_;
        std::string_view r = line_.substr(pos_);
        while (!r.empty() && isSpace(r.back())) r.remove_suffix(1);
        return r;
    }

private:
    std::string_view line_;
    size_t pos_ = 0;
};

// ASCII case folding, as std::tolower in the C locale but inline (the call was a tenth of
// reading a large ascii STL, three keyword tests per line).
bool iequals(std::string_view a, std::string_view b)
{
    if (a.size() != b.size()) return false;
    auto fold = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
    for (size_t i = 0; i < a.size(); ++i)
        if (fold(a[i]) != fold(b[i])) return false;
    return true;
}

Point readPointWords(Words& w, const std::string& src, int line, const char* what)
{
    Point p;
    for (int d = 0; d < 3; ++d)
    {
        std::string_view tok;
        if (!w.next(tok)) fatalIn(src, line, std::string("expected 3 coordinates for ") + what);
        double v;
        if (!toDouble(tok, v))
            fatalIn(src, line,
                    std::string("expected a number in ") + what + ", found " + shown(tok));
        if (!std::isfinite(v))
            fatalIn(src, line,
                    std::string("coordinate ") + shown(tok) + " of " + what + " is not finite");
        p[d] = v;
    }
    return p;
}

void appendPoint(std::string& out, const Point& p, char sep = ' ')
{
    appendNumber(out, p[0]);
    out += sep;
    appendNumber(out, p[1]);
    out += sep;
    appendNumber(out, p[2]);
}
} // namespace

// ---------------------------------------------------------------------------------------

SurfaceFormat surfaceFormatOf(const fs::path& file)
{
    fs::path p = file;
    if (lower(p.extension().string()) == ".gz") p = p.stem();
    const std::string ext = lower(p.extension().string());
    if (ext == ".stl" || ext == ".stlb") return SurfaceFormat::stl;
    if (ext == ".obj") return SurfaceFormat::obj;
    if (ext == ".fms") return SurfaceFormat::fms;
    if (ext == ".vtk") return SurfaceFormat::vtk;
    fatalIn(file.string(), 0,
            "unknown surface format " + shown(ext) +
                " (expected .stl, .stlb, .obj, .fms or .vtk, optionally with .gz)");
}

std::string surfaceStem(const fs::path& file)
{
    fs::path p = file.filename();
    if (lower(p.extension().string()) == ".gz") p = p.stem();
    return p.stem().string();
}

std::string readFileBytes(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in) fatalIn(file.string(), 0, "cannot open surface file for reading");
    // In one read of the file's size: char by char into a growing string was slow and held
    // up to twice the file while it grew.
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(file, ec);
    std::string bytes;
    if (!ec)
    {
        bytes.resize(static_cast<std::size_t>(size));
        in.read(bytes.data(), static_cast<std::streamsize>(size));
        bytes.resize(static_cast<std::size_t>(in.gcount()));
    }
    else
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
        static_cast<unsigned char>(bytes[1]) == 0x8b)
    {
        // gzip: inflate in chunks (windowBits 15+32 accepts gzip and zlib headers).
        z_stream zs{};
        if (inflateInit2(&zs, 15 + 32) != Z_OK)
            fatalIn(file.string(), 0, "zlib initialisation failed");
        zs.next_in = reinterpret_cast<Bytef*>(bytes.data());
        zs.avail_in = static_cast<uInt>(bytes.size());
        std::string out;
        char buf[1 << 16];
        int rc = Z_OK;
        while (rc != Z_STREAM_END)
        {
            zs.next_out = reinterpret_cast<Bytef*>(buf);
            zs.avail_out = sizeof(buf);
            rc = inflate(&zs, Z_NO_FLUSH);
            if (rc != Z_OK && rc != Z_STREAM_END)
            {
                inflateEnd(&zs);
                fatalIn(file.string(), 0,
                        "corrupt gzip data (zlib error " + std::to_string(rc) + ")");
            }
            out.append(buf, sizeof(buf) - zs.avail_out);
            if (rc == Z_OK && zs.avail_in == 0 && zs.avail_out != 0)
            {
                inflateEnd(&zs);
                fatalIn(file.string(), 0, "truncated gzip data");
            }
        }
        inflateEnd(&zs);
        return out;
    }
    return bytes;
}

void validateSurface(const TriSurface& s, const std::string& src)
{
    if (s.trianglePatch.size() != s.triangles.size())
        fatalIn(src, 0,
                "internal: " + std::to_string(s.trianglePatch.size()) + " patch indices for " +
                    std::to_string(s.triangles.size()) + " triangles");
    for (label i = 0; i < s.nPoints(); ++i)
        if (!s.points[i].allFinite())
            fatalIn(src, 0, "point " + std::to_string(i) + " is not finite");
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        for (label v : s.triangles[t])
            if (v < 0 || v >= s.nPoints())
                fatalIn(src, 0,
                        "triangle " + std::to_string(t) + " refers to point " + std::to_string(v) +
                            " but there are " + std::to_string(s.nPoints()) + " points");
        if (s.trianglePatch[t] < 0 || s.trianglePatch[t] >= s.nPatches())
            fatalIn(src, 0,
                    "triangle " + std::to_string(t) + " is in patch " +
                        std::to_string(s.trianglePatch[t]) + " but there are " +
                        std::to_string(s.nPatches()) + " patches");
    }
    for (size_t e = 0; e < s.featureEdges.size(); ++e)
        for (label v : s.featureEdges[e])
            if (v < 0 || v >= s.nPoints())
                fatalIn(src, 0,
                        "feature edge " + std::to_string(e) + " refers to point " +
                            std::to_string(v) + " but there are " + std::to_string(s.nPoints()) +
                            " points");
}

// --------------------------------------------------------------------------------- STL

namespace
{
// The ascii STL grammar over any line source, into s (empty); weld (may be null, else on
// s.points) joins repeated points.
template <class Lines>
void parseStlAsciiInto(Lines& lines, const std::string& src, TriSurface& s, ExactPointWelder* weld)
{
    std::string_view line;
    enum class State
    {
        outside,
        inSolid,
        inFacet,
        inLoop
    };
    State state = State::outside;
    label patch = noLabel;
    int nSolids = 0, nLoopVertices = 0, facetLine = 0;
    std::array<label, 3> tri{};
    while (lines.next(line))
    {
        const int ln = lines.lineNo();
        Words w(line);
        std::string_view kw;
        if (!w.next(kw)) continue;
        if (iequals(kw, "solid"))
        {
            if (state != State::outside)
                fatalIn(src, ln, "'solid' inside another solid (missing 'endsolid')");
            std::string name(w.rest());
            // Names are the first word (some exporters append comments after it).
            if (const size_t sp = name.find_first_of(" \t"); sp != std::string::npos)
                name.resize(sp);
            if (name.empty()) name = "patch" + std::to_string(nSolids);
            ++nSolids;
            patch = s.findOrAddPatch(name);
            state = State::inSolid;
        }
        else if (iequals(kw, "facet"))
        {
            if (state != State::inSolid)
                fatalIn(src, ln,
                        state == State::outside ? "'facet' outside a solid"
                                                : "'facet' inside a facet (missing 'endfacet')");
            state = State::inFacet;
            facetLine = ln;
        }
        else if (iequals(kw, "outer"))
        {
            if (state != State::inFacet) fatalIn(src, ln, "'outer loop' outside a facet");
            state = State::inLoop;
            nLoopVertices = 0;
        }
        else if (iequals(kw, "vertex"))
        {
            if (state != State::inLoop) fatalIn(src, ln, "'vertex' outside an 'outer loop'");
            if (nLoopVertices == 3)
                fatalIn(src, ln, "facet has more than 3 vertices (only triangles are allowed)");
            const Point p = readPointWords(w, src, ln, "vertex");
            if (weld)
                tri[nLoopVertices++] = weld->add(p);
            else
            {
                tri[nLoopVertices++] = s.nPoints();
                s.points.push_back(p);
            }
        }
        else if (iequals(kw, "endloop"))
        {
            if (state != State::inLoop) fatalIn(src, ln, "'endloop' without 'outer loop'");
            if (nLoopVertices != 3)
                fatalIn(src, ln,
                        "facet has " + std::to_string(nLoopVertices) + " vertices, expected 3");
            state = State::inFacet;
        }
        else if (iequals(kw, "endfacet"))
        {
            if (state != State::inFacet)
                fatalIn(src, ln, "'endfacet' without 'facet' or before 'endloop'");
            if (nLoopVertices != 3)
                fatalIn(src, facetLine,
                        "facet has " + std::to_string(nLoopVertices) + " vertices, expected 3");
            s.triangles.push_back(tri);
            s.trianglePatch.push_back(patch);
            nLoopVertices = 0;
            state = State::inSolid;
        }
        else if (iequals(kw, "endsolid"))
        {
            if (state != State::inSolid)
                fatalIn(src, ln, "'endsolid' inside a facet or without 'solid'");
            state = State::outside;
        }
        else
        {
            fatalIn(src, ln,
                    "expected an STL keyword (solid facet outer vertex endloop endfacet endsolid), "
                    "found " +
                        shown(kw));
        }
    }
    if (state != State::outside && state != State::inSolid)
        fatalIn(src, lines.lineNo(), "unexpected end of file inside a facet");
    if (nSolids == 0) fatalIn(src, 0, "no 'solid' found: not an ascii STL file");
    if (s.triangles.empty()) fatalIn(src, 0, "ascii STL contains no facets");
}
} // namespace

TriSurface parseStlAscii(std::string_view text, const std::string& src)
{
    LineReader lines(text);
    TriSurface s;
    parseStlAsciiInto(lines, src, s, nullptr);
    return s;
}

namespace
{
// The triangle count of a binary STL of size bytes whose header is head (84 bytes or
// fewer, the whole file then), checked against the size.
std::uint32_t binaryStlCount(std::string_view head, std::uint64_t size, const std::string& src)
{
    if (size < 84)
        fatalIn(src, 0,
                "binary STL needs at least 84 bytes (header and count), file has " +
                    std::to_string(size));
    std::uint32_t n = 0;
    std::memcpy(&n, head.data() + 80, 4);
    const std::uint64_t expected = 84ull + 50ull * n;
    if (expected != size)
        fatalIn(src, 0,
                "binary STL header says " + std::to_string(n) + " triangles (" +
                    std::to_string(expected) + " bytes) but the file has " + std::to_string(size) +
                    " bytes");
    if (n == 0) fatalIn(src, 0, "binary STL contains no triangles");
    if (n > static_cast<std::uint32_t>(std::numeric_limits<label>::max() / 3))
        fatalIn(src, 0, "binary STL has too many triangles for 32-bit labels");
    return n;
}

// Triangles first .. first + count of a binary STL from their 50-byte records, appended to s
// (patch 0); weld (may be null, else on s.points) joins repeated points.
void appendBinaryStlTriangles(const char* records, std::uint32_t first, std::uint32_t count,
                              const std::string& src, TriSurface& s, ExactPointWelder* weld)
{
    const char* p = records;
    for (std::uint32_t t = first; t < first + count; ++t, p += 50)
    {
        float v[9];
        std::memcpy(v, p + 12, sizeof(v)); // skip the normal: it is recomputed from the corners
        std::array<label, 3> tri;
        for (int k = 0; k < 3; ++k)
        {
            const Point q(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
            if (!q.allFinite())
                fatalIn(src, 0,
                        "binary STL triangle " + std::to_string(t) +
                            " has a non-finite coordinate");
            if (weld)
                tri[k] = weld->add(q);
            else
            {
                tri[k] = s.nPoints();
                s.points.push_back(q);
            }
        }
        s.triangles.push_back(tri);
        s.trianglePatch.push_back(0);
    }
}

// Ascii when the bytes after leading blanks start with "solid", unless the size matches the
// binary count and the bytes after the 84-byte header are not text (binary files may start
// with "solid" too). head: the first 600 bytes (or the whole file), size: the file's.
bool looksLikeAsciiStl(std::string_view head, std::uint64_t size)
{
    size_t i = 0;
    while (i < head.size() && isSpace(head[i])) ++i;
    const bool startsSolid = head.size() - i >= 5 && iequals(head.substr(i, 5), "solid");
    if (!startsSolid) return false;
    bool binarySizeMatches = false;
    if (size >= 84 && head.size() >= 84)
    {
        std::uint32_t n = 0;
        std::memcpy(&n, head.data() + 80, 4);
        binarySizeMatches = 84ull + 50ull * n == size;
    }
    bool text = true;
    for (size_t k = 84; k < std::min<size_t>(head.size(), 600); ++k)
    {
        const unsigned char c = static_cast<unsigned char>(head[k]);
        if (c < 9 || (c > 13 && c < 32) || c > 126) text = false;
    }
    return !(binarySizeMatches && !text);
}

bool isGzipFile(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    unsigned char magic[2] = {0, 0};
    in.read(reinterpret_cast<char*>(magic), 2);
    return in.gcount() == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
}

// An STL file (not compressed) read as it is parsed, a block at a time, with its repeated
// points joined; nRead gets the number of vertices in the file.
TriSurface readStlFile(const fs::path& file, const std::string& src, const std::string& stem,
                       label& nRead)
{
    const std::uint64_t size = fs::file_size(file);
    if (size == 0) fatalIn(src, 0, "empty file");
    std::ifstream in(file, std::ios::binary);
    if (!in) fatalIn(src, 0, "cannot open surface file for reading");
    std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(size, 600)), '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    TriSurface s;
    ExactPointWelder weld(s.points);
    if (looksLikeAsciiStl(head, size))
    {
        in.close();
        FileLineReader lines(file, src);
        parseStlAsciiInto(lines, src, s, &weld);
        nRead = 3 * s.nTriangles();
        return s;
    }
    const std::uint32_t n = binaryStlCount(head, size, src);
    s.patches.push_back({stem.empty() ? std::string("patch0") : stem, "patch"});
    s.triangles.reserve(n);
    s.trianglePatch.reserve(n);
    in.seekg(84);
    constexpr std::uint32_t block = 1u << 16;
    std::string records(50 * std::size_t(block), '\0');
    for (std::uint32_t first = 0; first < n; first += block)
    {
        const std::uint32_t count = std::min(block, n - first);
        in.read(records.data(), 50 * std::streamsize(count));
        if (in.gcount() != 50 * std::streamsize(count)) fatalIn(src, 0, "read error");
        appendBinaryStlTriangles(records.data(), first, count, src, s, &weld);
    }
    nRead = 3 * s.nTriangles();
    return s;
}
} // namespace

TriSurface parseStlBinary(std::string_view bytes, const std::string& src,
                          const std::string& patchName)
{
    const std::uint32_t n = binaryStlCount(bytes.substr(0, 84), bytes.size(), src);
    TriSurface s;
    s.patches.push_back({patchName.empty() ? std::string("patch0") : patchName, "patch"});
    s.points.reserve(3 * static_cast<size_t>(n));
    s.triangles.reserve(n);
    s.trianglePatch.reserve(n);
    appendBinaryStlTriangles(bytes.data() + 84, 0, n, src, s, nullptr);
    return s;
}

TriSurface parseStl(std::string_view bytes, const std::string& src,
                    const std::string& binaryPatchName)
{
    if (bytes.empty()) fatalIn(src, 0, "empty file");
    if (looksLikeAsciiStl(bytes.substr(0, 600), bytes.size())) return parseStlAscii(bytes, src);
    return parseStlBinary(bytes, src, binaryPatchName);
}

std::string formatStlAscii(const TriSurface& s)
{
    std::string out;
    out.reserve(static_cast<size_t>(s.nTriangles()) * 250);
    // One solid per patch, triangles in their original order within it.
    std::vector<std::vector<label>> byPatch(std::max<label>(s.nPatches(), 1));
    for (label t = 0; t < s.nTriangles(); ++t)
        byPatch[s.nPatches() ? s.trianglePatch[t] : 0].push_back(t);
    for (size_t p = 0; p < byPatch.size(); ++p)
    {
        if (byPatch[p].empty()) continue;
        const std::string name = s.nPatches() ? s.patches[p].name : std::string("patch0");
        out += "solid " + name + "\n";
        for (label t : byPatch[p])
        {
            Vector n = s.areaNormal(t);
            const double mag = n.norm();
            n = mag > VSMALL ? Vector(n / mag) : Vector::Zero();
            out += "  facet normal ";
            appendPoint(out, n);
            out += "\n    outer loop\n";
            for (label v : s.triangles[t])
            {
                out += "      vertex ";
                appendPoint(out, s.points[v]);
                out += '\n';
            }
            out += "    endloop\n  endfacet\n";
        }
        out += "endsolid " + name + "\n";
    }
    return out;
}

std::string formatStlBinary(const TriSurface& s)
{
    std::string out(84 + 50 * static_cast<size_t>(s.nTriangles()), '\0');
    const char header[] = "polyMesher binary STL";
    std::memcpy(out.data(), header, sizeof(header) - 1);
    const std::uint32_t n = static_cast<std::uint32_t>(s.nTriangles());
    std::memcpy(out.data() + 80, &n, 4);
    char* p = out.data() + 84;
    for (label t = 0; t < s.nTriangles(); ++t, p += 50)
    {
        Vector nrm = s.areaNormal(t);
        const double mag = nrm.norm();
        nrm = mag > VSMALL ? Vector(nrm / mag) : Vector::Zero();
        float v[12];
        for (int d = 0; d < 3; ++d) v[d] = static_cast<float>(nrm[d]);
        for (int k = 0; k < 3; ++k)
            for (int d = 0; d < 3; ++d)
                v[3 + 3 * k + d] = static_cast<float>(s.points[s.triangles[t][k]][d]);
        std::memcpy(p, v, sizeof(v));
        const std::uint16_t attr = 0;
        std::memcpy(p + 48, &attr, 2);
    }
    return out;
}

// --------------------------------------------------------------------------------- OBJ

TriSurface parseObj(std::string_view text, const std::string& src, const std::string& defaultPatch)
{
    if (text.empty()) fatalIn(src, 0, "empty file");
    TriSurface s;
    LineReader lines(text);
    std::string_view line;
    std::string group = defaultPatch;
    label patch = noLabel; // created when the first face of a group appears
    std::vector<label> face;
    long long maxIndex = -1;
    int maxIndexLine = 0;
    std::string pending; // a line continued with a trailing backslash
    while (lines.next(line))
    {
        const int ln = lines.lineNo();
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (!line.empty() && line.back() == '\\')
        {
            pending.append(line.substr(0, line.size() - 1));
            pending += ' ';
            continue;
        }
        std::string joined;
        if (!pending.empty())
        {
            joined = pending + std::string(line);
            pending.clear();
            line = joined;
        }
        Words w(line);
        std::string_view kw;
        if (!w.next(kw) || kw.front() == '#') continue;
        if (kw == "v")
        {
            s.points.push_back(readPointWords(w, src, ln, "vertex"));
        }
        else if (kw == "g" || kw == "o")
        {
            // The first name is the patch ("g a b" puts the faces in groups a and b).
            std::string_view name;
            group = w.next(name) ? std::string(name) : defaultPatch;
            patch = noLabel;
        }
        else if (kw == "f")
        {
            face.clear();
            std::string_view tok;
            while (w.next(tok))
            {
                // "v", "v/vt", "v//vn", "v/vt/vn": only the vertex index matters.
                const std::string_view vtok = tok.substr(0, tok.find('/'));
                long long idx;
                if (!toLong(vtok, idx))
                    fatalIn(src, ln, "expected a vertex index in face, found " + shown(tok));
                const long long nv = static_cast<long long>(s.points.size());
                if (idx < 0)
                {
                    // OBJ relative index: -1 is the last vertex defined above this line.
                    // (Compared as idx < -nv: negating idx overflows for the smallest value.)
                    if (idx < -nv)
                        fatalIn(src, ln,
                                "face refers to relative vertex " + shown(vtok) + " but only " +
                                    std::to_string(nv) + " vertices are defined before line " +
                                    std::to_string(ln));
                    idx = nv + idx;
                }
                else if (idx == 0)
                    fatalIn(src, ln, "face refers to vertex 0 (OBJ indices start at 1)");
                else
                {
                    idx -= 1;
                    if (idx > std::numeric_limits<label>::max() - 1)
                        fatalIn(src, ln, "vertex index " + shown(tok) + " is too large");
                    if (idx > maxIndex)
                    {
                        maxIndex = idx;
                        maxIndexLine = ln;
                    }
                }
                face.push_back(static_cast<label>(idx));
            }
            if (face.size() < 3)
                fatalIn(src, ln,
                        "face has " + std::to_string(face.size()) +
                            " vertices, expected at least 3");
            if (patch == noLabel) patch = s.findOrAddPatch(group);
            // Fan triangulation from the first vertex, as the polygon is given.
            for (size_t k = 1; k + 1 < face.size(); ++k)
            {
                s.triangles.push_back({face[0], face[k], face[k + 1]});
                s.trianglePatch.push_back(patch);
            }
        }
        // Everything else (vn, vt, s, l, usemtl, mtllib, ...) does not shape the surface.
    }
    if (maxIndex >= static_cast<long long>(s.points.size()))
        fatalIn(src, maxIndexLine,
                "face refers to vertex " + std::to_string(maxIndex + 1) +
                    " but the file defines only " + std::to_string(s.points.size()) + " vertices");
    if (s.triangles.empty()) fatalIn(src, 0, "OBJ file contains no faces");
    return s;
}

namespace
{
// Whether parseObj reads "g name" back as exactly this name: one word (no white space),
// not ending in a backslash (that would continue the line onto the next).
bool objNameReadsBack(const std::string& name)
{
    if (name.empty() || name.back() == '\\') return false;
    for (char c : name)
        if (isSpace(c)) return false;
    return true;
}

// The group name written for each patch: its own name when that reads back, else the
// name with white space and trailing backslashes made '_' (then _2, _3... until unique).
std::vector<std::string> objGroupNames(const TriSurface& s, const std::vector<bool>& used)
{
    std::vector<std::string> names(used.size());
    std::set<std::string> taken;
    for (size_t p = 0; p < used.size(); ++p)
    {
        const std::string& name = s.nPatches() ? s.patches[p].name : std::string("patch0");
        if (used[p] && objNameReadsBack(name) && taken.insert(name).second) names[p] = name;
    }
    for (size_t p = 0; p < used.size(); ++p)
    {
        if (!used[p] || !names[p].empty()) continue;
        std::string base = s.nPatches() ? s.patches[p].name : std::string();
        for (char& c : base)
            if (isSpace(c)) c = '_';
        for (size_t k = base.size(); k > 0 && base[k - 1] == '\\'; --k) base[k - 1] = '_';
        if (base.empty()) base = "patch" + std::to_string(p);
        std::string name = base;
        for (int k = 2; !taken.insert(name).second; ++k) name = base + "_" + std::to_string(k);
        names[p] = name;
    }
    return names;
}
} // namespace

std::string formatObj(const TriSurface& s)
{
    std::string out = "# polyMesher surface: " + std::to_string(s.nPoints()) + " points, " +
                      std::to_string(s.nTriangles()) + " triangles\n";
    for (const Point& p : s.points)
    {
        out += "v ";
        appendPoint(out, p);
        out += '\n';
    }
    std::vector<std::vector<label>> byPatch(std::max<label>(s.nPatches(), 1));
    for (label t = 0; t < s.nTriangles(); ++t)
        byPatch[s.nPatches() ? s.trianglePatch[t] : 0].push_back(t);
    std::vector<bool> used(byPatch.size());
    for (size_t p = 0; p < byPatch.size(); ++p) used[p] = !byPatch[p].empty();
    const std::vector<std::string> groupNames = objGroupNames(s, used);
    for (size_t p = 0; p < byPatch.size(); ++p)
    {
        if (byPatch[p].empty()) continue;
        out += "g " + groupNames[p] + "\n";
        for (label t : byPatch[p])
        {
            out += "f";
            for (label v : s.triangles[t])
            {
                out += ' ';
                appendLabel(out, v + 1);
            }
            out += '\n';
        }
    }
    return out;
}

// --------------------------------------------------------------------------------- FMS

namespace
{
// Tokens of OpenFOAM's list syntax: words/numbers, and ( ) { } as single characters.
class FoamLexer
{
public:
    FoamLexer(std::string_view text, const std::string& src) : text_(text), src_(src) {}

    struct Tok
    {
        std::string_view text;
        int line = 0;
        bool eof = false;
        bool isPunct(char c) const { return text.size() == 1 && text[0] == c; }
    };

    Tok next()
    {
        skip();
        Tok t;
        t.line = line_;
        if (pos_ >= text_.size())
        {
            t.eof = true;
            return t;
        }
        const char c = text_[pos_];
        if (c == '(' || c == ')' || c == '{' || c == '}' || c == ';')
        {
            t.text = text_.substr(pos_++, 1);
            return t;
        }
        const size_t start = pos_;
        while (pos_ < text_.size() && !isSpace(text_[pos_]) && text_[pos_] != '(' &&
               text_[pos_] != ')' && text_[pos_] != '{' && text_[pos_] != '}' && text_[pos_] != ';')
            ++pos_;
        t.text = text_.substr(start, pos_ - start);
        return t;
    }
    Tok peek()
    {
        const size_t p = pos_;
        const int l = line_;
        Tok t = next();
        pos_ = p;
        line_ = l;
        return t;
    }
    void expect(char c, const char* what)
    {
        const Tok t = next();
        if (!t.isPunct(c))
            fatalIn(src_, t.line,
                    std::string("expected '") + c + "' " + what + ", found " +
                        (t.eof ? std::string("end of file") : shown(t.text)));
    }
    long long integer(const char* what)
    {
        const Tok t = next();
        long long v;
        if (t.eof || !toLong(t.text, v))
            fatalIn(src_, t.line,
                    std::string("expected an integer (") + what + "), found " +
                        (t.eof ? std::string("end of file") : shown(t.text)));
        return v;
    }
    double number(const char* what)
    {
        const Tok t = next();
        double v;
        if (t.eof || !toDouble(t.text, v))
            fatalIn(src_, t.line,
                    std::string("expected a number (") + what + "), found " +
                        (t.eof ? std::string("end of file") : shown(t.text)));
        if (!std::isfinite(v))
            fatalIn(src_, t.line, std::string(what) + " " + shown(t.text) + " is not finite");
        return v;
    }
    std::string word(const char* what)
    {
        const Tok t = next();
        if (t.eof || (t.text.size() == 1 && std::strchr("(){};", t.text[0])))
            fatalIn(src_, t.line,
                    std::string("expected a word (") + what + "), found " +
                        (t.eof ? std::string("end of file") : shown(t.text)));
        return std::string(t.text);
    }
    // "N" of a counted list; the opening '(' is consumed by the caller.
    label count(const char* what, long long limit)
    {
        const Tok t = peek();
        const long long n = integer(what);
        if (n < 0 || n > limit)
            fatalIn(src_, t.line,
                    std::string("list size ") + std::to_string(n) + " of " + what +
                        " is out of range");
        return static_cast<label>(n);
    }
    // After N items: the list must close here; otherwise the count is wrong.
    void closeList(label n, const char* what)
    {
        const Tok t = next();
        if (!t.isPunct(')'))
            fatalIn(src_, t.line,
                    std::string("list of ") + what + " declared " + std::to_string(n) +
                        " entries but does not end after them (found " +
                        (t.eof ? std::string("end of file") : shown(t.text)) + ")");
    }
    // Reads one item's opening '(' or detects a premature ')'.
    void openItem(label i, label n, const char* what)
    {
        const Tok t = next();
        if (t.isPunct(')'))
            fatalIn(src_, t.line,
                    std::string("list of ") + what + " declared " + std::to_string(n) +
                        " entries but ends after " + std::to_string(i));
        if (!t.isPunct('('))
            fatalIn(src_, t.line,
                    std::string("expected '(' starting ") + what + " " + std::to_string(i) +
                        ", found " + (t.eof ? std::string("end of file") : shown(t.text)));
    }
    int line() const { return line_; }
    const std::string& src() const { return src_; }

private:
    void skip()
    {
        while (pos_ < text_.size())
        {
            const char c = text_[pos_];
            if (c == '\n')
            {
                ++line_;
                ++pos_;
            }
            else if (isSpace(c))
                ++pos_;
            else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/')
            {
                while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
            }
            else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*')
            {
                pos_ += 2;
                while (pos_ + 1 < text_.size() && !(text_[pos_] == '*' && text_[pos_ + 1] == '/'))
                {
                    if (text_[pos_] == '\n') ++line_;
                    ++pos_;
                }
                pos_ = std::min(pos_ + 2, text_.size());
            }
            else
                break;
        }
    }
    std::string_view text_;
    const std::string& src_;
    size_t pos_ = 0;
    int line_ = 1;
};

// A list of labels "N(a b c)" or "N{a}" (uniform); index limits checked by the caller.
std::vector<label> readLabelList(FoamLexer& lex, const char* what, long long maxEntries)
{
    const label n = lex.count(what, maxEntries);
    std::vector<label> items;
    const auto open = lex.next();
    if (open.isPunct('{'))
    {
        const long long v = lex.integer(what);
        lex.expect('}', "closing a uniform list");
        items.assign(n, static_cast<label>(v));
        return items;
    }
    if (!open.isPunct('('))
        fatalIn(lex.src(), open.line, std::string("expected '(' starting the list of ") + what);
    items.reserve(std::min<label>(n, 1 << 20));
    for (label i = 0; i < n; ++i)
    {
        const auto t = lex.peek();
        if (t.isPunct(')'))
            fatalIn(lex.src(), t.line,
                    std::string("list of ") + what + " declared " + std::to_string(n) +
                        " entries but ends after " + std::to_string(i));
        const long long v = lex.integer(what);
        if (v < std::numeric_limits<label>::min() || v > std::numeric_limits<label>::max())
            fatalIn(lex.src(), t.line, std::string("label ") + std::to_string(v) + " out of range");
        items.push_back(static_cast<label>(v));
    }
    lex.closeList(n, what);
    return items;
}

void readSubsets(FoamLexer& lex, std::vector<SurfaceSubset>& subsets, const char* what,
                 long long maxItem)
{
    const label n = lex.count(what, 1 << 20);
    lex.expect('(', (std::string("starting the ") + what).c_str());
    for (label i = 0; i < n; ++i)
    {
        const auto t = lex.peek();
        if (t.isPunct(')'))
            fatalIn(lex.src(), t.line,
                    std::string("list of ") + what + " declared " + std::to_string(n) +
                        " entries but ends after " + std::to_string(i));
        SurfaceSubset sub;
        sub.name = lex.word("subset name");
        lex.integer("subset type"); // cfMesh's meshSubset type flag; implied by the list
        const auto where = lex.peek();
        sub.items = readLabelList(lex, what, 1ll << 30);
        for (label v : sub.items)
            if (v < 0 || v >= maxItem)
                fatalIn(lex.src(), where.line,
                        std::string("subset '") + sub.name + "' of " + what + " refers to " +
                            std::to_string(v) + " but there are only " + std::to_string(maxItem));
        subsets.push_back(std::move(sub));
    }
    lex.closeList(n, what);
}
} // namespace

TriSurface parseFms(std::string_view text, const std::string& src)
{
    if (text.empty()) fatalIn(src, 0, "empty file");
    FoamLexer lex(text, src);
    TriSurface s;
    // Optional FoamFile header.
    if (lex.peek().text == "FoamFile")
    {
        lex.next();
        lex.expect('{', "after FoamFile");
        int depth = 1;
        while (depth > 0)
        {
            const auto t = lex.next();
            if (t.eof) fatalIn(src, t.line, "unterminated FoamFile header");
            if (t.isPunct('{')) ++depth;
            if (t.isPunct('}')) --depth;
        }
    }
    const long long sizeLimit = static_cast<long long>(text.size()); // each entry takes > 1 byte

    // Patches: N( name type name type ... )
    {
        const label n = lex.count("patches", sizeLimit);
        lex.expect('(', "starting the list of patches");
        for (label i = 0; i < n; ++i)
        {
            if (lex.peek().isPunct(')'))
                fatalIn(src, lex.peek().line,
                        "list of patches declared " + std::to_string(n) +
                            " entries but ends after " + std::to_string(i));
            SurfacePatch p;
            p.name = lex.word("patch name");
            p.type = lex.word("patch type");
            s.patches.push_back(std::move(p));
        }
        lex.closeList(n, "patches");
    }
    // Points: N( (x y z) ... )
    {
        const label n = lex.count("points", sizeLimit);
        lex.expect('(', "starting the list of points");
        s.points.reserve(n);
        for (label i = 0; i < n; ++i)
        {
            lex.openItem(i, n, "points");
            Point p;
            for (int d = 0; d < 3; ++d) p[d] = lex.number("point coordinate");
            lex.expect(')', "closing a point");
            s.points.push_back(p);
        }
        lex.closeList(n, "points");
    }
    // Triangles: N( ((a b c) patch) ... )
    {
        const label n = lex.count("triangles", sizeLimit);
        lex.expect('(', "starting the list of triangles");
        s.triangles.reserve(n);
        s.trianglePatch.reserve(n);
        for (label i = 0; i < n; ++i)
        {
            lex.openItem(i, n, "triangles");
            const int ln = lex.line();
            lex.expect('(', "starting a triangle's points");
            std::array<label, 3> f;
            for (int k = 0; k < 3; ++k)
            {
                const long long v = lex.integer("triangle point");
                if (v < 0 || v >= s.nPoints())
                    fatalIn(src, ln,
                            "triangle " + std::to_string(i) + " refers to point " +
                                std::to_string(v) + " but there are " +
                                std::to_string(s.nPoints()) + " points");
                f[k] = static_cast<label>(v);
            }
            lex.expect(')', "closing a triangle's points (only 3 are allowed)");
            const long long p = lex.integer("triangle patch");
            if (p < 0 || p >= s.nPatches())
                fatalIn(src, ln,
                        "triangle " + std::to_string(i) + " is in patch " + std::to_string(p) +
                            " but there are " + std::to_string(s.nPatches()) + " patches");
            lex.expect(')', "closing a triangle");
            s.triangles.push_back(f);
            s.trianglePatch.push_back(static_cast<label>(p));
        }
        lex.closeList(n, "triangles");
    }
    // The rest is optional in older files: feature edges, point/facet/edge subsets.
    if (!lex.peek().eof)
    {
        const label n = lex.count("feature edges", sizeLimit);
        lex.expect('(', "starting the list of feature edges");
        for (label i = 0; i < n; ++i)
        {
            lex.openItem(i, n, "feature edges");
            const int ln = lex.line();
            std::array<label, 2> e;
            for (int k = 0; k < 2; ++k)
            {
                const long long v = lex.integer("feature edge point");
                if (v < 0 || v >= s.nPoints())
                    fatalIn(src, ln,
                            "feature edge " + std::to_string(i) + " refers to point " +
                                std::to_string(v) + " but there are " +
                                std::to_string(s.nPoints()) + " points");
                e[k] = static_cast<label>(v);
            }
            lex.expect(')', "closing a feature edge");
            s.featureEdges.push_back(e);
        }
        lex.closeList(n, "feature edges");
    }
    if (!lex.peek().eof) readSubsets(lex, s.pointSubsets, "point subsets", s.nPoints());
    if (!lex.peek().eof) readSubsets(lex, s.faceSubsets, "facet subsets", s.nTriangles());
    if (!lex.peek().eof)
        readSubsets(lex, s.edgeSubsets, "edge subsets",
                    static_cast<long long>(s.featureEdges.size()));
    if (const auto t = lex.peek(); !t.eof)
        fatalIn(src, t.line, "unexpected " + shown(t.text) + " after the last FMS list");
    if (s.triangles.empty()) fatalIn(src, 0, "FMS file contains no triangles");
    return s;
}

std::string formatFms(const TriSurface& s)
{
    std::string out;
    // Patches.
    appendLabel(out, s.nPatches());
    out += "(\n";
    for (const auto& p : s.patches) out += p.name + "\n" + p.type + "\n";
    out += ")\n";
    // Points.
    appendLabel(out, s.nPoints());
    out += "(";
    for (const Point& p : s.points)
    {
        out += "(";
        appendPoint(out, p);
        out += ")\n";
    }
    out += ")\n";
    // Triangles.
    appendLabel(out, s.nTriangles());
    out += "\n(\n";
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        const auto& f = s.triangles[t];
        out += "((";
        appendLabel(out, f[0]);
        out += ' ';
        appendLabel(out, f[1]);
        out += ' ';
        appendLabel(out, f[2]);
        out += ") ";
        appendLabel(out, s.trianglePatch[t]);
        out += ")\n";
    }
    out += ")\n";
    // Feature edges.
    appendLabel(out, static_cast<long long>(s.featureEdges.size()));
    out += "\n(\n";
    for (const auto& e : s.featureEdges)
    {
        out += "(";
        appendLabel(out, e[0]);
        out += ' ';
        appendLabel(out, e[1]);
        out += ")\n";
    }
    out += ")\n";
    // Subsets: name, cfMesh's meshSubset type flag (facet 2 as in the shared files,
    // point 4, edge 8), labels.
    auto subsets = [&](const std::vector<SurfaceSubset>& list, int type)
    {
        appendLabel(out, static_cast<long long>(list.size()));
        out += "(";
        for (const auto& sub : list)
        {
            out += sub.name + "\n";
            appendLabel(out, type);
            out += "\n";
            appendLabel(out, static_cast<long long>(sub.items.size()));
            out += "\n(\n";
            for (label v : sub.items)
            {
                appendLabel(out, v);
                out += '\n';
            }
            out += ")\n";
        }
        out += ")\n";
    };
    subsets(s.pointSubsets, 4);
    subsets(s.faceSubsets, 2);
    subsets(s.edgeSubsets, 8);
    return out;
}

// --------------------------------------------------------------------------------- VTK

TriSurface parseVtk(std::string_view text, const std::string& src)
{
    if (text.empty()) fatalIn(src, 0, "empty file");
    // Header: "# vtk DataFile Version x.y", title line, ASCII, DATASET POLYDATA.
    LineReader lines(text);
    std::string_view l1, l2, l3;
    if (!lines.next(l1) || l1.find("vtk") == std::string_view::npos)
        fatalIn(src, 1, "expected '# vtk DataFile Version ...'");
    if (!lines.next(l2) || !lines.next(l3)) fatalIn(src, lines.lineNo(), "truncated VTK header");
    {
        Words w(l3);
        std::string_view f;
        if (!w.next(f) || !iequals(f, "ASCII"))
            fatalIn(src, 3, "only ASCII legacy VTK is supported, found " + shown(l3));
    }
    // Tokenise from line 4 on with line numbers.
    size_t offset = l1.size() + l2.size() + l3.size() + 3;
    if (offset > text.size()) offset = text.size();
    std::string_view body = text.substr(offset);
    struct WordTok
    {
        std::string_view text;
        int line;
    };
    std::vector<WordTok> toks;
    {
        int ln = 4;
        size_t i = 0;
        while (i < body.size())
        {
            if (body[i] == '\n')
            {
                ++ln;
                ++i;
                continue;
            }
            if (isSpace(body[i]))
            {
                ++i;
                continue;
            }
            const size_t st = i;
            while (i < body.size() && !isSpace(body[i])) ++i;
            toks.push_back({body.substr(st, i - st), ln});
        }
    }
    size_t k = 0;
    auto tok = [&](const char* what) -> WordTok
    {
        if (k >= toks.size())
            fatalIn(src, toks.empty() ? 4 : toks.back().line,
                    std::string("unexpected end of file, expected ") + what);
        return toks[k++];
    };
    auto integer = [&](const char* what) -> long long
    {
        const WordTok t = tok(what);
        long long v;
        if (!toLong(t.text, v))
            fatalIn(src, t.line,
                    std::string("expected an integer (") + what + "), found " + shown(t.text));
        return v;
    };
    auto number = [&](const char* what) -> double
    {
        const WordTok t = tok(what);
        double v;
        if (!toDouble(t.text, v))
            fatalIn(src, t.line,
                    std::string("expected a number (") + what + "), found " + shown(t.text));
        if (!std::isfinite(v))
            fatalIn(src, t.line, std::string(what) + " " + shown(t.text) + " is not finite");
        return v;
    };
    const long long limit = static_cast<long long>(text.size());
    {
        const WordTok a = tok("DATASET");
        const WordTok b = tok("POLYDATA");
        if (!iequals(a.text, "DATASET") || !iequals(b.text, "POLYDATA"))
            fatalIn(src, a.line,
                    "expected 'DATASET POLYDATA', found " + shown(a.text) + " " + shown(b.text));
    }
    TriSurface s;
    std::vector<label> region;
    std::vector<std::vector<label>> polys;
    std::vector<int> polyLine;
    while (k < toks.size())
    {
        const WordTok kw = tok("a section");
        if (iequals(kw.text, "POINTS"))
        {
            const long long n = integer("number of points");
            if (n < 0 || n > limit)
                fatalIn(src, kw.line, "number of points " + std::to_string(n) + " out of range");
            tok("point data type");
            s.points.resize(static_cast<size_t>(n));
            for (long long i = 0; i < n; ++i)
                for (int d = 0; d < 3; ++d) s.points[i][d] = number("point coordinate");
        }
        else if (iequals(kw.text, "POLYGONS") || iequals(kw.text, "TRIANGLE_STRIPS"))
        {
            if (iequals(kw.text, "TRIANGLE_STRIPS"))
                fatalIn(src, kw.line, "TRIANGLE_STRIPS are not supported");
            const long long n = integer("number of polygons");
            const long long size = integer("polygon list size");
            if (n < 0 || n > limit || size < 0 || size > limit)
                fatalIn(src, kw.line, "polygon counts out of range");
            if (k < toks.size() && iequals(toks[k].text, "OFFSETS"))
            {
                // VTK 5.1: OFFSETS (n entries) and CONNECTIVITY (size entries).
                ++k;
                tok("offsets type");
                std::vector<long long> offsets(static_cast<size_t>(n));
                for (auto& o : offsets) o = integer("offset");
                const WordTok c = tok("CONNECTIVITY");
                if (!iequals(c.text, "CONNECTIVITY"))
                    fatalIn(src, c.line, "expected CONNECTIVITY, found " + shown(c.text));
                tok("connectivity type");
                std::vector<label> conn(static_cast<size_t>(size));
                const int connLine = c.line;
                for (auto& v : conn) v = static_cast<label>(integer("connectivity"));
                for (long long i = 0; i + 1 < n; ++i)
                {
                    if (offsets[i] < 0 || offsets[i + 1] < offsets[i] || offsets[i + 1] > size)
                        fatalIn(src, kw.line,
                                "polygon offsets are not increasing within the connectivity");
                    polys.emplace_back(conn.begin() + offsets[i], conn.begin() + offsets[i + 1]);
                    polyLine.push_back(connLine);
                }
            }
            else
            {
                long long used = 0;
                for (long long i = 0; i < n; ++i)
                {
                    const int ln = k < toks.size() ? toks[k].line : kw.line;
                    const long long m = integer("polygon size");
                    if (m < 0 || used + m + 1 > size)
                        fatalIn(src, ln,
                                "polygon " + std::to_string(i) +
                                    " overruns the declared list size " + std::to_string(size));
                    used += m + 1;
                    std::vector<label> poly(static_cast<size_t>(m));
                    for (auto& v : poly)
                    {
                        const long long x = integer("polygon vertex");
                        if (x < 0 || x > std::numeric_limits<label>::max())
                            fatalIn(src, ln,
                                    "polygon vertex " + std::to_string(x) + " out of range");
                        v = static_cast<label>(x);
                    }
                    polys.push_back(std::move(poly));
                    polyLine.push_back(ln);
                }
                if (used != size)
                    fatalIn(src, kw.line,
                            "POLYGONS declared list size " + std::to_string(size) +
                                " but the polygons use " + std::to_string(used));
            }
        }
        else if (iequals(kw.text, "CELL_DATA"))
        {
            const long long n = integer("number of cells");
            // Look for an integer field called region (OpenFOAM) or any first scalar field.
            while (k < toks.size())
            {
                const WordTok t = tok("cell data");
                if (iequals(t.text, "SCALARS"))
                {
                    const std::string name(tok("scalar name").text);
                    tok("scalar type");
                    long long nComp = 1;
                    if (k + 1 < toks.size() && iequals(toks[k + 1].text, "LOOKUP_TABLE"))
                        nComp = integer("number of components");
                    if (k < toks.size() && iequals(toks[k].text, "LOOKUP_TABLE")) k += 2;
                    if (nComp != 1)
                        fatalIn(src, t.line,
                                "cell scalars with " + std::to_string(nComp) +
                                    " components are not supported");
                    std::vector<label> vals(
                        static_cast<size_t>(std::max<long long>(0, std::min(n, limit))));
                    for (auto& v : vals) v = static_cast<label>(number("cell value"));
                    if (region.empty()) region = std::move(vals);
                }
                else if (iequals(t.text, "FIELD"))
                {
                    tok("field name");
                    const long long nArrays = integer("number of arrays");
                    for (long long a = 0; a < nArrays && a < limit; ++a)
                    {
                        const std::string name(tok("array name").text);
                        const long long comps = integer("components");
                        const long long tuples = integer("tuples");
                        tok("array type");
                        if (comps < 0 || tuples < 0 || comps * tuples > limit)
                            fatalIn(src, t.line, "field array size out of range");
                        std::vector<label> vals;
                        for (long long i = 0; i < comps * tuples; ++i)
                            vals.push_back(static_cast<label>(number("field value")));
                        if (region.empty() && comps == 1 &&
                            (lower(name) == "region" || lower(name) == "patch"))
                            region = std::move(vals);
                    }
                }
                else
                {
                    --k; // POINT_DATA or another section
                    break;
                }
            }
        }
        else if (iequals(kw.text, "POINT_DATA"))
        {
            break; // point data does not shape the surface
        }
        else if (iequals(kw.text, "VERTICES") || iequals(kw.text, "LINES"))
        {
            const long long n = integer("count");
            const long long size = integer("size");
            if (n < 0 || size < 0 || size > limit) fatalIn(src, kw.line, "list size out of range");
            for (long long i = 0; i < size; ++i) integer("index");
        }
        else
            fatalIn(src, kw.line, "unexpected " + shown(kw.text) + " in VTK polydata");
    }
    // Polygons -> triangles (fan), patches from the region field when present.
    // Our writer lists the patch names in the title line ("polyMesher surface a b").
    std::vector<std::string> names;
    if (l2.substr(0, 18) == "polyMesher surface")
    {
        Words w(l2.substr(18));
        std::string_view nm;
        while (w.next(nm)) names.emplace_back(nm);
    }
    for (size_t i = 0; i < polys.size(); ++i)
    {
        const auto& poly = polys[i];
        if (poly.size() < 3)
            fatalIn(src, polyLine[i],
                    "polygon " + std::to_string(i) + " has " + std::to_string(poly.size()) +
                        " vertices, expected at least 3");
        for (label v : poly)
            if (v < 0 || v >= s.nPoints())
                fatalIn(src, polyLine[i],
                        "polygon " + std::to_string(i) + " refers to point " + std::to_string(v) +
                            " but there are " + std::to_string(s.nPoints()) + " points");
        label r = i < region.size() ? region[i] : 0;
        if (r < 0 || r > 100000) r = 0;
        const label patch = s.findOrAddPatch(
            r < static_cast<label>(names.size()) ? names[r] : "patch" + std::to_string(r));
        for (size_t j = 1; j + 1 < poly.size(); ++j)
        {
            s.triangles.push_back({poly[0], poly[j], poly[j + 1]});
            s.trianglePatch.push_back(patch);
        }
    }
    if (s.triangles.empty()) fatalIn(src, 0, "VTK file contains no polygons");
    return s;
}

std::string formatVtk(const TriSurface& s)
{
    std::string out = "# vtk DataFile Version 2.0\npolyMesher surface";
    for (const auto& p : s.patches) out += " " + p.name;
    out += "\nASCII\nDATASET POLYDATA\nPOINTS ";
    appendLabel(out, s.nPoints());
    out += " double\n";
    for (const Point& p : s.points)
    {
        appendPoint(out, p);
        out += '\n';
    }
    out += "POLYGONS ";
    appendLabel(out, s.nTriangles());
    out += ' ';
    appendLabel(out, 4ll * s.nTriangles());
    out += '\n';
    for (const auto& f : s.triangles)
    {
        out += "3 ";
        appendLabel(out, f[0]);
        out += ' ';
        appendLabel(out, f[1]);
        out += ' ';
        appendLabel(out, f[2]);
        out += '\n';
    }
    out += "CELL_DATA ";
    appendLabel(out, s.nTriangles());
    out += "\nFIELD attributes 1\nregion 1 ";
    appendLabel(out, s.nTriangles());
    out += " int\n";
    for (label p : s.trianglePatch)
    {
        appendLabel(out, p);
        out += '\n';
    }
    return out;
}

// ------------------------------------------------------------------------ read / write

namespace
{
TriSurface parseSurfaceBytes(const fs::path& file, SurfaceFormat format, const std::string& src)
{
    const std::string bytes = readFileBytes(file);
    if (bytes.empty()) fatalIn(src, 0, "empty file");
    TriSurface s;
    switch (format)
    {
    case SurfaceFormat::stl:
        s = parseStl(bytes, src, surfaceStem(file));
        break;
    case SurfaceFormat::obj:
        s = parseObj(bytes, src, surfaceStem(file));
        break;
    case SurfaceFormat::fms:
        s = parseFms(bytes, src);
        break;
    case SurfaceFormat::vtk:
        s = parseVtk(bytes, src);
        break;
    }
    validateSurface(s, src);
    return s;
}
} // namespace

TriSurface readSurface(const fs::path& file, const SurfaceReadOptions& options)
{
    Timer timer;
    const std::string src = file.string();
    const SurfaceFormat format = surfaceFormatOf(file);
    if (!fs::exists(file)) fatalIn(src, 0, "surface file does not exist");
    TriSurface s;
    label nRead = 0;
    if (format == SurfaceFormat::stl && fs::is_regular_file(file) && !isGzipFile(file))
    {
        s = readStlFile(file, src, surfaceStem(file), nRead);
        validateSurface(s, src);
    }
    else
    {
        s = parseSurfaceBytes(file, format, src);
        nRead = s.nPoints();
    }
    label merged = nRead - s.nPoints();
    if (options.mergePoints) merged += mergeCoincidentPoints(s, options.mergeTolerance);
    info() << "Read surface " << src << ": " << s.nTriangles() << " triangles, " << s.nPoints()
           << " points (" << nRead << " read, " << merged << " merged), " << s.nPatches()
           << " patches in " << timer.seconds() << " s\n";
    return s;
}

void writeFileAtomically(const fs::path& file, std::string_view bytes)
{
    const std::string target = file.string();
    const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
    const fs::path tmp =
        dir / ("." + file.filename().string() + ".tmp" + std::to_string(::getpid()));
    const bool gz = lower(file.extension().string()) == ".gz";
    if (gz)
    {
        gzFile g = gzopen(tmp.c_str(), "wb6");
        if (!g) fatalIn(target, 0, "cannot open " + tmp.string() + " for writing");
        size_t done = 0;
        while (done < bytes.size())
        {
            const unsigned chunk =
                static_cast<unsigned>(std::min<size_t>(bytes.size() - done, 1u << 30));
            if (gzwrite(g, bytes.data() + done, chunk) != static_cast<int>(chunk))
            {
                gzclose(g);
                fs::remove(tmp);
                fatalIn(target, 0, "write error (gzip)");
            }
            done += chunk;
        }
        if (gzclose(g) != Z_OK)
        {
            fs::remove(tmp);
            fatalIn(target, 0, "write error closing gzip stream");
        }
    }
    else
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) fatalIn(target, 0, "cannot open " + tmp.string() + " for writing");
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out)
        {
            std::error_code ec;
            fs::remove(tmp, ec);
            fatalIn(target, 0, "write error");
        }
    }
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec)
    {
        fs::remove(tmp, ec);
        fatalIn(target, 0, "cannot rename the temporary file onto the target: " + ec.message());
    }
}

void writeSurface(const fs::path& file, const TriSurface& s, const SurfaceWriteOptions& options)
{
    validateSurface(s, file.string());
    std::string bytes;
    const bool stlb = lower((lower(file.extension().string()) == ".gz" ? file.stem() : file)
                                .extension()
                                .string()) == ".stlb";
    switch (surfaceFormatOf(file))
    {
    case SurfaceFormat::stl:
        bytes = (options.binary || stlb) ? formatStlBinary(s) : formatStlAscii(s);
        break;
    case SurfaceFormat::obj:
        bytes = formatObj(s);
        break;
    case SurfaceFormat::fms:
        bytes = formatFms(s);
        break;
    case SurfaceFormat::vtk:
        bytes = formatVtk(s);
        break;
    }
    writeFileAtomically(file, bytes);
    info() << "Wrote surface " << file.string() << ": " << s.nTriangles() << " triangles, "
           << s.nPoints() << " points, " << s.nPatches() << " patches\n";
}
} // namespace pm
