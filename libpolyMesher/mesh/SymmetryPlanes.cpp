#include "mesh/SymmetryPlanes.hpp"

#include "core/Log.hpp"

#include <cmath>
#include <string>

namespace pm
{
namespace
{
// Unit normal of a face from the fan of triangles around its vertex average (OpenFOAM's
// decomposition).
Vector unitNormal(const PolyMesh& m, label f)
{
    auto fv = m.face(f);
    Point c = Point::Zero();
    for (label v : fv) c += m.points[v];
    c /= static_cast<double>(fv.size());
    Vector a = Vector::Zero();
    for (std::size_t j = 0; j < fv.size(); ++j)
    {
        a += (m.points[fv[j]] - c).cross(m.points[fv[(j + 1) % fv.size()]] - c);
    }
    const double mag = a.norm();
    return mag > 0 ? Vector(a / mag) : Vector(Vector::Zero());
}
} // namespace

std::vector<NonPlanarPatch> demoteNonPlanarSymmetryPlanes(PolyMesh& mesh)
{
    // OpenFOAM (symmetryPlanePolyPatch): the average of the face unit normals must be
    // within magSqr < SMALL (1e-15) of every face's normal.
    constexpr double small = 1e-15;
    std::vector<NonPlanarPatch> changed;
    for (Patch& p : mesh.patches)
    {
        if (p.type != "symmetryPlane" || p.size == 0) continue;
        Vector avg = Vector::Zero();
        for (label f = p.start; f < p.start + p.size; ++f) avg += unitNormal(mesh, f);
        avg /= static_cast<double>(p.size);
        NonPlanarPatch worst{p.name, -1, 0.0};
        for (label f = p.start; f < p.start + p.size; ++f)
        {
            const double d2 = (avg - unitNormal(mesh, f)).squaredNorm();
            if (d2 > small && std::sqrt(d2) > worst.deviation)
            {
                worst.deviation = std::sqrt(d2);
                worst.worstFace = f;
            }
        }
        if (worst.worstFace >= 0)
        {
            p.type = "symmetry";
            for (std::string& g : p.inGroups)
            {
                if (g == "symmetryPlane") g = "symmetry";
            }
            changed.push_back(worst);
        }
    }
    return changed;
}

void demoteNonPlanarSymmetryPlanesWithWarning(PolyMesh& mesh)
{
    for (const NonPlanarPatch& np : demoteNonPlanarSymmetryPlanes(mesh))
    {
        warning("patch " + np.name + ": symmetryPlane is not planar (face " +
                std::to_string(np.worstFace) + "'s normal differs from the average by " +
                std::to_string(np.deviation) +
                "), which OpenFOAM refuses: written as type symmetry");
    }
}
} // namespace pm
