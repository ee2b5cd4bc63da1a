#include "octree/Octree.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <numeric>
#include <regex>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/DisjointSets.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "surface/SurfaceSearch.hpp"
#include "surface/TriangleGeometry.hpp"

namespace pm
{
namespace
{
constexpr std::uint32_t exactBit = 0x80000000u;
constexpr std::uint32_t primMask = 0x7fffffffu;

inline std::uint64_t spreadBits(std::uint64_t v)
{
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
}

inline std::uint64_t mortonKey(int level, std::uint64_t i, std::uint64_t j, std::uint64_t k)
{
    const int s = Octree::maxDepth - level;
    return spreadBits(i << s) | (spreadBits(j << s) << 1) | (spreadBits(k << s) << 2);
}

template <class Body> void parallelFor(std::size_t n, Body&& body, std::size_t grain = 256)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t a = r.begin(); a != r.end(); ++a) body(a);
                      });
}

// Distance from (s, r) to a convex polygon in the meridian half-plane (0 inside).
double distanceToPolygon(double s, double r, const std::array<std::array<double, 2>, 4>& q)
{
    bool inside = true;
    double best = GREAT;
    for (int e = 0; e < 4; ++e)
    {
        const auto& a = q[e];
        const auto& b = q[(e + 1) % 4];
        const double ex = b[0] - a[0], ey = b[1] - a[1];
        const double px = s - a[0], py = r - a[1];
        // Counter-clockwise polygon: inside is to the left of every edge.
        if (ex * py - ey * px < 0.0) inside = false;
        const double len2 = ex * ex + ey * ey;
        const double t = len2 > 0.0 ? std::clamp((px * ex + py * ey) / len2, 0.0, 1.0) : 0.0;
        const double dx = px - t * ex, dy = py - t * ey;
        best = std::min(best, std::sqrt(dx * dx + dy * dy));
    }
    return inside ? 0.0 : best;
}

bool regexMatch(const std::string& pattern, const std::string& name)
{
    if (pattern == name) return true;
    try
    {
        return std::regex_match(name, std::regex(pattern));
    }
    catch (const std::regex_error&)
    {
        return false;
    }
}
} // namespace

int levelForCellSize(double cellSize, double maxCellSize, int globalLevel)
{
    int n = 0;
    const double target = cellSize * (1.0 + 1e-9);
    while (maxCellSize / std::ldexp(1.0, n) > target && n < 64) ++n;
    return globalLevel + n;
}

Octree::Octree(const TriSurface& surface, const OctreeSettings& settings,
               const RefinementGeometry& extra)
    : surface_(surface), settings_(settings)
{
    settings_.check();
    if (surface_.nTriangles() == 0)
        fatal("octree: the surface " + settings.surfaceFile.string() + " has no triangles");
    if (extra.surfaces.size() != settings_.surfaceRefinement.size() ||
        extra.edgeMeshes.size() != settings_.edgeRefinement.size())
    {
        fatal("octree: the refinement geometry does not match surfaceMeshRefinement / "
              "edgeMeshRefinement (load it with loadRefinementGeometry)");
    }
    setUpRoot();
    setUpPrimitives(extra);
}

void Octree::setUpRoot()
{
    // cfMesh: the largest span of the surface box plus half a maxCellSize, rounded up
    // to maxCellSize * 2^g, centred on the surface box.
    const BoundBox bb = surface_.bounds();
    const double maxSize = settings_.maxCellSize;
    const double size = bb.span().maxCoeff() + 0.5 * maxSize;
    globalLevel_ = 0;
    while (size / std::ldexp(1.0, globalLevel_) >= maxSize * (1.0 - 1e-12)) ++globalLevel_;
    if (globalLevel_ > maxRefinementLevel)
    {
        std::ostringstream os;
        os << "maxCellSize " << maxSize << " needs " << globalLevel_
           << " octree levels for a surface of size " << size << " (at most " << maxRefinementLevel
           << "); increase maxCellSize";
        fatalIn(settings_.source, 0, os.str());
    }
    rootSize_ = maxSize * std::ldexp(1.0, globalLevel_);
    // Shifted by less than 0.001 maxCellSize (by non-dyadic fractions) so that faces
    // of the surface that are aligned with the axes never coincide with leaf faces:
    // otherwise the leaves on both sides touch the surface and a thin region can
    // have no inside leaf at all.
    const Vector shift = 1e-3 * maxSize * Vector(0.70710678, 0.57735027, 0.44721360);
    origin_ = bb.centre() - Point::Constant(0.5 * rootSize_) - shift;
    boundaryLevel_ = settings_.boundaryCellSize
                         ? std::max(globalLevel_, levelForCellSize(*settings_.boundaryCellSize,
                                                                   maxSize, globalLevel_))
                         : globalLevel_;
    // Automatic refinement stops at the deepest level whose leaves are not smaller
    // than minCellSize.
    autoFloorLevel_ = globalLevel_;
    if (settings_.automatic.minCellSize > 0.0)
    {
        while (leafSize(autoFloorLevel_ + 1) >= settings_.automatic.minCellSize * (1.0 - 1e-9) &&
               autoFloorLevel_ < maxRefinementLevel)
            ++autoFloorLevel_;
    }
}

