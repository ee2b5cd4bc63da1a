#include "layers/BoundaryLayers.hpp"

#include <algorithm>
#include <cmath>
#include <regex>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "fitting/Orthogonaliser.hpp"
#include "fitting/OrthogonalityPolish.hpp"
#include "layers/SurfaceOrthogonaliser.hpp"
#include "quality/MeshGeometry.hpp"

namespace pm
{
namespace
{
void readPatchSettings(const Dictionary& d, PatchLayerSettings& s)
{
    auto where = [&](const char* key)
    {
        const Entry* e = d.find(key);
        return e ? e->file() + ":" + std::to_string(e->line()) : std::string("boundaryLayers");
    };
    if (d.found("nLayers")) s.nLayers = d.get<label>("nLayers");
    if (d.found("thicknessRatio")) s.thicknessRatio = d.get<double>("thicknessRatio");
    if (d.found("maxFirstLayerThickness"))
    {
        s.maxFirstLayerThickness = d.get<double>("maxFirstLayerThickness");
    }
    if (s.nLayers < 0)
    {
        fatal(where("nLayers") + ": boundaryLayers nLayers " + std::to_string(s.nLayers) +
              " must be 0 or more");
    }
    if (!(s.thicknessRatio >= 1.0 && s.thicknessRatio <= 10.0))
    {
        fatal(where("thicknessRatio") + ": boundaryLayers thicknessRatio " +
              std::to_string(s.thicknessRatio) + " must be between 1 and 10");
    }
    if (!(s.maxFirstLayerThickness > 0.0))
    {
        fatal(where("maxFirstLayerThickness") +
              ": boundaryLayers maxFirstLayerThickness must be positive");
    }
}

struct EdgeUse
{
    label lo, hi, face; // face: index into the boundary face list
    bool operator<(const EdgeUse& o) const
    {
        return lo != o.lo ? lo < o.lo : (hi != o.hi ? hi < o.hi : face < o.face);
    }
};

struct NewFace
{
    label owner, neighbour, patch, seq, vStart, vCount;
};

// OpenFOAM's face skewness (quality/MeshGeometry), internal or boundary face.
double skewnessOf(const PolyMesh& m, label f, const Point& fc, const Vector& area,
                  const Point& ownCentre, const Point* neiCentre)
{
    return neiCentre ? faceSkewness(m, f, fc, area, ownCentre, *neiCentre)
                     : boundaryFaceSkewness(m, f, fc, area, ownCentre);
}
// Cosine of the non-orthogonality of a face with area vector a and centre line d.
double cosineOf(const Vector& a, const Vector& d)
{
    return a.dot(d) / (a.norm() * d.norm() + VSMALL);
}

// Cosine of the non-orthogonality and skewness of every internal face, by checkMesh's
// definitions; optionally the skewness of every boundary face too, and whether a face's
// pyramids (face centre and area against its cells' centres) are not positive.
void internalFaceFigures(const PolyMesh& m, const CellFaceAddressing& cells,
                         std::vector<double>& cosine, std::vector<double>& skewness,
                         std::vector<double>* boundarySkewness = nullptr,
                         std::vector<char>* badPyramid = nullptr)
{
    std::vector<Point> fc, cc;
    std::vector<Vector> fa;
    std::vector<scalar> cv;
    computeFaceGeometry(m, fc, fa);
    computeCellGeometry(m, cells, fc, fa, cc, cv);
    const label nI = m.nInternalFaces();
    cosine.resize(nI);
    skewness.resize(nI);
    tbb::parallel_for(label(0), nI,
                      [&](label f)
                      {
                          const Point &co = cc[m.owner[f]], &cn = cc[m.neighbour[f]];
                          cosine[f] = cosineOf(fa[f], cn - co);
                          skewness[f] = faceSkewness(m, f, fc[f], fa[f], co, cn);
                      });
    if (badPyramid)
    {
        badPyramid->assign(m.nFaces(), 0);
        tbb::parallel_for(label(0), m.nFaces(),
                          [&](label f)
                          {
                              const double tol = 1e-12 * fa[f].squaredNorm();
                              bool bad = fa[f].dot(fc[f] - cc[m.owner[f]]) <= tol;
                              if (f < nI)
                                  bad = bad || fa[f].dot(fc[f] - cc[m.neighbour[f]]) >= -tol;
                              (*badPyramid)[f] = bad;
                          });
    }
    if (!boundarySkewness) return;
    boundarySkewness->resize(m.nBoundaryFaces());
    tbb::parallel_for(label(0), m.nBoundaryFaces(),
                      [&](label b)
                      {
                          const label f = nI + b;
                          (*boundarySkewness)[b] =
                              boundaryFaceSkewness(m, f, fc[f], fa[f], cc[m.owner[f]]);
                      });
}

// Per point, whether it is on a boundary face.
std::vector<char> boundaryPoints(const PolyMesh& m)
{
    std::vector<char> on(m.nPoints(), 0);
    for (label f = m.nInternalFaces(); f < m.nFaces(); ++f)
    {
        for (label v : m.face(f)) on[v] = 1;
    }
    return on;
}

// Spreads the inward move of the layered points (rank >= 0; their innermost points keep
// their indices in out) over nRings rings of interior points (on no boundary face) behind
// them, by mesh edges: each ring point moves by the average of its neighbours' moves,
// weighted by 1 / edge length (Gauss-Seidel sweeps), the layered points' moves held and
// the points past the last ring, or on other boundary faces, held in place. On a line of
// points that is a move falling linearly with the distance: the squeeze spread evenly.
// Then, as checkMesh would see them, a face that comes out with a pyramid not positive, or
// beyond the bounds and worse than before, puts the spread points of its cells back (all
// of them after a few rounds). Returns the points moved and put back.
std::pair<label, label> spreadSqueeze(PolyMesh& out, const PolyMesh& mesh,
                                      const std::vector<label>& rank, int nRings, double cosLimit,
                                      double maxSkewness)
{
    const label nP = mesh.nPoints();
    std::vector<char> seed(nP, 0);
    for (label v = 0; v < nP; ++v) seed[v] = rank[v] >= 0;
    std::vector<label> ringPoints;
    {
        const std::vector<signed char> ring = edgeRings(mesh, seed, boundaryPoints(mesh), nRings);
        for (label v = 0; v < nP; ++v)
            if (ring[v] > 0) ringPoints.push_back(v);
    }
    std::vector<char>().swap(seed);
    if (ringPoints.empty()) return {0, 0};
    std::vector<label> index(nP, -1);
    for (std::size_t i = 0; i < ringPoints.size(); ++i)
        index[ringPoints[i]] = static_cast<label>(i);
    std::vector<std::pair<label, label>> links; // (ring point index, any neighbour)
    // Each edge is in several faces: the duplicates go chunk by chunk (neighbouring faces are
    // mostly in one chunk), so the list never holds them all at once.
    std::size_t unique = 0;
    auto dedupe = [&](std::size_t from)
    {
        std::sort(links.begin() + from, links.end());
        links.erase(std::unique(links.begin() + from, links.end()), links.end());
    };
    for (label f = 0; f < mesh.nFaces(); ++f)
    {
        auto fv = mesh.face(f);
        const std::size_t n = fv.size();
        for (std::size_t j = 0; j < n; ++j)
        {
            const label a = fv[j], b = fv[(j + 1) % n];
            if (index[a] >= 0) links.push_back({index[a], b});
            if (index[b] >= 0) links.push_back({index[b], a});
        }
        if (links.size() - unique > 65536)
        {
            dedupe(unique);
            unique = links.size();
        }
    }
    dedupe(0);
    links.shrink_to_fit();
    std::vector<Vector> move(ringPoints.size(), Vector::Zero());
    for (int sweep = 0; sweep < 4 * nRings + 8; ++sweep)
    {
        for (std::size_t k = 0; k < links.size();)
        {
            const label i = links[k].first;
            Vector sum = Vector::Zero();
            double wsum = 0.0;
            for (; k < links.size() && links[k].first == i; ++k)
            {
                const label q = links[k].second;
                const Vector m = rank[q] >= 0    ? Vector(out.points[q] - mesh.points[q])
                                 : index[q] >= 0 ? move[index[q]]
                                                 : Vector::Zero();
                const double w =
                    1.0 / ((mesh.points[q] - mesh.points[ringPoints[i]]).norm() + VSMALL);
                sum += w * m;
                wsum += w;
            }
            move[i] = sum / wsum;
        }
    }
    // Not held while the cells are checked (the layers' memory peak is near).
    std::vector<std::pair<label, label>>().swap(links);
    std::vector<label>().swap(index);
    const CellFaceAddressing cells = makeCellFaceAddressing(out);
    std::vector<double> cosPre, skewPre, boundarySkewPre;
    internalFaceFigures(out, cells, cosPre, skewPre, &boundarySkewPre);
    std::vector<char> spread(nP, 0);
    for (label p : ringPoints) spread[p] = 1;
    for (std::size_t i = 0; i < ringPoints.size(); ++i)
        out.points[ringPoints[i]] = mesh.points[ringPoints[i]] + move[i];
    label nMoved = 0, nBackTotal = 0;
    for (label v = 0; v < nP; ++v) nMoved += spread[v] && out.points[v] != mesh.points[v];
    std::vector<double> cosNow, skewNow, boundarySkewNow;
    std::vector<char> badPyramid, restore(nP, 0);
    for (int round = 0;; ++round)
    {
        internalFaceFigures(out, cells, cosNow, skewNow, &boundarySkewNow, &badPyramid);
        std::fill(restore.begin(), restore.end(), 0);
        label nBad = 0;
        const label nI = out.nInternalFaces();
        for (label f = 0; f < out.nFaces(); ++f)
        {
            bool bad = badPyramid[f];
            if (f < nI)
            {
                bad = bad || cosNow[f] < std::min(cosLimit, cosPre[f]) - 1e-12 ||
                      skewNow[f] > std::max(maxSkewness, skewPre[f]) + 1e-12;
            }
            else
            {
                bad = bad || boundarySkewNow[f - nI] >
                                 std::max(maxSkewness, boundarySkewPre[f - nI]) + 1e-12;
            }
            if (!bad) continue;
            ++nBad;
            for (label c : {out.owner[f], f < nI ? out.neighbour[f] : out.owner[f]})
            {
                for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                {
                    for (label v : out.face(*fp))
                    {
                        if (v < nP && spread[v]) restore[v] = 1;
                    }
                }
            }
        }
        if (nBad == 0) break;
        label nBack = 0;
        for (std::size_t i = 0; i < ringPoints.size(); ++i)
        {
            const label v = ringPoints[i];
            const bool back = restore[v] || round >= 8;
            if (back && out.points[v] != mesh.points[v])
            {
                out.points[v] = mesh.points[v];
                ++nBack;
            }
        }
        nBackTotal += nBack;
        if (nBack == 0) break;
    }
    // The spread is kept only if the faces it changed are more orthogonal in all (1 - cos
    // summed): on a regular mesh squeezing a few more cells a little can cost more than the
    // first cells gain (a shaken box of cubes), behind a fitted boundary it gains (thin cells).
    double change = 0.0; // cosNow is the figures of the points as they are now
    for (label f = 0; f < out.nInternalFaces(); ++f) change += cosPre[f] - cosNow[f];
    if (change > 0.0)
    {
        for (label v : ringPoints)
        {
            if (out.points[v] == mesh.points[v]) continue;
            out.points[v] = mesh.points[v];
            ++nBackTotal;
        }
    }
    return {nMoved, nBackTotal};
}
} // namespace

bool BoundaryLayerSettings::any() const
{
    return std::any_of(patches.begin(), patches.end(),
                       [](const PatchLayerSettings& p) { return p.nLayers > 0; });
}

BoundaryLayerSettings readBoundaryLayerSettings(const Dictionary& bl,
                                                const std::vector<Patch>& patches)
{
    BoundaryLayerSettings s;
    PatchLayerSettings global;
    readPatchSettings(bl, global);
    auto where = [&](const char* key)
    {
        const Entry* e = bl.find(key);
        return e ? e->file() + ":" + std::to_string(e->line()) : std::string("boundaryLayers");
    };
    s.thicknessFraction = bl.getOrDefault<double>("thicknessFraction", s.thicknessFraction);
    if (!(s.thicknessFraction > 0.0 && s.thicknessFraction < 0.9))
    {
        fatal(where("thicknessFraction") + ": boundaryLayers thicknessFraction " +
              std::to_string(s.thicknessFraction) + " must be in (0, 0.9)");
    }
    s.targetNonOrthogonality =
        bl.getOrDefault<double>("targetNonOrthogonality", s.targetNonOrthogonality);
    // Below 20 degrees hardly a prism on a fitted boundary would pass; 90 is no bound.
    if (!(s.targetNonOrthogonality >= 20.0 && s.targetNonOrthogonality < 90.0))
    {
        fatal(where("targetNonOrthogonality") + ": boundaryLayers targetNonOrthogonality " +
              std::to_string(s.targetNonOrthogonality) + " must be in [20, 90) degrees");
    }
    s.patches.assign(patches.size(), global);
    if (const Dictionary* per = bl.findDict("patchBoundaryLayers"))
    {
        for (std::size_t p = 0; p < patches.size(); ++p)
        {
            // OpenFOAM's rule: an exact key wins, then regex keys, last one first.
            if (const Entry* e = per->find(patches[p].name); e && e->isDict())
            {
                readPatchSettings(e->dict(), s.patches[p]);
            }
        }
        for (const Entry& e : per->entries())
        {
            if (!e.isDict())
            {
                fatal(e.file() + ":" + std::to_string(e.line()) + ": patchBoundaryLayers entry '" +
                      e.keyword() + "' must be a dictionary");
            }
            PatchLayerSettings check = global; // every entry is checked, matched or not
            readPatchSettings(e.dict(), check);
        }
    }
    return s;
}

bool asksForLayers(const Dictionary& bl)
{
    if (bl.getOrDefault<label>("nLayers", 0) > 0) return true;
    if (const Dictionary* per = bl.findDict("patchBoundaryLayers"))
    {
        for (const Entry& e : per->entries())
        {
            if (e.isDict() && e.dict().getOrDefault<label>("nLayers", 0) > 0) return true;
        }
    }
    return false;
}

PolyMesh insertBoundaryLayers(const PolyMesh& input, const BoundaryLayerSettings& settings,
                              BoundaryLayerStats* statsOut)
{
    Timer timer;
    BoundaryLayerStats stats;
    auto giveUp = [&](const std::string& why)
    {
        stats.inserted = false;
        stats.reason = why;
        stats.seconds = timer.seconds();
        if (statsOut) *statsOut = stats;
        return input;
    };
    const label nPatches = static_cast<label>(input.patches.size());
    if (static_cast<label>(settings.patches.size()) != nPatches)
    {
        fatal("insertBoundaryLayers: settings for " + std::to_string(settings.patches.size()) +
              " patches, the mesh has " + std::to_string(nPatches));
    }
    label nL = 0;
    for (const auto& p : settings.patches) nL = std::max(nL, p.nLayers);
    if (nL == 0) return giveUp("no patch asks for layers");
    stats.nLayers = nL;

    // Every layer repeats the surface mesh's 2D non-orthogonality on its side faces (along
    // feature edges, the stagger of the faces on the two sides): first the boundary points
    // slide within the surface to lower it, then the layers grow from there.
    PolyMesh slid;
    if (settings.orthogonaliseSurface)
    {
        slid = input;
        std::vector<char> layeredFace(input.nBoundaryFaces(), 0);
        for (label p = 0; p < nPatches; ++p)
        {
            if (settings.patches[p].nLayers <= 0) continue;
            const Patch& patch = input.patches[p];
            for (label f = patch.start; f < patch.start + patch.size; ++f)
                layeredFace[f - input.nInternalFaces()] = 1;
        }
        SurfaceOrthogonaliserSettings so;
        so.maxSkewness = std::min(so.maxSkewness, settings.maxSkewness);
        so.maxNonOrthogonality =
            std::min(so.maxNonOrthogonality,
                     std::min(settings.maxNonOrthogonality, settings.targetNonOrthogonality));
        const SurfaceOrthogonaliserStats r = orthogonaliseLayerSurface(slid, layeredFace, so);
        stats.nSurfaceMoved = r.nMoved;
        stats.nSurfaceUndone = r.nUndone;
        stats.surfaceNonOrthBefore = r.averageBefore;
        stats.surfaceNonOrthAfter = r.averageAfter;
    }
    const PolyMesh& mesh = settings.orthogonaliseSurface ? slid : input;

    const label nP = mesh.nPoints();
    const label nC = mesh.nCells();
    const label nI = mesh.nInternalFaces();
    const label nB = mesh.nBoundaryFaces();
    std::vector<label> patchOf(nB, -1);
    for (label p = 0; p < nPatches; ++p)
    {
        for (label f = mesh.patches[p].start; f < mesh.patches[p].start + mesh.patches[p].size; ++f)
        {
            patchOf[f - nI] = p;
        }
    }
    // Faces whose prisms come out invalid (folded faces over sharp edges) are dropped
    // from the layer and the topology is rebuilt; the layer then ends there as at a
    // patch without layers.
    std::vector<char> faceLayered(nB, 0);
    for (label b = 0; b < nB; ++b) faceLayered[b] = settings.patches[patchOf[b]].nLayers > 0;
    auto layered = [&](label b) { return faceLayered[b] != 0; };
    std::vector<double> pointFraction(nP, 1.0); // of the full stack thickness
    label nDropped = 0, firstLayered = 0;
    PolyMesh out;
    std::vector<label> layeredPoints, rank;
    std::vector<double> thickness, stack; // asked for, and as placed
    label nLP = 0;
    // The input mesh does not change between attempts: its boundary face areas once.
    std::vector<Vector> boundaryArea(nB);
    tbb::parallel_for(label(0), nB,
                      [&](label b)
                      {
                          Point c;
                          faceCentreAndArea(mesh, nI + b, c, boundaryArea[b]);
                      });
    // The input's internal faces: a face behind the layer may end up beyond the bound only
    // as far as it was beyond it already.
    const double maxSkewness = settings.maxSkewness;
    const double limitAngle =
        std::min(settings.maxNonOrthogonality, settings.targetNonOrthogonality);
    const double cosLimit = std::cos(limitAngle * pi / 180.0);
    std::vector<double> cosBefore, skewBefore;
    internalFaceFigures(mesh, makeCellFaceAddressing(mesh), cosBefore, skewBefore);
    int attemptsMade = 0;
    // Each rebuild drops the faces of the prisms that failed; on curved walls the holes
    // grew over many rebuilds before they closed (sBend: 79), so the cap is loose.
    constexpr int maxRebuilds = 100;
    constexpr int nRebuildsOneByOne = 8;
    // The new topology's faces and their order, kept between attempts.
    std::vector<NewFace> faces;
    std::vector<label> verts, order, bucketStart;
    for (int attempt = 0;; ++attempt)
    {
        attemptsMade = attempt;
        stats.nBorderPoints = 0;
        // Point normals (area-weighted; by angle, below) of the layered and of the other boundary
        // faces, the local face size, and the settings' patch at each layered point.
        std::vector<Vector> layerNormal(nP, Vector::Zero()), otherNormal(nP, Vector::Zero());
        std::vector<double> sizeSum(nP, 0.0), areaSum(nP, 0.0);
        std::vector<Vector> angleNormal(nP, Vector::Zero());
        std::vector<label> nLayeredFacesAt(nP, 0), settingsPatch(nP, -1);
        std::vector<label> layeredFaces; // boundary index b
        for (label b = 0; b < nB; ++b)
        {
            const Vector& a = boundaryArea[b];
            const bool lay = layered(b);
            if (lay) layeredFaces.push_back(b);
            auto fv = mesh.face(nI + b);
            const label n = static_cast<label>(fv.size());
            for (label j = 0; j < n; ++j)
            {
                const label v = fv[j];
                if (lay)
                {
                    const Vector e0 = mesh.points[fv[(j + n - 1) % n]] - mesh.points[v];
                    const Vector e1 = mesh.points[fv[(j + 1) % n]] - mesh.points[v];
                    const double angle = std::atan2(e0.cross(e1).norm(), e0.dot(e1));
                    const double mag = a.norm();
                    if (mag > VSMALL) angleNormal[v] += (angle / mag) * a;
                    areaSum[v] += mag;
                    layerNormal[v] += a;
                    sizeSum[v] += std::sqrt(a.norm());
                    ++nLayeredFacesAt[v];
                    if (settingsPatch[v] < 0 || patchOf[b] < settingsPatch[v])
                        settingsPatch[v] = patchOf[b];
                }
                else
                {
                    otherNormal[v] += a;
                }
            }
        }
        // Where the layered faces at a point turn (a feature edge or corner: the area-
        // weighted normal shorter than 0.9 of the areas' sum, faces some 50 degrees apart
        // or more), the normal weighted by the faces' angles at the point: the bisector at
        // an edge, whatever the faces' sizes. By area, a large face would tilt the stacks
        // of the small faces on the other side nearly flat (a box of 1:4 cells: 65 degrees
        // between the layers). Elsewhere by area, which keeps the stacks of the large faces
        // straightest (a lower average non-orthogonality on the shared cases).
        for (label v = 0; v < nP; ++v)
        {
            if (areaSum[v] > 0.0 && layerNormal[v].norm() < 0.9 * areaSum[v] &&
                angleNormal[v].norm() > VSMALL)
            {
                layerNormal[v] = angleNormal[v].normalized() * layerNormal[v].norm();
            }
        }
        const label nLF = static_cast<label>(layeredFaces.size());
        stats.nLayeredFaces = nLF;
        if (nLF == 0) return giveUp("the layered patches have no faces");
        if (attempt == 0) firstLayered = nLF;
        // Takes out of the layer every layered face with a flagged point; returns how many.
        auto unlayerFacesAt = [&](const std::vector<char>& at)
        {
            label n = 0;
            for (label b : layeredFaces)
            {
                if (!faceLayered[b]) continue;
                for (label v : mesh.face(nI + b))
                {
                    if (at[v])
                    {
                        faceLayered[b] = 0;
                        ++n;
                        break;
                    }
                }
            }
            return n;
        };

        // Layered points, each with nL new points (levels 1..nL; level 0 is the original
        // point, moved inwards, level nL stays on the surface).
        rank.assign(nP, -1);
        layeredPoints.clear();
        for (label v = 0; v < nP; ++v)
        {
            if (nLayeredFacesAt[v] > 0)
            {
                rank[v] = static_cast<label>(layeredPoints.size());
                layeredPoints.push_back(v);
            }
        }
        nLP = static_cast<label>(layeredPoints.size());
        auto level = [&](label v, label k) { return k == 0 ? v : nP + rank[v] * nL + (k - 1); };

        // Inward direction and stack thickness per layered point.
        std::vector<Vector> inward(nLP);
        thickness.assign(nLP, 0.0);
        std::vector<char> noDirection(nP, 0);
        bool anyNoDirection = false;
        for (label i = 0; i < nLP; ++i)
        {
            const label v = layeredPoints[i];
            Vector d = -layerNormal[v];
            const bool border = otherNormal[v].squaredNorm() > 0.0;
            if (border)
            {
                // Slide in the unlayered patch where it meets the layer at an angle (an
                // inlet across a wall), keeping its faces in place. Where it continues the
                // layered wall (a face left without layers), the layer ends in a step:
                // the point moves straight in and the unlayered face follows it.
                ++stats.nBorderPoints;
                const Vector m = otherNormal[v].normalized();
                const Vector slid = d - d.dot(m) * m;
                if (slid.norm() > 0.5 * d.norm()) d = slid;
            }
            const double dn = d.norm();
            // No clear inward direction (faces facing opposite ways, or a layered patch
            // nearly parallel to the unlayered one it meets): no layer around here.
            if (dn < 0.1 * layerNormal[v].norm() || dn < VSMALL)
            {
                noDirection[v] = 1;
                anyNoDirection = true;
                continue;
            }
            inward[i] = d / dn;
            const PatchLayerSettings& ps = settings.patches[settingsPatch[v]];
            double total = settings.thicknessFraction * sizeSum[v] / nLayeredFacesAt[v];
            // First (wall) layer t1 with total = t1 (1 + r + ... + r^(nL-1)).
            const double r = ps.thicknessRatio;
            const double series = r == 1.0 ? double(nL) : (std::pow(r, nL) - 1.0) / (r - 1.0);
            if (total / series > ps.maxFirstLayerThickness)
                total = ps.maxFirstLayerThickness * series;
            thickness[i] = total;
        }

        if (anyNoDirection)
        {
            const label n = unlayerFacesAt(noDirection);
            nDropped += n;
            stats.nDroppedNoDirection += n;
            if (attempt >= maxRebuilds || nDropped > firstLayered / 3)
            {
                return giveUp(std::to_string(nDropped) + " of " + std::to_string(firstLayered) +
                              " faces have no clear inward direction or give invalid prisms");
            }
            continue;
        }

        // Topology: every face as (owner, neighbour, patch, vertices).
        faces.clear();
        verts.clear();
        faces.reserve(mesh.nFaces() + nLF * (2 * nL + 4 * nL));
        auto add = [&](label own, label nei, label patch, const label* v, label n)
        {
            faces.push_back({own, nei, patch, static_cast<label>(faces.size()),
                             static_cast<label>(verts.size()), n});
            verts.insert(verts.end(), v, v + n);
        };
        for (label f = 0; f < nI; ++f)
        {
            auto fv = mesh.face(f);
            add(mesh.owner[f], mesh.neighbour[f], -1, fv.data(), static_cast<label>(fv.size()));
        }
        auto prism = [&](label i, label k) { return nC + i * nL + k; };
        std::vector<label> buf;
        for (label i = 0; i < nLF; ++i)
        {
            const label b = layeredFaces[i], f = nI + b;
            auto fv = mesh.face(f);
            const label n = static_cast<label>(fv.size());
            for (label k = 0; k <= nL; ++k)
            {
                buf.resize(n);
                for (label j = 0; j < n; ++j) buf[j] = level(fv[j], k);
                if (k == 0)
                    add(mesh.owner[f], prism(i, 0), -1, buf.data(), n);
                else if (k < nL)
                    add(prism(i, k - 1), prism(i, k), -1, buf.data(), n);
                else
                    add(prism(i, nL - 1), -1, patchOf[b], buf.data(), n);
            }
        }
        for (label b = 0; b < nB; ++b)
        {
            if (layered(b)) continue;
            auto fv = mesh.face(nI + b);
            add(mesh.owner[nI + b], -1, patchOf[b], fv.data(), static_cast<label>(fv.size()));
        }
        // Side faces: pair the boundary edges of the layered faces.
        std::vector<EdgeUse> edges;
        for (label b = 0; b < nB; ++b)
        {
            auto fv = mesh.face(nI + b);
            const label n = static_cast<label>(fv.size());
            for (label j = 0; j < n; ++j)
            {
                const label a = fv[j], c = fv[(j + 1) % n];
                if (nLayeredFacesAt[a] == 0 || nLayeredFacesAt[c] == 0) continue;
                edges.push_back({std::min(a, c), std::max(a, c), b});
            }
        }
        std::sort(edges.begin(), edges.end());
        std::vector<label> layerIndex(nB, -1);
        for (label i = 0; i < nLF; ++i) layerIndex[layeredFaces[i]] = i;
        auto direction = [&](label b, label lo, label hi)
        {
            // True if face b runs lo -> hi.
            auto fv = mesh.face(nI + b);
            const label n = static_cast<label>(fv.size());
            for (label j = 0; j < n; ++j)
            {
                if (fv[j] == lo && fv[(j + 1) % n] == hi) return true;
            }
            return false;
        };
        for (std::size_t e = 0; e < edges.size();)
        {
            std::size_t g = e;
            while (g < edges.size() && edges[g].lo == edges[e].lo && edges[g].hi == edges[e].hi)
                ++g;
            if (g - e != 2)
            {
                return giveUp("boundary edge (" + std::to_string(edges[e].lo) + " " +
                              std::to_string(edges[e].hi) + ") is used by " +
                              std::to_string(g - e) + " boundary faces");
            }
            const label b1 = edges[e].face, b2 = edges[e + 1].face;
            const label lo = edges[e].lo, hi = edges[e].hi;
            const bool l1 = layered(b1), l2 = layered(b2);
            e = g;
            if (!l1 && !l2) continue;
            for (label k = 0; k < nL; ++k)
            {
                // The quad (a_k, b_k, b_k+1, a_k+1) of an edge a -> b of a layered face
                // points out of that face's prism.
                label own, nei = -1, patch = -1, from;
                if (l1 && l2)
                {
                    const label c1 = prism(layerIndex[b1], k), c2 = prism(layerIndex[b2], k);
                    own = std::min(c1, c2);
                    nei = std::max(c1, c2);
                    from = own == c1 ? b1 : b2;
                }
                else
                {
                    from = l1 ? b1 : b2;
                    own = prism(layerIndex[from], k);
                    patch = patchOf[l1 ? b2 : b1];
                }
                const bool forward = direction(from, lo, hi);
                const label a = forward ? lo : hi, c = forward ? hi : lo;
                const label q[4] = {level(a, k), level(c, k), level(c, k + 1), level(a, k + 1)};
                add(own, nei, patch, q, 4);
            }
        }

        // OpenFOAM order: internal faces by (owner, neighbour), then boundary faces by patch,
        // ties in the order the faces were added. By buckets (owner, or patch), filled in
        // that order, then each owner's few faces by neighbour: the order of a comparison
        // sort of all faces, for a fraction of its cost (it was a tenth of the layers' time).
        const label nOutCells = nC + nLF * nL;
        const label nFacesOut = static_cast<label>(faces.size());
        auto bucketOf = [&](const NewFace& nf)
        { return nf.neighbour >= 0 ? nf.owner : nOutCells + nf.patch; };
        bucketStart.assign(nOutCells + nPatches + 1, 0);
        for (const NewFace& nf : faces) ++bucketStart[bucketOf(nf) + 1];
        for (std::size_t k = 1; k < bucketStart.size(); ++k) bucketStart[k] += bucketStart[k - 1];
        order.resize(nFacesOut);
        {
            std::vector<label> fill(bucketStart.begin(), bucketStart.end() - 1);
            for (label x = 0; x < nFacesOut; ++x) order[fill[bucketOf(faces[x])]++] = x;
        }
        tbb::parallel_for(
            label(0), nOutCells,
            [&](label c)
            {
                std::sort(order.begin() + bucketStart[c], order.begin() + bucketStart[c + 1],
                          [&](label x, label y)
                          {
                              const label a = faces[x].neighbour, b = faces[y].neighbour;
                              return a != b ? a < b : x < y;
                          });
            });
        // Cleared, not replaced: the arrays keep their pages from the last attempt.
        out.points.clear();
        out.faceOffsets.assign(1, 0);
        out.faceVertices.clear();
        out.owner.clear();
        out.neighbour.clear();
        out.patches.clear();
        out.faceVertices.reserve(verts.size());
        out.faceOffsets.reserve(faces.size() + 1);
        out.owner.reserve(faces.size());
        out.neighbour.reserve(bucketStart[nOutCells]);
        out.points.resize(nP + nLP * nL);
        std::copy(mesh.points.begin(), mesh.points.end(), out.points.begin());
        std::vector<label> patchSize(nPatches, 0);
        for (label x : order)
        {
            const NewFace& nf = faces[x];
            out.addFace(std::span<const label>(verts.data() + nf.vStart, nf.vCount), nf.owner,
                        nf.neighbour);
            if (nf.neighbour < 0) ++patchSize[nf.patch];
        }
        label start = out.nInternalFaces();
        for (label p = 0; p < nPatches; ++p)
        {
            Patch patch = mesh.patches[p];
            patch.start = start;
            patch.size = patchSize[p];
            start += patch.size;
            out.patches.push_back(patch);
        }
        out.setNCells(nC + nLF * nL);
        stats.nPrismCells = nLF * nL;

        // Geometry, shrinking the stack where a cell behind the layer comes out inverted.
        // Boundary edges between layered points, to keep neighbouring stacks within a
        // factor maxStackRatio of each other (a sudden step skews the faces between them).
        std::vector<std::pair<label, label>> stackEdges;
        for (label b : layeredFaces)
        {
            auto fv = mesh.face(nI + b);
            for (std::size_t j = 0; j < fv.size(); ++j)
            {
                const label a = fv[j], c = fv[(j + 1) % fv.size()];
                if (a < c)
                    stackEdges.push_back({rank[a], rank[c]});
                else
                    stackEdges.push_back({rank[c], rank[a]});
            }
        }
        std::sort(stackEdges.begin(), stackEdges.end());
        stackEdges.erase(std::unique(stackEdges.begin(), stackEdges.end()), stackEdges.end());
        stack.assign(nLP, 0.0);
        auto placePoints = [&]()
        {
            for (label i = 0; i < nLP; ++i)
                stack[i] = thickness[i] * pointFraction[layeredPoints[i]];
            for (int sweep = 0; sweep < 4; ++sweep)
            {
                for (const auto& [a, c] : stackEdges)
                {
                    stack[a] = std::min(stack[a], settings.maxStackRatio * stack[c]);
                    stack[c] = std::min(stack[c], settings.maxStackRatio * stack[a]);
                }
            }
            tbb::parallel_for(
                label(0), nLP,
                [&](label i)
                {
                    const label v = layeredPoints[i];
                    const PatchLayerSettings& ps = settings.patches[settingsPatch[v]];
                    const double total = stack[i];
                    const double r = ps.thicknessRatio;
                    // Level k at depth(k) below the surface; the wall layer is
                    // the thinnest: depth(nL-1) = t1, ratios growing inwards.
                    double t = total * (r == 1.0 ? 1.0 / nL : (r - 1.0) / (std::pow(r, nL) - 1.0));
                    double depth = 0.0;
                    const Point& surface = mesh.points[v];
                    out.points[level(v, nL)] = surface;
                    for (label k = nL - 1; k >= 0; --k)
                    {
                        depth += t;
                        t *= r;
                        out.points[level(v, k)] = surface + depth * inward[i];
                    }
                });
        };
        const CellFaceAddressing cells = makeCellFaceAddressing(out);
        // The input face each internal face of out was (-1 for the prisms' faces), and the
        // cells behind the layer whose shape the moved points change.
        std::vector<label> inputFace(out.nInternalFaces());
        for (label j = 0; j < out.nInternalFaces(); ++j)
        {
            const label seq = faces[order[j]].seq;
            inputFace[j] = seq < nI ? seq : -1;
        }
        std::vector<char> touched(nC, 0);
        tbb::parallel_for(label(0), nC,
                          [&](label c)
                          {
                              for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                              {
                                  for (label v : out.face(*fp))
                                  {
                                      if (v < nP && rank[v] >= 0) touched[c] = 1;
                                  }
                              }
                          });
        std::vector<char> badCell;
        bool rebuild = false;
        for (int round = 0;; ++round)
        {
            placePoints();
            // Plain vectors, not quality's MeshGeometry: fitting has a struct of that name too.
            std::vector<Point> faceCentres, cellCentres;
            std::vector<Vector> faceAreas;
            std::vector<scalar> cellVolumes;
            computeFaceGeometry(out, faceCentres, faceAreas);
            computeCellGeometry(out, cells, faceCentres, faceAreas, cellCentres, cellVolumes);
            // A cell is bad if checkMesh would call it so: a face pyramid (face centre and
            // area against the cell centre) not positive, or a volume not positive.
            const label nF = out.nFaces();
            std::vector<char> badOwn(nF, 0), badNei(nF, 0), badSide(nF, 0);
            tbb::parallel_for(
                tbb::blocked_range<label>(0, nF, 4096),
                [&](const tbb::blocked_range<label>& r)
                {
                    for (label f = r.begin(); f < r.end(); ++f)
                    {
                        const Point& fc = faceCentres[f];
                        const Vector& a = faceAreas[f];
                        const double ownPyramid = a.dot(fc - cellCentres[out.owner[f]]);
                        const double tol = 1e-12 * a.squaredNorm();
                        if (ownPyramid <= tol) badOwn[f] = 1;
                        const bool internal = f < out.nInternalFaces();
                        const label own = out.owner[f];
                        const label nei = internal ? out.neighbour[f] : -1;
                        if (own < nC && nei < nC && (touched[own] || (internal && touched[nei])))
                        {
                            // Behind the layer: a face whose cells the moved points made
                            // too non-orthogonal or too skewed (beyond the bound and beyond
                            // what it was) thins the layer there.
                            const label g = internal ? inputFace[f] : -1;
                            const double skew = skewnessOf(out, f, fc, a, cellCentres[own],
                                                           internal ? &cellCentres[nei] : nullptr);
                            bool bad = skew > std::max(maxSkewness, g >= 0 ? skewBefore[g] : 0.0);
                            if (internal)
                            {
                                const double c = cosineOf(a, cellCentres[nei] - cellCentres[own]);
                                bad = bad || c < std::min(cosLimit, cosBefore[g]) - 1e-12;
                            }
                            if (bad)
                            {
                                badOwn[f] = 1;
                                if (internal) badNei[f] = 1;
                            }
                        }
                        if (own >= nC || nei >= nC)
                        {
                            // checkMesh's skewness of a prism's face; a bad
                            // one marks the prism(s) bad.
                            const double skew = skewnessOf(out, f, fc, a, cellCentres[own],
                                                           internal ? &cellCentres[nei] : nullptr);
                            bool bad = skew > maxSkewness;
                            if (internal && !bad)
                            {
                                // and its non-orthogonality; a side face between two stacks
                                // that fails only this needs one of them gone, not both.
                                const double c = cosineOf(a, cellCentres[nei] - cellCentres[own]);
                                const bool side =
                                    own >= nC && nei >= nC && (own - nC) / nL != (nei - nC) / nL;
                                if (c < cosLimit && side)
                                    badSide[f] = 1;
                                else
                                    bad = c < cosLimit;
                            }
                            if (bad)
                            {
                                if (own >= nC) badOwn[f] = 1;
                                if (nei >= nC) badNei[f] = 1;
                            }
                        }
                        if (f < out.nInternalFaces() &&
                            a.dot(fc - cellCentres[out.neighbour[f]]) >= -tol)
                        {
                            badNei[f] = 1;
                        }
                    }
                });
            badCell.assign(out.nCells(), 0);
            for (label f = 0; f < nF; ++f)
            {
                if (badOwn[f]) badCell[out.owner[f]] = 1;
                if (badNei[f]) badCell[out.neighbour[f]] = 1;
            }
            {
                // Of two stacks whose side face is too non-orthogonal (the surface mesh's
                // own skew across that edge, mostly), the one on the smaller face goes,
                // unless one of them goes already; the side face then is a boundary face.
                std::vector<char> stackBad(nLF, 0);
                for (label c = nC; c < out.nCells(); ++c)
                {
                    if (badCell[c]) stackBad[(c - nC) / nL] = 1;
                }
                for (label f = 0; f < out.nInternalFaces(); ++f)
                {
                    if (!badSide[f]) continue;
                    const label cA = out.owner[f], cB = out.neighbour[f];
                    const label sA = (cA - nC) / nL, sB = (cB - nC) / nL;
                    if (stackBad[sA] || stackBad[sB]) continue;
                    const double aA = boundaryArea[layeredFaces[sA]].squaredNorm();
                    const double aB = boundaryArea[layeredFaces[sB]].squaredNorm();
                    const bool dropA = aA < aB || (aA == aB && sA < sB);
                    stackBad[dropA ? sA : sB] = 1;
                    badCell[dropA ? cA : cB] = 1;
                }
            }
            label nBad = 0, nBadPrisms = 0;
            for (label c = 0; c < out.nCells(); ++c)
            {
                nBad += badCell[c];
                nBadPrisms += badCell[c] && c >= nC;
            }
            if (nBad == 0) break;
            ++stats.shrinkRounds;
            if (nBadPrisms > 0)
            {
                // Drop the faces of the bad prisms from the layer; rebuilt below, after the
                // thinning for the bad cells behind the layer. Only those faces: a bad prism
                // is mostly one face that the surface mesh or the cell behind makes bad, and
                // its neighbours are fine (taking them too cost a tenth of the layer). If
                // the hole still grows after a few rebuilds, the faces around the bad prisms
                // go too, so that it closes in few more.
                label n = 0;
                if (attempt < nRebuildsOneByOne)
                {
                    for (label c = nC; c < out.nCells(); ++c)
                    {
                        const label b = layeredFaces[(c - nC) / nL];
                        if (badCell[c] && faceLayered[b])
                        {
                            faceLayered[b] = 0;
                            ++n;
                        }
                    }
                }
                else
                {
                    std::vector<char> dropAt(nP, 0);
                    for (label c = nC; c < out.nCells(); ++c)
                    {
                        if (!badCell[c]) continue;
                        for (label v : mesh.face(nI + layeredFaces[(c - nC) / nL])) dropAt[v] = 1;
                    }
                    n = unlayerFacesAt(dropAt);
                }
                nDropped += n;
                stats.nDroppedBadPrisms += n;
                rebuild = true;
            }
            if (round >= settings.maxShrinkRounds)
            {
                return giveUp(std::to_string(nBad) +
                              " cells behind the layer stay inverted after " +
                              std::to_string(round) + " rounds of thinner layers");
            }
            // Halve the stack once at every layered point of a bad cell; a point that
            // would go below a quarter (too thin: aspect ratio) ends the layer instead.
            std::vector<char> halve(nP, 0);
            for (label c = 0; c < nC; ++c)
            {
                if (!badCell[c]) continue;
                for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                {
                    for (label v : out.face(*fp))
                    {
                        if (v < nP && rank[v] >= 0) halve[v] = 1;
                    }
                }
            }
            bool dropAny = false;
            std::vector<char> endsLayer(nP, 0);
            for (label v = 0; v < nP; ++v)
            {
                if (!halve[v]) continue;
                if (pointFraction[v] == 1.0) ++stats.nShrunkPoints;
                if (pointFraction[v] > 0.3)
                {
                    pointFraction[v] *= 0.5;
                    continue;
                }
                endsLayer[v] = 1;
                dropAny = true;
            }
            if (dropAny)
            {
                const label n = unlayerFacesAt(endsLayer);
                nDropped += n;
                stats.nDroppedThin += n;
            }
            if (dropAny) rebuild = true;
            if (rebuild) break;
        }
        if (!rebuild) break;
        if (attempt >= maxRebuilds || nDropped > firstLayered / 3)
        {
            return giveUp(std::to_string(nDropped) + " of " + std::to_string(firstLayered) +
                          " faces give invalid prisms");
        }
    } // attempts
    // Not held while the cells behind the layer are orthogonalised (the memory peak).
    std::vector<NewFace>().swap(faces);
    // Nor the input's figures and the attempts' per-point and per-face arrays.
    std::vector<double>().swap(cosBefore);
    std::vector<double>().swap(skewBefore);
    std::vector<Vector>().swap(boundaryArea);
    std::vector<double>().swap(pointFraction);
    std::vector<label>().swap(verts);
    std::vector<label>().swap(order);
    std::vector<label>().swap(bucketStart);
    stats.nDroppedFaces = nDropped;
    stats.attempts = attemptsMade;
    stats.minThickness = 1e300;
    for (label i = 0; i < nLP; ++i)
    {
        const double t = stack[i];
        stats.minThickness = std::min(stats.minThickness, t);
        stats.maxThickness = std::max(stats.maxThickness, t);
    }
    stats.inserted = true;
    if (settings.spreadRings > 0)
    {
        const auto [moved, back] =
            spreadSqueeze(out, mesh, rank, settings.spreadRings, cosLimit, maxSkewness);
        stats.nSpreadMoved = moved;
        stats.nSpreadUndone = back;
    }
    if (settings.orthogonaliseBehind)
    {
        // The cells behind the layer were squeezed towards the inside: lower their
        // non-orthogonality with the prisms held as they are.
        const CellFaceAddressing cells = makeCellFaceAddressing(out);
        std::vector<double> cosPre, skewPre, boundarySkewPre;
        internalFaceFigures(out, cells, cosPre, skewPre, &boundarySkewPre);
        const std::vector<Point> pre = out.points;
        {
            const MeshAddressing addr(out);
            FittingGeometry geom(out, addr);
            std::vector<char> fixed(out.nPoints(), 0);
            for (label c = nC; c < out.nCells(); ++c)
            {
                for (label f : addr.cellFaces[c])
                {
                    for (label v : out.face(f)) fixed[v] = 1;
                }
            }
            const OrthogonaliserResult r = orthogonalise(out, addr, fixed, {}, nullptr, geom);
            stats.nOrthogonalisedMoves = r.nMoved;
        }
        // The orthogonaliser guards the worst face around each point, so a face that was not
        // the worst may still come out beyond the bound: the moved points of its cells go
        // back, until no face is beyond the bound and worse than before.
        std::vector<double> cosNow, skewNow, boundarySkewNow;
        std::vector<char> restore(out.nPoints(), 0), badPyramid;
        for (int round = 0;; ++round)
        {
            internalFaceFigures(out, cells, cosNow, skewNow, &boundarySkewNow, &badPyramid);
            std::fill(restore.begin(), restore.end(), 0);
            label nBad = 0;
            // A boundary face of a cell behind the layer (where the layer ends) is held to
            // the skewness bound too: checkMesh's maximum counts it.
            for (label b = 0; b < out.nBoundaryFaces(); ++b)
            {
                if (boundarySkewNow[b] <= std::max(maxSkewness, boundarySkewPre[b]) + 1e-12)
                    continue;
                ++nBad;
                const label c = out.owner[out.nInternalFaces() + b];
                for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                {
                    for (label v : out.face(*fp)) restore[v] = 1;
                }
            }
            for (label f = 0; f < out.nFaces(); ++f)
            {
                if (f >= out.nInternalFaces())
                {
                    if (!badPyramid[f]) continue;
                    ++nBad;
                    const label c = out.owner[f];
                    for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                    {
                        for (label v : out.face(*fp)) restore[v] = 1;
                    }
                    continue;
                }
                const bool bad = badPyramid[f] ||
                                 (cosNow[f] < std::min(cosLimit, cosPre[f]) - 1e-12) ||
                                 (skewNow[f] > std::max(maxSkewness, skewPre[f]) + 1e-12);
                if (!bad) continue;
                ++nBad;
                for (label c : {out.owner[f], out.neighbour[f]})
                {
                    for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                    {
                        for (label v : out.face(*fp)) restore[v] = 1;
                    }
                }
            }
            if (nBad == 0) break;
            label nBack = 0;
            for (label v = 0; v < out.nPoints(); ++v)
            {
                // After a few rounds, every moved point goes back (the input to the
                // orthogonaliser passed these checks).
                if ((restore[v] || round >= 8) && out.points[v] != pre[v])
                {
                    out.points[v] = pre[v];
                    ++nBack;
                }
            }
            stats.nOrthogonalisedUndone += nBack;
            if (nBack == 0) break;
        }
    }
    if (settings.polishRings >= 0)
    {
        // The prisms' points below the surface (each moving normal to its stack, so the
        // layers keep their thicknesses) and the interior points within polishRings edges of
        // the layer: a last pass on the sum of 1 - cos that checkMesh averages.
        const std::vector<char> onBoundary = boundaryPoints(out);
        std::vector<label> points;
        std::vector<Vector> normals;
        std::vector<char> seed(nP, 0);
        for (label v = 0; v < nP; ++v) seed[v] = rank[v] >= 0;
        // Through the input's points only (the prisms' points are not rings).
        const std::vector<signed char> ring =
            edgeRings(out, seed, std::vector<char>(nP, 0), settings.polishRings);
        for (label v = 0; v < nP; ++v)
        {
            if (ring[v] < 0 || onBoundary[v]) continue;
            points.push_back(v);
            normals.push_back(Vector::Zero());
            if (rank[v] >= 0)
            {
                const Vector d = out.points[nP + rank[v] * nL + nL - 1] - out.points[v];
                normals.back() = d / (d.norm() + VSMALL);
            }
        }
        for (label i = 0; i < nLP; ++i)
        {
            const label v = layeredPoints[i];
            const Vector d = out.points[nP + i * nL + nL - 1] - out.points[v];
            for (label k = 1; k < nL; ++k)
            {
                const label q = nP + i * nL + (k - 1);
                if (onBoundary[q]) continue;
                points.push_back(q);
                normals.push_back(d / (d.norm() + VSMALL));
            }
        }
        OrthogonalityPolishSettings ps;
        ps.maxNonOrthogonality = limitAngle;
        ps.maxSkewness = maxSkewness;
        const OrthogonalityPolishStats r = polishOrthogonality(out, points, normals, ps);
        stats.nPolishPoints = r.nPoints;
        stats.nPolishMoves = r.nMoves;
        stats.polishSumBefore = r.sumBefore;
        stats.polishSumAfter = r.sumAfter;
        stats.polishSeconds = r.seconds;
    }
    stats.seconds = timer.seconds();
    if (statsOut) *statsOut = stats;
    return out;
}

void printBoundaryLayerStats(const BoundaryLayerStats& s, std::ostream& os)
{
    if (!s.inserted)
    {
        os << "    no layers: " << s.reason << "\n";
        return;
    }
    os << "    " << s.nLayers << " layers on " << s.nLayeredFaces
       << " boundary faces: " << s.nPrismCells << " prism cells; " << s.nDroppedFaces
       << " faces left without layers (" << s.nDroppedNoDirection << " no inward direction, "
       << s.nDroppedBadPrisms << " with bad prisms, " << s.nDroppedThin
       << " where the cells behind needed a thinner stack); " << s.nBorderPoints
       << " points where the layer ends\n";
    os << "    stack thickness " << s.minThickness << " .. " << s.maxThickness << ", "
       << s.nShrunkPoints << " points thinned to keep cells valid; " << s.shrinkRounds
       << " checks failed, " << s.attempts << " rebuilds; " << s.nOrthogonalisedMoves
       << " point moves behind the layer for orthogonality (" << s.nOrthogonalisedUndone
       << " put back); " << s.seconds << " s\n";
    if (s.nSpreadMoved > 0)
    {
        os << "    " << s.nSpreadMoved
           << " interior points behind the layer take part of its move (" << s.nSpreadUndone
           << " put back)\n";
    }
    if (s.nPolishPoints > 0)
    {
        os << "    " << s.nPolishMoves << " moves of " << s.nPolishPoints
           << " points near the layer for orthogonality, sum of 1 - cos " << s.polishSumBefore
           << " -> " << s.polishSumAfter << "; " << s.polishSeconds << " s\n";
    }
    if (s.nSurfaceMoved + s.nSurfaceUndone > 0)
    {
        os << "    surface mesh before the layers: " << s.nSurfaceMoved
           << " points slid within the surface (" << s.nSurfaceUndone
           << " put back), 2D non-orthogonality of the layered edges " << s.surfaceNonOrthBefore
           << " -> " << s.surfaceNonOrthAfter << " (average)\n";
    }
}
} // namespace pm
