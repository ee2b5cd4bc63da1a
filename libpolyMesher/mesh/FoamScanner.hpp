// FoamScanner: a minimal, fast tokenizer for OpenFOAM data files (points, faces,
// owner, boundary, zones): numbers by std::from_chars, words, quoted strings,
// comments, counted/uniform lists and the raw bytes of binary lists. Internal to the
// mesh module; a full dictionary parser lives in core/Dictionary.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace pm::polyMeshIO
{
class FoamScanner
{
public:
    FoamScanner(std::string_view data, const std::string& fileName) : data_(data), file_(fileName)
    {
    }

    // Reads the FoamFile block if present (leaves the position after it) and sets the
    // binary format and label/scalar sizes from it. Unsupported sizes are fatal.
    FoamHeader readHeader();

    void skipSpace(); // whitespace and comments
    bool atEnd()
    {
        skipSpace();
        return pos_ >= data_.size();
    }
    char peek() // next significant character, '\0' at end
    {
        skipSpace();
        return pos_ < data_.size() ? data_[pos_] : '\0';
    }
    void expect(char c, const std::string& context);
    bool accept(char c)
    {
        if (peek() == c)
        {
            ++pos_;
            return true;
        }
        return false;
    }

    label readLabel(const std::string& what);
    double readScalar(const std::string& what);
    std::string readWord(const std::string& what); // a word or a quoted string
    std::string readQuoted(const std::string& what);
    // Raw text up to the ';' ending an entry (which is consumed) or a balanced
    // { } block, whitespace runs collapsed to one space.
    std::string readEntryText(const std::string& what);

    // A list of labels: "N(a b c)", "(a b c)", "N{a}" (uniform) or binary "N(raw)".
    // Appends to out; returns the number of entries read.
    std::size_t readLabelList(std::vector<label>& out, const std::string& what);
    std::vector<Point> readPointList(const std::string& what);
    std::vector<bool> readBoolList(const std::string& what);
    // Skips the optional "List<T>" word some entries carry before their list.
    void skipListTypeWord();

    [[noreturn]] void error(const std::string& message) const;
    [[noreturn]] void endedEarly(const std::string& what, std::size_t found,
                                 std::size_t size) const;
    // The next token as text for messages: 'abc', or "end of file".
    std::string describeNext();

    bool binary() const { return binary_; }
    std::size_t position() const { return pos_; }
    std::size_t remaining() const { return data_.size() - pos_; }
    const std::string& fileName() const { return file_; }

private:
    struct ListStart
    {
        std::int64_t size = -1; // -1: uncounted "( ... )"
        bool uniform = false;   // "N{value}"
    };
    ListStart readListStart(const std::string& what, std::size_t elementBytes);
    void readRaw(void* dest, std::size_t bytes, std::int64_t n, const std::string& what);
    int lineAt(std::size_t pos) const;

    std::string_view data_;
    std::string file_;
    std::size_t pos_ = 0;
    bool binary_ = false;
    int labelBytes_ = 4;
    int scalarBytes_ = 8;
};
} // namespace pm::polyMeshIO
