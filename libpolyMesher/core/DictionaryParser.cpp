#include "core/DictionaryParser.hpp"

#include <cctype>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/Error.hpp"
#include "core/Log.hpp"

namespace pm
{
namespace
{
constexpr int maxNesting = 128; // dictionaries inside dictionaries
constexpr std::uintmax_t maxFileBytes = 256u << 20;

bool isSpace(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}
bool isDigit(char c)
{
    return c >= '0' && c <= '9';
}
bool isPunctuationChar(char c)
{
    return c == '(' || c == ')' || c == '{' || c == '}' || c == '[' || c == ']' || c == ';' ||
           c == ',';
}
bool isNumberChar(char c)
{
    return isDigit(c) || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
}

[[noreturn]] void fail(const std::string& file, int line, const std::string& message)
{
    fatalIn(file, line, message);
}

std::string quoteForMessage(const Token& token)
{
    std::string text = token.toText();
    if (text.size() > 60) text = text.substr(0, 57) + "...";
    return "'" + text + "'";
}

// A keyword as messages show it: control bytes (a NUL would cut the message) as '?'.
std::string shownKeyword(const std::string& keyword)
{
    std::string text = keyword.size() > 60 ? keyword.substr(0, 57) + "..." : keyword;
    for (char& c : text)
        if (static_cast<unsigned char>(c) < 32 || c == 127) c = '?';
    return text;
}

std::string readWholeFile(const std::filesystem::path& file, const std::string& fromFile,
                          int fromLine)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
        fail(fromFile, fromLine, "cannot open file '" + file.string() + "': not a regular file");
    const auto size = std::filesystem::file_size(file, ec);
    if (ec || size > maxFileBytes)
        fail(fromFile, fromLine,
             "cannot read file '" + file.string() + "' (too large or unreadable)");
    std::ifstream in(file, std::ios::binary);
    if (!in) fail(fromFile, fromLine, "cannot open file '" + file.string() + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// $VAR, ${VAR} and a leading ~ in #include file names, from the environment.
std::string expandEnvironment(const std::string& name, const std::string& file, int line)
{
    std::string out;
    std::size_t i = 0;
    if (name.size() >= 2 && name[0] == '~' && name[1] == '/')
    {
        const char* home = std::getenv("HOME");
        if (!home) fail(file, line, "cannot expand '~' in '" + name + "': HOME is not set");
        out = home;
        i = 1;
    }
    while (i < name.size())
    {
        if (name[i] != '$')
        {
            out += name[i++];
            continue;
        }
        std::string var;
        if (i + 1 < name.size() && name[i + 1] == '{')
        {
            const std::size_t close = name.find('}', i + 2);
            if (close == std::string::npos) fail(file, line, "missing '}' in '" + name + "'");
            var = name.substr(i + 2, close - i - 2);
            i = close + 1;
        }
        else
        {
            std::size_t j = i + 1;
            while (j < name.size() &&
                   (std::isalnum(static_cast<unsigned char>(name[j])) || name[j] == '_'))
                ++j;
            var = name.substr(i + 1, j - i - 1);
            i = j;
        }
        const char* value = var.empty() ? nullptr : std::getenv(var.c_str());
        if (!value)
            fail(file, line,
                 "cannot expand '$" + var + "' in '" + name + "': not set in the environment");
        out += value;
    }
    return out;
}

std::size_t countItems(const Dictionary& dict)
{
    std::size_t n = 0;
    for (const Entry& e : dict.entries())
        n += 1 + (e.isDict() ? countItems(e.dict()) : e.tokens().size());
    return n;
}

Token punctuation(char c, int line)
{
    Token t;
    t.kind = Token::Kind::punctuation;
    t.text.assign(1, c);
    t.line = line;
    return t;
}

// A dictionary's entries as the tokens that would be read for them (no outer braces).
void appendDictionaryTokens(const Dictionary& dict, int line, std::vector<Token>& out)
{
    for (const Entry& e : dict.entries())
    {
        Token key;
        key.kind = e.isPattern() ? Token::Kind::string : Token::Kind::word;
        key.text = e.keyword();
        key.line = line;
        out.push_back(key);
        if (e.isDict())
        {
            out.push_back(punctuation('{', line));
            appendDictionaryTokens(e.dict(), line, out);
            out.push_back(punctuation('}', line));
            continue;
        }
        for (const Token& t : e.tokens())
        {
            out.push_back(t);
            out.back().line = line;
        }
        out.push_back(punctuation(';', line));
    }
}

std::vector<Token> dictionaryTokens(const Dictionary& dict, int line)
{
    std::vector<Token> tokens;
    appendDictionaryTokens(dict, line, tokens);
    return tokens;
}

// A file may start with a UTF-8 byte-order mark; it is not part of the first keyword.
std::string_view withoutByteOrderMark(std::string_view text)
{
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    return text;
}

std::vector<std::string> split(const std::string& text, char separator)
{
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true)
    {
        const std::size_t at = text.find(separator, start);
        parts.push_back(text.substr(start, at - start));
        if (at == std::string::npos) break;
        start = at + 1;
    }
    return parts;
}
} // namespace

// ------------------------------------------------------------------ lexer

DictionaryLexer::DictionaryLexer(std::string_view text, std::string file)
    : text_(text), file_(std::move(file))
{
}

bool DictionaryLexer::next(Token& token)
{
    if (havePeeked_)
    {
        havePeeked_ = false;
        if (peekedValid_) token = std::move(peeked_);
        return peekedValid_;
    }
    return lex(token);
}

bool DictionaryLexer::peek(Token& token)
{
    if (!havePeeked_)
    {
        peekedValid_ = lex(peeked_);
        havePeeked_ = true;
    }
    if (peekedValid_) token = peeked_;
    return peekedValid_;
}

void DictionaryLexer::skipSpaceAndComments()
{
    const std::size_t n = text_.size();
    while (pos_ < n)
    {
        const char c = text_[pos_];
        if (isSpace(c))
        {
            if (c == '\n') ++line_;
            ++pos_;
        }
        else if (c == '/' && pos_ + 1 < n && text_[pos_ + 1] == '/')
        {
            while (pos_ < n && text_[pos_] != '\n') ++pos_;
        }
        else if (c == '/' && pos_ + 1 < n && text_[pos_ + 1] == '*')
        {
            const int startLine = line_;
            pos_ += 2;
            while (true)
            {
                if (pos_ + 1 >= n)
                    fail(file_, startLine, "unterminated comment: '/*' without a closing '*/'");
                if (text_[pos_] == '*' && text_[pos_ + 1] == '/')
                {
                    pos_ += 2;
                    break;
                }
                if (text_[pos_] == '\n') ++line_;
                ++pos_;
            }
        }
        else
            break;
    }
}

bool DictionaryLexer::lex(Token& token)
{
    skipSpaceAndComments();
    const std::size_t n = text_.size();
    if (pos_ >= n) return false;
    token = Token{};
    token.line = line_;
    const char c = text_[pos_];
    const char c1 = pos_ + 1 < n ? text_[pos_ + 1] : '\0';
    const char c2 = pos_ + 2 < n ? text_[pos_ + 2] : '\0';
    if (c == '"')
        lexString(token);
    else if (isPunctuationChar(c))
    {
        token.kind = Token::Kind::punctuation;
        token.text.assign(1, c);
        ++pos_;
    }
    else if (c == '#' && c1 == '{')
        lexVerbatim(token);
    else if (isDigit(c) || ((c == '+' || c == '-' || c == '.') && isDigit(c1)) ||
             ((c == '+' || c == '-') && c1 == '.' && isDigit(c2)))
    {
        if (!lexNumber(token)) lexWord(token, pos_);
    }
    else
        lexWord(token, pos_);
    return true;
}

void DictionaryLexer::lexString(Token& token)
{
    const int startLine = line_;
    const std::size_t n = text_.size();
    token.kind = Token::Kind::string;
    ++pos_; // opening quote
    while (true)
    {
        if (pos_ >= n) fail(file_, startLine, "unterminated string: missing closing '\"'");
        const char c = text_[pos_];
        if (c == '\\' && pos_ + 1 < n)
        {
            const char e = text_[pos_ + 1];
            if (e == '"' || e == '\\')
            {
                token.text += e;
                pos_ += 2;
            }
            else if (e == '\n') // line continuation
            {
                ++line_;
                pos_ += 2;
            }
            else
            {
                token.text += c;
                ++pos_;
            }
            continue;
        }
        ++pos_;
        if (c == '"') return;
        if (c == '\n') ++line_;
        token.text += c;
    }
}

void DictionaryLexer::lexVerbatim(Token& token)
{
    const int startLine = line_;
    const std::size_t close = text_.find("#}", pos_ + 2);
    if (close == std::string_view::npos)
        fail(file_, startLine, "unterminated verbatim block: '#{' without a closing '#}'");
    token.kind = Token::Kind::verbatim;
    token.text.assign(text_.substr(pos_ + 2, close - pos_ - 2));
    for (char c : token.text)
        if (c == '\n') ++line_;
    pos_ = close + 2;
}

void DictionaryLexer::lexWord(Token& token, std::size_t start)
{
    // OpenFOAM words: anything but space, quotes, ; { }; parentheses only when balanced
    // inside the word, so div(phi,U) is one word. [ ] end a word (dimension sets).
    const std::size_t n = text_.size();
    pos_ = start;
    if (text_[start] == '$' && start + 1 < n && text_[start + 1] == '{')
    {
        // ${scoped.name}: the braces belong to the variable.
        const std::size_t close = text_.find_first_of("}\n", start + 2);
        if (close != std::string_view::npos && text_[close] == '}')
        {
            pos_ = close + 1;
            token.kind = Token::Kind::word;
            token.text.assign(text_.substr(start, pos_ - start));
            return;
        }
    }
    int depth = 0;
    while (pos_ < n)
    {
        const char c = text_[pos_];
        if (isSpace(c) || c == '"' || c == ';' || c == '{' || c == '}' || c == '[' || c == ']')
            break;
        if (c == '/' && pos_ + 1 < n && (text_[pos_ + 1] == '/' || text_[pos_ + 1] == '*')) break;
        if (c == '(')
            ++depth;
        else if (c == ')')
        {
            if (depth == 0) break;
            --depth;
        }
        ++pos_;
    }
    if (pos_ == start) ++pos_; // never return an empty word
    token.kind = Token::Kind::word;
    token.text.assign(text_.substr(start, pos_ - start));
}

bool DictionaryLexer::lexNumber(Token& token)
{
    const std::size_t n = text_.size();
    const std::size_t start = pos_;
    std::size_t end = start;
    while (end < n && isNumberChar(text_[end])) ++end;
    if (end < n)
    {
        // A following word character (not a list bracket or comma) makes it a word: 1st.
        const char c = text_[end];
        const bool comment =
            c == '/' && end + 1 < n && (text_[end + 1] == '/' || text_[end + 1] == '*');
        if (!isSpace(c) && !isPunctuationChar(c) && c != '"' && !comment) return false;
    }
    std::string_view text = text_.substr(start, end - start);
    std::string_view digits = text;
    if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);
    if (digits.empty() || digits[0] == '+') return false;
    double value = 0.0;
    const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (result.ptr != digits.data() + digits.size()) return false;
    if (result.ec == std::errc::result_out_of_range)
    {
        // Underflow reads as zero; overflow is not a number (so inf never sneaks in).
        const std::size_t ePos = digits.find_first_of("eE");
        if (ePos == std::string_view::npos || ePos + 1 >= digits.size() || digits[ePos + 1] != '-')
            return false;
        value = 0.0;
    }
    else if (result.ec != std::errc())
        return false;
    token.kind = Token::Kind::number;
    token.text.assign(text);
    token.number = value;
    token.isInteger = text.find_first_of(".eE") == std::string_view::npos;
    if (token.isInteger)
    {
        long long integer = 0;
        const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), integer);
        token.isInteger = r.ec == std::errc() && r.ptr == digits.data() + digits.size();
    }
    pos_ = end;
    return true;
}

