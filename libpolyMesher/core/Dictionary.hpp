// Dictionary: OpenFOAM dictionary syntax (FoamFile header, comments, nested
// dictionaries, lists and counted lists, vectors, quoted strings, $variables,
// #include, regex keys). Every token remembers its file and line so that a missing
// or ill-typed entry is reported where the user can find it.
//
// Look-up follows OpenFOAM: an exact key wins, then the regex keys ("patch.*") in
// reverse order of appearance.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/Types.hpp"

namespace pm
{
// One lexical token of a dictionary entry, with where it came from.
struct Token
{
    enum class Kind { word, string, number, punctuation };
    Kind kind = Kind::word;
    std::string text; // word/number text, string contents without quotes, or "(" ")" etc.
    double number = 0.0;
    bool isInteger = false;
    int line = 0;
};

class Dictionary;

// A primitive entry (tokens up to ';') or a sub-dictionary.
class Entry
{
public:
    const std::string& keyword() const { return keyword_; }
    bool isDict() const { return dict_ != nullptr; }
    const Dictionary& dict() const; // fatal if not a dictionary
    Dictionary& dict();
    const std::vector<Token>& tokens() const { return tokens_; }
    int line() const { return line_; }
    const std::string& file() const { return file_; }

    // Typed readers; a wrong type is fatal, naming file, line and keyword.
    double toScalar() const;
    label toLabel() const;
    bool toBool() const; // true/false, yes/no, on/off, 1/0
    std::string toWord() const; // a word or a quoted string
    std::vector<double> toScalarList() const; // (1 2 3) or 3(1 2 3)
    std::vector<std::string> toWordList() const;
    std::vector<label> toLabelList() const;
    std::array<double, 3> toVector() const; // (x y z)

    Entry(std::string keyword, std::vector<Token> tokens, std::string file, int line);
    Entry(std::string keyword, std::unique_ptr<Dictionary> dict, std::string file, int line);
    ~Entry();
    Entry(Entry&&) noexcept;
    Entry& operator=(Entry&&) noexcept;

private:
    std::string keyword_;
    std::vector<Token> tokens_;
    std::unique_ptr<Dictionary> dict_;
    std::string file_;
    int line_ = 0;
    friend class Dictionary;
};

class Dictionary
{
public:
    Dictionary();
    ~Dictionary();
    Dictionary(const Dictionary&);
    Dictionary& operator=(const Dictionary&);
    Dictionary(Dictionary&&) noexcept;
    Dictionary& operator=(Dictionary&&) noexcept;

    // Parse a file (with #include relative to it) or text; syntax errors are fatal
    // with file and line. sourceName is what messages call the text.
    static Dictionary readFile(const std::filesystem::path& file);
    static Dictionary parse(std::string_view text, const std::string& sourceName);

    // The entry for a keyword under OpenFOAM's matching rule, or nullptr.
    const Entry* find(std::string_view keyword) const;
    bool found(std::string_view keyword) const { return find(keyword) != nullptr; }
    bool isDict(std::string_view keyword) const;
    // Fatal ("keyword 'x' is missing in dictionary 'y' of file F") if absent.
    const Entry& lookup(std::string_view keyword) const;
    const Dictionary& subDict(std::string_view keyword) const;
    const Dictionary* findDict(std::string_view keyword) const; // nullptr if absent

    // Typed look-up; T is one of double, label, bool, std::string,
    // std::array<double,3>, std::vector<double>, std::vector<label>,
    // std::vector<std::string>.
    template <class T> T get(std::string_view keyword) const;
    template <class T> T getOrDefault(std::string_view keyword, const T& deflt) const;

    // Entries in order of appearance (regex keys included, as written).
    const std::vector<Entry>& entries() const { return entries_; }
    std::vector<std::string> keys() const;

    // Where this dictionary came from, for messages: file, line of its opening brace
    // and its scoped name (e.g. "meshDict::localRefinement::inlet").
    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& name() const { return name_; }

    // Building and writing.
    void add(std::string keyword, std::string valueText); // value as it would be written
    Dictionary& addDict(std::string keyword);
    // OpenFOAM layout: "key    value;" and nested braces, 4-space indent.
    std::string write(int indent = 0) const;

private:
    std::vector<Entry> entries_;
    std::string file_;
    std::string name_;
    int line_ = 0;
    friend class DictionaryParser;
};
} // namespace pm
