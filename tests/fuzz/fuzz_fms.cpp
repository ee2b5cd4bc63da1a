// libFuzzer target: the cfMesh FMS reader (and, for what parses, diagnostics and
// feature edges, which must accept any structurally valid surface).
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/Error.hpp"
#include "surface/FeatureEdges.hpp"
#include "surface/SurfaceDiagnostics.hpp"
#include "surface/SurfaceIO.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    pm::TriSurface s;
    try
    {
        s = pm::parseFms(text, "fuzz.fms");
        pm::validateSurface(s, "fuzz.fms");
    }
    catch (const pm::FatalError&)
    {
        return 0;
    }
    const pm::TriSurface back = pm::parseFms(pm::formatFms(s), "roundtrip.fms");
    if (back.nTriangles() != s.nTriangles() || back.featureEdges != s.featureEdges ||
        back.faceSubsets.size() != s.faceSubsets.size())
        std::abort();
    if (s.nTriangles() < 2000)
    {
        pm::SurfaceDiagnosticsOptions o;
        const pm::SurfaceDiagnostics d = pm::diagnoseSurface(s, o);
        const pm::FeatureEdges f = pm::findFeatureEdges(s);
        if (d.nTriangles != s.nTriangles() || f.nEdges() > d.nEdges) std::abort();
    }
    return 0;
}