bool isPlainWord(std::string_view text)
{
    // #word is a directive and $word a variable where a keyword stands; a lone $ is a word.
    if (text.empty() || text[0] == '#' || (text[0] == '$' && text.size() > 1)) return false;
    try
    {
        DictionaryLexer lexer(text, "");
        Token token;
        if (!lexer.next(token)) return false;
        if (token.kind != Token::Kind::word || token.text != text) return false;
        Token more;
        return !lexer.next(more);
    }
    catch (const FatalError&)
    {
        return false;
    }
}

// ------------------------------------------------------------------ parser

DictionaryParser::DictionaryParser(const DictionaryParseOptions& options)
    : options_(options), budget_(options.maxCopiedTokens)
{
}

void DictionaryParser::parseText(std::string_view text, const std::string& file, Dictionary& into)
{
    const std::filesystem::path path(file);
    into.setName(path.filename().string(), file, 0);
    scope_.assign(1, &into);
    DictionaryLexer lexer(withoutByteOrderMark(text), file);
    parseBody(lexer, into, false, 0, false);
}

void DictionaryParser::parseFile(const std::filesystem::path& file, Dictionary& into)
{
    const std::string text = readWholeFile(file, file.string(), 0);
    std::error_code ec;
    includeStack_.push_back(std::filesystem::weakly_canonical(file, ec).string());
    parseText(text, file.string(), into);
}