void Octree::setUpPrimitives(const RefinementGeometry& extra)
{
    const auto clampLevel = [&](int l)
    {
        if (l > maxRefinementLevel && !depthWarned_)
        {
            warning("a requested cell size needs more than " + std::to_string(maxRefinementLevel) +
                    " octree levels; limited to level " + std::to_string(maxRefinementLevel));
            depthWarned_ = true;
        }
        return std::uint8_t(std::min(l, int(maxRefinementLevel)));
    };
    const auto levelOf = [&](const SizeRequest& s)
    {
        if (s.additionalLevels >= 0) return clampLevel(globalLevel_ + s.additionalLevels);
        return clampLevel(std::max(
            globalLevel_, levelForCellSize(s.cellSize, settings_.maxCellSize, globalLevel_)));
    };

    // Rules per main-surface triangle: (level, thickness).
    const label nTri = surface_.nTriangles();
    std::vector<std::uint8_t> exact(nTri, clampLevel(boundaryLevel_));
    std::vector<std::vector<std::pair<std::uint8_t, double>>> thick(nTri);
    if (settings_.boundaryThickness > 0.0)
    {
        for (auto& t : thick)
            t.emplace_back(clampLevel(boundaryLevel_), settings_.boundaryThickness);
    }
    for (const PatchRefinement& r : settings_.localRefinement)
    {
        const std::uint8_t lvl = levelOf(r.size);
        std::vector<char> patchMatch(surface_.patches.size(), 0);
        bool any = false;
        for (std::size_t p = 0; p < surface_.patches.size(); ++p)
        {
            patchMatch[p] = regexMatch(r.pattern, surface_.patches[p].name);
            any = any || patchMatch[p];
        }
        auto apply = [&](label t)
        {
            exact[t] = std::max(exact[t], lvl);
            if (r.size.thickness > 0.0) thick[t].emplace_back(lvl, r.size.thickness);
        };
        for (label t = 0; t < nTri; ++t)
            if (patchMatch[surface_.trianglePatch[t]]) apply(t);
        for (const SurfaceSubset& s : surface_.faceSubsets)
        {
            if (!regexMatch(r.pattern, s.name)) continue;
            any = true;
            for (label t : s.items)
                if (t >= 0 && t < nTri) apply(t);
        }
        if (!any)
        {
            warning("localRefinement '" + r.pattern + "' (" + r.file + ":" +
                    std::to_string(r.line) + ") matches no patch or face subset of the surface");
        }
        else
        {
            info() << "    localRefinement " << r.pattern << ": level " << int(lvl)
                   << " (cell size " << leafSize(lvl) << ")\n";
        }
    }

    std::vector<std::uint8_t> autoLevel(nTri, 0);
    automaticRefinementLevels(autoLevel);
    for (label t = 0; t < nTri; ++t) exact[t] = std::max(exact[t], autoLevel[t]);

    // Flatten into primitives with shared rule sets.
    std::map<std::vector<std::pair<std::uint8_t, double>>, label> setIndex;
    auto ruleSetOf = [&](std::vector<std::pair<std::uint8_t, double>> rules)
    {
        if (rules.empty()) return noLabel;
        std::sort(rules.begin(), rules.end(),
                  [](const auto& a, const auto& b)
                  { return a.second != b.second ? a.second < b.second : a.first > b.first; });
        rules.erase(std::unique(rules.begin(), rules.end()), rules.end());
        auto it = setIndex.find(rules);
        if (it != setIndex.end()) return it->second;
        const label id = static_cast<label>(ruleSets_.size());
        setIndex.emplace(rules, id);
        ruleSets_.push_back(rules);
        return id;
    };
    auto addPrimitive = [&](label a, label b, label c, std::uint8_t level,
                            std::vector<std::pair<std::uint8_t, double>> rules)
    {
        double margin = 0.0;
        for (const auto& r : rules) margin = std::max(margin, r.second);
        prims_.push_back({a, b, c});
        primExact_.push_back(level);
        primRuleSet_.push_back(ruleSetOf(std::move(rules)));
        primMargin_.push_back(margin);
    };

    primPoints_ = surface_.points;
    for (label t = 0; t < nTri; ++t)
    {
        const auto& tr = surface_.triangles[t];
        addPrimitive(tr[0], tr[1], tr[2], exact[t], std::move(thick[t]));
    }
    nWallPrims_ = nTri;

    for (std::size_t s = 0; s < extra.surfaces.size(); ++s)
    {
        const TriSurface& surf = extra.surfaces[s];
        const FileRefinement& r = settings_.surfaceRefinement[s];
        const std::uint8_t lvl = levelOf(r.size);
        const label offset = static_cast<label>(primPoints_.size());
        primPoints_.insert(primPoints_.end(), surf.points.begin(), surf.points.end());
        for (const auto& tr : surf.triangles)
        {
            std::vector<std::pair<std::uint8_t, double>> rules;
            if (r.size.thickness > 0.0) rules.emplace_back(lvl, r.size.thickness);
            addPrimitive(tr[0] + offset, tr[1] + offset, tr[2] + offset, lvl, rules);
        }
        info() << "    surfaceMeshRefinement " << r.name << ": " << surf.nTriangles()
               << " triangles, level " << int(lvl) << "\n";
    }
    for (std::size_t s = 0; s < extra.edgeMeshes.size(); ++s)
    {
        const EdgeMesh& em = extra.edgeMeshes[s];
        const FileRefinement& r = settings_.edgeRefinement[s];
        const std::uint8_t lvl = levelOf(r.size);
        const label offset = static_cast<label>(primPoints_.size());
        primPoints_.insert(primPoints_.end(), em.points.begin(), em.points.end());
        for (const auto& e : em.edges)
        {
            std::vector<std::pair<std::uint8_t, double>> rules;
            if (r.size.thickness > 0.0) rules.emplace_back(lvl, r.size.thickness);
            addPrimitive(e[0] + offset, e[1] + offset, e[1] + offset, lvl, rules);
        }
        info() << "    edgeMeshRefinement " << r.name << ": " << em.edges.size() << " edges, level "
               << int(lvl) << "\n";
    }
    if (primPoints_.size() > std::size_t(primMask)) fatal("octree: too many refinement primitives");

    for (const ObjectRefinement& o : settings_.objects)
    {
        objects_.push_back({o, levelOf(o.size), o.size.thickness});
        info() << "    objectRefinement " << o.name << ": level " << int(objects_.back().level)
               << " (cell size " << leafSize(objects_.back().level) << ")\n";
    }
}

