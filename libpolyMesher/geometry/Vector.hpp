// Points and vectors: Eigen's fixed-size 3-vectors, and the axis-aligned bounding box
// every spatial structure (octree, BVH) is built on.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

#include "core/Types.hpp"

namespace pm
{
using Vector = Eigen::Vector3d;
using Point = Eigen::Vector3d;
using Tensor = Eigen::Matrix3d;

struct BoundBox
{
    Point min = Point::Constant(std::numeric_limits<double>::max());
    Point max = Point::Constant(-std::numeric_limits<double>::max());

    BoundBox() = default;
    BoundBox(const Point& lo, const Point& hi) : min(lo), max(hi) {}

    bool empty() const { return (max.array() < min.array()).any(); }
    void add(const Point& p)
    {
        min = min.cwiseMin(p);
        max = max.cwiseMax(p);
    }
    void add(const BoundBox& b)
    {
        min = min.cwiseMin(b.min);
        max = max.cwiseMax(b.max);
    }
    Vector span() const { return max - min; }
    Point centre() const { return 0.5 * (min + max); }
    double mag() const { return span().norm(); }
    bool contains(const Point& p) const
    {
        return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
    }
    bool overlaps(const BoundBox& b) const
    {
        return (b.min.array() <= max.array()).all() && (b.max.array() >= min.array()).all();
    }
    BoundBox inflated(double d) const
    {
        return {min - Vector::Constant(d), max + Vector::Constant(d)};
    }
};
} // namespace pm
