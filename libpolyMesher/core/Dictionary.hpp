// Dictionary: OpenFOAM dictionary syntax (FoamFile header, comments, nested
// dictionaries, lists and counted lists, vectors, quoted strings, $variables,
// #include, regex keys). Every token remembers its file and line so that a missing
// or ill-typed entry is reported where the user can find it.
//
// Look-up follows OpenFOAM: an exact key wins, then the regex keys ("patch.*") in
// reverse order of appearance. A later duplicate key replaces an earlier one (two
// sub-dictionaries with the same key are merged), as OpenFOAM's default #inputMode.
//
// $variables are expanded while reading, from entries defined before them: $a (this
// dictionary, then the enclosing ones), $..a / $../a (parent), $:a.b / $/a/b (top),
// $a.b (scoped), ${a}. "key $dict;" makes key a copy of that dictionary and "$dict;"
// merges it in place. #include "file" is relative to the including file;
// #includeEtc reads $WM_PROJECT_DIR/etc (skipped with a warning without it);
// #inputMode is ignored; #remove works; #calc/#eval/#codeStream are fatal.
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
    // verbatim: a #{ ... #} code block, text without the delimiters.
    enum class Kind
    {
        word,
        string,
        number,
        punctuation,
        verbatim
    };
    Kind kind = Kind::word;
    std::string text; // word/number text, string contents without quotes, or "(" ")" etc.
    double number = 0.0;
    bool isInteger = false;
    int line = 0;

    bool isPunctuation(char c) const
    {
        return kind == Kind::punctuation && text.size() == 1 && text[0] == c;
    }
    // The token as it would be written in a dictionary (strings quoted and escaped).
    std::string toText() const;
};

// The tokens of a primitive entry as one line of dictionary text: "(1 2 3)".
std::string tokensToText(const std::vector<Token>& tokens);

class Dictionary;
struct KeyPattern; // compiled regular expression of a quoted keyword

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

    // A quoted keyword is a regular expression (ECMAScript, whole-string match).
    bool isPattern() const { return pattern_ != nullptr; }
    // Whether this entry's keyword matches a look-up key (literally or as a pattern).
    bool matches(std::string_view key) const;
    // Makes the keyword a pattern; fatal (file, line) if it is not a valid regex.
    void setPattern();

    // The value as dictionary text (for messages and writing).
    std::string valueText() const { return tokensToText(tokens_); }

    // Typed readers; a wrong type is fatal, naming file, line and keyword.
    double toScalar() const;
    label toLabel() const;
    bool toBool() const;                      // true/false, yes/no, on/off, y/n, t/f, 1/0
    std::string toWord() const;               // a word, a quoted string or a number's text
    std::vector<double> toScalarList() const; // (1 2 3), 3(1 2 3) or 3{1}
    std::vector<std::string> toWordList() const;
    std::vector<label> toLabelList() const;
    std::array<double, 3> toVector() const;                  // (x y z)
    std::vector<std::array<double, 3>> toVectorList() const; // ((0 0 0) (1 0 0))

    Entry(std::string keyword, std::vector<Token> tokens, std::string file, int line);
    Entry(std::string keyword, std::unique_ptr<Dictionary> dict, std::string file, int line);
    ~Entry();
    Entry(const Entry&);
    Entry& operator=(const Entry&);
    Entry(Entry&&) noexcept;
    Entry& operator=(Entry&&) noexcept;

private:
    [[noreturn]] void wrongType(const std::string& expected) const;

    std::string keyword_;
    std::vector<Token> tokens_;
    std::unique_ptr<Dictionary> dict_;
    std::shared_ptr<const KeyPattern> pattern_;
    std::string file_;
    int line_ = 0;
    friend class Dictionary;
    friend class DictionaryParser;
};

// What a parse may do beyond the text itself.
struct DictionaryParseOptions
{
    bool allowIncludes = true;
    // When not empty, #include may only name files inside this directory.
    std::filesystem::path includeRoot;
    int maxIncludeDepth = 16;
    // Tokens and entries that $variable substitution may copy in all (a bound on
    // recursive expansion such as b ($a $a); c ($b $b); ...).
    std::size_t maxCopiedTokens = 1'000'000;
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
    static Dictionary readFile(const std::filesystem::path& file,
                               const DictionaryParseOptions& options = {});
    static Dictionary parse(std::string_view text, const std::string& sourceName,
                            const DictionaryParseOptions& options = {});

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
    // std::vector<std::string>, std::vector<std::array<double,3>>.
    template <class T> T get(std::string_view keyword) const;
    template <class T> T getOrDefault(std::string_view keyword, const T& deflt) const;
    // The value if present (and of the right type; a wrong type is still fatal).
    template <class T> std::optional<T> getOptional(std::string_view keyword) const;

    // Entries in order of appearance (regex keys included, as written).
    const std::vector<Entry>& entries() const { return entries_; }
    std::vector<std::string> keys() const;
    bool empty() const { return entries_.empty(); }
    std::size_t size() const { return entries_.size(); }

    // Warns (file and line) about every keyword not in `known` that this dictionary
    // holds, so that a setting polyMesher does not implement is never silently ignored.
    // Returns how many were reported. FoamFile is always known.
    int warnUnknownKeys(const std::vector<std::string>& known) const;

    // Where this dictionary came from, for messages: file, line of its opening brace
    // and its scoped name (e.g. "meshDict::localRefinement::inlet").
    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& name() const { return name_; }

    // Building and writing. add() replaces an entry with the same keyword in place.
    void add(std::string keyword, std::string valueText); // value as it would be written
    void add(std::string keyword, double value);
    void add(std::string keyword, label value);
    void add(std::string keyword, const std::array<double, 3>& value);
    Dictionary& addDict(std::string keyword); // the existing sub-dictionary if there is one
    void add(Entry entry);                    // merge rule as when parsing
    bool remove(std::string_view keyword);    // exact keyword; false if absent
    // OpenFOAM layout: "key    value;" and nested braces, 4-space indent.
    std::string write(int indent = 0) const;
    // A complete file (banner comment + entries), written to a temporary and renamed.
    void writeFile(const std::filesystem::path& file) const;

    // Same structure and tokens (kinds and texts), ignoring files and lines.
    bool operator==(const Dictionary& other) const;

private:
    void setName(std::string name, std::string file, int line);

    std::vector<Entry> entries_;
    std::string file_;
    std::string name_;
    int line_ = 0;
    friend class DictionaryParser;
    friend class Entry;
};
} // namespace pm
