#include "core/Dictionary.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <unistd.h>

#include "core/DictionaryParser.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "core/Version.hpp"

namespace pm
{
struct KeyPattern
{
    std::regex regex;
};

namespace
{
constexpr std::size_t maxUniformList = 100'000'000;

// std::regex compiles and matches recursively: refuse patterns whose size could blow
// the stack or the memory (deep groups, long text, large {n,m} repeats).
std::string patternTooComplex(const std::string& pattern)
{
    if (pattern.size() > 512) return "longer than 512 characters";
    int depth = 0;
    double expansion = 1.0;
    bool inBracket = false;
    for (std::size_t i = 0; i < pattern.size(); ++i)
    {
        const char c = pattern[i];
        if (c == '\\')
        {
            ++i;
            continue;
        }
        if (inBracket)
        {
            if (c == ']') inBracket = false;
            continue;
        }
        if (c == '[')
            inBracket = true;
        else if (c == '(')
        {
            if (++depth > 16) return "groups nested more than 16 deep";
        }
        else if (c == ')')
            --depth;
        else if (c == '{')
        {
            double largest = 0.0;
            double value = 0.0;
            std::size_t j = i + 1;
            for (; j < pattern.size() && pattern[j] != '}'; ++j)
            {
                if (pattern[j] >= '0' && pattern[j] <= '9')
                    value = std::min(1e9, value * 10 + (pattern[j] - '0'));
                else
                {
                    largest = std::max(largest, value);
                    value = 0.0;
                }
            }
            largest = std::max(largest, value);
            expansion *= std::max(1.0, largest);
            if (expansion > 1000.0) return "repeat counts {n,m} too large";
            i = j;
        }
    }
    return {};
}

std::string shortText(std::string text)
{
    if (text.size() > 60) text = text.substr(0, 57) + "...";
    return text;
}

// A list value: optional count, then (items) or {item} (uniform). Items are single
// tokens or bracketed groups, as [begin, end) token ranges.
struct ListItems
{
    std::vector<std::pair<std::size_t, std::size_t>> items;
    std::size_t uniformCount = 0; // > 0 (or uniform flag) for N{item}
    bool uniform = false;
};

bool readList(const std::vector<Token>& t, ListItems& list, std::string& why)
{
    std::size_t pos = 0;
    const std::size_t n = t.size();
    bool counted = false;
    std::size_t count = 0;
    if (pos < n && t[pos].kind == Token::Kind::number)
    {
        if (!t[pos].isInteger || t[pos].number < 0)
        {
            why = "a list size must be a non-negative integer";
            return false;
        }
        counted = true;
        count = static_cast<std::size_t>(t[pos].number);
        ++pos;
    }
    const auto readItem = [&](std::size_t& p) -> bool
    {
        if (p >= n) return false;
        if (t[p].isPunctuation('('))
        {
            int depth = 0;
            const std::size_t begin = p;
            for (; p < n; ++p)
            {
                if (t[p].isPunctuation('(')) ++depth;
                if (t[p].isPunctuation(')') && --depth == 0)
                {
                    list.items.emplace_back(begin, ++p);
                    return true;
                }
            }
            return false;
        }
        if (t[p].kind == Token::Kind::punctuation) return false;
        list.items.emplace_back(p, p + 1);
        ++p;
        return true;
    };
    if (counted && pos < n && t[pos].isPunctuation('{'))
    {
        ++pos;
        if (!readItem(pos) || pos >= n || !t[pos].isPunctuation('}') || pos + 1 != n)
        {
            why = "a uniform list N{value} holds one value";
            return false;
        }
        if (count > maxUniformList)
        {
            why = "a uniform list of more than " + std::to_string(maxUniformList) + " items";
            return false;
        }
        list.uniform = true;
        list.uniformCount = count;
        return true;
    }
    if (pos >= n || !t[pos].isPunctuation('('))
    {
        why = "a list must start with '('";
        return false;
    }
    ++pos;
    while (pos < n && !t[pos].isPunctuation(')'))
    {
        if (!readItem(pos))
        {
            why = "a list item must be a value or a ( ) group";
            return false;
        }
    }
    if (pos >= n || pos + 1 != n)
    {
        why = pos >= n ? "the list has no closing ')'" : "text after the list's closing ')'";
        return false;
    }
    if (counted && count != list.items.size())
    {
        why = "the list size " + std::to_string(count) + " does not match its " +
              std::to_string(list.items.size()) + " items";
        return false;
    }
    return true;
}

bool scalarToken(const Token& t, double& value)
{
    if (t.kind != Token::Kind::number || !std::isfinite(t.number)) return false;
    value = t.number;
    return true;
}

bool labelToken(const Token& t, label& value)
{
    if (t.kind != Token::Kind::number || !t.isInteger) return false;
    if (t.number < std::numeric_limits<label>::min() ||
        t.number > std::numeric_limits<label>::max())
        return false;
    value = static_cast<label>(t.number);
    return true;
}

bool wordToken(const Token& t, std::string& value)
{
    if (t.kind != Token::Kind::word && t.kind != Token::Kind::string &&
        t.kind != Token::Kind::number)
        return false;
    value = t.text;
    return true;
}

bool vectorTokens(const std::vector<Token>& t, std::size_t begin, std::size_t end,
                  std::array<double, 3>& v)
{
    if (end - begin != 5 || !t[begin].isPunctuation('(') || !t[end - 1].isPunctuation(')'))
        return false;
    for (int k = 0; k < 3; ++k)
        if (!scalarToken(t[begin + 1 + k], v[k])) return false;
    return true;
}

std::string escapeString(const std::string& text)
{
    std::string out = "\"";
    for (char c : text)
    {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

std::string formatScalar(double value)
{
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", value);
    // Shortest text that reads back to the same double.
    for (int precision = 6; precision < 17; ++precision)
    {
        char shorter[64];
        std::snprintf(shorter, sizeof shorter, "%.*g", precision, value);
        if (std::strtod(shorter, nullptr) == value) return shorter;
    }
    return text;
}
} // namespace

// ------------------------------------------------------------------ tokens

std::string Token::toText() const
{
    switch (kind)
    {
    case Kind::string:
        return escapeString(text);
    case Kind::verbatim:
        return "#{" + text + "#}";
    default:
        return text;
    }
}

std::string tokensToText(const std::vector<Token>& tokens)
{
    std::string out;
    for (std::size_t i = 0; i < tokens.size(); ++i)
    {
        const Token& t = tokens[i];
        if (i > 0)
        {
            const Token& prev = tokens[i - 1];
            bool space = true;
            if (prev.isPunctuation('(') || prev.isPunctuation('[')) space = false;
            // A word holding '(' must keep its distance from ')': div(phi ) is two tokens.
            const bool wordWithParen =
                prev.kind == Token::Kind::word && prev.text.find('(') != std::string::npos;
            if ((t.isPunctuation(')') || t.isPunctuation(']') || t.isPunctuation(';')) &&
                !wordWithParen)
                space = false;
            if (t.isPunctuation(',') && prev.kind != Token::Kind::word) space = false;
            if (prev.kind == Token::Kind::number && prev.isInteger &&
                (t.isPunctuation('(') || t.isPunctuation('{')))
                space = false; // counted and uniform lists: 3(1 2 3), 5{0}
            if (space) out += ' ';
        }
        out += t.toText();
    }
    return out;
}

// ------------------------------------------------------------------ entries

Entry::Entry(std::string keyword, std::vector<Token> tokens, std::string file, int line)
    : keyword_(std::move(keyword)), tokens_(std::move(tokens)), file_(std::move(file)), line_(line)
{
}

Entry::Entry(std::string keyword, std::unique_ptr<Dictionary> dict, std::string file, int line)
    : keyword_(std::move(keyword)), dict_(std::move(dict)), file_(std::move(file)), line_(line)
{
}

Entry::~Entry() = default;
Entry::Entry(Entry&&) noexcept = default;
Entry& Entry::operator=(Entry&&) noexcept = default;

Entry::Entry(const Entry& other)
    : keyword_(other.keyword_), tokens_(other.tokens_),
      dict_(other.dict_ ? std::make_unique<Dictionary>(*other.dict_) : nullptr),
      pattern_(other.pattern_), file_(other.file_), line_(other.line_)
{
}

Entry& Entry::operator=(const Entry& other)
{
    if (this != &other)
    {
        Entry copy(other);
        *this = std::move(copy);
    }
    return *this;
}

const Dictionary& Entry::dict() const
{
    if (!dict_)
        fatalIn(file_, line_,
                "keyword '" + keyword_ + "' is not a dictionary: it has the value '" +
                    shortText(valueText()) + "'");
    return *dict_;
}

Dictionary& Entry::dict()
{
    return const_cast<Dictionary&>(static_cast<const Entry&>(*this).dict());
}

bool Entry::matches(std::string_view key) const
{
    if (keyword_ == key) return true;
    if (!pattern_) return false;
    return std::regex_match(key.begin(), key.end(), pattern_->regex);
}

void Entry::setPattern()
{
    const std::string why = patternTooComplex(keyword_);
    if (!why.empty())
        fatalIn(file_, line_, "regular expression key \"" + shortText(keyword_) + "\" is " + why);
    auto pattern = std::make_shared<KeyPattern>();
    try
    {
        auto flags = std::regex::ECMAScript;
#ifdef __GLIBCXX__
        // libstdc++'s breadth-first matcher: polynomial time on any key.
        flags |= std::regex_constants::__polynomial;
#endif
        pattern->regex = std::regex(keyword_, flags);
    }
    catch (const std::regex_error& e)
    {
        fatalIn(file_, line_,
                "invalid regular expression key \"" + shortText(keyword_) + "\": " + e.what());
    }
    pattern_ = std::move(pattern);
}

void Entry::wrongType(const std::string& expected) const
{
    std::string found;
    if (dict_)
        found = "a dictionary";
    else if (tokens_.empty())
        found = "no value";
    else
        found = "'" + shortText(valueText()) + "'";
    std::string message =
        "wrong type for keyword '" + keyword_ + "': expected " + expected + ", found " + found;
    // A value running over several lines usually means a ';' was forgotten.
    for (std::size_t i = 1; i < tokens_.size(); ++i)
        if (tokens_[i].line > tokens_[0].line && tokens_[i].kind == Token::Kind::word)
        {
            message +=
                " (missing ';' at the end of line " + std::to_string(tokens_[i - 1].line) + "?)";
            break;
        }
    fatalIn(file_, line_, message);
}

double Entry::toScalar() const
{
    double value = 0.0;
    if (dict_ || tokens_.size() != 1 || !scalarToken(tokens_[0], value)) wrongType("a scalar");
    return value;
}

label Entry::toLabel() const
{
    label value = 0;
    if (dict_ || tokens_.size() != 1 || !labelToken(tokens_[0], value))
        wrongType("a label (an integer)");
    return value;
}

bool Entry::toBool() const
{
    if (!dict_ && tokens_.size() == 1)
    {
        const Token& t = tokens_[0];
        if (t.kind == Token::Kind::number && t.isInteger && (t.number == 0 || t.number == 1))
            return t.number == 1;
        if (t.kind == Token::Kind::word)
        {
            static const char* yes[] = {"true", "yes", "on", "y", "t"};
            static const char* no[] = {"false", "no", "off", "n", "f", "none"};
            for (const char* w : yes)
                if (t.text == w) return true;
            for (const char* w : no)
                if (t.text == w) return false;
        }
    }
    wrongType("a switch (true/false, yes/no, on/off, 1/0)");
}

std::string Entry::toWord() const
{
    std::string value;
    if (dict_ || tokens_.size() != 1 || !wordToken(tokens_[0], value))
        wrongType("a word or a quoted string");
    return value;
}

namespace
{
template <class T, class Read>
std::vector<T> readItems(const std::vector<Token>& tokens, bool isDict, Read read, std::string& why)
{
    std::vector<T> values;
    if (isDict)
    {
        why = "is a dictionary";
        return values;
    }
    ListItems list;
    if (!readList(tokens, list, why)) return values;
    values.reserve(list.uniform ? list.uniformCount : list.items.size());
    for (const auto& [begin, end] : list.items)
    {
        T value{};
        if (!read(begin, end, value))
        {
            why = "item '" + shortText(Token(tokens[begin]).toText()) + "' (line " +
                  std::to_string(tokens[begin].line) + ") has the wrong type";
            values.clear();
            return values;
        }
        values.push_back(value);
    }
    if (list.uniform) values.assign(list.uniformCount, values.empty() ? T{} : values.front());
    return values;
}
} // namespace

std::vector<double> Entry::toScalarList() const
{
    std::string why;
    auto values = readItems<double>(
        tokens_, isDict(),
        [&](std::size_t b, std::size_t e, double& v)
        { return e == b + 1 && scalarToken(tokens_[b], v); },
        why);
    if (!why.empty()) wrongType("a list of scalars (" + why + ")");
    return values;
}

std::vector<label> Entry::toLabelList() const
{
    std::string why;
    auto values = readItems<label>(
        tokens_, isDict(),
        [&](std::size_t b, std::size_t e, label& v)
        { return e == b + 1 && labelToken(tokens_[b], v); },
        why);
    if (!why.empty()) wrongType("a list of labels (" + why + ")");
    return values;
}

std::vector<std::string> Entry::toWordList() const
{
    std::string why;
    auto values = readItems<std::string>(
        tokens_, isDict(),
        [&](std::size_t b, std::size_t e, std::string& v)
        { return e == b + 1 && wordToken(tokens_[b], v); },
        why);
    if (!why.empty()) wrongType("a list of words (" + why + ")");
    return values;
}

std::array<double, 3> Entry::toVector() const
{
    std::array<double, 3> v{};
    if (dict_ || !vectorTokens(tokens_, 0, tokens_.size(), v)) wrongType("a vector (x y z)");
    return v;
}

std::vector<std::array<double, 3>> Entry::toVectorList() const
{
    std::string why;
    auto values = readItems<std::array<double, 3>>(
        tokens_, isDict(),
        [&](std::size_t b, std::size_t e, std::array<double, 3>& v)
        { return vectorTokens(tokens_, b, e, v); },
        why);
    if (!why.empty()) wrongType("a list of vectors ((x y z) ...) (" + why + ")");
    return values;
}

// ------------------------------------------------------------------ dictionaries

Dictionary::Dictionary() = default;
Dictionary::~Dictionary() = default;
Dictionary::Dictionary(const Dictionary&) = default;
Dictionary& Dictionary::operator=(const Dictionary&) = default;
Dictionary::Dictionary(Dictionary&&) noexcept = default;
Dictionary& Dictionary::operator=(Dictionary&&) noexcept = default;

Dictionary Dictionary::readFile(const std::filesystem::path& file,
                                const DictionaryParseOptions& options)
{
    Dictionary dict;
    DictionaryParser parser(options);
    parser.parseFile(file, dict);
    return dict;
}

Dictionary Dictionary::parse(std::string_view text, const std::string& sourceName,
                             const DictionaryParseOptions& options)
{
    Dictionary dict;
    DictionaryParser parser(options);
    parser.parseText(text, sourceName, dict);
    return dict;
}

void Dictionary::setName(std::string name, std::string file, int line)
{
    name_ = std::move(name);
    file_ = std::move(file);
    line_ = line;
}

const Entry* Dictionary::find(std::string_view keyword) const
{
    for (const Entry& e : entries_)
        if (e.keyword_ == keyword) return &e;
    for (auto it = entries_.rbegin(); it != entries_.rend(); ++it)
        if (it->pattern_ && it->matches(keyword)) return &*it;
    return nullptr;
}

bool Dictionary::isDict(std::string_view keyword) const
{
    const Entry* e = find(keyword);
    return e && e->isDict();
}

const Entry& Dictionary::lookup(std::string_view keyword) const
{
    const Entry* e = find(keyword);
    if (!e)
    {
        std::string where = "dictionary '" + name_ + "'";
        if (!file_.empty()) where += " of file " + file_;
        if (line_ > 0) where += " (opened at line " + std::to_string(line_) + ")";
        throw FatalError("keyword '" + std::string(keyword) + "' is missing in " + where, file_,
                         line_);
    }
    return *e;
}

const Dictionary& Dictionary::subDict(std::string_view keyword) const
{
    return lookup(keyword).dict();
}

const Dictionary* Dictionary::findDict(std::string_view keyword) const
{
    const Entry* e = find(keyword);
    return e && e->isDict() ? &e->dict() : nullptr;
}

namespace
{
template <class T> T convert(const Entry& e)
{
    if constexpr (std::is_same_v<T, double>)
        return e.toScalar();
    else if constexpr (std::is_same_v<T, label>)
        return e.toLabel();
    else if constexpr (std::is_same_v<T, bool>)
        return e.toBool();
    else if constexpr (std::is_same_v<T, std::string>)
        return e.toWord();
    else if constexpr (std::is_same_v<T, std::array<double, 3>>)
        return e.toVector();
    else if constexpr (std::is_same_v<T, std::vector<double>>)
        return e.toScalarList();
    else if constexpr (std::is_same_v<T, std::vector<label>>)
        return e.toLabelList();
    else if constexpr (std::is_same_v<T, std::vector<std::string>>)
        return e.toWordList();
    else if constexpr (std::is_same_v<T, std::vector<std::array<double, 3>>>)
        return e.toVectorList();
    else
        static_assert(sizeof(T) == 0, "Dictionary::get: unsupported type");
}
} // namespace

template <class T> T Dictionary::get(std::string_view keyword) const
{
    return convert<T>(lookup(keyword));
}

template <class T> T Dictionary::getOrDefault(std::string_view keyword, const T& deflt) const
{
    const Entry* e = find(keyword);
    return e ? convert<T>(*e) : deflt;
}

template <class T> std::optional<T> Dictionary::getOptional(std::string_view keyword) const
{
    const Entry* e = find(keyword);
    if (!e) return std::nullopt;
    return convert<T>(*e);
}

#define PM_DICTIONARY_TYPE(T)                                                                      \
    template T Dictionary::get<T>(std::string_view) const;                                         \
    template T Dictionary::getOrDefault<T>(std::string_view, const T&) const;                      \
    template std::optional<T> Dictionary::getOptional<T>(std::string_view) const;
PM_DICTIONARY_TYPE(double)
PM_DICTIONARY_TYPE(label)
PM_DICTIONARY_TYPE(bool)
PM_DICTIONARY_TYPE(std::string)
using Vector3Array = std::array<double, 3>;
using ScalarVector = std::vector<double>;
using LabelVector = std::vector<label>;
using StringVector = std::vector<std::string>;
using Vector3ArrayVector = std::vector<std::array<double, 3>>;
PM_DICTIONARY_TYPE(Vector3Array)
PM_DICTIONARY_TYPE(ScalarVector)
PM_DICTIONARY_TYPE(LabelVector)
PM_DICTIONARY_TYPE(StringVector)
PM_DICTIONARY_TYPE(Vector3ArrayVector)
#undef PM_DICTIONARY_TYPE

std::vector<std::string> Dictionary::keys() const
{
    std::vector<std::string> result;
    result.reserve(entries_.size());
    for (const Entry& e : entries_) result.push_back(e.keyword_);
    return result;
}

int Dictionary::warnUnknownKeys(const std::vector<std::string>& known) const
{
    int count = 0;
    for (const Entry& e : entries_)
    {
        if (e.keyword_ == "FoamFile") continue;
        bool isKnown = false;
        for (const std::string& k : known) isKnown = isKnown || k == e.keyword_;
        if (isKnown) continue;
        ++count;
        warning(e.file_ + ":" + std::to_string(e.line_) + ": keyword '" + e.keyword_ +
                "' in dictionary '" + name_ + "' is not used by polyMesher; ignored");
    }
    return count;
}

void Dictionary::add(Entry entry)
{
    for (Entry& existing : entries_)
    {
        if (existing.keyword_ != entry.keyword_) continue;
        if (existing.isDict() && entry.isDict())
        {
            // Two dictionaries with one keyword merge, the later entries winning.
            for (Entry& e : entry.dict_->entries_) existing.dict_->add(std::move(e));
            existing.pattern_ = entry.pattern_;
            existing.file_ = entry.file_;
            existing.line_ = entry.line_;
        }
        else
            existing = std::move(entry);
        return;
    }
    entries_.push_back(std::move(entry));
}

void Dictionary::add(std::string keyword, std::string valueText)
{
    const std::string source = name_.empty() ? "<value of " + keyword + ">" : name_;
    std::vector<Token> tokens;
    DictionaryLexer lexer(valueText, source);
    Token t;
    while (lexer.next(t)) tokens.push_back(t);
    int depth = 0;
    for (const Token& token : tokens)
    {
        if (token.isPunctuation('(') || token.isPunctuation('{') || token.isPunctuation('['))
            ++depth;
        else if (token.isPunctuation(')') || token.isPunctuation('}') || token.isPunctuation(']'))
            --depth;
        else if (token.isPunctuation(';') && depth == 0)
            depth = -1;
        if (depth < 0) break;
    }
    if (depth != 0 || (!tokens.empty() && tokens[0].isPunctuation('{')))
        fatal("Dictionary::add: value '" + shortText(valueText) + "' for keyword '" + keyword +
              "' is not a single balanced value");
    add(Entry(std::move(keyword), std::move(tokens), file_, 0));
}

void Dictionary::add(std::string keyword, double value)
{
    add(std::move(keyword), formatScalar(value));
}

void Dictionary::add(std::string keyword, label value)
{
    add(std::move(keyword), std::to_string(value));
}

void Dictionary::add(std::string keyword, const std::array<double, 3>& value)
{
    add(std::move(keyword), "(" + formatScalar(value[0]) + " " + formatScalar(value[1]) + " " +
                                formatScalar(value[2]) + ")");
}

Dictionary& Dictionary::addDict(std::string keyword)
{
    for (Entry& e : entries_)
        if (e.keyword_ == keyword && e.isDict()) return *e.dict_;
    auto sub = std::make_unique<Dictionary>();
    sub->setName(name_.empty() ? keyword : name_ + "::" + keyword, file_, 0);
    add(Entry(keyword, std::move(sub), file_, 0));
    for (Entry& e : entries_)
        if (e.keyword_ == keyword) return *e.dict_;
    fatal("Dictionary::addDict: internal error");
}

bool Dictionary::remove(std::string_view keyword)
{
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
        if (it->keyword_ == keyword)
        {
            entries_.erase(it);
            return true;
        }
    return false;
}

std::string Dictionary::write(int indent) const
{
    const std::string pad(static_cast<std::size_t>(indent) * 4, ' ');
    std::string out;
    for (const Entry& e : entries_)
    {
        const std::string key =
            e.isPattern() || !isPlainWord(e.keyword_) ? escapeString(e.keyword_) : e.keyword_;
        if (e.isDict())
        {
            out += pad + key + "\n" + pad + "{\n" + e.dict_->write(indent + 1) + pad + "}\n";
            if (indent == 0) out += "\n";
            continue;
        }
        out += pad + key;
        if (!e.tokens_.empty())
        {
            out.append(key.size() < 16 ? 16 - key.size() : 1, ' ');
            out += e.valueText();
        }
        out += ";\n";
    }
    // A reader takes EF BB BF at the very start of a text for a UTF-8 byte-order mark and
    // drops it, so a first keyword that begins with U+FEFF must not stand at byte 0. It is
    // not quoted instead: a quoted keyword is a regex key in OpenFOAM.
    if (indent == 0 && out.compare(0, 3, "\xEF\xBB\xBF") == 0)
        out.insert(0, "// the first keyword begins with U+FEFF (not a byte-order mark)\n");
    return out;
}

void Dictionary::writeFile(const std::filesystem::path& file) const
{
    std::string text =
        "/*--------------------------------*- C++ -*----------------------------------*\\\n"
        "  Written by polyMesher " +
        std::string(polyMesherVersionString) +
        "\n\\*---------------------------------------------------------------------------*/\n";
    text += write(0);
    text += "\n// ************************************************************************* //\n";
    std::error_code ec;
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
    const std::filesystem::path temporary =
        file.string() + ".tmp" + std::to_string(static_cast<long>(::getpid()));
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        out << text;
        out.close();
        if (!out) fatal("cannot write file " + temporary.string());
    }
    std::filesystem::rename(temporary, file, ec);
    if (ec)
    {
        std::filesystem::remove(temporary, ec);
        fatal("cannot rename " + temporary.string() + " to " + file.string());
    }
}

bool Dictionary::operator==(const Dictionary& other) const
{
    if (entries_.size() != other.entries_.size()) return false;
    for (std::size_t i = 0; i < entries_.size(); ++i)
    {
        const Entry& a = entries_[i];
        const Entry& b = other.entries_[i];
        if (a.keyword_ != b.keyword_ || a.isPattern() != b.isPattern() || a.isDict() != b.isDict())
            return false;
        if (a.isDict())
        {
            if (!(*a.dict_ == *b.dict_)) return false;
            continue;
        }
        if (a.tokens_.size() != b.tokens_.size()) return false;
        for (std::size_t k = 0; k < a.tokens_.size(); ++k)
            if (a.tokens_[k].kind != b.tokens_[k].kind || a.tokens_[k].text != b.tokens_[k].text)
                return false;
    }
    return true;
}
} // namespace pm
