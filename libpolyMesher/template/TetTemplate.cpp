// buildTetTemplate: the scheme is described in TetTemplate.hpp. Four passes over the
// leaves: neighbours (face types and edge midpoints), counts, point keys (sorted and
// numbered), tetrahedra.
#include "template/TetTemplate.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <memory>
#include <numeric>
#include <sstream>

#include "core/Error.hpp"
#include "core/Log.hpp"

namespace pm
{
namespace
{
using Key = std::uint64_t;

// Interleave the low 21 bits of x into every third bit.
inline std::uint64_t spreadBits(std::uint32_t x)
{
    std::uint64_t v = x & 0x1fffffu;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
}

inline std::uint32_t compactBits(std::uint64_t v)
{
    v &= 0x1249249249249249ull;
    v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ull;
    v = (v ^ (v >> 4)) & 0x100f00f00f00f00full;
    v = (v ^ (v >> 8)) & 0x1f0000ff0000ffull;
    v = (v ^ (v >> 16)) & 0x1f00000000ffffull;
    v = (v ^ (v >> 32)) & 0x1fffffull;
    return static_cast<std::uint32_t>(v);
}

inline Key mortonKey(std::uint32_t x, std::uint32_t y, std::uint32_t z)
{
    return spreadBits(x) | spreadBits(y) << 1 | spreadBits(z) << 2;
}

using Int3 = std::array<int, 3>;

// Local points of one leaf, coordinates in half leaf sizes from its min corner.
enum : int
{
    lpCorner = 0, // 8 corners, index bx + 2 by + 4 bz
    lpMid = 8,    // 12 edge midpoints, index 4 axis + bu + 2 bv (u = axis+1, v = axis+2)
    lpCentre = 20,
    lpFaceCentre = 21, // 6 faces, index 2 axis + side
    lpNbrCentre = 27,  // centre of the same-size neighbour across each face
    nLocalPoints = 33
};

// Face kinds (what lies across a face).
enum : std::uint8_t
{
    faceBoundary = 0, // no kept leaf: fan
    faceFiner = 1,    // kept leaves one level finer (some of the four): fan
    faceSame = 2,     // a kept leaf of the same size: octahedron
    faceCoarser = 3   // a kept leaf one level coarser: diagonal split
};

inline int edgeIndex(int axis, const Int3& bits)
{
    return 4 * axis + bits[(axis + 1) % 3] + 2 * bits[(axis + 2) % 3];
}

struct LocalTables
{
    std::array<Int3, nLocalPoints> coord{};
    std::array<std::array<int, 4>, 6> faceCorners{}; // cyclic corners of each face
    std::array<std::array<int, 4>, 6> faceEdges{};   // edge from faceCorners[k] to [k+1]