void DictionaryParser::chargeBudget(std::size_t n, const std::string& file, int line)
{
    if (n > budget_)
        fail(file, line,
             "$variable expansion copies more than " + std::to_string(options_.maxCopiedTokens) +
                 " tokens (recursive expansion?)");
    budget_ -= n;
}

void DictionaryParser::parseBody(DictionaryLexer& lexer, Dictionary& dict, bool inBraces,
                                 int openLine, bool discardHeader)
{
    const std::string& file = lexer.file();
    Token token;
    while (true)
    {
        if (!lexer.next(token))
        {
            if (inBraces)
                fail(file, openLine,
                     "unterminated dictionary '" + dict.name() + "': the '{' has no matching '}'");
            return;
        }
        if (token.kind == Token::Kind::punctuation)
        {
            if (token.text == "}")
            {
                if (inBraces) return;
                fail(file, token.line, "unexpected '}' without a matching '{'");
            }
            if (token.text == ";") continue; // a stray ';' is harmless
            fail(file, token.line, "expected a keyword, found " + quoteForMessage(token));
        }
        if (token.kind == Token::Kind::word && token.text[0] == '#')
        {
            parseDirective(lexer, token, dict);
            continue;
        }
        if (token.kind == Token::Kind::word && token.text[0] == '$' && token.text.size() > 1)
        {
            // $dict at a keyword's place: merge that dictionary's entries here. OpenFOAM
            // skips an undefined one silently; we say so.
            const Entry* var = resolveVariable(file, token, false);
            if (!var)
            {
                warning(file + ":" + std::to_string(token.line) + ": undefined variable '" +
                        token.text + "' in dictionary '" + dict.name() + "' is ignored");
                Token semicolon;
                if (lexer.peek(semicolon) && semicolon.isPunctuation(';')) lexer.next(semicolon);
                continue;
            }
            if (!var->isDict())
                fail(file, token.line,
                     "'" + token.text +
                         "' at the place of a keyword must name a dictionary, "
                         "but it is the value '" +
                         var->valueText() + "'");
            chargeBudget(countItems(var->dict()), file, token.line);
            const std::vector<Entry> copies = var->dict().entries();
            for (const Entry& e : copies) dict.add(Entry(e));
            Token semicolon;
            if (lexer.peek(semicolon) && semicolon.isPunctuation(';')) lexer.next(semicolon);
            continue;
        }
        if (token.kind != Token::Kind::word && token.kind != Token::Kind::string)
            fail(file, token.line, "expected a keyword, found " + quoteForMessage(token));

        const std::string keyword = token.text;
        const bool pattern = token.kind == Token::Kind::string;
        const int keyLine = token.line;
        Token value;
        if (!lexer.peek(value))
            fail(file, keyLine, "missing value and ';' after keyword '" + keyword + "'");
        if (value.isPunctuation('{'))
        {
            lexer.next(value);
            if (static_cast<int>(scope_.size()) >= maxNesting)
                fail(file, value.line,
                     "dictionaries nested more than " + std::to_string(maxNesting) + " deep");
            auto sub = std::make_unique<Dictionary>();
            sub->setName(dict.name() + "::" + keyword, file, value.line);
            scope_.push_back(sub.get());
            parseBody(lexer, *sub, true, value.line, false);
            scope_.pop_back();
            if (discardHeader && keyword == "FoamFile") continue;
            Entry entry(keyword, std::move(sub), file, keyLine);
            if (pattern) entry.setPattern();
            dict.add(std::move(entry));
            continue;
        }
        std::vector<Token> tokens;
        const Entry* dictVariable = nullptr;
        readPrimitive(lexer, keyword, keyLine, tokens, dictVariable);
        if (discardHeader && keyword == "FoamFile") continue;
        if (dictVariable)
        {
            // keyword $otherDict; makes a copy of that dictionary.
            chargeBudget(countItems(dictVariable->dict()), file, keyLine);
            auto sub = std::make_unique<Dictionary>(dictVariable->dict());
            sub->setName(dict.name() + "::" + keyword, file, keyLine);
            Entry entry(keyword, std::move(sub), file, keyLine);
            if (pattern) entry.setPattern();
            dict.add(std::move(entry));
            continue;
        }
        Entry entry(keyword, std::move(tokens), file, keyLine);
        if (pattern) entry.setPattern();
        dict.add(std::move(entry));
    }
}

