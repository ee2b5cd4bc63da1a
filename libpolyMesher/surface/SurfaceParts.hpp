// SurfaceParts: the connected parts of a surface (triangles joined across edges) and which
// closed ones contain a point, so that an assembly of overlapping solids is meshed as
// their union: a part's triangles inside another part are buried, not boundary. A CAD
// assembly (a bolt through a plate, an appendage stuck through a wall) crosses itself along
// curves that no triangle edge marks; inside the crossing the triangles are inside the
// solid (or the fluid) on both sides, and the nearest-triangle tests would take them for
// boundary (the concave-corner peel made cavities along them, the feature capture pulled
// points onto their edges).
// Which parts enclose fluid is told by nesting: a part inside no other encloses fluid (the
// far-field box, a duct, each part of an assembly meshed inside); one inside a fluid part is
// solid (a body in the box, a hub mostly inside its housing in that box); one inside solid
// parts only encloses fluid. Open parts (a baffle, a sheet) enclose nothing and are never
// tested.
#pragma once

#include <vector>

#include "surface/SurfaceEdges.hpp"
#include "surface/SurfaceSearch.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
class SurfaceParts
{
public:
    // search must be of surface; both must outlive this.
    SurfaceParts(const TriSurface& surface, const SurfaceSearch& search);
    // The same from the surface's edge table (the feature edges sort the same sides).
    SurfaceParts(const TriSurface& surface, const SurfaceSearch& search, const SurfaceEdges& edges);

    label nParts() const { return nParts_; }
    label partOf(label triangle) const { return trianglePart_[triangle]; }
    // Closed enough to have an inside (at most 2 % of its edges open).
    bool closed(label part) const { return closed_[part] != 0; }
    // The closed part encloses fluid (inside no closed part that encloses fluid).
    bool enclosesFluid(label part) const { return fluid_[part] != 0; }
    // Some closed part other than `part` overlaps another closed part's inside: only then
    // can a point be inside another part, and the tests below do any work.
    bool anyOverlap() const { return anyOverlap_; }

    // The closed parts containing p (ray parity per part, two of three rays), ascending.
    void partsContaining(const Point& p, std::vector<label>& out) const;

    // Is p, beyond the surface of part `near`, inside the fluid all the same? It is when it
    // lies inside another part that encloses fluid and in none that is solid (the union of
    // the fluid parts less the solid ones).
    bool inFluidOfOthers(const Point& p, label near) const;

    // Is the point x of part `own`'s surface buried: inside another part of the same kind
    // (two overlapping fluid parts, two overlapping bodies) or inside a solid one? Within
    // minDepth of that part's surface (parts touching face to face, a copy shifted by a
    // fraction of the cell size) is not inside it; minDepth 0: on its surface within rounding.
    bool buried(const Point& x, label own, double minDepth = 0.0) const;
    // Per triangle, 1 where its centroid is buried (all 0 without overlaps). Parallel.
    std::vector<char> buriedTriangles() const;

private:
    const SurfaceSearch& search_;
    const TriSurface& surface_;
    std::vector<label> trianglePart_;
    std::vector<char> closed_, fluid_;
    label nParts_ = 0;
    bool anyOverlap_ = false;
    double reach_ = 0.0;
    double touchTolerance_ = 0.0; // a point this close to a part's triangle is on its surface
};
} // namespace pm