    LocalTables()
    {
        for (int c = 0; c < 8; ++c)
        {
            coord[lpCorner + c] = {2 * (c & 1), 2 * ((c >> 1) & 1), 2 * ((c >> 2) & 1)};
        }
        for (int e = 0; e < 12; ++e)
        {
            const int a = e / 4;
            Int3 p{};
            p[a] = 1;
            p[(a + 1) % 3] = 2 * (e & 1);
            p[(a + 2) % 3] = 2 * ((e >> 1) & 1);
            coord[lpMid + e] = p;
        }
        coord[lpCentre] = {1, 1, 1};
        for (int f = 0; f < 6; ++f)
        {
            const int a = f / 2, s = f & 1;
            Int3 p{1, 1, 1};
            p[a] = 2 * s;
            coord[lpFaceCentre + f] = p;
            p[a] = s ? 3 : -1;
            coord[lpNbrCentre + f] = p;

            const int u = (a + 1) % 3, v = (a + 2) % 3;
            const int cyc[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            for (int k = 0; k < 4; ++k)
            {
                Int3 bits{};
                bits[a] = s;
                bits[u] = cyc[k][0];
                bits[v] = cyc[k][1];
                faceCorners[f][k] = bits[0] + 2 * bits[1] + 4 * bits[2];
                // The edge to the next corner runs along u (k even) or v (k odd).
                faceEdges[f][k] = edgeIndex(k % 2 == 0 ? u : v, bits);
            }
        }
    }
};

const LocalTables& tables()
{
    static const LocalTables t;
    return t;
}

// Six times the signed volume, exact in small integers.
inline long orient(const Int3& a, const Int3& b, const Int3& c, const Int3& d)
{
    const long b0 = b[0] - a[0], b1 = b[1] - a[1], b2 = b[2] - a[2];
    const long c0 = c[0] - a[0], c1 = c[1] - a[1], c2 = c[2] - a[2];
    const long d0 = d[0] - a[0], d1 = d[1] - a[1], d2 = d[2] - a[2];
    return b0 * (c1 * d2 - c2 * d1) - b1 * (c0 * d2 - c2 * d0) + b2 * (c0 * d1 - c1 * d0);
}

std::string leafText(const OctreeLeaves& leaves, label l)
{
    const LeafCoord& c = leaves.leaves[l];
    std::ostringstream os;
    os << "leaf " << l << " (level " << int(c.level) << ", " << c.i << ' ' << c.j << ' ' << c.k
       << ')';
    return os.str();
}

// Kept leaves sorted by the Morton key of their min corner at the finest level; finds
// the leaf containing a finest-level cell by a galloping search from a nearby position.
class LeafLocator
{
public:
    LeafLocator(const OctreeLeaves& leaves, int maxLevel) : maxLevel_(maxLevel)
    {
        const label n = leaves.size();
        start_.resize(n);
        level_.resize(n);
        tbb::parallel_for(tbb::blocked_range<label>(0, n),
                          [&](const tbb::blocked_range<label>& r)
                          {
                              for (label l = r.begin(); l < r.end(); ++l)
                              {
                                  const LeafCoord& c = leaves.leaves[l];
                                  const int d = maxLevel - c.level;
                                  start_[l] = mortonKey(c.i << d, c.j << d, c.k << d);
                                  level_[l] = c.level;
                              }
                          });
        bool sorted = true;
        for (label l = 1; l < n && sorted; ++l)
        {
            sorted = start_[l - 1] < start_[l];
        }
        if (!sorted)
        {
            // Not in our Morton order: keep a permutation (ties broken by index).
            leafOf_.resize(n);
            std::iota(leafOf_.begin(), leafOf_.end(), 0);
            tbb::parallel_sort(leafOf_.begin(), leafOf_.end(),
                               [&](label a, label b)
                               { return start_[a] != start_[b] ? start_[a] < start_[b] : a < b; });
            std::vector<Key> s(n);
            std::vector<std::uint8_t> lv(n);
            posOf_.resize(n);
            for (label p = 0; p < n; ++p)
            {
                s[p] = start_[leafOf_[p]];
                lv[p] = level_[leafOf_[p]];
                posOf_[leafOf_[p]] = p;
            }
            start_.swap(s);
            level_.swap(lv);
        }
        for (label p = 1; p < n; ++p)
        {
            if (start_[p - 1] + span(p - 1) > start_[p])
            {
                fatal("buildTetTemplate: octree leaves overlap: " + leafText(leaves, leaf(p - 1)) +
                      " and " + leafText(leaves, leaf(p)));
            }
        }
    }

    label leaf(label pos) const { return leafOf_.empty() ? pos : leafOf_[pos]; }
    label pos(label leaf) const { return posOf_.empty() ? leaf : posOf_[leaf]; }
    int level(label pos) const { return level_[pos]; }