void DictionaryParser::readPrimitive(DictionaryLexer& lexer, const std::string& keyword,
                                     int keyLine, std::vector<Token>& tokens,
                                     const Entry*& dictVariable)
{
    const std::string& file = lexer.file();
    std::vector<char> open; // brackets still open, to report mismatches
    std::vector<int> openLines;
    Token token;
    while (true)
    {
        if (!lexer.next(token))
        {
            if (!open.empty())
                fail(file, openLines.back(),
                     std::string("unterminated list: '") + open.back() + "' in entry '" + keyword +
                         "' (line " + std::to_string(keyLine) + ") is never closed");
            fail(file, keyLine,
                 "missing ';' at the end of entry '" + keyword + "' (end of input reached)");
        }
        if (token.kind == Token::Kind::punctuation)
        {
            const char c = token.text[0];
            if (c == ';' && open.empty()) return;
            if (c == '(' || c == '{' || c == '[')
            {
                open.push_back(c);
                openLines.push_back(token.line);
            }
            else if (c == ')' || c == '}' || c == ']')
            {
                if (open.empty())
                {
                    if (c == '}')
                        fail(file, token.line,
                             "missing ';' at the end of entry '" + keyword + "' (line " +
                                 std::to_string(keyLine) + ") before '}'");
                    fail(file, token.line,
                         std::string("unexpected '") + c + "' in entry '" + keyword +
                             "' without a matching opening bracket");
                }
                const char expected = open.back() == '(' ? ')' : open.back() == '{' ? '}' : ']';
                if (c != expected)
                    fail(file, token.line,
                         std::string("mismatched '") + c + "' in entry '" + keyword +
                             "': expected '" + expected + "' to close the '" + open.back() +
                             "' of line " + std::to_string(openLines.back()));
                open.pop_back();
                openLines.pop_back();
            }
        }
        else if (token.kind == Token::Kind::word && token.text[0] == '$' && token.text.size() > 1)
        {
            const Entry* var = resolveVariable(file, token);
            if (var->isDict())
            {
                Token semicolon;
                if (tokens.empty() && open.empty() && lexer.peek(semicolon) &&
                    semicolon.isPunctuation(';'))
                {
                    lexer.next(semicolon); // key $dict; is a copy of that dictionary
                    dictVariable = var;
                    return;
                }
                // Among other tokens outside brackets its entries' ';' would end the entry
                // when the value is read again, so only a whole value or a bracketed one.
                if (open.empty())
                    fail(file, token.line,
                         "variable '" + token.text + "' in entry '" + shownKeyword(keyword) +
                             "' names a dictionary: it must be the whole value ('key " +
                             token.text + ";') or stand inside ( ) or { }");
                // Inside a value (a dictionary in a list), the dictionary's entries as tokens.
                const std::vector<Token> contents = dictionaryTokens(var->dict(), token.line);
                chargeBudget(contents.size(), file, token.line);
                tokens.insert(tokens.end(), contents.begin(), contents.end());
                continue;
            }
            chargeBudget(var->tokens().size(), file, token.line);
            for (const Token& t : var->tokens())
            {
                tokens.push_back(t);
                tokens.back().line = token.line;
            }
            continue;
        }
        else if (token.kind == Token::Kind::word &&
                 (token.text == "#eval" || token.text == "#calc" || token.text == "#codeStream"))
            fail(file, token.line, "directive '" + token.text + "' is not supported by polyMesher");
        tokens.push_back(std::move(token));
    }
}

