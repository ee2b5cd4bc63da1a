#include "workflow/ConcaveCornerPeel.hpp"

#include "surface/SurfaceParts.hpp"

#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

namespace pm
{
BeyondSurface concaveCornerTest(const TriSurface& surface, const SurfaceSearch& search,
                                const ConcaveCornerPeelOptions& options)
{
    const double cornerCos = std::cos(options.cornerAngle * pi / 180.0);
    // The surface's overall orientation, by its signed volume: normals out of what it
    // encloses (+1) or into it (-1, an inside-out export). It decides where the nearest
    // triangle is edge-on to the template's outward direction.
    double volume = 0.0;
    for (const auto& tr : surface.triangles)
        volume += surface.points[tr[0]].dot(surface.points[tr[1]].cross(surface.points[tr[2]]));
    const double overall = volume < 0.0 ? -1.0 : 1.0;
    // Overlapping parts: beyond one part's triangle may still be inside another part.
    const auto parts = std::make_shared<const SurfaceParts>(surface, search);
    return [&surface, &search, options, cornerCos, overall,
            parts](const Point& p, const Vector& outward, double size)
    {
        const NearestHit h = search.nearest(p, 4.0 * size * size);
        if (!h.hit()) return false;
        auto unitNormal = [&](label ti)
        {
            const Vector n = surface.areaNormal(ti);
            const double len = n.norm();
            return len > VSMALL ? Vector(n / len) : Vector(Vector::Zero());
        };
        // The nearest triangle is oriented by the template's outward direction, and the
        // triangles around it like it: the surface is taken as consistent locally (a
        // flipped triangle changes only this one decision, never the mesh's validity).
        // Edge-on (axis-aligned faces and template) the overall orientation decides, so an
        // inside-out export is judged as the same surface the right way out.
        const double facing = unitNormal(h.triangle).dot(outward);
        const double sign = std::abs(facing) < 1e-9 ? overall : (facing < 0.0 ? -1.0 : 1.0);
        const Vector n = sign * unitNormal(h.triangle);
        const double bar = options.margin * size;
        if ((p - h.point).dot(n) <= bar) return false;
        const bool corner = search.anyWithinRadius(
            p, std::sqrt(h.distanceSqr) + options.reach * size,
            [&](label ti)
            {
                const Vector m = sign * unitNormal(ti);
                return m.dot(n) < cornerCos &&
                       (p - surface.points[surface.triangles[ti][0]]).dot(m) > bar;
            });
        return corner && !parts->inFluidOfOthers(p, parts->partOf(h.triangle));
    };
}
} // namespace pm
