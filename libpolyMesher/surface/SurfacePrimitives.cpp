#include "surface/SurfacePrimitives.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "core/Error.hpp"

namespace pm
{
namespace
{
// Adds triangle (a, b, c), reversed if its normal points against `outward`: the
// generators then never have to get the winding right by hand.
void addOriented(TriSurface& s, label a, label b, label c, const Vector& outward, label patch)
{
    const Vector n = (s.points[b] - s.points[a]).cross(s.points[c] - s.points[a]);
    if (n.dot(outward) < 0) std::swap(b, c);
    s.triangles.push_back({a, b, c});
    s.trianglePatch.push_back(patch);
}

Point centroid(const TriSurface& s, label a, label b, label c)
{
    return (s.points[a] + s.points[b] + s.points[c]) / 3.0;
}

// Ring of n points of the given radius around centre in the plane normal to axis.
void addRing(TriSurface& s, const Point& centre, const Vector& axis, double radius, int n)
{
    Vector u = axis.unitOrthogonal();
    Vector v = axis.normalized().cross(u);
    for (int i = 0; i < n; ++i)
    {
        const double phi = 2.0 * pi * i / n;
        s.points.push_back(centre + radius * (std::cos(phi) * u + std::sin(phi) * v));
    }
}

// Triangulated cap closing ring [first, first + n) with a centre point.
void addCap(TriSurface& s, label first, int n, const Point& centre, const Vector& outward,
            label patch)
{
    const label c = static_cast<label>(s.points.size());
    s.points.push_back(centre);
    for (int i = 0; i < n; ++i)
    {
        addOriented(s, c, first + i, first + (i + 1) % n, outward, patch);
    }
}
} // namespace

TriSurface makeBox(const Point& lo, const Point& hi, int nDiv, const std::string& patchName,
                   bool onePatchPerSide)
{
    if (nDiv < 1) fatal("makeBox: nDiv must be at least 1, not " + std::to_string(nDiv));
    if (!((hi.array() > lo.array()).all())) fatal("makeBox: the box has no volume");
    TriSurface s;
    // Points on a (nDiv+1)^3 lattice, only those on the box surface are used; index
    // them through a map so that sides share their edge points.
    std::map<std::array<int, 3>, label> pointIndex;
    auto pointAt = [&](int i, int j, int k)
    {
        const std::array<int, 3> key{i, j, k};
        auto it = pointIndex.find(key);
        if (it != pointIndex.end()) return it->second;
        const Vector t(double(i) / nDiv, double(j) / nDiv, double(k) / nDiv);
        s.points.push_back(lo + (hi - lo).cwiseProduct(t));
        const label id = static_cast<label>(s.points.size()) - 1;
        pointIndex.emplace(key, id);
        return id;
    };
    const char* sideNames[6] = {"xMin", "xMax", "yMin", "yMax", "zMin", "zMax"};
    for (int axis = 0; axis < 3; ++axis)
    {
        const int a1 = (axis + 1) % 3;
        const int a2 = (axis + 2) % 3;
        for (int side = 0; side < 2; ++side)
        {
            const label patch = s.findOrAddPatch(
                onePatchPerSide ? patchName + sideNames[2 * axis + side] : patchName);
            Vector outward = Vector::Zero();
            outward[axis] = side == 0 ? -1.0 : 1.0;
            for (int u = 0; u < nDiv; ++u)
            {
                for (int v = 0; v < nDiv; ++v)
                {
                    auto corner = [&](int du, int dv)
                    {
                        std::array<int, 3> ijk{};
                        ijk[axis] = side * nDiv;
                        ijk[a1] = u + du;
                        ijk[a2] = v + dv;
                        return pointAt(ijk[0], ijk[1], ijk[2]);
                    };
                    const label p00 = corner(0, 0), p10 = corner(1, 0);
                    const label p11 = corner(1, 1), p01 = corner(0, 1);
                    addOriented(s, p00, p10, p11, outward, patch);
                    addOriented(s, p00, p11, p01, outward, patch);
                }
            }
        }
    }
    return s;
}

TriSurface makeSphere(const Point& centre, double radius, int levels, const std::string& patchName)
{
    if (radius <= 0) fatal("makeSphere: radius must be positive");
    TriSurface s;
    const label patch = s.findOrAddPatch(patchName);
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Point> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                            {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                            {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<label, 3>> tris = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (auto& q : p) q.normalize();
    for (int l = 0; l < levels; ++l)
    {
        std::map<std::pair<label, label>, label> midpoint;
        auto mid = [&](label a, label b)
        {
            const auto key = std::minmax(a, b);
            auto it = midpoint.find(key);
            if (it != midpoint.end()) return it->second;
            p.push_back((p[a] + p[b]).normalized());
            const label id = static_cast<label>(p.size()) - 1;
            midpoint.emplace(key, id);
            return id;
        };
        std::vector<std::array<label, 3>> finer;
        finer.reserve(4 * tris.size());
        for (const auto& tri : tris)
        {
            const label ab = mid(tri[0], tri[1]), bc = mid(tri[1], tri[2]),
                        ca = mid(tri[2], tri[0]);
            finer.push_back({tri[0], ab, ca});
            finer.push_back({tri[1], bc, ab});
            finer.push_back({tri[2], ca, bc});
            finer.push_back({ab, bc, ca});
        }
        tris.swap(finer);
    }
    for (const auto& q : p) s.points.push_back(centre + radius * q);
    for (const auto& tri : tris)
    {
        addOriented(s, tri[0], tri[1], tri[2], centroid(s, tri[0], tri[1], tri[2]) - centre, patch);
    }
    return s;
}

TriSurface makeCylinder(const Point& p0, const Point& p1, double radius, int nCirc,
                        const std::string& patchName)
{
    if (radius <= 0 || nCirc < 3) fatal("makeCylinder: need radius > 0 and at least 3 segments");
    const Vector axis = p1 - p0;
    const double length = axis.norm();
    if (length <= 0) fatal("makeCylinder: the two end points coincide");
    TriSurface s;
    const label wall = s.findOrAddPatch(patchName);
    const label cap0 = s.findOrAddPatch(patchName + "Cap0");
    const label cap1 = s.findOrAddPatch(patchName + "Cap1");
    // Axial divisions so that the side triangles are not slivers.
    const int nAxial = std::max(1, static_cast<int>(std::ceil(length / (2 * pi * radius / nCirc))));
    for (int a = 0; a <= nAxial; ++a)
        addRing(s, p0 + axis * (double(a) / nAxial), axis, radius, nCirc);
    for (int a = 0; a < nAxial; ++a)
    {
        const Point c = p0 + axis * ((a + 0.5) / nAxial);
        for (int i = 0; i < nCirc; ++i)
        {
            const label q00 = a * nCirc + i, q01 = a * nCirc + (i + 1) % nCirc;
            const label q10 = q00 + nCirc, q11 = q01 + nCirc;
            addOriented(s, q00, q01, q11, centroid(s, q00, q01, q11) - c, wall);
            addOriented(s, q00, q11, q10, centroid(s, q00, q11, q10) - c, wall);
        }
    }
    addCap(s, 0, nCirc, p0, -axis, cap0);
    addCap(s, nAxial * nCirc, nCirc, p1, axis, cap1);
    return s;
}

TriSurface makeTorus(const Point& centre, double R, double r, int nMajor, int nMinor,
                     const std::string& patchName)
{
    if (!(R > r && r > 0) || nMajor < 3 || nMinor < 3)
        fatal("makeTorus: need R > r > 0 and >= 3 segments");
    TriSurface s;
    const label patch = s.findOrAddPatch(patchName);
    for (int i = 0; i < nMajor; ++i)
    {
        const double phi = 2 * pi * i / nMajor;
        const Vector radial(std::cos(phi), std::sin(phi), 0);
        for (int j = 0; j < nMinor; ++j)
        {
            const double theta = 2 * pi * j / nMinor;
            s.points.push_back(centre + (R + r * std::cos(theta)) * radial +
                               Vector(0, 0, r * std::sin(theta)));
        }
    }
    for (int i = 0; i < nMajor; ++i)
    {
        for (int j = 0; j < nMinor; ++j)
        {
            const label a = i * nMinor + j, b = ((i + 1) % nMajor) * nMinor + j;
            const label c = ((i + 1) % nMajor) * nMinor + (j + 1) % nMinor,
                        d = i * nMinor + (j + 1) % nMinor;
            for (const auto& tri : {std::array<label, 3>{a, b, c}, std::array<label, 3>{a, c, d}})
            {
                const Point g = centroid(s, tri[0], tri[1], tri[2]);
                Vector radial(g.x() - centre.x(), g.y() - centre.y(), 0);
                const Point core = centre + R * radial.normalized();
                addOriented(s, tri[0], tri[1], tri[2], g - core, patch);
            }
        }
    }
    return s;
}

TriSurface makeBentPipe(double radius, double legLength, double bendRadius, double bendAngleDeg,
                        int nCirc)
{
    if (radius <= 0 || legLength < 0 || bendRadius <= radius || nCirc < 3)
    {
        fatal("makeBentPipe: need radius > 0, legLength >= 0, bendRadius > radius, >= 3 segments");
    }
    // Centreline: inlet leg along +x ending at the origin, an arc about (0, bendRadius, 0)
    // turning towards +y, then the outlet leg.
    const double bend = bendAngleDeg * pi / 180.0;
    const double ds = 2 * pi * radius / nCirc;
    std::vector<Point> centres;
    std::vector<Vector> tangents;
    const int nLeg = legLength > 0 ? std::max(1, static_cast<int>(std::ceil(legLength / ds))) : 0;
    for (int a = 0; a < nLeg; ++a)
    {
        centres.emplace_back(-legLength + legLength * a / nLeg, 0, 0);
        tangents.emplace_back(1, 0, 0);
    }
    const int nBend = std::max(2, static_cast<int>(std::ceil(bendRadius * bend / ds)));
    const Point pivot(0, bendRadius, 0);
    for (int a = 0; a <= nBend; ++a)
    {
        const double t = bend * a / nBend;
        centres.push_back(pivot + bendRadius * Vector(std::sin(t), -std::cos(t), 0));
        tangents.emplace_back(std::cos(t), std::sin(t), 0);
    }
    const Point bendEnd = centres.back();
    const Vector outDir = tangents.back();
    for (int a = 1; a <= nLeg; ++a)
    {
        centres.push_back(bendEnd + outDir * (legLength * a / nLeg));
        tangents.push_back(outDir);
    }
    TriSurface s;
    const label wall = s.findOrAddPatch("wall");
    const label inlet = s.findOrAddPatch("inlet");
    const label outlet = s.findOrAddPatch("outlet");
    // Rings share the in-plane reference direction z so they do not twist.
    for (std::size_t a = 0; a < centres.size(); ++a)
    {
        const Vector t = tangents[a].normalized();
        const Vector u(0, 0, 1);
        const Vector v = t.cross(u);
        for (int i = 0; i < nCirc; ++i)
        {
            const double phi = 2 * pi * i / nCirc;
            s.points.push_back(centres[a] + radius * (std::cos(phi) * u + std::sin(phi) * v));
        }
    }
    const label nRings = static_cast<label>(centres.size());
    for (label a = 0; a + 1 < nRings; ++a)
    {
        const Point c = 0.5 * (centres[a] + centres[a + 1]);
        for (int i = 0; i < nCirc; ++i)
        {
            const label q00 = a * nCirc + i, q01 = a * nCirc + (i + 1) % nCirc;
            const label q10 = q00 + nCirc, q11 = q01 + nCirc;
            addOriented(s, q00, q01, q11, centroid(s, q00, q01, q11) - c, wall);
            addOriented(s, q00, q11, q10, centroid(s, q00, q11, q10) - c, wall);
        }
    }
    addCap(s, 0, nCirc, centres.front(), -tangents.front(), inlet);
    addCap(s, (nRings - 1) * nCirc, nCirc, centres.back(), tangents.back(), outlet);
    return s;
}

TriSurface makeExtrudedPolygon(const std::vector<std::array<double, 2>>& outline, double z0,
                               double z1, const std::string& patchName)
{
    const label n = static_cast<label>(outline.size());
    if (n < 3 || !(z1 > z0)) fatal("makeExtrudedPolygon: need >= 3 outline points and z1 > z0");
    // Work counter-clockwise so that ear tests use one sign.
    double area2 = 0;
    for (label i = 0; i < n; ++i)
    {
        const auto& p = outline[i];
        const auto& q = outline[(i + 1) % n];
        area2 += p[0] * q[1] - q[0] * p[1];
    }
    if (std::abs(area2) <= 0) fatal("makeExtrudedPolygon: the outline has no area");
    std::vector<label> ring(n);
    for (label i = 0; i < n; ++i) ring[i] = area2 > 0 ? i : n - 1 - i;

    auto cross2 = [&](label a, label b, label c)
    {
        const auto &A = outline[a], &B = outline[b], &C = outline[c];
        return (B[0] - A[0]) * (C[1] - A[1]) - (B[1] - A[1]) * (C[0] - A[0]);
    };
    // Ear clipping: O(n^2), outlines are short.
    std::vector<std::array<label, 3>> capTris;
    std::vector<label> left = ring;
    while (left.size() > 3)
    {
        bool clipped = false;
        const label m = static_cast<label>(left.size());
        for (label i = 0; i < m && !clipped; ++i)
        {
            const label a = left[(i + m - 1) % m], b = left[i], c = left[(i + 1) % m];
            if (cross2(a, b, c) <= 0) continue; // reflex corner
            bool empty = true;
            for (label v : left)
            {
                if (v == a || v == b || v == c) continue;
                if (cross2(a, b, v) >= 0 && cross2(b, c, v) >= 0 && cross2(c, a, v) >= 0)
                {
                    empty = false;
                    break;
                }
            }
            if (!empty) continue;
            capTris.push_back({a, b, c});
            left.erase(left.begin() + i);
            clipped = true;
        }
        if (!clipped) fatal("makeExtrudedPolygon: the outline is not a simple polygon");
    }
    capTris.push_back({left[0], left[1], left[2]});

    TriSurface s;
    const label bottom = s.findOrAddPatch(patchName + "Bottom");
    const label top = s.findOrAddPatch(patchName + "Top");
    const label sides = s.findOrAddPatch(patchName + "Sides");
    for (label i = 0; i < n; ++i) s.points.emplace_back(outline[i][0], outline[i][1], z0);
    for (label i = 0; i < n; ++i) s.points.emplace_back(outline[i][0], outline[i][1], z1);
    for (const auto& t : capTris)
    {
        addOriented(s, t[0], t[1], t[2], Vector(0, 0, -1), bottom);
        addOriented(s, t[0] + n, t[1] + n, t[2] + n, Vector(0, 0, 1), top);
    }
    for (label k = 0; k < n; ++k)
    {
        const label i = ring[k], j = ring[(k + 1) % n];
        // Outward normal of a counter-clockwise edge (i -> j) is (dy, -dx).
        const Vector outward(outline[j][1] - outline[i][1], outline[i][0] - outline[j][0], 0);
        addOriented(s, i, j, j + n, outward, sides);
        addOriented(s, i, j + n, i + n, outward, sides);
    }
    return s;
}

void appendSurface(TriSurface& a, const TriSurface& b)
{
    const label offset = a.nPoints();
    a.points.insert(a.points.end(), b.points.begin(), b.points.end());
    std::vector<label> patchMap(b.patches.size());
    for (std::size_t p = 0; p < b.patches.size(); ++p)
    {
        patchMap[p] = a.findOrAddPatch(b.patches[p].name);
        a.patches[patchMap[p]].type = b.patches[p].type;
    }
    for (label t = 0; t < b.nTriangles(); ++t)
    {
        const auto& tri = b.triangles[t];
        a.triangles.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
        a.trianglePatch.push_back(patchMap[b.trianglePatch[t]]);
    }
    for (const auto& e : b.featureEdges) a.featureEdges.push_back({e[0] + offset, e[1] + offset});
}

void flipAll(TriSurface& s)
{
    for (auto& tri : s.triangles) std::swap(tri[1], tri[2]);
}

void punchHoles(TriSurface& s, int nHoles, double holeRadius, unsigned seed)
{
    if (s.triangles.empty() || nHoles <= 0) return;
    std::mt19937 rng(seed);
    std::uniform_int_distribution<label> pick(0, s.nTriangles() - 1);
    std::vector<Point> holeCentres;
    for (int h = 0; h < nHoles; ++h)
    {
        const auto& tri = s.triangles[pick(rng)];
        holeCentres.push_back(centroid(s, tri[0], tri[1], tri[2]));
    }
    std::vector<std::array<label, 3>> kept;
    std::vector<label> keptPatch;
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        const auto& tri = s.triangles[t];
        const Point g = centroid(s, tri[0], tri[1], tri[2]);
        const bool inHole =
            std::any_of(holeCentres.begin(), holeCentres.end(),
                        [&](const Point& c) { return (g - c).norm() < holeRadius; });
        if (!inHole)
        {
            kept.push_back(tri);
            keptPatch.push_back(s.trianglePatch[t]);
        }
    }
    s.triangles.swap(kept);
    s.trianglePatch.swap(keptPatch);
}

void flipRandomTriangles(TriSurface& s, double fraction, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (auto& tri : s.triangles)
    {
        if (u(rng) < fraction) std::swap(tri[1], tri[2]);
    }
}
} // namespace pm
