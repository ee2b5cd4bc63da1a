#include "core/Error.hpp"

namespace pm
{
namespace
{
std::string composeWhat(const std::string& message, const std::string& file, int line)
{
    if (file.empty()) return message;
    // Appended piecewise: GCC 12 warns (-Wrestrict, falsely) about chained operator+.
    std::string what = file;
    if (line > 0)
    {
        what += ':';
        what += std::to_string(line);
    }
    what += ": ";
    what += message;
    return what;
}
} // namespace

FatalError::FatalError(const std::string& message, std::string file, int line)
    : std::runtime_error(composeWhat(message, file, line)), message_(message),
      file_(std::move(file)), line_(line)
{
}

void fatal(const std::string& message)
{
    throw FatalError(message);
}

void fatalIn(const std::string& file, int line, const std::string& message)
{
    throw FatalError(message, file, line);
}
} // namespace pm