const Entry* DictionaryParser::resolveVariable(const std::string& file, const Token& token,
                                               bool mustExist) const
{
    std::string name = token.text.substr(1);
    if (!name.empty() && name[0] == '{')
    {
        if (name.size() < 3 || name.back() != '}')
            fail(file, token.line, "malformed variable '" + token.text + "'");
        name = name.substr(1, name.size() - 2);
    }
    const auto undefined = [&]() -> const Entry*
    {
        if (!mustExist) return nullptr;
        fail(file, token.line,
             "undefined variable '" + token.text + "' (no such entry in '" + scope_.back()->name() +
                 "' or the dictionaries around it)");
    };
    if (name.empty()) return undefined();

    // Plain name: this dictionary, then the ones around it (OpenFOAM's recursive search).
    const auto searchUp = [&](std::size_t top, const std::string& key) -> const Entry*
    {
        for (std::size_t i = top + 1; i-- > 0;)
            if (const Entry* e = scope_[i]->find(key)) return e;
        return nullptr;
    };
    const std::size_t top = scope_.size() - 1;
    if (name[0] != ':' && name[0] != '/' && name[0] != '.' && name[0] != '^')
        if (const Entry* e = searchUp(top, name)) return e;

    std::vector<const Dictionary*> path(scope_.begin(), scope_.end());
    std::vector<std::string> keys;
    bool recursiveFirst = false;
    if (name.find('/') != std::string::npos)
    {
        // Slash scoping: /a/b from the top, ../a from the parent, a/b relative.
        if (name[0] == '/') path.resize(1);
        keys = split(name, '/');
        std::vector<std::string> cleaned;
        for (const std::string& k : keys)
            if (!k.empty() && k != ".") cleaned.push_back(k);
        keys = cleaned;
        recursiveFirst = name[0] != '/' && name[0] != '.';
    }
    else
    {
        // Dot scoping: :a.b from the top, ..a from the parent, a.b from where a is found.
        std::string rest = name;
        if (name[0] == ':' || name[0] == '^')
        {
            path.resize(1);
            rest = name.substr(1);
        }
        else if (name[0] == '.')
        {
            std::size_t dots = 0;
            while (dots < name.size() && name[dots] == '.') ++dots;
            if (dots - 1 > top) return undefined();
            path.resize(path.size() - (dots - 1));
            rest = name.substr(dots);
        }
        else
            recursiveFirst = true;
        keys = split(rest, '.');
    }
    if (keys.empty()) return undefined();
    const Entry* entry = nullptr;
    for (std::size_t k = 0; k < keys.size(); ++k)
    {
        const std::string& key = keys[k];
        if (key == "..")
        {
            if (entry || path.size() < 2) return undefined();
            path.pop_back();
            continue;
        }
        if (key.empty()) return undefined();
        if (entry)
        {
            if (!entry->isDict()) return undefined();
            path.push_back(&entry->dict());
            entry = nullptr;
        }
        if (recursiveFirst && k == 0)
            entry = searchUp(path.size() - 1, key);
        else
            entry = path.back()->find(key);
        if (!entry) return undefined();
    }
    if (!entry) return undefined();
    return entry;
}

