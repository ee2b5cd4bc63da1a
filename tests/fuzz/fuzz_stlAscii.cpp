// libFuzzer target: the ascii STL reader. Bad input must end in FatalError, never a
// crash; what parses must survive a write/read round trip with the same triangles.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/Error.hpp"
#include "surface/SurfaceIO.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    pm::TriSurface s;
    try
    {
        s = pm::parseStlAscii(text, "fuzz.stl");
        pm::validateSurface(s, "fuzz.stl");
    }
    catch (const pm::FatalError&)
    {
        return 0;
    }
    pm::mergeCoincidentPoints(s, 1e-9);
    const pm::TriSurface back = pm::parseStlAscii(pm::formatStlAscii(s), "roundtrip.stl");
    if (back.nTriangles() != s.nTriangles() || back.nPatches() > s.nPatches()) std::abort();
    return 0;
}
