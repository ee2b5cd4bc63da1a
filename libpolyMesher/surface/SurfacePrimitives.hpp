// SurfacePrimitives: closed triangulated shapes made from their parameters (box,
// sphere, cylinder, torus, a bent pipe with inlet and outlet patches) and the
// operations that make a clean surface dirty on purpose (holes, flipped triangles,
// overlapping copies). Tutorials and tests make their geometry with these, so the
// repository needs no third-party surface files.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "surface/TriSurface.hpp"

namespace pm
{
// Axis-aligned box, each side split into nDiv x nDiv quads (two triangles each),
// normals pointing out. With onePatchPerSide the patches are xMin xMax yMin yMax zMin
// zMax (prefixed by patchName), otherwise one patch patchName.
TriSurface makeBox(const Point& lo, const Point& hi, int nDiv, const std::string& patchName,
                   bool onePatchPerSide = false);

// Icosphere: an icosahedron subdivided `levels` times, points pushed onto the sphere.
TriSurface makeSphere(const Point& centre, double radius, int levels, const std::string& patchName);

// Closed cylinder from p0 to p1 with caps as patches <name>Cap0 / <name>Cap1.
TriSurface makeCylinder(const Point& p0, const Point& p1, double radius, int nCircumferential,
                        const std::string& patchName);

// Torus around the z axis through centre.
TriSurface makeTorus(const Point& centre, double majorRadius, double minorRadius, int nMajor,
                     int nMinor, const std::string& patchName);

// A pipe of the given radius: a straight inlet leg along +x, a bend of bendAngle
// degrees with centreline radius bendRadius in the x-y plane, and a straight outlet
// leg. Patches: inlet (cap), outlet (cap), wall.
TriSurface makeBentPipe(double radius, double legLength, double bendRadius, double bendAngleDeg,
                        int nCircumferential);

// A prism over a simple polygon (x-y vertices, either winding) from z0 to z1: an L or
// T outline gives a machined part with both convex and concave edges. Patches
// <name>Bottom, <name>Top and <name>Sides.
TriSurface makeExtrudedPolygon(const std::vector<std::array<double, 2>>& outline, double z0,
                               double z1, const std::string& patchName);

// Appends b to a (points, triangles, patches by name: equal names are merged).
void appendSurface(TriSurface& a, const TriSurface& b);
// Reverses the orientation of every triangle (e.g. a body inside a far-field box).
void flipAll(TriSurface& s);

// Dirty operations, deterministic for a given seed.
// Removes the triangles whose centroid lies within holeRadius of nHoles points chosen
// on the surface.
void punchHoles(TriSurface& s, int nHoles, double holeRadius, unsigned seed);
// Reverses the orientation of about `fraction` of the triangles.
void flipRandomTriangles(TriSurface& s, double fraction, unsigned seed);
} // namespace pm
