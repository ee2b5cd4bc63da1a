// toPolyMesh and the template quality figures. Triangles are matched by bucketing each
// tetrahedron face on its smallest vertex (a counting sort) and sorting the small
// buckets, so the cost is linear in the number of tetrahedra and the result does not
// depend on the thread count.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iomanip>
#include <memory>
#include <ostream>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "template/TetTemplate.hpp"

namespace pm
{
namespace
{
// Vertices of the face opposite vertex f, ordered so the normal points out of a
// positively oriented tetrahedron.
constexpr int tetFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

struct FaceEntry
{
    label b, c;    // the two larger vertices of the triangle
    label tetFace; // 4 * tet + face
    bool operator<(const FaceEntry& o) const
    {
        if (b != o.b)
        {
            return b < o.b;
        }
        if (c != o.c)
        {
            return c < o.c;
        }
        return tetFace < o.tetFace;
    }
};

constexpr label grain = 4096;
} // namespace

PolyMesh toPolyMesh(const TetTemplate& tt, const std::string& patchName)
{
    Timer timer;
    const label nTets = tt.nTets();
    const label nPoints = tt.nPoints();
    if (std::int64_t(nTets) * 4 > std::numeric_limits<label>::max())
    {
        fatal("toPolyMesh: too many tetrahedra for 32-bit face indices: " + std::to_string(nTets));
    }

    // Each triangle's vertices, sorted.
    auto sortedFace = [&](label t, int f)
    {
        const auto& tet = tt.tets[t];
        std::array<label, 3> v{tet[tetFace[f][0]], tet[tetFace[f][1]], tet[tetFace[f][2]]};
        if (v[0] > v[1]) std::swap(v[0], v[1]);
        if (v[1] > v[2]) std::swap(v[1], v[2]);
        if (v[0] > v[1]) std::swap(v[0], v[1]);
        return v;
    };

    // Counting sort of the 4 nTets faces on their smallest vertex.
    std::vector<label> bucketStart(std::size_t(nPoints) + 1, 0);
    tbb::parallel_for(tbb::blocked_range<label>(0, nTets, grain),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          for (label t = r.begin(); t < r.end(); ++t)
                          {
                              for (int f = 0; f < 4; ++f)
                              {
                                  const label a = sortedFace(t, f)[0];
                                  if (a < 0 || a >= nPoints)
                                  {
                                      fatal("toPolyMesh: tetrahedron " + std::to_string(t) +
                                            " has vertex " + std::to_string(a) + " out of range");
                                  }
                                  std::atomic_ref<label>(bucketStart[a + 1])
                                      .fetch_add(1, std::memory_order_relaxed);
                              }
                          }
                      });
    for (label p = 0; p < nPoints; ++p)
    {
        bucketStart[p + 1] += bucketStart[p];
    }
    // 4 tet + face per bucket slot (the vertices are looked up again when the bucket is
    // sorted: a third of the memory of storing them). Filled completely below.
    std::unique_ptr<label[]> entries(new label[4 * std::size_t(nTets)]);
    {
        std::vector<label> cursor(bucketStart.begin(), bucketStart.end() - 1);
        tbb::parallel_for(tbb::blocked_range<label>(0, nTets, grain),
                          [&](const tbb::blocked_range<label>& r)
                          {
                              for (label t = r.begin(); t < r.end(); ++t)
                              {
                                  for (int f = 0; f < 4; ++f)
                                  {
                                      const auto v = sortedFace(t, f);
                                      const label pos =
                                          std::atomic_ref<label>(cursor[v[0]])
                                              .fetch_add(1, std::memory_order_relaxed);
                                      entries[pos] = 4 * t + f;
                                  }
                              }
                          });
    }

