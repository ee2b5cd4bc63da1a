// A fixed pseudo-random number in [-1, 1) for item i, component c (splitmix64 of both), the
// same on every platform and thread count: the tests shake meshes with it.
#pragma once

#include <cstdint>

namespace pm::test
{
inline double noise(std::uint64_t i, int c)
{
    std::uint64_t x =
        i * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(c) * 0xBF58476D1CE4E5B9ull;
    x ^= x >> 31;
    x *= 0x94D049BB133111EBull;
    x ^= x >> 29;
    return static_cast<double>(x >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}
} // namespace pm::test
