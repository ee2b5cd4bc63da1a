// Kept apart from NearestSurface.cpp so that code using only the brute-force scan
// does not pull in SurfaceSearch.
#include "fitting/NearestSurface.hpp"

namespace pm
{
NearestHit SearchNearest::nearest(const Point& p) const
{
    return search_.nearest(p);
}
} // namespace pm