    // Sort each bucket (a total order, so the fill order above does not matter) and pair
    // equal triangles: nbr[4 t + f] = the tetrahedron across face f, or -1.
    std::vector<label> nbr(4 * std::size_t(nTets), -1);
    std::atomic<label> badPoint{-1};
    tbb::parallel_for(tbb::blocked_range<label>(0, nPoints, grain),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          std::vector<FaceEntry> bucket;
                          for (label p = r.begin(); p < r.end(); ++p)
                          {
                              bucket.clear();
                              for (label e = bucketStart[p]; e < bucketStart[p + 1]; ++e)
                              {
                                  const auto v = sortedFace(entries[e] / 4, entries[e] % 4);
                                  bucket.push_back({v[1], v[2], entries[e]});
                              }
                              std::sort(bucket.begin(), bucket.end());
                              const auto first = bucket.begin();
                              const auto last = bucket.end();
                              for (auto it = first; it != last;)
                              {
                                  auto next = it + 1;
                                  while (next != last && next->b == it->b && next->c == it->c)
                                  {
                                      ++next;
                                  }
                                  const auto count = next - it;
                                  if (count == 2)
                                  {
                                      nbr[it->tetFace] = (it + 1)->tetFace / 4;
                                      nbr[(it + 1)->tetFace] = it->tetFace / 4;
                                  }
                                  else if (count > 2)
                                  {
                                      // Keep the smallest such point: the same message
                                      // for any thread count.
                                      label cur = badPoint.load();
                                      while ((cur < 0 || p < cur) &&
                                             !badPoint.compare_exchange_weak(cur, p))
                                      {
                                      }
                                  }
                                  it = next;
                              }
                          }
                      });
    entries.reset();
    if (badPoint >= 0)
    {
        fatal("toPolyMesh: a triangle at point " + std::to_string(badPoint.load()) +
              " is shared by more than two tetrahedra");
    }

    // Faces per cell: internal faces to higher cells (upper-triangular order), then the
    // boundary faces in cell order.
    std::vector<label> internalStart(std::size_t(nTets) + 1, 0),
        boundaryStart(std::size_t(nTets) + 1, 0);
    for (label t = 0; t < nTets; ++t)
    {
        int ni = 0, nb = 0;
        for (int f = 0; f < 4; ++f)
        {
            const label o = nbr[4 * std::size_t(t) + f];
            ni += o > t;
            nb += o < 0;
        }
        internalStart[t + 1] = internalStart[t] + ni;
        boundaryStart[t + 1] = boundaryStart[t] + nb;
    }
    const label nInternal = internalStart[nTets];
    const label nBoundary = boundaryStart[nTets];
    const label nFaces = nInternal + nBoundary;

    PolyMesh mesh;
    mesh.points = tt.points;
    mesh.faceOffsets.resize(std::size_t(nFaces) + 1);
    mesh.faceVertices.resize(3 * std::size_t(nFaces));
    mesh.owner.resize(nFaces);
    mesh.neighbour.resize(nInternal);
    tbb::parallel_for(tbb::blocked_range<label>(0, nFaces + 1, grain),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          for (label f = r.begin(); f < r.end(); ++f)
                          {
                              mesh.faceOffsets[f] = 3 * f;
                          }
                      });
    tbb::parallel_for(
        tbb::blocked_range<label>(0, nTets, grain),
        [&](const tbb::blocked_range<label>& r)
        {
            for (label t = r.begin(); t < r.end(); ++t)
            {
                const auto& tet = tt.tets[t];
                auto put = [&](label face, int f)
                {
                    for (int k = 0; k < 3; ++k)
                    {
                        mesh.faceVertices[3 * std::size_t(face) + k] = tet[tetFace[f][k]];
                    }
                    mesh.owner[face] = t;
                };
                // Owned internal faces sorted by neighbour (at most four).
                std::array<int, 4> order{0, 1, 2, 3};
                std::sort(order.begin(), order.end(),
                          [&](int x, int y)
                          { return nbr[4 * std::size_t(t) + x] < nbr[4 * std::size_t(t) + y]; });
                label face = internalStart[t];
                label bface = nInternal + boundaryStart[t];
                for (int f = 0; f < 4; ++f)
                {
                    const label o = nbr[4 * std::size_t(t) + f];
                    if (o < 0)
                    {
                        put(bface++, f);
                    }
                }
                for (const int f : order)
                {
                    const label o = nbr[4 * std::size_t(t) + f];
                    if (o > t)
                    {
                        put(face, f);
                        mesh.neighbour[face] = o;
                        ++face;
                    }
                }
            }
        });

    Patch patch;
    patch.name = patchName;
    patch.type = "patch";
    patch.start = nInternal;
    patch.size = nBoundary;
    mesh.patches.push_back(patch);
    mesh.setNCells(nTets);
    info() << "    Tet template as polyMesh: " << nTets << " cells, " << nFaces << " faces ("
           << nInternal << " internal, " << nBoundary << " boundary) in " << timer.seconds()
           << " s\n";
    return mesh;
}

