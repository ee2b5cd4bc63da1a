// Basic scalar and index types shared by every module. Indices are 32-bit, as in
// OpenFOAM's default (Debian) build, which keeps flat arrays small.
#pragma once

#include <cstdint>
#include <limits>

namespace pm
{
using label = std::int32_t;
using scalar = double;

inline constexpr label noLabel = -1;
inline constexpr scalar VSMALL = 1e-300;
inline constexpr scalar ROOTVSMALL = 1e-150;
inline constexpr scalar SMALL = 1e-15;
inline constexpr scalar GREAT = 1e15;
inline constexpr scalar pi = 3.14159265358979323846;
} // namespace pm
