// libFuzzer target: the binary STL reader (and the ascii/binary detection of parseStl).
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/Error.hpp"
#include "surface/SurfaceIO.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try
    {
        pm::TriSurface s = pm::parseStlBinary(bytes, "fuzz.stl", "fuzz");
        pm::validateSurface(s, "fuzz.stl");
        pm::mergeCoincidentPoints(s, 1e-9);
        const pm::TriSurface back =
            pm::parseStlBinary(pm::formatStlBinary(s), "roundtrip.stl", "fuzz");
        if (back.nTriangles() != s.nTriangles()) std::abort();
    }
    catch (const pm::FatalError&)
    {
    }
    try
    {
        pm::TriSurface s = pm::parseStl(bytes, "fuzz.stl", "fuzz");
        pm::validateSurface(s, "fuzz.stl");
    }
    catch (const pm::FatalError&)
    {
    }
    return 0;
}