void Octree::automaticRefinementLevels(std::vector<std::uint8_t>& autoLevel) const
{
    const AutomaticRefinement& a = settings_.automatic;
    if (!a.curvature && !a.proximity) return;
    const label nTri = surface_.nTriangles();
    std::vector<double> size(nTri, GREAT);
    std::vector<Vector> normal(nTri);
    std::vector<Point> centre(nTri);
    parallelFor(nTri,
                [&](std::size_t t)
                {
                    const Vector n = surface_.areaNormal(label(t));
                    const double m = n.norm();
                    normal[t] = m > 0.0 ? Vector(n / m) : Vector::Zero();
                    centre[t] = surface_.centre(label(t));
                });

    if (a.curvature)
    {
        // Curvature across each edge: angle between the normals over the distance of
        // the centroids; edges sharper than the feature angle are features.
        std::vector<std::array<label, 3>> edges; // (min point, max point, triangle)
        edges.reserve(3 * std::size_t(nTri));
        for (label t = 0; t < nTri; ++t)
        {
            const auto& tr = surface_.triangles[t];
            for (int e = 0; e < 3; ++e)
            {
                const label p = tr[e], q = tr[(e + 1) % 3];
                if (p != q) edges.push_back({std::min(p, q), std::max(p, q), t});
            }
        }
        std::sort(edges.begin(), edges.end());
        const double cosFeature = std::cos(a.curvatureFeatureAngle * pi / 180.0);
        for (std::size_t e = 0; e + 1 < edges.size(); ++e)
        {
            if (edges[e][0] != edges[e + 1][0] || edges[e][1] != edges[e + 1][1]) continue;
            const label t0 = edges[e][2], t1 = edges[e + 1][2];
            if (normal[t0].isZero() || normal[t1].isZero()) continue;
            const double c = std::clamp(normal[t0].dot(normal[t1]), -1.0, 1.0);
            if (c < cosFeature) continue; // a feature edge, not curvature
            const double angle = std::acos(c);
            if (angle < 1e-6) continue;
            const double d = (centre[t0] - centre[t1]).norm();
            const double radius = d / angle;
            const double s = radius / a.cellsPerRadius;
            size[t0] = std::min(size[t0], s);
            size[t1] = std::min(size[t1], s);
        }
    }
    if (a.proximity)
    {
        // Thickness of the gap (or wall) in front of and behind each triangle: the
        // nearest opposite-facing surface along its normal.
        const SurfaceSearch search(surface_);
        const double range = a.cellsAcrossGap * settings_.maxCellSize;
        parallelFor(
            nTri,
            [&](std::size_t t)
            {
                if (normal[t].isZero()) return;
                double best = GREAT;
                for (int sgn = -1; sgn <= 1; sgn += 2)
                {
                    const Vector dir = double(sgn) * normal[t];
                    const Point p0 = centre[t] + 1e-9 * range * dir;
                    const SegmentHit h = search.firstIntersection(p0, centre[t] + range * dir);
                    if (h.triangle == noLabel || h.triangle == label(t)) continue;
                    if (std::abs(normal[h.triangle].dot(normal[t])) < 0.5) continue;
                    best = std::min(best, (h.point - centre[t]).norm());
                }
                if (best < GREAT) size[t] = std::min(size[t], best / a.cellsAcrossGap);
            },
            64);
    }
    label nRefined = 0;
    for (label t = 0; t < nTri; ++t)
    {
        if (size[t] >= GREAT) continue;
        const int l = std::min(levelForCellSize(size[t], settings_.maxCellSize, globalLevel_),
                               autoFloorLevel_);
        autoLevel[t] = std::uint8_t(std::min(l, int(maxRefinementLevel)));
        if (autoLevel[t] > boundaryLevel_) ++nRefined;
    }
    info() << "    automatic refinement (" << (a.curvature ? "curvature" : "")
           << (a.curvature && a.proximity ? ", " : "") << (a.proximity ? "proximity" : "")
           << "): " << nRefined << " triangles ask for more than the boundary level, floor level "
           << autoFloorLevel_ << " (cell size " << leafSize(autoFloorLevel_) << ")\n";
}

void Octree::initRootLeaf()
{
    coords_.assign(1, LeafCoord{});
    keys_.assign(1, 0);
    itemStart_.assign({0, 0});
    items_.clear();
    const double half = 0.5 * rootSize_;
    const Point c = origin_ + Point::Constant(half);
    bool wall = false;
    for (std::uint32_t p = 0; p < prims_.size(); ++p)
    {
        const auto& pr = prims_[p];
        const Point &a = primPoints_[pr[0]], &b = primPoints_[pr[1]], &cc = primPoints_[pr[2]];
        if (!tri::triangleOverlapsBox(a, b, cc, c, Vector::Constant(half + primMargin_[p])))
            continue;
        const bool ex = tri::triangleOverlapsBox(a, b, cc, c, Vector::Constant(half));
        items_.push_back(p | (ex ? exactBit : 0u));
        wall = wall || (ex && label(p) < nWallPrims_);
    }
    itemStart_[1] = static_cast<std::int64_t>(items_.size());
    state_.assign(1, std::uint8_t(dirtyBit | (wall ? wallBit : 0)));
}

BoundBox Octree::leafBox(label leaf) const
{
    const LeafCoord& c = coords_[leaf];
    const double h = leafSize(c.level);
    const Point lo = origin_ + h * Point(c.i, c.j, c.k);
    return {lo, lo + Point::Constant(h)};
}

Point Octree::leafCentre(label leaf, double& half) const
{
    const LeafCoord& c = coords_[leaf];
    const double h = leafSize(c.level);
    half = 0.5 * h;
    return origin_ + h * Point(c.i + 0.5, c.j + 0.5, c.k + 0.5);
}

std::vector<label> Octree::wallTriangles(label leaf) const
{
    std::vector<label> out;
    for (std::int64_t x = itemStart_[leaf]; x < itemStart_[leaf + 1]; ++x)
    {
        const std::uint32_t p = items_[x] & primMask;
        if ((items_[x] & exactBit) && label(p) < nWallPrims_) out.push_back(label(p));
    }
    return out;
}

label Octree::findLeaf(int level, std::int64_t i, std::int64_t j, std::int64_t k, label hint) const
{
    const std::uint64_t key =
        mortonKey(level, std::uint64_t(i), std::uint64_t(j), std::uint64_t(k));
    // The last leaf whose key is <= key. Neighbours are mostly close in Morton order,
    // so gallop from the hint before the binary search.
    const std::int64_t n = static_cast<std::int64_t>(keys_.size());
    std::int64_t lo, hi; // keys_[lo] <= key < keys_[hi] (hi may be n)
    if (hint < 0 || hint >= n)
    {
        lo = 0;
        hi = n;
    }
    else if (keys_[hint] <= key)
    {
        lo = hint;
        std::int64_t step = 1;
        hi = hint + 1;
        while (hi < n && keys_[hi] <= key)
        {
            lo = hi;
            hi += step;
            step *= 2;
        }
        hi = std::min(hi, n);
    }
    else
    {
        hi = hint;
        std::int64_t step = 1;
        lo = hint - 1;
        while (lo > 0 && keys_[lo] > key)
        {
            hi = lo;
            lo -= step;
            step *= 2;
        }
        lo = std::max<std::int64_t>(lo, 0);
    }
    const auto it = std::upper_bound(keys_.begin() + lo, keys_.begin() + hi, key);
    return static_cast<label>(it - keys_.begin()) - 1;
}

label Octree::findLeaf(const Point& p) const
{
    const double h = leafSize(maxDepth);
    const std::int64_t n = std::int64_t(1) << maxDepth;
    std::int64_t ijk[3];
    for (int d = 0; d < 3; ++d)
    {
        ijk[d] =
            std::clamp<std::int64_t>(std::int64_t(std::floor((p[d] - origin_[d]) / h)), 0, n - 1);
    }
    return findLeaf(maxDepth, ijk[0], ijk[1], ijk[2]);
}

bool Octree::primitiveOverlaps(std::uint32_t prim, const Point& centre, double half) const
{
    const auto& pr = prims_[prim];
    return tri::triangleOverlapsBox(primPoints_[pr[0]], primPoints_[pr[1]], primPoints_[pr[2]],
                                    centre, Vector::Constant(half));
}