    // Position of the leaf containing finest cell (x, y, z), or -1; coordinates may be
    // out of range (then -1).
    label find(std::int64_t x, std::int64_t y, std::int64_t z, label hint) const
    {
        const std::int64_t limit = std::int64_t(1) << maxLevel_;
        if (x < 0 || y < 0 || z < 0 || x >= limit || y >= limit || z >= limit)
        {
            return -1;
        }
        const Key m = mortonKey(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
        const label n = static_cast<label>(start_.size());
        // Galloping search for the last start <= m, from hint.
        label lo, hi; // start_[lo] <= m < start_[hi] (hi may be n, lo may be -1)
        if (start_[hint] <= m)
        {
            lo = hint;
            label step = 1;
            hi = hint + 1;
            while (hi < n && start_[hi] <= m)
            {
                lo = hi;
                step *= 2;
                hi = std::min<label>(n, hint + step);
            }
        }
        else
        {
            hi = hint;
            label step = 1;
            lo = hint - 1;
            while (lo >= 0 && start_[lo] > m)
            {
                hi = lo;
                step *= 2;
                lo = std::max<label>(-1, hint - step);
            }
        }
        while (hi - lo > 1)
        {
            const label mid = lo + (hi - lo) / 2;
            if (start_[mid] <= m)
            {
                lo = mid;
            }
            else
            {
                hi = mid;
            }
        }
        if (lo < 0 || m >= start_[lo] + span(lo))
        {
            return -1;
        }
        return lo;
    }

private:
    Key span(label pos) const { return Key(1) << (3 * (maxLevel_ - level_[pos])); }

    int maxLevel_;
    std::vector<Key> start_;
    std::vector<std::uint8_t> level_;
    std::vector<label> leafOf_, posOf_;
};

struct PointEntry
{
    Key key;
    label slot;
    bool operator<(const PointEntry& o) const { return key != o.key ? key < o.key : slot < o.slot; }
};

constexpr label grain = 1024;
} // namespace

TetTemplate buildTetTemplate(const OctreeLeaves& leaves)
{
    Timer timer;
    TetTemplate result;
    const label n = leaves.size();
    if (n == 0)
    {
        return result;
    }
    if (!leaves.status.empty() && leaves.status.size() != leaves.leaves.size())
    {
        fatal("buildTetTemplate: " + std::to_string(leaves.leaves.size()) + " leaves but " +
              std::to_string(leaves.status.size()) + " status entries");
    }
    if (n > (std::numeric_limits<label>::max() - 64) / 10)
    {
        fatal("buildTetTemplate: too many leaves for 32-bit indices: " + std::to_string(n));
    }
    int maxLevel = 0;
    for (label l = 0; l < n; ++l)
    {
        const LeafCoord& c = leaves.leaves[l];
        if (c.level > maxTemplateLevel)
        {
            fatal("buildTetTemplate: " + leafText(leaves, l) + " is deeper than level " +
                  std::to_string(maxTemplateLevel) + ", the deepest the template supports");
        }
        const std::uint32_t limit = 1u << c.level;
        if (c.i >= limit || c.j >= limit || c.k >= limit)
        {
            fatal("buildTetTemplate: " + leafText(leaves, l) +
                  " lies outside the root box (coordinates must be below 2^level)");
        }
        maxLevel = std::max<int>(maxLevel, c.level);
    }

    const LocalTables& T = tables();
    const LeafLocator locator(leaves, maxLevel);

    // Pass 1: what lies across each face, and which edge midpoints are vertices (as the
    // corner slot 8 * leaf + corner of a finer leaf that has it as a corner).
    std::vector<std::uint8_t> faceKind(6 * std::size_t(n));
    std::vector<label> faceNbr(6 * std::size_t(n), -1);
    std::vector<label> edgeMid(12 * std::size_t(n), -1);
    // For faces with finer leaves across: which quarters (bit u + 2 v) hold a kept leaf.
    std::vector<std::uint8_t> faceQuarters(6 * std::size_t(n), 0);
    {
        Progress progress("tet template neighbours", n);
        tbb::parallel_for(
            tbb::blocked_range<label>(0, n, grain),
            [&](const tbb::blocked_range<label>& r)
            {
                for (label l = r.begin(); l < r.end(); ++l)
                {
                    const LeafCoord& c = leaves.leaves[l];
                    const int L = c.level;
                    const int d = maxLevel - L;
                    const std::int64_t S = std::int64_t(1) << d;
                    const std::array<std::int64_t, 3> I{
                        std::int64_t(c.i) << d, std::int64_t(c.j) << d, std::int64_t(c.k) << d};
                    const label hint = locator.pos(l);
                    auto findCell = [&](const std::array<std::int64_t, 3>& x)
                    { return locator.find(x[0], x[1], x[2], hint); };
                    auto unbalanced = [&](label pos)
                    {
                        fatal("buildTetTemplate: octree not 2:1 balanced: " + leafText(leaves, l) +
                              " touches " + leafText(leaves, locator.leaf(pos)));
                    };

                    for (int f = 0; f < 6; ++f)
                    {
                        const int a = f / 2, s = f & 1;
                        const int u = (a + 1) % 3, v = (a + 2) % 3;
                        std::array<std::int64_t, 3> x = I;
                        x[a] = s ? I[a] + S : I[a] - 1;
                        const label pos = findCell(x);
                        std::uint8_t kind = faceBoundary;
                        if (pos >= 0 && locator.level(pos) <= L)
                        {
                            if (locator.level(pos) == L)
                            {
                                kind = faceSame;
                                faceNbr[6 * std::size_t(l) + f] = locator.leaf(pos);
                            }
                            else if (locator.level(pos) == L - 1)
                            {
                                kind = faceCoarser;
                                faceNbr[6 * std::size_t(l) + f] = locator.leaf(pos);
                            }
                            else
                            {
                                unbalanced(pos);
                            }
                        }
                        else if (d > 0)
                        {
                            // Finer leaves or none: look at each quarter of the face.
                            for (int q = 0; q < 4; ++q)
                            {
                                std::array<std::int64_t, 3> y = x;
                                y[u] += (q & 1) * (S / 2);
                                y[v] += (q >> 1) * (S / 2);
                                const label p = q == 0 ? pos : findCell(y);
                                if (p < 0)
                                {
                                    continue;
                                }
                                if (locator.level(p) != L + 1)
                                {
                                    unbalanced(p);
                                }
                                kind = faceFiner;
                                faceQuarters[6 * std::size_t(l) + f] |= std::uint8_t(1u << q);
                            }
                        }
                        else if (pos >= 0)
                        {
                            unbalanced(pos);
                        }
                        faceKind[6 * std::size_t(l) + f] = kind;
                    }

                    // 2:1 balance across edges and corners: the neighbours of this leaf's
                    // size diagonally across each edge and corner must not lie in a leaf
                    // more than one level coarser. With the face neighbours above, every
                    // leaf two or more levels coarser that touches this one is found.
                    for (int dz = -1; dz <= 1; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx)
                            {
                                if ((dx != 0) + (dy != 0) + (dz != 0) < 2)
                                {
                                    continue;
                                }
                                const int dir[3] = {dx, dy, dz};
                                std::array<std::int64_t, 3> x;
                                for (int k = 0; k < 3; ++k)
                                {
                                    x[k] = dir[k] < 0 ? I[k] - 1 : dir[k] > 0 ? I[k] + S : I[k];
                                }
                                const label p = findCell(x);
                                if (p >= 0 && locator.level(p) < L - 1)
                                {
                                    unbalanced(p);
                                }
                            }

                    if (d > 0)
                    {
                        for (int e = 0; e < 12; ++e)
                        {
                            const int a = e / 4, u = (a + 1) % 3, v = (a + 2) % 3;
                            const int bu = e & 1, bv = (e >> 1) & 1;
                            std::array<std::int64_t, 3> m;
                            m[a] = I[a] + S / 2;
                            m[u] = I[u] + bu * S;
                            m[v] = I[v] + bv * S;
                            // The three quadrants around the edge other than this leaf's.
                            const int quadrants[3][2] = {{bu, 1 - bv}, {1 - bu, bv}, {bu, bv}};
                            const int acrossFace[3] = {2 * u + bu, 2 * v + bv, -1};
                            for (int q = 0; q < 3; ++q)
                            {
                                if (acrossFace[q] >= 0)
                                {
                                    const std::uint8_t k =
                                        faceKind[6 * std::size_t(l) + acrossFace[q]];
                                    if (k == faceSame || k == faceCoarser)
                                    {
                                        continue;
                                    }
                                }
                                // The cells on both sides of the midpoint along the edge:
                                // finer leaves there are different leaves, and either may
                                // be missing from the kept ones.
                                std::array<std::int64_t, 3> x = m;
                                x[u] = quadrants[q][0] ? m[u] : m[u] - 1;
                                x[v] = quadrants[q][1] ? m[v] : m[v] - 1;
                                label p = findCell(x);
                                if (p < 0)
                                {
                                    x[a] = m[a] - 1;
                                    p = findCell(x);
                                }
                                if (p < 0 || locator.level(p) <= L)
                                {
                                    continue;
                                }
                                if (locator.level(p) > L + 1)
                                {
                                    unbalanced(p);
                                }
                                const label X = locator.leaf(p);
                                const LeafCoord& xc = leaves.leaves[X];
                                const int dx = maxLevel - xc.level;
                                const std::array<std::int64_t, 3> XI{std::int64_t(xc.i) << dx,
                                                                     std::int64_t(xc.j) << dx,
                                                                     std::int64_t(xc.k) << dx};
                                int corner = 0;
                                for (int k = 0; k < 3; ++k)
                                {
                                    corner |= int(m[k] != XI[k]) << k;
                                }
                                edgeMid[12 * std::size_t(l) + e] = 8 * X + corner;
                                break;
                            }
                        }
                        // A coarser neighbour face must have no midpoints on its edges.
                        for (int f = 0; f < 6; ++f)
                        {
                            if (faceKind[6 * std::size_t(l) + f] != faceCoarser)
                            {
                                continue;
                            }
                            for (int k = 0; k < 4; ++k)
                            {
                                const label slot = edgeMid[12 * std::size_t(l) + T.faceEdges[f][k]];
                                if (slot >= 0)
                                {
                                    fatal("buildTetTemplate: octree not 2:1 balanced: " +
                                          leafText(leaves, slot / 8) + " touches " +
                                          leafText(leaves, faceNbr[6 * std::size_t(l) + f]));
                                }
                            }
                        }
                    }
                }
                progress.advance(r.size());
            });
    }

    // Pass 2: tetrahedra and fan face centres per leaf.
    auto segments = [&](label l, int f)
    {
        int s = 4;
        for (int k = 0; k < 4; ++k)
        {
            s += edgeMid[12 * std::size_t(l) + T.faceEdges[f][k]] >= 0;
        }
        return s;
    };
    // The polyline around face f (local corners and existing midpoints), in order.
    auto polyline = [&](label l, int f, std::array<int, 8>& pts)
    {
        int np = 0;
        for (int k = 0; k < 4; ++k)
        {
            pts[np++] = lpCorner + T.faceCorners[f][k];
            const int e = T.faceEdges[f][k];
            if (edgeMid[12 * std::size_t(l) + e] >= 0)
            {
                pts[np++] = lpMid + e;
            }
        }
        return np;
    };
    // Whether the fan triangle on segment (pa, pb) of fan face f is on the boundary: no
    // kept leaf across, or its quarter of the face holds none. A segment from corner to
    // corner spans two quarters; neither holds a kept leaf (it would own the midpoint).
    auto boundarySegment = [&](label l, int f, int pa, int pb)
    {
        if (faceKind[6 * std::size_t(l) + f] == faceBoundary)
        {
            return true;
        }
        if (pa >= lpMid && pb >= lpMid)
        {
            return false; // two midpoints never share a segment
        }
        if (pa < lpMid && pb < lpMid)
        {
            return true;
        }
        const Int3& corner = T.coord[pa < lpMid ? pa : pb];
        const int a = f / 2;
        const int q = corner[(a + 1) % 3] / 2 + corner[(a + 2) % 3];
        return !(faceQuarters[6 * std::size_t(l) + f] >> q & 1);
    };
    std::vector<label> tetOffset(n + 1, 0), fanOffset(n + 1, 0), boundaryOffset(n + 1, 0);
    std::array<std::int64_t, 3> kindCount{0, 0, 0}; // bcc, transition, boundary
    for (label l = 0; l < n; ++l)
    {
        int nt = 0, nf = 0, nb = 0;
        for (int f = 0; f < 6; ++f)
        {
            switch (faceKind[6 * std::size_t(l) + f])
            {
            case faceSame:
                if (f & 1)
                {
                    const int s = segments(l, f);
                    nt += s;
                    kindCount[0] += s;
                }
                break;
            case faceCoarser:
                nt += 2;
                kindCount[1] += 2;
                break;
            default:
            {
                std::array<int, 8> pts;
                const int s = polyline(l, f, pts);
                nt += s;
                ++nf;
                kindCount[faceKind[6 * std::size_t(l) + f] == faceFiner ? 1 : 2] += s;
                for (int k = 0; k < s; ++k)
                {
                    nb += boundarySegment(l, f, pts[k], pts[(k + 1) % s]);
                }
            }
            }
        }
        if (std::int64_t(tetOffset[l]) + nt > std::numeric_limits<label>::max())
        {
            fatal("buildTetTemplate: more tetrahedra than 32-bit indices allow");
        }
        tetOffset[l + 1] = tetOffset[l] + nt;
        fanOffset[l + 1] = fanOffset[l] + nf;
        boundaryOffset[l + 1] = boundaryOffset[l] + nb;
    }
    const label nTets = tetOffset[n];
    const label nFans = fanOffset[n];

    // Pass 3: point keys (Morton code of coordinates in half finest leaf sizes), sorted
    // with their slots; equal keys are one point.
    const std::size_t nSlots = 9 * std::size_t(n) + nFans;
    std::vector<label> pointOfSlot(nSlots);
    {
        // Filled completely below: no zero-initialisation.
        std::unique_ptr<PointEntry[]> entries(new PointEntry[nSlots]);
        tbb::parallel_for(tbb::blocked_range<label>(0, n, grain),
                          [&](const tbb::blocked_range<label>& r)
                          {
                              for (label l = r.begin(); l < r.end(); ++l)
                              {
                                  const LeafCoord& c = leaves.leaves[l];
                                  const int d = maxLevel - c.level;
                                  const std::uint32_t S2 = 2u
                                                           << d; // leaf size in half finest sizes
                                  const std::uint32_t X[3] = {c.i * S2, c.j * S2, c.k * S2};
                                  for (int k = 0; k < 8; ++k)
                                  {
                                      entries[8 * std::size_t(l) + k] = {
                                          mortonKey(X[0] + (k & 1) * S2, X[1] + ((k >> 1) & 1) * S2,
                                                    X[2] + ((k >> 2) & 1) * S2),
                                          8 * l + k};
                                  }
                                  const std::uint32_t h = S2 / 2;
                                  entries[8 * std::size_t(n) + l] = {
                                      mortonKey(X[0] + h, X[1] + h, X[2] + h), 8 * n + l};
                                  label slot = 9 * n + fanOffset[l];
                                  for (int f = 0; f < 6; ++f)
                                  {
                                      const std::uint8_t kind = faceKind[6 * std::size_t(l) + f];
                                      if (kind != faceBoundary && kind != faceFiner)
                                      {
                                          continue;
                                      }
                                      std::uint32_t p[3] = {X[0] + h, X[1] + h, X[2] + h};
                                      p[f / 2] = X[f / 2] + (f & 1) * S2;
                                      entries[slot] = {mortonKey(p[0], p[1], p[2]), slot};
                                      ++slot;
                                  }
                              }
                          });
        tbb::parallel_sort(entries.get(), entries.get() + nSlots);

        label nPoints = 0;
        for (std::size_t e = 0; e < nSlots; ++e)
        {
            if (e > 0 && entries[e].key != entries[e - 1].key)
            {
                ++nPoints;
            }
            pointOfSlot[entries[e].slot] = nPoints;
        }
        ++nPoints;
        result.points.resize(nPoints);
        const double h2 = leaves.rootSize / double(std::uint64_t(2) << maxLevel);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nSlots, 4 * grain),
                          [&](const tbb::blocked_range<std::size_t>& r)
                          {
                              for (std::size_t e = r.begin(); e < r.end(); ++e)
                              {
                                  if (e > 0 && entries[e].key == entries[e - 1].key)
                                  {
                                      continue;
                                  }
                                  const Key k = entries[e].key;
                                  result.points[pointOfSlot[entries[e].slot]] =
                                      leaves.origin + h2 * Point(compactBits(k),
                                                                 compactBits(k >> 1),
                                                                 compactBits(k >> 2));
                              }
                          });
    }