void DictionaryParser::parseDirective(DictionaryLexer& lexer, const Token& directive,
                                      Dictionary& dict)
{
    const std::string& file = lexer.file();
    const std::string& name = directive.text;
    const auto argument = [&](const char* what) -> Token
    {
        Token arg;
        if (!lexer.next(arg) || (arg.kind != Token::Kind::string && arg.kind != Token::Kind::word &&
                                 arg.kind != Token::Kind::number))
            fail(file, directive.line, "expected " + std::string(what) + " after '" + name + "'");
        return arg;
    };
    if (name == "#include" || name == "#includeIfPresent" || name == "#sinclude")
    {
        const Token arg = argument("a file name");
        std::filesystem::path target(expandEnvironment(arg.text, file, arg.line));
        if (target.is_relative()) target = std::filesystem::path(file).parent_path() / target;
        std::error_code ec;
        if (name != "#include" && !std::filesystem::exists(target, ec)) return;
        parseIncludeFile(target, file, directive.line, dict);
    }
    else if (name == "#includeEtc" || name == "#sincludeEtc" || name == "#includeEtcIfPresent")
    {
        // From OpenFOAM's etc directory when WM_PROJECT_DIR names one; else skipped.
        const Token arg = argument("a file name");
        const char* project = std::getenv("WM_PROJECT_DIR");
        std::error_code ec;
        const std::filesystem::path target =
            project ? std::filesystem::path(project) / "etc" / arg.text : std::filesystem::path();
        if (project && std::filesystem::is_regular_file(target, ec))
            parseIncludeFile(target, file, directive.line, dict);
        else if (name == "#includeEtc")
            warning(file + ":" + std::to_string(directive.line) + ": #includeEtc \"" + arg.text +
                    "\" not found (no $WM_PROJECT_DIR/etc/" + arg.text + "); skipped");
    }
    else if (name == "#includeFunc" || name == "#includeFunctionObject")
    {
        warning(file + ":" + std::to_string(directive.line) + ": " + name +
                " is not supported; the rest of the line is skipped");
        Token t;
        while (lexer.peek(t) && t.line == directive.line) lexer.next(t);
    }
    else if (name == "#inputMode")
        argument("a mode");
    else if (name == "#remove")
    {
        Token arg;
        if (!lexer.next(arg))
            fail(file, directive.line, "expected a keyword or a list after '#remove'");
        std::vector<std::string> keys;
        if (arg.isPunctuation('('))
        {
            while (true)
            {
                if (!lexer.next(arg)) fail(file, directive.line, "unterminated '#remove (' list");
                if (arg.isPunctuation(')')) break;
                keys.push_back(arg.text);
            }
        }
        else
            keys.push_back(arg.text);
        for (const std::string& key : keys) dict.remove(key);
    }
    else if (name == "#default" || name == "#overwrite" || name == "#merge" || name == "#warn" ||
             name == "#error")
    {
        // Entry-mode prefixes of the next entry: read it with the default merge rule.
    }
    else if (name == "#calc" || name == "#codeStream" || name == "#eval" || name == "#if" ||
             name == "#ifeq" || name == "#else" || name == "#endif" || name == "#ifEq")
        fail(file, directive.line, "directive '" + name + "' is not supported by polyMesher");
    else
        fail(file, directive.line, "unknown directive '" + name + "'");
}

