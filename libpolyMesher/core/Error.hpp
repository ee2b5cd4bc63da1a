// FatalError: the one exception type for bad input and impossible settings. It carries
// the file and line (or entity) it is about, so the message can name them; utilities
// catch it in runUtility(), print it OpenFOAM-style and exit non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace pm
{
class FatalError : public std::runtime_error
{
public:
    // file and line are where in the user's input the problem is; line 0 = not known.
    explicit FatalError(const std::string& message, std::string file = {}, int line = 0);

    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& message() const { return message_; }

private:
    std::string message_;
    std::string file_;
    int line_;
};

// Throw a FatalError; these read well at the call site.
[[noreturn]] void fatal(const std::string& message);
[[noreturn]] void fatalIn(const std::string& file, int line, const std::string& message);
} // namespace pm