bool Octree::objectTouches(const ObjectRule& r, const Point& centre, double half) const
{
    const ObjectRefinement& o = r.object;
    const double h = half + r.thickness;
    switch (o.type)
    {
    case ObjectRefinement::Type::box:
    {
        const Vector e = 0.5 * o.lengths + Vector::Constant(h);
        return ((centre - o.centre).cwiseAbs().array() <= e.array()).all();
    }
    case ObjectRefinement::Type::sphere:
    {
        const Point lo = centre - Vector::Constant(h), hi = centre + Vector::Constant(h);
        const double rr = o.radius;
        return tri::boxDistanceSqr(o.centre, lo.data(), hi.data()) <= rr * rr;
    }
    case ObjectRefinement::Type::line:
        return tri::triangleOverlapsBox(o.p0, o.p1, o.p1, centre, Vector::Constant(h));
    case ObjectRefinement::Type::cone:
    case ObjectRefinement::Type::hollowCone:
    {
        // Meridian section: a trapezoid in (axial, radial); a leaf touches the solid
        // (conservatively) when its centre is within its half-diagonal of it.
        const Vector axis = o.p1 - o.p0;
        const double len = axis.norm();
        const Vector u = axis / len;
        const Vector d = centre - o.p0;
        const double s = d.dot(u);
        const double rad = (d - s * u).norm();
        const double ri0 = o.type == ObjectRefinement::Type::cone ? 0.0 : o.radius0Inner;
        const double ri1 = o.type == ObjectRefinement::Type::cone ? 0.0 : o.radius1Inner;
        const std::array<std::array<double, 2>, 4> q{
            {{0.0, ri0}, {len, ri1}, {len, o.radius1}, {0.0, o.radius0}}};
        return distanceToPolygon(s, rad, q) <= std::sqrt(3.0) * half + r.thickness;
    }
    }
    return false;
}

std::uint8_t Octree::requiredLevel(label leaf, bool volumeSources) const
{
    const std::uint8_t level = coords_[leaf].level;
    std::uint8_t req = level;
    double half;
    const Point c = leafCentre(leaf, half);
    for (std::int64_t x = itemStart_[leaf]; x < itemStart_[leaf + 1]; ++x)
    {
        const std::uint32_t p = items_[x] & primMask;
        const bool ex = items_[x] & exactBit;
        if (ex) req = std::max(req, primExact_[p]);
        const label rs = primRuleSet_[p];
        if (rs == noLabel) continue;
        for (const auto& [lv, th] : ruleSets_[rs])
        {
            if (lv > req && (ex || primitiveOverlaps(p, c, half + th))) req = lv;
        }
    }
    if (volumeSources && !(state_[leaf] & discardedBit))
    {
        req = std::max(req, std::uint8_t(globalLevel_));
        for (const ObjectRule& o : objects_)
        {
            if (o.level > req && objectTouches(o, c, half)) req = o.level;
        }
    }
    return std::min(req, std::uint8_t(maxRefinementLevel));
}

void Octree::split(const std::vector<std::uint8_t>& flag)
{
    const std::size_t n = coords_.size();
    std::vector<std::int64_t> newPos(n + 1, 0);
    for (std::size_t a = 0; a < n; ++a) newPos[a + 1] = newPos[a] + (flag[a] ? 8 : 1);
    const std::size_t m = std::size_t(newPos[n]);

    // Pass 1: which children each inherited primitive touches (inflated and exact).
    std::vector<std::uint16_t> masks(items_.size(), 0);
    std::vector<std::int64_t> count(m + 1, 0);
    parallelFor(
        n,
        [&](std::size_t a)
        {
            const std::int64_t b = itemStart_[a], e = itemStart_[a + 1];
            if (!flag[a])
            {
                count[newPos[a]] = e - b;
                return;
            }
            const LeafCoord& pc = coords_[a];
            const double h = leafSize(pc.level + 1);
            const double half = 0.5 * h;
            Point centres[8];
            for (int c = 0; c < 8; ++c)
            {
                centres[c] = origin_ + h * Point(2.0 * pc.i + (c & 1) + 0.5,
                                                 2.0 * pc.j + ((c >> 1) & 1) + 0.5,
                                                 2.0 * pc.k + ((c >> 2) & 1) + 0.5);
            }
            for (std::int64_t x = b; x < e; ++x)
            {
                const std::uint32_t p = items_[x] & primMask;
                const bool parentExact = items_[x] & exactBit;
                const double margin = primMargin_[p];
                std::uint16_t mk = 0;
                for (int c = 0; c < 8; ++c)
                {
                    if (!primitiveOverlaps(p, centres[c], half + margin)) continue;
                    mk |= std::uint16_t(1u << c);
                    if (parentExact && (margin == 0.0 || primitiveOverlaps(p, centres[c], half)))
                        mk |= std::uint16_t(1u << (c + 8));
                }
                masks[x] = mk;
                for (int c = 0; c < 8; ++c) count[newPos[a] + c] += (mk >> c) & 1;
            }
        },
        64);

    std::vector<std::int64_t> start(m + 1, 0);
    for (std::size_t a = 0; a < m; ++a) start[a + 1] = start[a] + count[a];
    std::vector<std::uint32_t> items(static_cast<std::size_t>(start[m]));
    std::vector<LeafCoord> coords(m);
    std::vector<std::uint64_t> keys(m);
    std::vector<std::uint8_t> state(m);

    // Pass 2: fill the children in Morton order.
    parallelFor(
        n,
        [&](std::size_t a)
        {
            const std::int64_t b = itemStart_[a], e = itemStart_[a + 1];
            const std::int64_t pos = newPos[a];
            if (!flag[a])
            {
                std::copy(items_.begin() + b, items_.begin() + e, items.begin() + start[pos]);
                coords[pos] = coords_[a];
                keys[pos] = keys_[a];
                state[pos] = state_[a]; // the callers decide what stays dirty
                return;
            }
            const LeafCoord& pc = coords_[a];
            const std::uint8_t inherited = state_[a] & std::uint8_t(discardedBit | keptBit);
            for (int c = 0; c < 8; ++c)
            {
                LeafCoord cc;
                cc.level = std::uint8_t(pc.level + 1);
                cc.i = 2 * pc.i + (c & 1);
                cc.j = 2 * pc.j + ((c >> 1) & 1);
                cc.k = 2 * pc.k + ((c >> 2) & 1);
                coords[pos + c] = cc;
                keys[pos + c] = mortonKey(cc.level, cc.i, cc.j, cc.k);
                std::int64_t w = start[pos + c];
                bool wall = false;
                for (std::int64_t x = b; x < e; ++x)
                {
                    if (!((masks[x] >> c) & 1)) continue;
                    const std::uint32_t p = items_[x] & primMask;
                    const bool ex = (masks[x] >> (c + 8)) & 1;
                    items[w++] = p | (ex ? exactBit : 0u);
                    wall = wall || (ex && label(p) < nWallPrims_);
                }
                state[pos + c] = std::uint8_t(inherited | dirtyBit | (wall ? wallBit : 0));
            }
        },
        64);

    coords_ = std::move(coords);
    keys_ = std::move(keys);
    state_ = std::move(state);
    itemStart_ = std::move(start);
    items_ = std::move(items);
}

