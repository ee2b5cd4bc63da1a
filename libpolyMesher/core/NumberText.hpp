// NumberText: appends numbers to text output in the shortest form that reads back to the
// same value (std::to_chars), without streams or locales: the surface and feature-edge
// writers format millions of numbers this way.
#pragma once

#include <charconv>
#include <string>

namespace pm
{
inline void appendNumber(std::string& out, double v)
{
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    out.append(buf, r.ptr);
}

inline void appendLabel(std::string& out, long long v)
{
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    out.append(buf, r.ptr);
}
} // namespace pm
