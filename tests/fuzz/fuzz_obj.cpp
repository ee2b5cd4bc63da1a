// libFuzzer target: the OBJ reader; parsed surfaces must round-trip: what formatObj writes
// parses to the same points and triangles (grouped by patch), and writes the same again.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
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
    const std::string written = pm::formatObj(s);
    pm::TriSurface back;
    try
    {
        back = pm::parseObj(written, "roundtrip.obj");
    }
    catch (const pm::FatalError& e)
    {
        std::fprintf(stderr, "written OBJ does not parse: %s\n---\n%s---\n", e.what(),
                     written.c_str());
        std::abort();
    }
    const std::string again = pm::formatObj(back);
    if (back.nTriangles() != s.nTriangles() || back.nPoints() != s.nPoints() ||
        back.points != s.points || again != written)
    {
        std::fprintf(stderr, "round trip changed the surface:\n---\n%s---\n%s---\n",
                     written.c_str(), again.c_str());
        std::abort();
    }
    return 0;
}
