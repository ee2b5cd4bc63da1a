#include "quality/MeshQualityLimits.hpp"

#include <string>

#include "core/Dictionary.hpp"
#include "core/Error.hpp"

namespace pm
{
namespace
{
double boundedValue(const Dictionary& d, const char* keyword, double deflt, double lo, double hi)
{
    const Entry* e = d.find(keyword);
    if (!e) return deflt;
    const double v = e->toScalar();
    if (!(v > lo && v < hi))
    {
        fatal(e->file() + ":" + std::to_string(e->line()) + ": meshQualitySettings " + keyword +
              " " + e->valueText() + " must be in (" + std::to_string(lo) + ", " +
              std::to_string(hi) + ")");
    }
    return v;
}
} // namespace

MeshQualityLimits readMeshQualityLimits(const Dictionary& meshDict)
{
    MeshQualityLimits limits;
    const Dictionary* d = meshDict.findDict("meshQualitySettings");
    if (!d) return limits;
    d->warnUnknownKeys({"maxNonOrthogonality", "maxSkewness"});
    limits.maxNonOrthogonality =
        boundedValue(*d, "maxNonOrthogonality", limits.maxNonOrthogonality, 0.0, 90.0);
    limits.maxSkewness = boundedValue(*d, "maxSkewness", limits.maxSkewness, 0.0, 4.0);
    return limits;
}
} // namespace pm
