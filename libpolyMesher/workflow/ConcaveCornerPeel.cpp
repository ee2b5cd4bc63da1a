#include "workflow/ConcaveCornerPeel.hpp"

#include <cmath>
#include <cstdlib>
#include <vector>

namespace pm
{
BeyondSurface concaveCornerTest(const TriSurface& surface, const SurfaceSearch& search,
                                const ConcaveCornerPeelOptions& options)
{
    const double cornerCos = std::cos(options.cornerAngle * pi / 180.0);
    return
        [&surface, &search, options, cornerCos](const Point& p, const Vector& outward, double size)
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
        // Where the nearest triangle is edge-on to the outward direction (axis-aligned faces
        // and template), the near triangle most facing it tells the way, so that an
        // inside-out export is judged as the same surface the right way out.
        std::vector<label> near;
        const double radius = std::sqrt(h.distanceSqr) + options.reach * size;
        double facing = unitNormal(h.triangle).dot(outward);
        if (std::abs(facing) < 1e-9)
        {
            search.trianglesWithinRadius(p, radius, near);
            for (label ti : near)
            {
                const double d = unitNormal(ti).dot(outward);
                if (std::abs(d) > std::abs(facing)) facing = d;
            }
        }
        const double sign = facing < 0.0 ? -1.0 : 1.0;
        const Vector n = sign * unitNormal(h.triangle);
        const double bar = options.margin * size;
        if ((p - h.point).dot(n) <= bar) return false;
        if (near.empty()) search.trianglesWithinRadius(p, radius, near);
        for (label ti : near)
        {
            const Vector m = sign * unitNormal(ti);
            if (m.dot(n) >= cornerCos) continue;
            if ((p - surface.points[surface.triangles[ti][0]]).dot(m) > bar) return true;
        }
        return false;
    };
}
} // namespace pm
