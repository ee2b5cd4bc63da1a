// The shared library's own symbol: its version (core/Version.hpp is the one place it
// is written; CMake reads it from there too).
#include "core/Version.hpp"

namespace pm
{
const char* polyMesherVersion() { return polyMesherVersionString; }
} // namespace pm