bool Octree::refineRound(bool volumeSources)
{
    const std::size_t n = coords_.size();
    std::vector<std::uint8_t> flag(n, 0);
    std::atomic<bool> any{false};
    parallelFor(n,
                [&](std::size_t a)
                {
                    if (!(state_[a] & dirtyBit)) return;
                    if (volumeSources && (state_[a] & discardedBit)) return;
                    if (requiredLevel(label(a), volumeSources) > coords_[a].level)
                    {
                        flag[a] = 1;
                        any.store(true, std::memory_order_relaxed);
                    }
                    else
                    {
                        state_[a] &= std::uint8_t(~dirtyBit);
                    }
                });
    if (!any) return false;
    split(flag);
    return true;
}

label Octree::refine(bool volumeSources, const char* what)
{
    const Timer t;
    label rounds = 0;
    while (refineRound(volumeSources)) ++rounds;
    info() << "    " << what << ": " << rounds << " rounds, " << nLeaves() << " leaves, "
           << t.seconds() << " s\n";
    return rounds;
}

void Octree::balance()
{
    const Timer t;
    // Every leaf is checked once; afterwards only the new leaves and those that asked
    // a neighbour to split (the neighbour may need another split).
    for (auto& s : state_)
        s = (s & discardedBit) ? std::uint8_t(s & ~dirtyBit) : std::uint8_t(s | dirtyBit);
    label rounds = 0;
    while (true)
    {
        const std::size_t n = coords_.size();
        std::vector<std::uint8_t> flag(n, 0), asked(n, 0);
        std::atomic<bool> any{false};
        parallelFor(
            n,
            [&](std::size_t a)
            {
                if (!(state_[a] & dirtyBit) || (state_[a] & discardedBit)) return;
                const LeafCoord& c = coords_[a];
                if (c.level < 2) return;
                const std::int64_t nCells = std::int64_t(1) << c.level;
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx)
                        {
                            if (!dx && !dy && !dz) continue;
                            const std::int64_t i = std::int64_t(c.i) + dx,
                                               j = std::int64_t(c.j) + dy,
                                               k = std::int64_t(c.k) + dz;
                            if (i < 0 || j < 0 || k < 0 || i >= nCells || j >= nCells ||
                                k >= nCells)
                                continue;
                            // Inside a's grandparent every leaf is at least one
                            // level below a's: no look-up needed.
                            if ((i >> 2) == (c.i >> 2) && (j >> 2) == (c.j >> 2) &&
                                (k >> 2) == (c.k >> 2))
                                continue;
                            const label b = findLeaf(c.level, i, j, k, label(a));
                            if ((state_[b] & discardedBit) || coords_[b].level + 1 >= c.level)
                                continue;
                            std::atomic_ref<std::uint8_t>(flag[b]).store(1,
                                                                         std::memory_order_relaxed);
                            asked[a] = 1;
                            any.store(true, std::memory_order_relaxed);
                        }
            });
        if (!any) break;
        for (std::size_t a = 0; a < n; ++a)
        {
            if (asked[a] && !flag[a])
                state_[a] |= dirtyBit;
            else
                state_[a] &= std::uint8_t(~dirtyBit);
        }
        split(flag);
        ++rounds;
    }
    for (auto& s : state_) s &= std::uint8_t(~dirtyBit);
    info() << "    2:1 balance: " << rounds << " rounds, " << nLeaves() << " leaves, "
           << t.seconds() << " s\n";
}

