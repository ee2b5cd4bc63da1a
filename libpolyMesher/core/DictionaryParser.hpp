// DictionaryParser: the private lexer and parser behind Dictionary::parse/readFile.
// The lexer follows OpenFOAM's ISstream rules (words may hold ( ) when balanced,
// numbers are read greedily, "..." strings with escapes, #{ #} verbatim blocks); the
// parser builds entries in order, so $variables see what was defined before them.
// Every failure is a FatalError with file and line; nothing recurses on the input
// without a depth limit, so garbage cannot crash or hang it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "core/Dictionary.hpp"

namespace pm
{
class DictionaryLexer
{
public:
    DictionaryLexer(std::string_view text, std::string file);

    // The next token; false at the end of the input.
    bool next(Token& token);
    // The next token without consuming it; false at the end.
    bool peek(Token& token);

    const std::string& file() const { return file_; }
    int line() const { return line_; }

private:
    bool lex(Token& token);
    void skipSpaceAndComments();
    void lexString(Token& token);
    void lexVerbatim(Token& token);
    void lexWord(Token& token, std::size_t start);
    bool lexNumber(Token& token);

    std::string_view text_;
    std::string file_;
    std::size_t pos_ = 0;
    int line_ = 1;
    bool havePeeked_ = false;
    bool peekedValid_ = false;
    Token peeked_;
};

// Whether text would be read back as exactly one word token equal to it.
bool isPlainWord(std::string_view text);

class DictionaryParser
{
public:
    explicit DictionaryParser(const DictionaryParseOptions& options);

    void parseText(std::string_view text, const std::string& file, Dictionary& into);
    void parseFile(const std::filesystem::path& file, Dictionary& into);

private:
    // discardHeader: an included file's FoamFile header is not an entry of the includer.
    void parseBody(DictionaryLexer& lexer, Dictionary& dict, bool inBraces, int openLine,
                   bool discardHeader);
    void parseDirective(DictionaryLexer& lexer, const Token& directive, Dictionary& dict);
    void parseIncludeFile(const std::filesystem::path& file, const std::string& fromFile,
                          int fromLine, Dictionary& dict);
    void readPrimitive(DictionaryLexer& lexer, const std::string& keyword, int keyLine,
                       std::vector<Token>& tokens, const Entry*& dictVariable);
    // The entry a $variable names; fatal when undefined, or nullptr if !mustExist.
    const Entry* resolveVariable(const std::string& file, const Token& token,
                                 bool mustExist = true) const;
    void chargeBudget(std::size_t n, const std::string& file, int line);

    DictionaryParseOptions options_;
    std::vector<Dictionary*> scope_; // enclosing dictionaries, innermost last
    std::vector<std::string> includeStack_;
    std::size_t budget_; // tokens and entries that $variables may still copy
};
} // namespace pm
