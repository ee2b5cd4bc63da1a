#include "fitting/FeatureCaptureSlide.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace pm
{
namespace
{
// Centre and area vector of a face with point p at x (the fitting's definitions).
void faceWithPointAt(const PolyMesh& mesh, label f, label p, const Point& x, Point& centre,
                     Vector& area)
{
    const auto fv = mesh.face(f);
    const std::size_t n = fv.size();
    auto at = [&](std::size_t i) -> const Point& { return fv[i] == p ? x : mesh.points[fv[i]]; };
    Point avg = Point::Zero();
    for (std::size_t i = 0; i < n; ++i) avg += at(i);
    avg /= static_cast<double>(n);
    if (n == 3)
    {
        centre = avg;
        area = 0.5 * (at(1) - at(0)).cross(at(2) - at(0));
        return;
    }
    Vector sumN = Vector::Zero();
    double sumA = 0.0;
    Point sumAc = Point::Zero();
    for (std::size_t i = 0; i < n; ++i)
    {
        const Point& a = at(i);
        const Point& b = at(i + 1 == n ? 0 : i + 1);
        const Vector ni = (b - a).cross(avg - a);
        const double l = ni.norm();
        sumN += ni;
        sumA += l;
        sumAc += l * (a + b + avg);
    }
    centre = sumA < ROOTVSMALL ? avg : Point(sumAc / (3.0 * sumA));
    area = sumA < ROOTVSMALL ? Vector(Vector::Zero()) : Vector(0.5 * sumN);
}

// The faces and cells around a point, gathered once for all the positions tried for it
// in all passes: the faces (ascending), whether each holds the point, and each cell's
// faces as indices into them. Buffers: the figures at one position (per task).
struct PointStar
{
    std::span<const label> cells;
    std::vector<label> faces;
    std::vector<char> hasPoint;
    CsrList cellSlots; // per cell of the point: its faces, as indices into faces

    struct Buffers
    {
        std::vector<Point> fc, centre;
        std::vector<Vector> fa;
    };

    void gather(const PolyMesh& mesh, const MeshAddressing& addr, label p)
    {
        cells = addr.pointCells[p];
        for (label c : cells)
            for (label f : addr.cellFaces[c]) faces.push_back(f);
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        hasPoint.resize(faces.size());
        for (std::size_t i = 0; i < faces.size(); ++i)
        {
            const auto fv = mesh.face(faces[i]);
            hasPoint[i] = std::find(fv.begin(), fv.end(), p) != fv.end();
        }
        for (label c : cells)
        {
            for (label f : addr.cellFaces[c])
                cellSlots.list.push_back(static_cast<label>(
                    std::lower_bound(faces.begin(), faces.end(), f) - faces.begin()));
            cellSlots.offsets.push_back(static_cast<label>(cellSlots.list.size()));
        }
    }
};

// The worst non-orthogonality (degrees) of the internal faces of p's cells with p at x,
// or a value above 180 when a decomposition tet of one of them would fall below
// min(minTetQuality, its quality now). A position whose worst is not below cutoff is
// refused whatever its tets: its worst comes back without them being looked at.
double worstWithPointAt(const PolyMesh& mesh, const MeshAddressing& addr,
                        const FittingGeometry& geom, label p, const Point& x, double minTetQuality,
                        const PointStar& star, PointStar::Buffers& buf, double cutoff = GREAT)
{
    const auto cells = star.cells;
    const std::vector<label>& faces = star.faces;
    std::vector<Point>& fc = buf.fc;
    std::vector<Vector>& fa = buf.fa;
    fc.resize(faces.size());
    fa.resize(faces.size());
    buf.centre.resize(cells.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        if (star.hasPoint[i])
            faceWithPointAt(mesh, faces[i], p, x, fc[i], fa[i]);
        else
        {
            fc[i] = geom.faceCentres[faces[i]];
            fa[i] = geom.faceAreas[faces[i]];
        }
    }
    std::vector<Point>& centre = buf.centre;
    for (std::size_t k = 0; k < cells.size(); ++k)
    {
        const label c = cells[k];
        const auto cf = addr.cellFaces[c];
        const auto slots = star.cellSlots[static_cast<label>(k)];
        Point est = Point::Zero();
        for (label i : slots) est += fc[i];
        est /= static_cast<double>(cf.size());
        double sumV = 0.0;
        Point sumVc = Point::Zero();
        for (std::size_t j = 0; j < cf.size(); ++j)
        {
            const label f = cf[j];
            const label i = slots[j];
            double v3 = fa[i].dot(fc[i] - est);
            if (mesh.owner[f] != c) v3 = -v3;
            sumV += v3;
            sumVc += v3 * (0.75 * fc[i] + 0.25 * est);
        }
        centre[k] = std::abs(sumV) > VSMALL ? Point(sumVc / sumV) : est;
    }
    auto centreOf = [&](label c) -> const Point&
    {
        const auto it = std::lower_bound(cells.begin(), cells.end(), c);
        return it != cells.end() && *it == c ? centre[it - cells.begin()] : geom.cells[c].centre;
    };
    double worstCos = 1.0;
    const label nI = mesh.nInternalFaces();
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        const label f = faces[i];
        if (f >= nI) continue;
        const Vector d = centreOf(mesh.neighbour[f]) - centreOf(mesh.owner[f]);
        const double cosA = d.dot(fa[i]) / (d.norm() * fa[i].norm() + ROOTVSMALL);
        worstCos = std::min(worstCos, cosA);
    }
    const double worst = std::acos(std::clamp(worstCos, -1.0, 1.0)) * 180.0 / pi;
    if (worst >= cutoff) return worst;
    // Decomposition tets (face centre, edge, cell centre).
    for (std::size_t k = 0; k < cells.size(); ++k)
    {
        const label c = cells[k];
        const auto cf = addr.cellFaces[c];
        const auto slots = star.cellSlots[static_cast<label>(k)];
        double minV = GREAT, sumAbs = 0.0;
        label nTets = 0;
        for (std::size_t jf = 0; jf < cf.size(); ++jf)
        {
            const label f = cf[jf];
            const label i = slots[jf];
            const double sign = mesh.owner[f] == c ? -1.0 : 1.0;
            const auto fv = mesh.face(f);
            const Vector dc = centre[k] - fc[i];
            for (std::size_t j = 0; j < fv.size(); ++j)
            {
                const label a = fv[j], b = fv[j + 1 == fv.size() ? 0 : j + 1];
                const Vector va = (a == p ? x : mesh.points[a]) - fc[i];
                const Vector vb = (b == p ? x : mesh.points[b]) - fc[i];
                const double v = sign * va.cross(vb).dot(dc) / 6.0;
                minV = std::min(minV, v);
                sumAbs += std::abs(v);
                ++nTets;
            }
        }
        const double mean = sumAbs / std::max<label>(nTets, 1);
        const double q = mean > VSMALL ? minV / mean : -1.0;
        if (q < std::min(minTetQuality, geom.cells[c].tetQuality)) return 360.0;
    }
    return worst;
}
} // namespace