void DictionaryParser::parseIncludeFile(const std::filesystem::path& target,
                                        const std::string& fromFile, int fromLine, Dictionary& dict)
{
    if (!options_.allowIncludes)
        fail(fromFile, fromLine, "#include is not allowed in this dictionary");
    std::error_code ec;
    const std::string canonical = std::filesystem::weakly_canonical(target, ec).string();
    if (!options_.includeRoot.empty())
    {
        const std::string root =
            std::filesystem::weakly_canonical(options_.includeRoot, ec).string() + "/";
        if (canonical.compare(0, root.size(), root) != 0)
            fail(fromFile, fromLine,
                 "#include '" + target.string() + "' is outside the allowed directory '" +
                     options_.includeRoot.string() + "'");
    }
    if (static_cast<int>(includeStack_.size()) >= options_.maxIncludeDepth)
    {
        std::string chain;
        for (const std::string& f : includeStack_) chain += "\n    " + f;
        fail(fromFile, fromLine,
             "#include nested more than " + std::to_string(options_.maxIncludeDepth) +
                 " deep (a file including itself?); include chain:" + chain);
    }
    const std::string text = readWholeFile(target, fromFile, fromLine);
    includeStack_.push_back(canonical);
    DictionaryLexer lexer(withoutByteOrderMark(text), target.string());
    parseBody(lexer, dict, false, 0, true);
    includeStack_.pop_back();
}
} // namespace pm
