// SeamWelding: closes the hairline cracks of a CAD export whose faces were tessellated
// apart (no shared vertices along their borders, or vertices a rounding apart): points on
// open edges (edges of one triangle) that lie within a small gap of each other are joined,
// so the seam becomes an ordinary edge and the feature edges and regions run across it.
// Points inside the surface are never moved, so a closed surface is left as it is.
#pragma once

#include "surface/TriSurface.hpp"

namespace pm
{
struct SeamWeldOptions
{
    // Two open-edge points join when they are closer than this fraction of the shortest
    // open edge at either of them (so no edge is collapsed and a seam is not zipped up
    // crosswise) ...
    double edgeFraction = 0.1;
    // ... and closer than this distance (a fraction of the finest cell the mesh is to have:
    // a gap the mesh cannot see; 0 welds nothing).
    double maxGap = 0.0;
};

struct SeamWeldResult
{
    label nWelded = 0;      // points joined to another (removed)
    double widestGap = 0.0; // the largest distance closed
    label nOpenEdgesBefore = 0, nOpenEdgesAfter = 0;
};

// Each open-edge point, in point order, joins the lowest-numbered kept open-edge point
// within the gap that shares no triangle with it (the triangles stay triangles); the kept
// point stays where it is. Triangles, feature edges and point subsets are renumbered.
// Deterministic (no hashing order, no threads).
SeamWeldResult weldOpenSeams(TriSurface& surface, const SeamWeldOptions& options);
} // namespace pm