ChainSlideResult slideChainPoints(PolyMesh& mesh, const MeshAddressing& addr,
                                  const FeatureCurves& curves,
                                  const std::vector<std::vector<label>>& chains,
                                  const std::vector<std::vector<char>>& slides,
                                  const std::vector<double>& size, const ChainSlideOptions& options,
                                  FittingGeometry& geom)
{
    ChainSlideResult res;
    // The sliding points, each with its curve and place in the chain.
    struct Slider
    {
        label point, curve, index;
    };
    std::vector<Slider> sliders;
    for (std::size_t c = 0; c < chains.size(); ++c)
        for (std::size_t i = 1; i + 1 < chains[c].size(); ++i)
            if (slides[c][i])
                sliders.push_back({chains[c][i], static_cast<label>(c), static_cast<label>(i)});
    std::sort(sliders.begin(), sliders.end(),
              [](const Slider& a, const Slider& b) { return a.point < b.point; });
    res.nPoints = static_cast<label>(sliders.size());
    if (sliders.empty()) return res;
    // Colours: greedy in point order, no two points of a colour sharing a cell (so each
    // one's figures do not depend on another's move). The colours taken at a cell are kept
    // for the sliders' cells only (by index into sliderCells), as bits while they are few.
    std::vector<label> sliderCells;
    for (const Slider& s : sliders)
        for (label c : addr.pointCells[s.point]) sliderCells.push_back(c);
    std::sort(sliderCells.begin(), sliderCells.end());
    sliderCells.erase(std::unique(sliderCells.begin(), sliderCells.end()), sliderCells.end());
    auto cellSlot = [&](label c)
    { return std::lower_bound(sliderCells.begin(), sliderCells.end(), c) - sliderCells.begin(); };
    std::vector<std::uint64_t> cellBits(sliderCells.size(), 0);
    std::vector<std::vector<int>> cellMore(sliderCells.size()); // colours 64 and up
    std::vector<std::vector<std::size_t>> colours;
    for (std::size_t k = 0; k < sliders.size(); ++k)
    {
        const label p = sliders[k].point;
        int colour = 0;
        for (;; ++colour)
        {
            bool taken = false;
            for (label c : addr.pointCells[p])
            {
                const auto i = cellSlot(c);
                if (colour < 64)
                    taken = taken || (cellBits[i] >> colour & 1u);
                else
                    taken = taken || std::find(cellMore[i].begin(), cellMore[i].end(), colour) !=
                                         cellMore[i].end();
            }
            if (!taken) break;
        }
        for (label c : addr.pointCells[p])
        {
            const auto i = cellSlot(c);
            if (colour < 64)
                cellBits[i] |= std::uint64_t(1) << colour;
            else
                cellMore[i].push_back(colour);
        }
        if (static_cast<int>(colours.size()) <= colour) colours.resize(colour + 1);
        colours[colour].push_back(k);
    }
    std::vector<std::uint64_t>().swap(cellBits);
    std::vector<std::vector<int>>().swap(cellMore);
    std::vector<label>().swap(sliderCells);

    // The neighbourhood of each slider, gathered once for all passes.
    std::vector<PointStar> stars(sliders.size());
    tbb::parallel_for(std::size_t(0), sliders.size(),
                      [&](std::size_t k) { stars[k].gather(mesh, addr, sliders[k].point); });
    // The curve parameters of each slider's chain neighbours and its own (entries 3k,
    // 3k + 1, 3k + 2: previous, own, next), kept up to date as the sliders move (only
    // they move here).
    std::vector<double> param(3 * sliders.size());
    auto entryPoint = [&](std::size_t e)
    {
        const Slider& s = sliders[e / 3];
        return chains[s.curve][s.index + static_cast<label>(e % 3) - 1];
    };
    auto parameterOf = [&](std::size_t e)
    {
        double d;
        return curves.curves[sliders[e / 3].curve].nearestParameter(mesh.points[entryPoint(e)], d);
    };
    tbb::parallel_for(std::size_t(0), param.size(),
                      [&](std::size_t e) { param[e] = parameterOf(e); });
    std::vector<std::pair<label, label>> entries(param.size()); // (point, entry), ascending
    for (std::size_t e = 0; e < param.size(); ++e)
        entries[e] = {entryPoint(e), static_cast<label>(e)};
    std::sort(entries.begin(), entries.end());
    auto movedPoint = [&](label p)
    {
        auto it = std::lower_bound(entries.begin(), entries.end(), std::make_pair(p, label(0)));
        for (; it != entries.end() && it->first == p; ++it)
            param[it->second] = parameterOf(it->second);
    };
    // A slider that stayed keeps staying until a point moves in its cells or in the cells
    // across a face from them (its figures, its cells' tet limits and its curve parameters
    // depend on nothing else), so it is tried again only then. regionSliders: (cell,
    // slider) for every cell of each slider's region, ascending.
    std::vector<std::pair<label, label>> regionSliders;
    {
        const label nI = mesh.nInternalFaces();
        std::vector<label> region;
        for (std::size_t k = 0; k < sliders.size(); ++k)
        {
            region.clear();
            for (label c : addr.pointCells[sliders[k].point])
            {
                region.push_back(c);
                for (label f : addr.cellFaces[c])
                    if (f < nI)
                        region.push_back(mesh.owner[f] == c ? mesh.neighbour[f] : mesh.owner[f]);
            }
            std::sort(region.begin(), region.end());
            region.erase(std::unique(region.begin(), region.end()), region.end());
            for (label c : region) regionSliders.emplace_back(c, static_cast<label>(k));
        }
        std::sort(regionSliders.begin(), regionSliders.end());
    }
    std::vector<char> dirty(sliders.size(), 1);
    auto touch = [&](label q)
    {
        for (label c : addr.pointCells[q])
        {
            auto it = std::lower_bound(regionSliders.begin(), regionSliders.end(),
                                       std::make_pair(c, label(0)));
            for (; it != regionSliders.end() && it->first == c; ++it) dirty[it->second] = 1;
        }
    };
    tbb::enumerable_thread_specific<PointStar::Buffers> buffers;
    for (int pass = 0; pass < options.nPasses; ++pass)
    {
        label nPass = 0;
        for (const std::vector<std::size_t>& colour : colours)
        {
            std::vector<Point> best(colour.size());
            std::vector<char> moves(colour.size(), 0);
            tbb::parallel_for(std::size_t(0), colour.size(),
                              [&](std::size_t i)
                              {
                                  const std::size_t k = colour[i];
                                  if (!dirty[k]) return; // the same figures: it stays again
                                  dirty[k] = 0;
                                  const Slider& s = sliders[k];
                                  const FeatureCurve& curve = curves.curves[s.curve];
                                  const label p = s.point;
                                  const double sPrev = param[3 * k];
                                  const double s0 = param[3 * k + 1];
                                  const double sNext = param[3 * k + 2];
                                  // Strictly between the chain neighbours, so the chain keeps its
                                  // order.
                                  const double lo = sPrev + 0.2 * (s0 - sPrev);
                                  const double hi = sNext - 0.2 * (sNext - s0);
                                  const PointStar& star = stars[k];
                                  // Kept per thread: no allocation per slider and pass.
                                  PointStar::Buffers& buf = buffers.local();
                                  const double now =
                                      worstWithPointAt(mesh, addr, geom, p, mesh.points[p],
                                                       options.safe.minTetQuality, star, buf);
                                  double bestWorst = now;
                                  const double h = options.stepSize * size[p];
                                  for (int j = -options.nCandidates; j <= options.nCandidates; ++j)
                                  {
                                      if (j == 0) continue;
                                      const double sj = s0 + j * h;
                                      if (sj <= lo || sj >= hi) continue;
                                      const Point x = curve.at(sj);
                                      const double cutoff = bestWorst - options.minGain;
                                      const double w = worstWithPointAt(mesh, addr, geom, p, x,
                                                                        options.safe.minTetQuality,
                                                                        star, buf, cutoff);
                                      if (w < cutoff)
                                      {
                                          bestWorst = w;
                                          best[i] = x;
                                          moves[i] = 1;
                                      }
                                  }
                              });
            std::vector<label> movers;
            std::vector<Point> trial, from;
            for (std::size_t i = 0; i < colour.size(); ++i)
            {
                if (!moves[i]) continue;
                movers.push_back(sliders[colour[i]].point);
                trial.push_back(best[i]);
            }
            if (movers.empty()) continue;
            std::vector<Point> wanted = trial;
            for (label p : movers) from.push_back(mesh.points[p]);
            moveSafely(mesh, addr, movers, trial, options.safe, geom);
            // Part of the way is off a curved curve: back to where it was.
            std::vector<label> back;
            std::vector<Point> backTo;
            for (std::size_t i = 0; i < movers.size(); ++i)
            {
                if (mesh.points[movers[i]] == wanted[i])
                    ++nPass;
                else if (mesh.points[movers[i]] != from[i])
                {
                    back.push_back(movers[i]);
                    backTo.push_back(from[i]);
                }
            }
            moveSafely(mesh, addr, back, backTo, options.safe, geom);
            for (label p : movers)
            {
                movedPoint(p);
                touch(p);
            }
        }
        res.nSlid += nPass;
        if (nPass == 0) break;
    }
    return res;
}
} // namespace pm
