#include "mesh/FoamScanner.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>

#include "core/Error.hpp"

namespace pm::polyMeshIO
{
namespace
{
inline bool isSpace(char c)
{
    return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}
// Characters that end a word (and a number).
inline bool isDelimiter(char c)
{
    return isSpace(c) || c == '(' || c == ')' || c == '{' || c == '}' || c == ';' || c == '"' ||
           c == '[' || c == ']';
}
inline bool isNumberEnd(char c)
{
    return isDelimiter(c) || c == '/' || c == ',';
}

// A uniform list "N{v}" expands to N copies; cap what one token may allocate.
constexpr std::int64_t maxUniformBytes = std::int64_t(1) << 29;

bool isDigit(char c)
{
    return c >= '0' && c <= '9';
}
} // namespace

void FoamScanner::skipSpace()
{
    const std::size_t n = data_.size();
    while (pos_ < n)
    {
        const char c = data_[pos_];
        if (isSpace(c))
        {
            ++pos_;
        }
        else if (c == '/' && pos_ + 1 < n && data_[pos_ + 1] == '/')
        {
            const std::size_t e = data_.find('\n', pos_ + 2);
            pos_ = e == std::string_view::npos ? n : e + 1;
        }
        else if (c == '/' && pos_ + 1 < n && data_[pos_ + 1] == '*')
        {
            const std::size_t e = data_.find("*/", pos_ + 2);
            if (e == std::string_view::npos) error("unterminated /* comment");
            pos_ = e + 2;
        }
        else
        {
            break;
        }
    }
}

int FoamScanner::lineAt(std::size_t pos) const
{
    pos = std::min(pos, data_.size());
    return 1 + static_cast<int>(std::count(data_.begin(), data_.begin() + pos, '\n'));
}

void FoamScanner::error(const std::string& message) const
{
    if (binary_)
    {
        // Line numbers mean little inside raw data; give the byte offset too.
        throw FatalError(message + " (at byte " + std::to_string(pos_) + ")", file_, 0);
    }
    throw FatalError(message, file_, lineAt(pos_));
}

void FoamScanner::endedEarly(const std::string& what, std::size_t found, std::size_t size) const
{
    error("the list of " + what + " ends after " + std::to_string(found) +
          " entries but its size says " + std::to_string(size));
}

std::string FoamScanner::describeNext()
{
    skipSpace();
    if (pos_ >= data_.size()) return "end of file";
    std::size_t e = pos_;
    if (isDelimiter(data_[e]))
    {
        e = pos_ + 1;
    }
    else
    {
        while (e < data_.size() && e - pos_ < 24 && !isDelimiter(data_[e])) ++e;
    }
    std::string text;
    for (std::size_t i = pos_; i < e; ++i)
    {
        const unsigned char c = static_cast<unsigned char>(data_[i]);
        if (c >= 32 && c < 127)
        {
            text += static_cast<char>(c);
        }
        else
        {
            static const char* hex = "0123456789abcdef";
            text += "\\x";
            text += hex[c >> 4];
            text += hex[c & 15];
        }
    }
    return "'" + text + "'";
}

void FoamScanner::expect(char c, const std::string& context)
{
    if (peek() != c)
    {
        error("expected '" + std::string(1, c) + "' " + context + ", found " + describeNext());
    }
    ++pos_;
}

label FoamScanner::readLabel(const std::string& what)
{
    skipSpace();
    const char* first = data_.data() + pos_;
    const char* last = data_.data() + data_.size();
    const char* b = first;
    if (b < last && *b == '+') ++b;
    label value = 0;
    const auto [p, ec] = std::from_chars(b, last, value);
    if (ec == std::errc::result_out_of_range)
    {
        error("expected " + what + ", found " + describeNext() +
              " (out of the 32-bit label range)");
    }
    if (ec != std::errc() || (p < last && !isNumberEnd(*p)))
    {
        error("expected " + what + " (an integer), found " + describeNext());
    }
    pos_ = static_cast<std::size_t>(p - data_.data());
    return value;
}

double FoamScanner::readScalar(const std::string& what)
{
    skipSpace();
    const char* first = data_.data() + pos_;
    const char* last = data_.data() + data_.size();
    const char* b = first;
    if (b < last && *b == '+') ++b;
    double value = 0;
    const auto [p, ec] = std::from_chars(b, last, value);
    // Out of range (e.g. 1e-400) still gives the nearest value, as strtod does.
    if ((ec != std::errc() && ec != std::errc::result_out_of_range) ||
        (p < last && !isNumberEnd(*p)))
    {
        error("expected " + what + " (a number), found " + describeNext());
    }
    pos_ = static_cast<std::size_t>(p - data_.data());
    return value;
}

std::string FoamScanner::readQuoted(const std::string& what)
{
    if (peek() != '"') error("expected " + what + " (a quoted string), found " + describeNext());
    ++pos_;
    std::string out;
    while (pos_ < data_.size() && data_[pos_] != '"')
    {
        if (data_[pos_] == '\\' && pos_ + 1 < data_.size()) ++pos_;
        out += data_[pos_++];
    }
    if (pos_ >= data_.size()) error("unterminated quoted string in " + what);
    ++pos_;
    return out;
}

std::string FoamScanner::readWord(const std::string& what)
{
    const char c = peek();
    if (c == '"') return readQuoted(what);
    if (c == '\0' || isDelimiter(c)) error("expected " + what + ", found " + describeNext());
    const std::size_t b = pos_;
    while (pos_ < data_.size() && !isDelimiter(data_[pos_])) ++pos_;
    return std::string(data_.substr(b, pos_ - b));
}

std::string FoamScanner::readEntryText(const std::string& what)
{
    skipSpace();
    std::string out;
    int depth = 0;
    const bool block = pos_ < data_.size() && data_[pos_] == '{';
    bool pendingSpace = false;
    while (true)
    {
        if (pos_ >= data_.size()) error("unexpected end of file in " + what);
        const char c = data_[pos_];
        if (isSpace(c))
        {
            pendingSpace = !out.empty();
            ++pos_;
            continue;
        }
        if (c == ';' && depth == 0 && !block)
        {
            ++pos_;
            return out;
        }
        if (c == '}' && depth == 0)
        {
            error("expected ';' to end " + what + ", found '}'");
        }
        if (pendingSpace) out += ' ';
        pendingSpace = false;
        if (c == '"')
        {
            const std::size_t b = pos_;
            readQuoted(what);
            out.append(data_.substr(b, pos_ - b));
            continue;
        }
        if (c == '(' || c == '{' || c == '[') ++depth;
        if (c == ')' || c == '}' || c == ']')
        {
            if (--depth < 0) error("unbalanced '" + std::string(1, c) + "' in " + what);
        }
        out += c;
        ++pos_;
        if (block && depth == 0) return out;
    }
}

FoamHeader FoamScanner::readHeader()
{
    FoamHeader h;
    skipSpace();
    const std::size_t start = pos_;
    if (data_.substr(pos_, 8) != "FoamFile" ||
        (pos_ + 8 < data_.size() && !isDelimiter(data_[pos_ + 8])))
    {
        pos_ = start;
        return h; // no header: plain ascii data
    }
    pos_ += 8;
    h.present = true;
    expect('{', "after FoamFile");
    std::string arch;
    while (!accept('}'))
    {
        const std::string key = readWord("a FoamFile header keyword");
        std::string value = peek() == '"' ? readQuoted("FoamFile entry '" + key + "'")
                                          : readWord("the value of FoamFile entry '" + key + "'");
        // Anything more before ';' (unusual) is skipped.
        while (peek() != ';')
        {
            if (peek() == '\0' || peek() == '}') expect(';', "after FoamFile entry '" + key + "'");
            readWord("FoamFile entry '" + key + "'");
        }
        ++pos_;
        if (key == "format")
        {
            if (value == "binary")
                h.binary = true;
            else if (value == "ascii")
                h.binary = false;
            else
                error("unknown format '" + value + "' in the FoamFile header (ascii or binary)");
        }
        else if (key == "class")
            h.className = value;
        else if (key == "object")
            h.object = value;
        else if (key == "location")
            h.location = value;
        else if (key == "note")
            h.note = value;
        else if (key == "arch")
            arch = value;
    }
    if (!arch.empty())
    {
        auto bits = [&](const char* key, int deflt)
        {
            const std::size_t k = arch.find(key);
            if (k == std::string::npos) return deflt;
            int v = 0;
            const char* b = arch.data() + k + std::strlen(key);
            const auto [p, ec] = std::from_chars(b, arch.data() + arch.size(), v);
            if (ec != std::errc() || p == b)
                error("cannot read '" + std::string(key) + "' in arch \"" + arch + "\"");
            return v;
        };
        h.labelBits = bits("label=", 32);
        h.scalarBits = bits("scalar=", 64);
        if (h.binary && arch.find("MSB") != std::string::npos)
            error("big-endian binary data (arch \"" + arch + "\") is not supported");
    }
    if (h.binary)
    {
        if (h.labelBits != 32)
        {
            error("binary data with label size " + std::to_string(h.labelBits) + " (arch \"" +
                  arch +
                  "\") is not supported: polyMesher reads 32-bit labels only "
                  "(convert with foamFormatConvert -ascii, or use a label=32 build)");
        }
        if (h.scalarBits != 64 && h.scalarBits != 32)
        {
            error("binary data with scalar size " + std::to_string(h.scalarBits) + " (arch \"" +
                  arch + "\") is not supported (32 or 64)");
        }
        if constexpr (std::endian::native != std::endian::little)
        {
            error("binary polyMesh files can only be read on a little-endian machine");
        }
    }
    binary_ = h.binary;
    labelBytes_ = h.labelBits / 8;
    scalarBytes_ = h.scalarBits / 8;
    return h;
}

FoamScanner::ListStart FoamScanner::readListStart(const std::string& what, std::size_t elementBytes)
{
    ListStart ls;
    const char c = peek();
    if (c == '(')
    {
        ++pos_;
        return ls;
    }
    if (!isDigit(c))
    {
        error("expected a list of " + what + " (a size and '('), found " + describeNext());
    }
    const label n = readLabel("the size of the list of " + what);
    ls.size = n;
    const char d = peek();
    if (d == '{')
    {
        ++pos_;
        ls.uniform = true;
        if (static_cast<std::int64_t>(n) * static_cast<std::int64_t>(elementBytes) >
            maxUniformBytes)
        {
            error("uniform list of " + what + " with " + std::to_string(n) +
                  " entries is implausibly large");
        }
        return ls;
    }
    if (d != '(')
    {
        error("expected '(' or '{' after the list size " + std::to_string(n) + " of " + what +
              ", found " + describeNext());
    }
    ++pos_;
    return ls;
}

void FoamScanner::readRaw(void* dest, std::size_t bytes, std::int64_t n, const std::string& what)
{
    if (bytes > remaining())
    {
        error("truncated binary data: the list of " + what + " has " + std::to_string(n) +
              " entries (" + std::to_string(bytes) + " bytes) but only " +
              std::to_string(remaining()) + " bytes remain");
    }
    if (bytes) std::memcpy(dest, data_.data() + pos_, bytes);
    pos_ += bytes;
    if (pos_ >= data_.size() || data_[pos_] != ')')
    {
        error("binary list of " + std::to_string(n) + " " + what +
              " is not followed by ')': the file is truncated, or its data do not match the "
              "label/scalar sizes of its header");
    }
    ++pos_;
}

std::size_t FoamScanner::readLabelList(std::vector<label>& out, const std::string& what)
{
    const ListStart ls = readListStart(what, sizeof(label));
    const std::size_t first = out.size();
    if (ls.uniform)
    {
        const label v = readLabel("the value of the uniform list of " + what);
        expect('}', "after the value of the uniform list of " + what);
        out.resize(first + static_cast<std::size_t>(ls.size), v);
        return static_cast<std::size_t>(ls.size);
    }
    if (binary_ && ls.size >= 0)
    {
        const std::size_t n = static_cast<std::size_t>(ls.size);
        const std::size_t bytes = n * static_cast<std::size_t>(labelBytes_);
        if (bytes > remaining()) readRaw(nullptr, bytes, ls.size, what); // reports truncation
        out.resize(first + n);
        readRaw(out.data() + first, bytes, ls.size, what);
        return n;
    }
    if (ls.size >= 0)
    {
        // Each ascii entry takes at least two characters; refuse sizes the data cannot hold.
        const std::size_t n = static_cast<std::size_t>(ls.size);
        if (n > remaining())
        {
            error("the list of " + what + " claims " + std::to_string(n) +
                  " entries but the file has only " + std::to_string(remaining()) + " bytes left");
        }
        out.resize(first + n);
        label* dst = out.data() + first;
        for (std::size_t i = 0; i < n; ++i)
        {
            skipSpace();
            const char* b = data_.data() + pos_;
            const char* last = data_.data() + data_.size();
            const auto [p, ec] = std::from_chars(b, last, dst[i]);
            if (ec != std::errc() || (p < last && !isNumberEnd(*p)))
            {
                if (b < last && *b == ')') endedEarly(what, i, n);
                // The careful path: accepts '+', else throws with the message.
                dst[i] = readLabel(what + " (entry " + std::to_string(i) + ")");
                continue;
            }
            pos_ = static_cast<std::size_t>(p - data_.data());
        }
        if (peek() != ')')
        {
            error("expected ')' after " + std::to_string(n) + " entries of " + what + ", found " +
                  describeNext());
        }
        ++pos_;
        return n;
    }
    while (peek() != ')')
    {
        out.push_back(readLabel(what + " (entry " + std::to_string(out.size() - first) + ")"));
    }
    ++pos_;
    return out.size() - first;
}

std::vector<Point> FoamScanner::readPointList(const std::string& what)
{
    const ListStart ls = readListStart(what, sizeof(Point));
    std::vector<Point> pts;
    auto readPoint = [&](std::size_t i)
    {
        const std::string entry = what + " (entry " + std::to_string(i) + ")";
        expect('(', "to open " + entry);
        Point p;
        for (int k = 0; k < 3; ++k) p[k] = readScalar("a coordinate of " + entry);
        expect(')', "to close " + entry);
        return p;
    };
    if (ls.uniform)
    {
        const Point p = readPoint(0);
        expect('}', "after the value of the uniform list of " + what);
        pts.assign(static_cast<std::size_t>(ls.size), p);
        return pts;
    }
    if (binary_ && ls.size >= 0)
    {
        const std::size_t n = static_cast<std::size_t>(ls.size);
        const std::size_t bytes = n * 3 * static_cast<std::size_t>(scalarBytes_);
        if (bytes > remaining()) readRaw(nullptr, bytes, ls.size, what);
        pts.resize(n);
        if (scalarBytes_ == 8)
        {
            static_assert(sizeof(Point) == 3 * sizeof(double));
            readRaw(pts.data(), bytes, ls.size, what);
        }
        else
        {
            std::vector<float> tmp(3 * n);
            readRaw(tmp.data(), bytes, ls.size, what);
            for (std::size_t i = 0; i < n; ++i)
                pts[i] = Point(tmp[3 * i], tmp[3 * i + 1], tmp[3 * i + 2]);
        }
        return pts;
    }
    if (ls.size >= 0)
    {
        const std::size_t n = static_cast<std::size_t>(ls.size);
        if (n > remaining() / 7 + 1)
        {
            error("the list of " + what + " claims " + std::to_string(n) +
                  " points but the file has only " + std::to_string(remaining()) + " bytes left");
        }
        pts.resize(n);
        for (std::size_t i = 0; i < n; ++i)
        {
            if (peek() == ')') endedEarly(what, i, n);
            pts[i] = readPoint(i);
        }
        expect(')', "after " + std::to_string(n) + " " + what);
        return pts;
    }
    while (peek() != ')') pts.push_back(readPoint(pts.size()));
    ++pos_;
    return pts;
}

std::vector<bool> FoamScanner::readBoolList(const std::string& what)
{
    const ListStart ls = readListStart(what, 1);
    auto readBool = [&](std::size_t i)
    {
        const char c = peek();
        if (isDigit(c)) return readLabel(what + " (entry " + std::to_string(i) + ")") != 0;
        const std::string w = readWord(what + " (entry " + std::to_string(i) + ")");
        if (w == "true" || w == "on" || w == "yes") return true;
        if (w == "false" || w == "off" || w == "no") return false;
        error("expected a bool in " + what + " (entry " + std::to_string(i) + "), found '" + w +
              "'");
    };
    std::vector<bool> out;
    if (ls.uniform)
    {
        const bool v = readBool(0);
        expect('}', "after the value of the uniform list of " + what);
        out.assign(static_cast<std::size_t>(ls.size), v);
        return out;
    }
    if (binary_ && ls.size >= 0)
    {
        const std::size_t n = static_cast<std::size_t>(ls.size);
        if (n > remaining()) readRaw(nullptr, n, ls.size, what);
        std::vector<unsigned char> tmp(n);
        readRaw(tmp.data(), n, ls.size, what);
        out.resize(n);
        for (std::size_t i = 0; i < n; ++i) out[i] = tmp[i] != 0;
        return out;
    }
    if (ls.size >= 0)
    {
        const std::size_t n = static_cast<std::size_t>(ls.size);
        if (n > remaining())
        {
            error("the list of " + what + " claims " + std::to_string(n) +
                  " entries but the file has only " + std::to_string(remaining()) + " bytes left");
        }
        out.resize(n);
        for (std::size_t i = 0; i < n; ++i)
        {
            if (peek() == ')') endedEarly(what, i, n);
            out[i] = readBool(i);
        }
        expect(')', "after " + std::to_string(n) + " entries of " + what);
        return out;
    }
    while (peek() != ')') out.push_back(readBool(out.size()));
    ++pos_;
    return out;
}

void FoamScanner::skipListTypeWord()
{
    const char c = peek();
    if (c == 'L' && data_.substr(pos_, 5) == "List<")
    {
        readWord("a list type");
    }
}
} // namespace pm::polyMeshIO