    // Pass 4: the tetrahedra, leaf by leaf, each leaf's faces in order.
    result.tets.resize(nTets);
    result.tetLeaf.resize(nTets);
    result.boundaryTriangles.resize(boundaryOffset[n]);
    tbb::parallel_for(
        tbb::blocked_range<label>(0, n, grain),
        [&](const tbb::blocked_range<label>& r)
        {
            std::array<label, nLocalPoints> global;
            for (label l = r.begin(); l < r.end(); ++l)
            {
                global.fill(-1);
                for (int k = 0; k < 8; ++k)
                {
                    global[lpCorner + k] = pointOfSlot[8 * std::size_t(l) + k];
                }
                for (int e = 0; e < 12; ++e)
                {
                    const label slot = edgeMid[12 * std::size_t(l) + e];
                    if (slot >= 0)
                    {
                        global[lpMid + e] = pointOfSlot[slot];
                    }
                }
                global[lpCentre] = pointOfSlot[8 * std::size_t(n) + l];
                label fanSlot = 9 * n + fanOffset[l];

                label t = tetOffset[l];
                label b = boundaryOffset[l];
                auto emit = [&](int p0, int p1, int p2, int p3)
                {
                    const long o = orient(T.coord[p0], T.coord[p1], T.coord[p2], T.coord[p3]);
                    if (o == 0)
                    {
                        fatal("buildTetTemplate: internal error: flat tetrahedron in " +
                              leafText(leaves, l));
                    }
                    if (o < 0)
                    {
                        std::swap(p2, p3);
                    }
                    result.tets[t] = {global[p0], global[p1], global[p2], global[p3]};
                    result.tetLeaf[t] = l;
                    ++t;
                };

                const LeafCoord& c = leaves.leaves[l];
                for (int f = 0; f < 6; ++f)
                {
                    const std::uint8_t kind = faceKind[6 * std::size_t(l) + f];
                    std::array<int, 8> pts;
                    if (kind == faceSame)
                    {
                        if (!(f & 1))
                        {
                            continue; // made by the neighbour below
                        }
                        global[lpNbrCentre + f] =
                            pointOfSlot[8 * std::size_t(n) + faceNbr[6 * std::size_t(l) + f]];
                        const int np = polyline(l, f, pts);
                        for (int k = 0; k < np; ++k)
                        {
                            emit(lpCentre, lpNbrCentre + f, pts[k], pts[(k + 1) % np]);
                        }
                    }
                    else if (kind == faceCoarser)
                    {
                        // The coarse face's centre is the corner of this face at the middle
                        // of the parent: the far side along each tangential axis where this
                        // leaf is the lower child, the near side where it is the upper one.
                        const int a = f / 2;
                        const std::uint32_t ijk[3] = {c.i, c.j, c.k};
                        Int3 bits{};
                        bits[a] = f & 1;
                        for (int t2 = 1; t2 <= 2; ++t2)
                        {
                            const int ax = (a + t2) % 3;
                            bits[ax] = (ijk[ax] & 1) ? 0 : 1;
                        }
                        const int q = bits[0] + 2 * bits[1] + 4 * bits[2];
                        int kq = 0;
                        while (T.faceCorners[f][kq] != q)
                        {
                            ++kq;
                        }
                        const int q0 = lpCorner + q;
                        const int q1 = lpCorner + T.faceCorners[f][(kq + 1) % 4];
                        const int q2 = lpCorner + T.faceCorners[f][(kq + 2) % 4];
                        const int q3 = lpCorner + T.faceCorners[f][(kq + 3) % 4];
                        emit(lpCentre, q0, q1, q2);
                        emit(lpCentre, q0, q2, q3);
                    }
                    else
                    {
                        global[lpFaceCentre + f] = pointOfSlot[fanSlot++];
                        const int np = polyline(l, f, pts);
                        for (int k = 0; k < np; ++k)
                        {
                            emit(lpCentre, lpFaceCentre + f, pts[k], pts[(k + 1) % np]);
                            if (boundarySegment(l, f, pts[k], pts[(k + 1) % np]))
                            {
                                // The face opposite the leaf centre, outward.
                                const auto& tet = result.tets[t - 1];
                                result.boundaryTriangles[b++] = {tet[1], tet[2], tet[3]};
                            }
                        }
                    }
                }
            }
        });

    result.nBccTets = static_cast<label>(kindCount[0]);
    result.nTransitionTets = static_cast<label>(kindCount[1]);
    result.nBoundaryTets = static_cast<label>(kindCount[2]);
    info() << "    Tet template: " << result.nTets() << " tetrahedra (bcc " << result.nBccTets
           << ", transition " << result.nTransitionTets << ", boundary " << result.nBoundaryTets
           << "), " << result.nPoints() << " points from " << n << " leaves in " << timer.seconds()
           << " s, peak memory " << formatBytes(peakMemoryBytes()) << '\n';
    return result;
}
} // namespace pm
