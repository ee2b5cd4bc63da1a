// OctreeLeaves: what the octree hands to the tetrahedral template. The kept leaves of
// a 2:1 balanced octree (leaves sharing a vertex differ by at most one level) as flat
// integer coordinates: a leaf at level L with coordinates (i, j, k) is the cube
// origin + rootSize / 2^L * ([i, i+1] x [j, j+1] x [k, k+1]). Leaves are in Morton
// order and do not overlap.
#pragma once

#include <cstdint>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"

namespace pm
{
struct LeafCoord
{
    std::uint8_t level = 0;
    std::uint32_t i = 0, j = 0, k = 0;
};

enum class LeafStatus : std::uint8_t
{
    inside = 0, // fully in the meshed region, does not touch the surface
    boundary = 1, // intersected by the surface (the kept layer around the inside)
};

struct OctreeLeaves
{
    Point origin = Point::Zero();
    double rootSize = 1.0;
    std::uint8_t maxLevel = 0; // deepest level present
    std::vector<LeafCoord> leaves;
    std::vector<LeafStatus> status; // one per leaf

    double leafSize(std::uint8_t level) const { return rootSize / double(1u << level); }
    BoundBox leafBox(const LeafCoord& c) const
    {
        const double h = leafSize(c.level);
        const Point lo = origin + h * Point(c.i, c.j, c.k);
        return {lo, lo + Point::Constant(h)};
    }
    label size() const { return static_cast<label>(leaves.size()); }
};
} // namespace pm
