// The polyMesher version as a core constant, so that core (banner, written files)
// needs no symbol from the shared library. The one place the version is written:
// CMakeLists.txt and libpolyMesher/version.cpp read it from here.
#pragma once

namespace pm
{
inline constexpr const char* polyMesherVersionString = "0.1.0";
} // namespace pm