label Octree::classify(bool verbose)
{
    const std::size_t n = coords_.size();
    const bool anyDiscarded =
        std::any_of(state_.begin(), state_.end(), [](std::uint8_t s) { return s & discardedBit; });

    // Face adjacency of the leaves that do not touch the surface, found from the
    // finer (or equal) side of each pair; the coarse side's look-up lands in it.
    std::vector<label> faceNb(6 * n, noLabel);
    std::vector<std::uint8_t> onRootBoundary(n, 0);
    parallelFor(n,
                [&](std::size_t a)
                {
                    if (state_[a] & wallBit) return;
                    const LeafCoord& c = coords_[a];
                    const std::int64_t nCells = std::int64_t(1) << c.level;
                    static constexpr int dir[6][3] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                                      {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
                    for (int f = 0; f < 6; ++f)
                    {
                        const std::int64_t i = std::int64_t(c.i) + dir[f][0],
                                           j = std::int64_t(c.j) + dir[f][1],
                                           k = std::int64_t(c.k) + dir[f][2];
                        if (i < 0 || j < 0 || k < 0 || i >= nCells || j >= nCells || k >= nCells)
                        {
                            onRootBoundary[a] = 1;
                            continue;
                        }
                        faceNb[6 * a + f] = findLeaf(c.level, i, j, k, label(a));
                    }
                });
    DisjointSets uf(static_cast<label>(n));
    for (std::size_t a = 0; a < n; ++a)
    {
        if (state_[a] & wallBit) continue;
        for (int f = 0; f < 6; ++f)
        {
            const label b = faceNb[6 * a + f];
            if (b != noLabel && !(state_[b] & wallBit) && coords_[b].level <= coords_[a].level)
                uf.join(label(a), b);
        }
    }
    // Components numbered in order of their first leaf.
    std::vector<label> comp(n, noLabel);
    std::vector<label> rootComp(n, noLabel);
    label nComp = 0;
    for (std::size_t a = 0; a < n; ++a)
    {
        if (state_[a] & wallBit) continue;
        const label r = uf.find(label(a));
        if (rootComp[r] == noLabel) rootComp[r] = nComp++;
        comp[a] = rootComp[r];
    }
    std::vector<char> compOnBoundary(nComp, 0);
    std::vector<std::int64_t> compSize(nComp, 0);
    for (std::size_t a = 0; a < n; ++a)
    {
        if (comp[a] == noLabel) continue;
        compSize[comp[a]]++;
        if (onRootBoundary[a]) compOnBoundary[comp[a]] = 1;
    }

    // Calls visit(b) for every leaf b sharing a face, an edge or a vertex with leaf a (its 26
    // neighbour cells of its own size: a coarser or equal leaf there is the neighbour; a
    // subdivided cell is scanned, its leaves being contiguous in Morton order, for the leaves
    // touching a); true as soon as visit returns true.
    auto visitTouching = [&](std::size_t a, const auto& visit) -> bool
    {
        const LeafCoord& c = coords_[a];
        const int sa = maxDepth - c.level;
        const std::int64_t nCells = std::int64_t(1) << c.level;
        const std::int64_t alo[3] = {std::int64_t(c.i) << sa, std::int64_t(c.j) << sa,
                                     std::int64_t(c.k) << sa};
        const std::int64_t ahi[3] = {alo[0] + (std::int64_t(1) << sa),
                                     alo[1] + (std::int64_t(1) << sa),
                                     alo[2] + (std::int64_t(1) << sa)};
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                    if (!dx && !dy && !dz) continue;
                    const std::int64_t i = std::int64_t(c.i) + dx, j = std::int64_t(c.j) + dy,
                                       k = std::int64_t(c.k) + dz;
                    if (i < 0 || j < 0 || k < 0 || i >= nCells || j >= nCells || k >= nCells)
                        continue;
                    const label b = findLeaf(c.level, i, j, k, label(a));
                    if (coords_[b].level <= c.level)
                    {
                        if (visit(b)) return true;
                        continue;
                    }
                    const std::uint64_t keyHi =
                        mortonKey(c.level, i, j, k) + (std::uint64_t(1) << (3 * sa));
                    for (std::size_t x = std::size_t(b); x < n && keys_[x] < keyHi; ++x)
                    {
                        const LeafCoord& cx = coords_[x];
                        const int sx = maxDepth - cx.level;
                        const std::int64_t xlo[3] = {std::int64_t(cx.i) << sx,
                                                     std::int64_t(cx.j) << sx,
                                                     std::int64_t(cx.k) << sx};
                        const std::int64_t w = std::int64_t(1) << sx;
                        bool touch = true;
                        for (int d = 0; d < 3 && touch; ++d)
                            touch = xlo[d] <= ahi[d] && xlo[d] + w >= alo[d];
                        if (touch && visit(label(x))) return true;
                    }
                }
        return false;
    };

    // Pairs of regions (c1 < c2) with surface leaves between them at most two leaves thick:
    // the regions touching each surface leaf, joined with those of the surface leaves it
    // touches.
    auto neighbourRegions = [&]()
    {
        std::vector<label> wallIndex(n, noLabel);
        std::vector<label> walls;
        for (std::size_t a = 0; a < n; ++a)
            if (state_[a] & wallBit) wallIndex[a] = label(walls.size()), walls.push_back(label(a));
        constexpr int slots = 4;
        std::vector<std::array<label, slots>> near(walls.size());
        auto add = [](std::array<label, slots>& set, label c)
        {
            for (label& x : set)
            {
                if (x == c) return;
                if (x == noLabel)
                {
                    x = c;
                    return;
                }
            }
        };
        parallelFor(walls.size(),
                    [&](std::size_t w)
                    {
                        near[w].fill(noLabel);
                        visitTouching(std::size_t(walls[w]),
                                      [&](label b)
                                      {
                                          if (comp[b] != noLabel) add(near[w], comp[b]);
                                          return false;
                                      });
                    });
        // Per thread, sorted and made unique after: the same pairs whatever the threads.
        tbb::enumerable_thread_specific<std::vector<std::pair<label, label>>> found;
        parallelFor(walls.size(),
                    [&](std::size_t w)
                    {
                        std::array<label, 2 * slots> set;
                        set.fill(noLabel);
                        int m = 0;
                        auto take = [&](const std::array<label, slots>& from)
                        {
                            for (label c : from)
                                if (c != noLabel &&
                                    std::find(set.begin(), set.begin() + m, c) == set.begin() + m &&
                                    m < 2 * slots)
                                    set[m++] = c;
                        };
                        take(near[w]);
                        visitTouching(std::size_t(walls[w]),
                                      [&](label b)
                                      {
                                          if (wallIndex[b] != noLabel) take(near[wallIndex[b]]);
                                          return false;
                                      });
                        auto& mine = found.local();
                        for (int x = 0; x < m; ++x)
                            for (int y = x + 1; y < m; ++y)
                                mine.emplace_back(std::min(set[x], set[y]),
                                                  std::max(set[x], set[y]));
                    });
        std::vector<std::pair<label, label>> pairs;
        for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
        std::sort(pairs.begin(), pairs.end());
        pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
        return pairs;
    };

    // Which side of the surface a free leaf lies on, from the wall leaves across its faces:
    // each votes -1 (the side the normals point away from: the domain) or +1 by the triangle
    // nearest the leaf centre; 0 next to no wall.
    auto surfaceSide = [&](std::size_t a, double minCos)
    {
        double half;
        const Point p = leafCentre(label(a), half);
        int v = 0;
        for (int f = 0; f < 6; ++f)
        {
            const label w = faceNb[6 * a + f];
            if (w == noLabel || !(state_[w] & wallBit)) continue;
            double best = GREAT, bestCos = 0.0;
            for (std::int64_t x = itemStart_[w]; x < itemStart_[w + 1]; ++x)
            {
                const std::uint32_t t = items_[x] & primMask;
                if (!(items_[x] & exactBit) || label(t) >= nWallPrims_) continue;
                const auto& tr = surface_.triangles[t];
                const Point q = tri::nearestOnTriangle(
                    p, surface_.points[tr[0]], surface_.points[tr[1]], surface_.points[tr[2]]);
                const double d = (p - q).norm();
                Vector nn = surface_.areaNormal(label(t));
                const double m = nn.norm();
                if (m <= 0.0 || d <= 0.0) continue;
                const double cosA = (p - q).dot(nn) / (m * d);
                if (d < best * (1.0 - 1e-9) ||
                    (d <= best * (1.0 + 1e-9) && std::abs(cosA) > std::abs(bestCos)))
                {
                    best = std::min(best, d);
                    bestCos = cosA;
                }
            }
            if (bestCos < -minCos) --v;
            if (bestCos > minCos) ++v;
        }
        return v;
    };

    // Where the surface leaks, for the messages when a region that should be closed reaches
    // the root box: in the leaking regions, each free leaf takes the side of the nearest leaf
    // next to the surface (a breadth-first front from both sides at once); the fronts meet
    // in the holes and gaps the leaves pass through (and at the rims of open sheets). The
    // largest clusters of such meetings are named, with their size.
    auto describeLeaks = [&](const std::vector<char>& leaking)
    {
        std::vector<signed char> side(n, 0);
        std::vector<char> in(n, 0);
        parallelFor(n,
                    [&](std::size_t a)
                    {
                        if (comp[a] == noLabel || !leaking[comp[a]]) return;
                        in[a] = 1;
                        const int v = surfaceSide(a, 0.5);
                        side[a] = static_cast<signed char>(v < 0 ? -1 : (v > 0 ? 1 : 0));
                    });
        // Face adjacency both ways (faceNb holds it from the finer side only).
        std::vector<std::pair<label, label>> links;
        for (std::size_t a = 0; a < n; ++a)
        {
            if (!in[a]) continue;
            for (int f = 0; f < 6; ++f)
            {
                const label b = faceNb[6 * a + f];
                // From the coarser side the look-up lands anywhere in the finer cells.
                if (b == noLabel || !in[b] || coords_[b].level > coords_[a].level) continue;
                links.emplace_back(label(a), b);
                links.emplace_back(b, label(a));
            }
        }
        std::sort(links.begin(), links.end());
        links.erase(std::unique(links.begin(), links.end()), links.end());
        std::vector<std::size_t> start(n + 1, 0);
        for (const auto& l : links) ++start[std::size_t(l.first) + 1];
        for (std::size_t a = 0; a < n; ++a) start[a + 1] += start[a];
        std::vector<label> front, next;
        for (std::size_t a = 0; a < n; ++a)
            if (side[a] != 0) front.push_back(label(a));
        while (!front.empty())
        {
            next.clear();
            for (label a : front)
                for (std::size_t x = start[a]; x < start[a + 1]; ++x)
                {
                    const label b = links[x].second;
                    if (side[b] == 0) side[b] = side[a], next.push_back(b);
                }
            front.swap(next);
        }
        DisjointSets meet(static_cast<label>(n));
        std::vector<char> atMeeting(n, 0);
        for (const auto& [a, b] : links)
            if (side[a] * side[b] < 0) atMeeting[a] = atMeeting[b] = 1, meet.join(a, b);
        for (const auto& [a, b] : links)
            if (atMeeting[a] && atMeeting[b]) meet.join(a, b);
        struct Cluster
        {
            label root = noLabel, nLeaves = 0;
            Point sum = Point::Zero();
            BoundBox box;
        };
        std::map<label, Cluster> clusters;
        for (std::size_t a = 0; a < n; ++a)
        {
            if (!atMeeting[a]) continue;
            Cluster& c = clusters[meet.find(label(a))];
            double half;
            const Point centre = leafCentre(label(a), half);
            if (c.nLeaves == 0) c.root = meet.find(label(a)), c.box = BoundBox(centre, centre);
            ++c.nLeaves;
            c.sum += centre;
            c.box.add(centre - Point::Constant(half));
            c.box.add(centre + Point::Constant(half));
        }
        std::vector<Cluster> byCount;
        for (const auto& [root, c] : clusters) byCount.push_back(c);
        std::stable_sort(byCount.begin(), byCount.end(),
                         [](const Cluster& x, const Cluster& y) { return x.nLeaves > y.nLeaves; });
        std::ostringstream os;
        for (std::size_t i = 0; i < byCount.size() && i < 3; ++i)
        {
            const Cluster& c = byCount[i];
            os << (i == 0 ? "; it leaks at about (" : ", at (")
               << (c.sum / double(c.nLeaves)).transpose() << ") (" << c.nLeaves
               << " leaves in the box (" << c.box.min.transpose() << ") (" << c.box.max.transpose()
               << "))";
        }
        if (byCount.size() > 3) os << " and " << byCount.size() - 3 << " more places";
        return os.str();
    };

    std::vector<char> selected(nComp, 0);
    if (settings_.locationInMesh)
    {
        const Point& p = *settings_.locationInMesh;
        const BoundBox root(origin_, origin_ + Point::Constant(rootSize_));
        if (!root.contains(p))
        {
            std::ostringstream os;
            os << "locationInMesh (" << p.transpose() << ") is outside the octree root box ("
               << root.min.transpose() << ") (" << root.max.transpose() << ")";
            fatalIn(settings_.source, 0, os.str());
        }
        const label leaf = findLeaf(p);
        if (comp[leaf] == noLabel)
        {
            std::ostringstream os;
            os << "locationInMesh (" << p.transpose()
               << ") lies in an octree leaf intersected by the surface (size "
               << leafSize(coords_[leaf].level)
               << "); move it away from the surface by more than the local cell size";
            fatalIn(settings_.source, 0, os.str());
        }
        selected[comp[leaf]] = 1;
        if (compOnBoundary[comp[leaf]] && verbose)
        {
            std::vector<char> leaking(nComp, 0);
            leaking[comp[leaf]] = 1;
            warning("the region of locationInMesh reaches the octree root box: the surface is "
                    "not closed around it at the local cell size" +
                    describeLeaks(leaking));
        }
    }
    else
    {
        // Regions not reached from the root box; several of them are told apart by the
        // orientation of the surface (normals point out of the domain).
        label nCandidates = 0;
        for (label c = 0; c < nComp; ++c) nCandidates += !compOnBoundary[c];
        if (nCandidates == 0)
        {
            const std::string where = describeLeaks(compOnBoundary);
            fatal("octree: every region connects to the octree root box: the surface " +
                  settings_.surfaceFile.string() + " is not closed at the local cell size" + where +
                  (where.empty() ? " (close the surface" : " (close the surface there") +
                  ", refine near the gaps or give locationInMesh)");
        }
        if (nCandidates == 1)
        {
            for (label c = 0; c < nComp; ++c) selected[c] = !compOnBoundary[c];
        }
        else
        {
            // Each leaf face on the surface votes by its area: the far field's coarse leaves
            // would otherwise be outvoted by a refined body's many small ones.
            std::vector<float> vote(n, 0.0f);
            parallelFor(n,
                        [&](std::size_t a)
                        {
                            if (comp[a] == noLabel || compOnBoundary[comp[a]]) return;
                            double half;
                            leafCentre(label(a), half);
                            const int v = surfaceSide(a, 0.0);
                            vote[a] = float(std::clamp(v, -6, 6) * 4.0 * half * half);
                        });
            std::vector<double> compVote(nComp, 0.0);
            for (std::size_t a = 0; a < n; ++a)
                if (comp[a] != noLabel) compVote[comp[a]] += vote[a];
            // Nesting depth of the regions: 0 reached from the root box, 1 enclosed by the
            // outermost surfaces, 2 inside a body within those... Two regions are neighbours
            // when the surface leaves between them are at most two leaves thick.
            const std::vector<std::pair<label, label>> pairs = neighbourRegions();
            std::vector<std::vector<label>> next(nComp);
            for (const auto& [c1, c2] : pairs)
            {
                next[c1].push_back(c2);
                next[c2].push_back(c1);
            }
            std::vector<int> depth(nComp, -1);
            std::vector<label> front;
            for (label c = 0; c < nComp; ++c)
                if (compOnBoundary[c]) depth[c] = 0, front.push_back(c);
            for (int d = 1; !front.empty(); ++d)
            {
                std::vector<label> reached;
                for (label c : front)
                    for (label e : next[c])
                        if (depth[e] < 0) depth[e] = d, reached.push_back(e);
                std::sort(reached.begin(), reached.end());
                front = std::move(reached);
            }
            // The orientation chooses, but two neighbouring regions are never both kept (the
            // surface between them would be inside the mesh): of such a pair the one deeper
            // inside is not, as a body whose normals point out of it (as CAD writes them) in
            // a far-field box whose normals point out of the domain is solid all the same.
            std::int64_t nDeepDropped = 0, deepLeaves = 0;
            for (label c = 0; c < nComp; ++c)
                selected[c] = !compOnBoundary[c] && compVote[c] <= 0.0;
            std::vector<label> byDepth;
            for (label c = 0; c < nComp; ++c)
                if (depth[c] >= 2 && selected[c]) byDepth.push_back(c);
            std::stable_sort(byDepth.begin(), byDepth.end(),
                             [&](label a, label b) { return depth[a] < depth[b]; });
            for (label c : byDepth)
                for (label e : next[c])
                    if (selected[c] && selected[e] && depth[e] >= 0 && depth[e] < depth[c])
                    {
                        selected[c] = 0;
                        ++nDeepDropped;
                        deepLeaves += compSize[c];
                    }
            const bool warn = verbose && !regionWarningsGiven_;
            regionWarningsGiven_ = regionWarningsGiven_ || (verbose && nDeepDropped > 0);
            if (warn && nDeepDropped > 0)
            {
                warning("octree: " + std::to_string(nDeepDropped) +
                        (nDeepDropped == 1 ? " closed region" : " closed regions") +
                        " inside the domain (" + std::to_string(deepLeaves) +
                        " leaves), the surface round them facing as if they were part of it: "
                        "taken as solid bodies whose normals point out of them, not meshed (give "
                        "locationInMesh to choose the region)");
            }
            // Only regions nested deeper kept, none just inside the outermost surfaces: the
            // far field is dropped, as when every normal points into the fluid.
            bool outerKept = false, deeperKept = false;
            std::int64_t outerLeaves = 0;
            for (label c = 0; c < nComp; ++c)
            {
                if (depth[c] == 1) outerLeaves += compSize[c];
                if (selected[c]) (depth[c] == 1 ? outerKept : deeperKept) = true;
            }
            if (warn && deeperKept && !outerKept && outerLeaves > 0)
            {
                regionWarningsGiven_ = true;
                warning("octree: the region just inside the outermost surface (" +
                        std::to_string(outerLeaves) +
                        " leaves) is not meshed, only regions enclosed inside it: its surface "
                        "faces as if it were solid (normals into the fluid, e.g. an inside-out "
                        "far-field box); give locationInMesh if that region is the fluid");
            }
            if (std::none_of(selected.begin(), selected.end(), [](char s) { return s; }))
            {
                fatal("octree: the surface orientation marks every closed region as outside; "
                      "give locationInMesh");
            }
        }
    }

    // Kept: the selected regions plus the wall leaves sharing a vertex with them. Each
    // wall looks at its 26 neighbour cells of its own size: a coarser or equal leaf
    // there is the neighbour; a subdivided cell is scanned (its leaves are contiguous
    // in Morton order) for leaves touching the wall.
    std::vector<std::uint8_t> kept(n, 0);
    for (std::size_t a = 0; a < n; ++a)
        if (comp[a] != noLabel && selected[comp[a]]) kept[a] = 1;
    auto keptInside = [&](label b) { return comp[b] != noLabel && selected[comp[b]]; };
    parallelFor(n,
                [&](std::size_t a)
                {
                    if ((state_[a] & wallBit) && visitTouching(a, keptInside)) kept[a] = 2;
                });
    label reKept = 0;
    std::int64_t nKept = 0, nKeptWall = 0;
    for (std::size_t a = 0; a < n; ++a)
    {
        if (kept[a])
        {
            if (anyDiscarded && (state_[a] & discardedBit)) ++reKept;
            state_[a] = std::uint8_t((state_[a] | keptBit) & ~discardedBit);
            ++nKept;
            nKeptWall += (state_[a] & wallBit) ? 1 : 0;
        }
        else
        {
            state_[a] = std::uint8_t((state_[a] | discardedBit) & ~keptBit);
        }
    }
    if (verbose)
    {
        label nSel = 0;
        for (label c = 0; c < nComp; ++c) nSel += selected[c];
        info() << "    inside/outside: " << nComp << " regions (" << nSel << " kept), " << nKept
               << " kept leaves (" << (nKept - nKeptWall) << " inside, " << nKeptWall
               << " boundary)\n";
    }
    return reKept;
}

