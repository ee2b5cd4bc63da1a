// libFuzzer target: the OBJ reader; parsed surfaces must round-trip.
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
        s = pm::parseObj(text, "fuzz.obj");
        pm::validateSurface(s, "fuzz.obj");
    }
    catch (const pm::FatalError&)
    {
        return 0;
    }
    const pm::TriSurface back = pm::parseObj(pm::formatObj(s), "roundtrip.obj");
    if (back.nTriangles() != s.nTriangles() || back.nPoints() != s.nPoints()) std::abort();
    return 0;
}