TetTemplateQuality tetTemplateQuality(const TetTemplate& tt)
{
    struct Acc
    {
        double minDih = 180, maxDih = 0;
        double minVol = std::numeric_limits<double>::max();
        double maxVol = -std::numeric_limits<double>::max();
        double vol = 0;
        label nonPositive = 0;
        std::array<label, 9> hist{};
    };
    const label nTets = tt.nTets();
    // Fixed chunks combined in a fixed order, so the volume sum is the same for any
    // thread count.
    const Acc acc = tbb::parallel_deterministic_reduce(
        tbb::blocked_range<label>(0, nTets, grain), Acc{},
        [&](const tbb::blocked_range<label>& r, Acc a)
        {
            for (label t = r.begin(); t < r.end(); ++t)
            {
                const auto& tet = tt.tets[t];
                const Point* p[4] = {&tt.points[tet[0]], &tt.points[tet[1]], &tt.points[tet[2]],
                                     &tt.points[tet[3]]};
                const double v = (*p[1] - *p[0]).cross(*p[2] - *p[0]).dot(*p[3] - *p[0]) / 6.0;
                a.minVol = std::min(a.minVol, v);
                a.maxVol = std::max(a.maxVol, v);
                a.vol += v;
                a.nonPositive += v <= 0;
                Vector normal[4];
                for (int f = 0; f < 4; ++f)
                {
                    const Point& x = *p[tetFace[f][0]];
                    normal[f] = (*p[tetFace[f][1]] - x).cross(*p[tetFace[f][2]] - x);
                    normal[f] /= std::max(normal[f].norm(), VSMALL);
                }
                // The dihedral angle is 180 - acos(n_f . n_g), increasing in the cosine.
                double cMin = 1, cMax = -1;
                for (int f = 0; f < 4; ++f)
                {
                    for (int g = f + 1; g < 4; ++g)
                    {
                        const double c = normal[f].dot(normal[g]);
                        cMin = std::min(cMin, c);
                        cMax = std::max(cMax, c);
                    }
                }
                const double tetMin = 180.0 - std::acos(std::clamp(cMin, -1.0, 1.0)) * 180.0 / pi;
                const double tetMax = 180.0 - std::acos(std::clamp(cMax, -1.0, 1.0)) * 180.0 / pi;
                a.minDih = std::min(a.minDih, tetMin);
                a.maxDih = std::max(a.maxDih, tetMax);
                ++a.hist[std::clamp(int(tetMin / 10.0), 0, 8)];
            }
            return a;
        },
        [](Acc a, const Acc& b)
        {
            a.minDih = std::min(a.minDih, b.minDih);
            a.maxDih = std::max(a.maxDih, b.maxDih);
            a.minVol = std::min(a.minVol, b.minVol);
            a.maxVol = std::max(a.maxVol, b.maxVol);
            a.vol += b.vol;
            a.nonPositive += b.nonPositive;
            for (int k = 0; k < 9; ++k)
            {
                a.hist[k] += b.hist[k];
            }
            return a;
        },
        tbb::simple_partitioner());

    TetTemplateQuality q;
    q.nPoints = tt.nPoints();
    q.nTets = nTets;
    if (nTets > 0)
    {
        q.minDihedral = acc.minDih;
        q.maxDihedral = acc.maxDih;
        q.minVolume = acc.minVol;
        q.maxVolume = acc.maxVol;
    }
    q.totalVolume = acc.vol;
    q.nNonPositive = acc.nonPositive;
    q.minDihedralHistogram = acc.hist;
    return q;
}

void printTetTemplateQuality(const TetTemplate& tt, const TetTemplateQuality& q, std::ostream& os)
{
    os << "Tet template quality:\n"
       << "    points               : " << q.nPoints << '\n'
       << "    tetrahedra           : " << q.nTets << " (bcc " << tt.nBccTets << ", transition "
       << tt.nTransitionTets << ", boundary " << tt.nBoundaryTets << ")\n"
       << "    dihedral angle       : min " << std::fixed << std::setprecision(2) << q.minDihedral
       << " max " << q.maxDihedral << " degrees\n"
       << std::defaultfloat << std::setprecision(6) << "    tet volume           : min "
       << q.minVolume << " max " << q.maxVolume << " total " << q.totalVolume << '\n'
       << "    non-positive volume  : " << q.nNonPositive << '\n'
       << "    smallest dihedral per tet (degrees: count):";
    for (int k = 0; k < 9; ++k)
    {
        if (q.minDihedralHistogram[k] > 0)
        {
            os << ' ' << 10 * k << '-' << 10 * (k + 1) << ": " << q.minDihedralHistogram[k];
        }
    }
    os << '\n';
}
} // namespace pm