void Octree::build()
{
    const Timer total;
    info() << "Octree\n"
           << "    root box (" << origin_.transpose() << ") ("
           << (origin_ + Point::Constant(rootSize_)).transpose() << "), size " << rootSize_
           << "\n    maxCellSize " << settings_.maxCellSize << " is level " << globalLevel_
           << ", boundary level " << boundaryLevel_ << " (cell size " << leafSize(boundaryLevel_)
           << ")\n";
    initRootLeaf();
    refine(false, "surface refinement");
    classify(true);
    // Refinement of the kept region (maxCellSize, objects) and balancing may reveal
    // leaves that the first inside/outside discarded; repeat until it is stable.
    for (int pass = 0; pass < 4; ++pass)
    {
        for (auto& s : state_)
            if (!(s & discardedBit)) s |= dirtyBit;
        refine(true, "volume refinement (maxCellSize, objects)");
        balance();
        const label reKept = classify(true);
        if (reKept == 0) break;
        info() << "    " << reKept << " leaves joined the kept region: refining again\n";
    }
    const auto perLevel = leavesPerLevel(true);
    info() << "    kept leaves per level:";
    for (std::size_t l = 0; l < perLevel.size(); ++l)
        if (perLevel[l]) info() << " " << l << ":" << perLevel[l];
    info() << "\n    octree: " << nLeaves() << " leaves, " << total.seconds() << " s, peak memory "
           << formatBytes(peakMemoryBytes()) << "\n";
}

std::vector<label> Octree::leavesPerLevel(bool keptOnly) const
{
    std::vector<label> count(maxDepth + 1, 0);
    for (std::size_t a = 0; a < coords_.size(); ++a)
        if (!keptOnly || (state_[a] & keptBit)) count[coords_[a].level]++;
    return count;
}

int Octree::maxLevel() const
{
    int m = 0;
    for (const auto& c : coords_) m = std::max(m, int(c.level));
    return m;
}

OctreeLeaves Octree::keptLeaves() const
{
    OctreeLeaves out;
    out.origin = origin_;
    out.rootSize = rootSize_;
    for (std::size_t a = 0; a < coords_.size(); ++a)
    {
        if (!(state_[a] & keptBit)) continue;
        out.leaves.push_back(coords_[a]);
        out.status.push_back((state_[a] & wallBit) ? LeafStatus::boundary : LeafStatus::inside);
        out.maxLevel = std::max(out.maxLevel, coords_[a].level);
    }
    return out;
}
} // namespace pm
