// Points inside a closed (or nearly closed) surface, by ray parity voted over three
// directions, so that a few holes or flipped triangles do not fool it. Used to find a
// locationInMesh for other meshers (snappyHexMesh in bench/) and for sanity checks.
#pragma once

#include <optional>

#include "surface/SurfaceSearch.hpp"

namespace pm
{
// True when at least two of three axis-skewed rays from p cross the surface an odd
// number of times.
bool isInsideByParity(const SurfaceSearch& search, const Point& p);

// The inside point farthest from the surface among an n^3 lattice of candidates in the
// surface's bounding box (deterministic); nullopt if no candidate is inside.
std::optional<Point> deepInsidePoint(const SurfaceSearch& search, int n = 16);
} // namespace pm
