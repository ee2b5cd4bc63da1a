#include "workflow/MeshVerdict.hpp"

#include "quality/MeshQuality.hpp"

namespace pm
{
MeshVerdict meshVerdict(const PolyMesh& mesh)
{
    const CheckMeshResults r = checkMeshQuality(mesh);
    MeshVerdict v;
    v.failedChecks = r.failedChecks;
    v.maxNonOrthogonality = r.maxNonOrth;
    v.avgNonOrthogonality = r.avgNonOrth;
    v.maxSkewness = r.maxSkewness;
    return v;
}
} // namespace pm
