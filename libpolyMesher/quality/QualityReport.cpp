// QualityReport: histograms, the planar cut and index.html, all hand-written SVG/HTML.
#include "quality/QualityReport.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <unistd.h>
#include <unordered_map>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "quality/MeshGeometry.hpp"

namespace fs = std::filesystem;

namespace pm
{
namespace
{
std::string num(double x, const char* format = "%.4g")
{
    char buf[64];
    std::snprintf(buf, sizeof buf, format, x);
    return buf;
}

// Pixel coordinates: one decimal keeps a 1M-cell cut small and still sharp.
void appendPx(std::string& s, double x)
{
    char buf[32];
    const int n = std::snprintf(buf, sizeof buf, "%.1f", x);
    s.append(buf, static_cast<std::size_t>(n));
}

std::string xmlEscape(const std::string& text)
{
    std::string out;
    for (char c : text)
    {
        switch (c)
        {
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '&':
            out += "&amp;";
            break;
        case '"':
            out += "&quot;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

// 1, 2 or 5 times a power of ten, near range/nSteps.
scalar niceStep(scalar range, int nSteps)
{
    if (!(range > 0)) return 1;
    const scalar raw = range / nSteps;
    const scalar p = std::pow(10.0, std::floor(std::log10(raw)));
    const scalar m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

// A perceptually ordered map (dark blue -> green -> yellow), t in [0, 1].
std::string colourHex(scalar t)
{
    static const scalar stops[5][3] = {
        {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    t = std::clamp(t, 0.0, 1.0) * 4;
    const int i = std::min(3, static_cast<int>(t));
    const scalar f = t - i;
    char buf[8];
    int rgb[3];
    for (int k = 0; k < 3; ++k)
        rgb[k] = static_cast<int>(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
    return buf;
}

void fillStats(Histogram& h, std::span<const scalar> values)
{
    scalar sum = 0;
    h.minValue = std::numeric_limits<scalar>::max();
    h.maxValue = std::numeric_limits<scalar>::lowest();
    for (scalar x : values)
    {
        sum += x;
        h.minValue = std::min(h.minValue, x);
        h.maxValue = std::max(h.maxValue, x);
    }
    if (values.empty()) h.minValue = h.maxValue = 0;
    h.average = values.empty() ? 0 : sum / static_cast<scalar>(values.size());
}

constexpr int nColourBuckets = 16;
} // namespace

Histogram linearHistogram(std::span<const scalar> values, scalar lo, scalar hi, label nBins)
{
    if (nBins < 1 || !(hi > lo)) fatal("linearHistogram: need hi > lo and at least one bin");
    Histogram h;
    fillStats(h, values);
    h.edges.resize(nBins + 1);
    for (label i = 0; i <= nBins; ++i) h.edges[i] = lo + (hi - lo) * i / nBins;
    h.counts.assign(nBins, 0);
    for (scalar x : values)
    {
        const auto b = static_cast<label>(std::floor((x - lo) / (hi - lo) * nBins));
        ++h.counts[std::clamp<label>(b, 0, nBins - 1)];
    }
    h.nValues = static_cast<label>(values.size());
    return h;
}

Histogram logHistogram(std::span<const scalar> values, label nBins)
{
    if (nBins < 1) fatal("logHistogram: need at least one bin");
    std::vector<scalar> positive;
    positive.reserve(values.size());
    for (scalar x : values)
        if (x > 0) positive.push_back(x);
    Histogram h;
    fillStats(h, positive);
    h.logX = true;
    h.nExcluded = static_cast<label>(values.size() - positive.size());
    scalar lo = positive.empty() ? 1 : h.minValue, hi = positive.empty() ? 1 : h.maxValue;
    if (hi <= lo * (1 + 1e-9))
    {
        // All equal but for round-off: an odd number of bins, so they share the middle one.
        lo /= 1.1, hi *= 1.1;
        nBins += 1 - nBins % 2;
    }
    const scalar llo = std::log(lo), lhi = std::log(hi);
    h.edges.resize(nBins + 1);
    for (label i = 0; i <= nBins; ++i) h.edges[i] = std::exp(llo + (lhi - llo) * i / nBins);
    h.edges.front() = lo, h.edges.back() = hi;
    h.counts.assign(nBins, 0);
    for (scalar x : positive)
    {
        const auto b = static_cast<label>(std::floor((std::log(x) - llo) / (lhi - llo) * nBins));
        ++h.counts[std::clamp<label>(b, 0, nBins - 1)];
    }
    h.nValues = static_cast<label>(positive.size());
    return h;
}

Histogram integerHistogram(std::span<const label> values, label maxBins)
{
    Histogram h;
    h.integerBins = true;
    label lo = values.empty() ? 0 : *std::min_element(values.begin(), values.end());
    label hi = values.empty() ? 0 : *std::max_element(values.begin(), values.end());
    scalar sum = 0;
    for (label x : values) sum += x;
    h.minValue = lo, h.maxValue = hi;
    h.average = values.empty() ? 0 : sum / static_cast<scalar>(values.size());
    label nBins = hi - lo + 1;
    if (nBins > maxBins) nBins = maxBins, h.lastBinOpen = true;
    h.edges.resize(nBins + 1);
    for (label i = 0; i <= nBins; ++i) h.edges[i] = lo + i - 0.5;
    h.counts.assign(nBins, 0);
    for (label x : values) ++h.counts[std::min(x - lo, nBins - 1)];
    h.nValues = static_cast<label>(values.size());
    return h;
}

std::string histogramSvg(const Histogram& h)
{
    const double W = 720, H = 420, left = 80, right = 24, top = 56, bottom = 64;
    const double pw = W - left - right, ph = H - top - bottom;
    const auto nBins = static_cast<label>(h.counts.size());
    const scalar lo = h.edges.front(), hi = h.edges.back();
    auto xOf = [&](scalar x)
    {
        const scalar t = h.logX ? std::log(x / lo) / std::log(hi / lo) : (x - lo) / (hi - lo);
        return left + pw * std::clamp(t, -0.05, 1.05);
    };
    const label maxCount = nBins ? *std::max_element(h.counts.begin(), h.counts.end()) : 0;
    const scalar yStep = niceStep(std::max<label>(maxCount, 1), 5);
    const scalar yTop = std::max<scalar>(yStep, std::ceil(maxCount / yStep) * yStep);
    auto yOf = [&](scalar c) { return top + ph * (1 - c / yTop); };

    std::string s;
    s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"720\" height=\"420\" "
         "viewBox=\"0 0 720 420\" font-family=\"sans-serif\">\n";
    s += "<rect width=\"720\" height=\"420\" fill=\"white\"/>\n";
    std::string title = h.title + ": min " + num(h.minValue) + ", max " + num(h.maxValue) +
                        ", average " + num(h.average);
    if (h.nExcluded) title += " (" + std::to_string(h.nExcluded) + " non-positive not shown)";
    s += "<text x=\"360\" y=\"24\" text-anchor=\"middle\" font-size=\"15\" "
         "font-weight=\"bold\">" +
         xmlEscape(title) + "</text>\n";
    s += "<text x=\"360\" y=\"42\" text-anchor=\"middle\" font-size=\"11\" fill=\"#555\">" +
         std::to_string(h.nValues) + " values, " + std::to_string(nBins) + " bins" +
         (h.logX ? ", logarithmic" : "") + "</text>\n";

    // Count grid and axis.
    s += "<g font-size=\"11\" text-anchor=\"end\">\n";
    for (scalar c = 0; c <= yTop * (1 + 1e-9); c += yStep)
    {
        const double y = yOf(c);
        s += "<line x1=\"" + num(left, "%.1f") + "\" x2=\"" + num(left + pw, "%.1f") + "\" y1=\"" +
             num(y, "%.1f") + "\" y2=\"" + num(y, "%.1f") + "\" stroke=\"#ddd\"/>";
        s += "<text x=\"" + num(left - 6, "%.1f") + "\" y=\"" + num(y + 4, "%.1f") + "\">" +
             num(c, "%.0f") + "</text>\n";
    }
    s += "</g>\n";

    // Bars, with their counts above them when there is room.
    const bool showCounts = nBins <= 40;
    s += "<g fill=\"#3b6fb6\" stroke=\"#1d3d6b\" stroke-width=\"0.5\">\n";
    for (label i = 0; i < nBins; ++i)
    {
        if (!h.counts[i]) continue;
        const double x0 = xOf(h.edges[i]), x1 = xOf(h.edges[i + 1]), y = yOf(h.counts[i]);
        s += "<rect x=\"" + num(x0 + 0.5, "%.1f") + "\" y=\"" + num(y, "%.1f") + "\" width=\"" +
             num(std::max(0.5, x1 - x0 - 1), "%.1f") + "\" height=\"" + num(top + ph - y, "%.1f") +
             "\"/>\n";
    }
    s += "</g>\n";
    if (showCounts)
    {
        const int fontSize = nBins <= 20 ? 10 : 8;
        s += "<g font-size=\"" + std::to_string(fontSize) +
             "\" text-anchor=\"middle\" fill=\"#222\">\n";
        for (label i = 0; i < nBins; ++i)
        {
            if (!h.counts[i]) continue;
            const double xc = 0.5 * (xOf(h.edges[i]) + xOf(h.edges[i + 1]));
            s += "<text x=\"" + num(xc, "%.1f") + "\" y=\"" + num(yOf(h.counts[i]) - 3, "%.1f") +
                 "\">" + std::to_string(h.counts[i]) + "</text>\n";
        }
        s += "</g>\n";
    }

    // Value axis: integer labels per bin, bin edges on a log axis, nice steps otherwise.
    s += "<line x1=\"" + num(left, "%.1f") + "\" x2=\"" + num(left + pw, "%.1f") + "\" y1=\"" +
         num(top + ph, "%.1f") + "\" y2=\"" + num(top + ph, "%.1f") + "\" stroke=\"#000\"/>\n";
    s += "<line x1=\"" + num(left, "%.1f") + "\" x2=\"" + num(left, "%.1f") + "\" y1=\"" +
         num(top, "%.1f") + "\" y2=\"" + num(top + ph, "%.1f") + "\" stroke=\"#000\"/>\n";
    s += "<g font-size=\"11\" text-anchor=\"middle\">\n";
    auto tick = [&](scalar x, const std::string& label)
    {
        const double px = xOf(x);
        s += "<line x1=\"" + num(px, "%.1f") + "\" x2=\"" + num(px, "%.1f") + "\" y1=\"" +
             num(top + ph, "%.1f") + "\" y2=\"" + num(top + ph + 4, "%.1f") +
             "\" stroke=\"#000\"/><text x=\"" + num(px, "%.1f") + "\" y=\"" +
             num(top + ph + 17, "%.1f") + "\">" + xmlEscape(label) + "</text>\n";
    };
    if (h.integerBins)
    {
        const label every = std::max<label>(1, nBins / 20);
        for (label i = 0; i < nBins; i += every)
        {
            const auto k = static_cast<long>(std::lround(h.edges[i] + 0.5));
            tick(h.edges[i] + 0.5,
                 std::to_string(k) + (h.lastBinOpen && i == nBins - 1 ? "+" : ""));
        }
    }
    else if (h.logX)
    {
        const label every = std::max<label>(1, nBins / 6);
        for (label i = 0; i <= nBins; i += every) tick(h.edges[i], num(h.edges[i], "%.3g"));
    }
    else
    {
        const scalar step = niceStep(hi - lo, 9);
        for (scalar x = std::ceil(lo / step) * step; x <= hi * (1 + 1e-9) + 1e-12; x += step)
            tick(x, num(x, "%.4g"));
    }
    s += "</g>\n";
    s += "<text x=\"" + num(left + pw / 2, "%.1f") + "\" y=\"" + num(H - 14, "%.1f") +
         "\" text-anchor=\"middle\" font-size=\"13\">" + xmlEscape(h.xLabel) + "</text>\n";
    s += "<text x=\"18\" y=\"" + num(top + ph / 2, "%.1f") +
         "\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 18 " +
         num(top + ph / 2, "%.1f") + ")\">count</text>\n";

    if (h.marker && *h.marker >= lo && *h.marker <= hi)
    {
        const double px = xOf(*h.marker);
        s += "<line x1=\"" + num(px, "%.1f") + "\" x2=\"" + num(px, "%.1f") + "\" y1=\"" +
             num(top, "%.1f") + "\" y2=\"" + num(top + ph, "%.1f") +
             "\" stroke=\"#d62728\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"/>\n";
        s += "<text x=\"" + num(px - 4, "%.1f") + "\" y=\"" + num(top + 12, "%.1f") +
             "\" text-anchor=\"end\" font-size=\"11\" fill=\"#d62728\">" +
             xmlEscape(h.markerLabel) + "</text>\n";
    }
    s += "</svg>\n";
    return s;
}

int axisFromName(const std::string& name)
{
    if (name == "x" || name == "X") return 0;
    if (name == "y" || name == "Y") return 1;
    if (name == "z" || name == "Z") return 2;
    throw FatalError("option -cut: expected x, y or z (the plane's normal), found '" + name + "'");
}

PlaneCut cutMesh(const PolyMesh& mesh, int axis, scalar at)
{
    PlaneCut cut;
    cut.axis = axis;
    cut.at = at;
    // Normal z: (x, y); normal x: (y, z); normal y: (x, z), so the second axis is "up".
    cut.u = axis == 0 ? 1 : 0;
    cut.v = axis == 2 ? 1 : 2;

    // Crossing points are keyed by the mesh edge they lie on (lower vertex first) and
    // computed from that edge alone, so two faces sharing the edge get the same point.
    struct Crossing
    {
        std::uint64_t edge;
        scalar pu, pv;
    };
    auto crossing = [&](label a, label b)
    {
        if (a > b) std::swap(a, b);
        const Point& pa = mesh.points[a];
        const Point& pb = mesh.points[b];
        const scalar da = pa[axis] - at, db = pb[axis] - at;
        const scalar t = da / (da - db);
        return Crossing{(static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b),
                        pa[cut.u] + t * (pb[cut.u] - pa[cut.u]),
                        pa[cut.v] + t * (pb[cut.v] - pa[cut.v])};
    };

    std::vector<std::array<std::uint64_t, 2>> segmentEdges;
    std::vector<Crossing> work;
    for (label f = 0; f < mesh.nFaces(); ++f)
    {
        const auto verts = mesh.face(f);
        bool below = false, above = false;
        for (label p : verts) (mesh.points[p][axis] >= at ? above : below) = true;
        if (!(below && above)) continue;
        work.clear();
        const auto n = verts.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            const label a = verts[i], b = verts[(i + 1) % n];
            if ((mesh.points[a][axis] >= at) != (mesh.points[b][axis] >= at))
                work.push_back(crossing(a, b));
        }
        if (work.size() > 2)
        {
            // A non-convex face crosses more than twice: pair the points along the line.
            const scalar du = work.back().pu - work.front().pu;
            const scalar dv = work.back().pv - work.front().pv;
            std::sort(work.begin(), work.end(),
                      [&](const Crossing& x, const Crossing& y)
                      { return x.pu * du + x.pv * dv < y.pu * du + y.pv * dv; });
        }
        for (std::size_t i = 0; i + 1 < work.size(); i += 2)
        {
            cut.segments.push_back({work[i].pu, work[i].pv, work[i + 1].pu, work[i + 1].pv});
            cut.segmentFace.push_back(f);
            segmentEdges.push_back({work[i].edge, work[i + 1].edge});
        }
    }

    // Segments per cell (CSR), then chain each cell's segments into closed loops.
    const label nCells = mesh.nCells();
    std::vector<label> offsets(nCells + 1, 0);
    const auto nSeg = static_cast<label>(cut.segments.size());
    for (label s = 0; s < nSeg; ++s)
    {
        const label f = cut.segmentFace[s];
        ++offsets[mesh.owner[f] + 1];
        if (f < mesh.nInternalFaces()) ++offsets[mesh.neighbour[f] + 1];
    }
    for (label c = 0; c < nCells; ++c) offsets[c + 1] += offsets[c];
    std::vector<label> cellSegments(offsets[nCells]);
    {
        std::vector<label> fill(offsets.begin(), offsets.end() - 1);
        for (label s = 0; s < nSeg; ++s)
        {
            const label f = cut.segmentFace[s];
            cellSegments[fill[mesh.owner[f]]++] = s;
            if (f < mesh.nInternalFaces()) cellSegments[fill[mesh.neighbour[f]]++] = s;
        }
    }
    std::vector<char> used;
    for (label c = 0; c < nCells; ++c)
    {
        const label b = offsets[c], e = offsets[c + 1];
        if (b == e) continue;
        cut.cutCells.push_back(c);
        used.assign(e - b, 0);
        const std::size_t pointsBefore = cut.polygonPoints.size();
        const std::size_t polygonsBefore = cut.polygonCell.size();
        bool closed = true;
        for (label first = 0; first < e - b && closed; ++first)
        {
            if (used[first]) continue;
            used[first] = 1;
            const label s0 = cellSegments[b + first];
            const std::uint64_t start = segmentEdges[s0][0];
            std::uint64_t current = segmentEdges[s0][1];
            cut.polygonPoints.push_back({cut.segments[s0][0], cut.segments[s0][1]});
            cut.polygonPoints.push_back({cut.segments[s0][2], cut.segments[s0][3]});
            while (current != start)
            {
                label next = -1;
                int end = 0;
                for (label k = 0; k < e - b && next < 0; ++k)
                {
                    if (used[k]) continue;
                    const label s = cellSegments[b + k];
                    if (segmentEdges[s][0] == current)
                        next = k, end = 1;
                    else if (segmentEdges[s][1] == current)
                        next = k, end = 0;
                }
                if (next < 0)
                {
                    closed = false;
                    break;
                }
                used[next] = 1;
                const label s = cellSegments[b + next];
                current = segmentEdges[s][end];
                if (current != start)
                    cut.polygonPoints.push_back(
                        {cut.segments[s][2 * end], cut.segments[s][2 * end + 1]});
            }
            if (!closed) break;
            cut.polygonOffsets.push_back(static_cast<label>(cut.polygonPoints.size()));
            cut.polygonCell.push_back(c);
        }
        if (!closed)
        {
            // Drop this cell's partial loops: it is drawn by its segments only.
            cut.polygonPoints.resize(pointsBefore);
            cut.polygonCell.resize(polygonsBefore);
            cut.polygonOffsets.resize(polygonsBefore + 1);
            ++cut.nUnclosedCells;
        }
    }
    return cut;
}

std::vector<scalar> cellFieldForCut(const PolyMesh& mesh, const CheckMeshResults& results,
                                    const std::string& field)
{
    const label nCells = mesh.nCells();
    std::vector<scalar> value(nCells, 0);
    if (field == "size")
    {
        if (static_cast<label>(results.cellVolume.size()) != nCells)
            fatal("cellFieldForCut: the results hold no cell volumes (keepFields not set?)");
        for (label c = 0; c < nCells; ++c) value[c] = std::cbrt(std::abs(results.cellVolume[c]));
        return value;
    }
    const std::vector<scalar>* faceField = nullptr;
    if (field == "nonOrthogonality")
        faceField = &results.faceNonOrthogonality;
    else if (field == "skewness")
        faceField = &results.faceSkewness;
    else
        throw FatalError("option -field: expected nonOrthogonality, skewness or size, found '" +
                         field + "'");
    if (static_cast<label>(faceField->size()) != mesh.nFaces())
        fatal("cellFieldForCut: the results hold no per-face " + field +
              " (keepFields not set, or the check was skipped)");
    for (label f = 0; f < mesh.nFaces(); ++f)
    {
        const scalar x = (*faceField)[f];
        value[mesh.owner[f]] = std::max(value[mesh.owner[f]], x);
        if (f < mesh.nInternalFaces())
            value[mesh.neighbour[f]] = std::max(value[mesh.neighbour[f]], x);
    }
    return value;
}

std::string cutSvg(const PlaneCut& cut, const std::vector<scalar>& cellValues,
                   const std::string& fieldLabel)
{
    // Drawing area left of the colour bar; uniform scale, centred.
    const double areaX = 20, areaY = 50, areaW = 660, areaH = 730;
    scalar umin = std::numeric_limits<scalar>::max(), umax = std::numeric_limits<scalar>::lowest();
    scalar vmin = umin, vmax = umax;
    for (const auto& s : cut.segments)
    {
        umin = std::min({umin, s[0], s[2]}), umax = std::max({umax, s[0], s[2]});
        vmin = std::min({vmin, s[1], s[3]}), vmax = std::max({vmax, s[1], s[3]});
    }
    if (cut.segments.empty()) umin = vmin = 0, umax = vmax = 1;
    const scalar su = std::max(umax - umin, VSMALL), sv = std::max(vmax - vmin, VSMALL);
    const double scale = std::min(areaW / su, areaH / sv);
    const double ox = areaX + 0.5 * (areaW - su * scale), oy = areaY + 0.5 * (areaH + sv * scale);
    auto px = [&](scalar u) { return ox + (u - umin) * scale; };
    auto py = [&](scalar v) { return oy - (v - vmin) * scale; };

    scalar lo = std::numeric_limits<scalar>::max(), hi = std::numeric_limits<scalar>::lowest();
    for (label c : cut.cutCells) lo = std::min(lo, cellValues[c]), hi = std::max(hi, cellValues[c]);
    if (cut.cutCells.empty()) lo = 0, hi = 1;
    if (fieldLabel.rfind("non-orthogonality", 0) == 0) lo = 0;
    auto bucketOf = [&](scalar x)
    {
        if (!(hi > lo)) return 0;
        return std::clamp(static_cast<int>((x - lo) / (hi - lo) * nColourBuckets), 0,
                          nColourBuckets - 1);
    };

    static const char* axisName[3] = {"x", "y", "z"};
    std::string s;
    s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"800\" height=\"800\" "
         "viewBox=\"0 0 800 800\" font-family=\"sans-serif\">\n";
    s += "<rect width=\"800\" height=\"800\" fill=\"white\"/>\n";
    s += "<text x=\"400\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" +
         xmlEscape("Cut " + std::string(axisName[cut.axis]) + " = " + num(cut.at) + ": " +
                   std::to_string(cut.cutCells.size()) + " cells, coloured by " + fieldLabel) +
         "</text>\n";
    s += "<text x=\"400\" y=\"40\" text-anchor=\"middle\" font-size=\"11\" fill=\"#555\">" +
         xmlEscape("horizontal " + std::string(axisName[cut.u]) + " [" + num(umin) + ", " +
                   num(umax) + "], vertical " + axisName[cut.v] + " [" + num(vmin) + ", " +
                   num(vmax) + "]") +
         "</text>\n";

    // One path per colour bucket: a 1M-cell cut stays a few MB.
    std::vector<std::string> bucketPaths(nColourBuckets);
    const auto nPoly = static_cast<label>(cut.polygonCell.size());
    for (label p = 0; p < nPoly; ++p)
    {
        std::string& d = bucketPaths[bucketOf(cellValues[cut.polygonCell[p]])];
        for (label i = cut.polygonOffsets[p]; i < cut.polygonOffsets[p + 1]; ++i)
        {
            d += i == cut.polygonOffsets[p] ? 'M' : 'L';
            appendPx(d, px(cut.polygonPoints[i][0]));
            d += ' ';
            appendPx(d, py(cut.polygonPoints[i][1]));
        }
        d += 'Z';
    }
    for (int b = 0; b < nColourBuckets; ++b)
        if (!bucketPaths[b].empty())
            s += "<path fill=\"" + colourHex((b + 0.5) / nColourBuckets) + "\" d=\"" +
                 bucketPaths[b] + "\"/>\n";

    // The face segments: cell outlines, thinner when the cells are small on screen.
    const double width = std::clamp(
        400.0 / std::sqrt(static_cast<double>(std::max<std::size_t>(cut.cutCells.size(), 1))), 0.1,
        0.8);
    std::string d;
    d.reserve(cut.segments.size() * 24);
    for (const auto& seg : cut.segments)
    {
        d += 'M';
        appendPx(d, px(seg[0]));
        d += ' ';
        appendPx(d, py(seg[1]));
        d += 'L';
        appendPx(d, px(seg[2]));
        d += ' ';
        appendPx(d, py(seg[3]));
    }
    if (!d.empty())
        s += "<path fill=\"none\" stroke=\"#222\" stroke-width=\"" + num(width, "%.2f") +
             "\" d=\"" + d + "\"/>\n";

    // Colour bar with the value of each bucket boundary every fourth bucket.
    const double barX = 712, barY = 80, barW = 22, barH = 640;
    s += "<g stroke=\"none\">\n";
    for (int b = 0; b < nColourBuckets; ++b)
    {
        const double y0 = barY + barH * (1 - (b + 1.0) / nColourBuckets);
        s += "<rect x=\"" + num(barX, "%.1f") + "\" y=\"" + num(y0, "%.1f") + "\" width=\"" +
             num(barW, "%.1f") + "\" height=\"" + num(barH / nColourBuckets + 0.5, "%.1f") +
             "\" fill=\"" + colourHex((b + 0.5) / nColourBuckets) + "\"/>\n";
    }
    s += "</g>\n<rect x=\"" + num(barX, "%.1f") + "\" y=\"" + num(barY, "%.1f") + "\" width=\"" +
         num(barW, "%.1f") + "\" height=\"" + num(barH, "%.1f") +
         "\" fill=\"none\" stroke=\"#000\" stroke-width=\"0.5\"/>\n";
    s += "<g font-size=\"11\">\n";
    for (int b = 0; b <= nColourBuckets; b += 4)
    {
        const double y = barY + barH * (1 - static_cast<double>(b) / nColourBuckets);
        s += "<text x=\"" + num(barX + barW + 4, "%.1f") + "\" y=\"" + num(y + 4, "%.1f") + "\">" +
             num(lo + (hi - lo) * b / nColourBuckets, "%.3g") + "</text>\n";
    }
    // The field's name runs up the left side of the bar, clear of the drawing.
    const std::string labelY = num(barY + barH / 2, "%.1f");
    s += "</g>\n<text x=\"702\" y=\"" + labelY +
         "\" text-anchor=\"middle\" font-size=\"11\" transform=\"rotate(-90 702 " + labelY +
         ")\">" + xmlEscape(fieldLabel) + "</text>\n";
    s += "</svg>\n";
    return s;
}

void requireReportableMesh(const PolyMesh& mesh, const std::string& what)
{
    if (mesh.nCells() <= 0 || mesh.nFaces() <= 0 || mesh.nPoints() <= 0)
        throw FatalError("cannot make a quality report of an empty mesh: expected cells, faces "
                         "and points, found " +
                             std::to_string(mesh.nCells()) + " cells, " +
                             std::to_string(mesh.nFaces()) + " faces and " +
                             std::to_string(mesh.nPoints()) + " points",
                         what);
}

namespace
{
void writeText(const fs::path& file, const std::string& text)
{
    std::ofstream out(file, std::ios::binary);
    if (!out) throw FatalError("cannot open the report file for writing", file.string());
    out << text;
    out.close();
    if (!out) throw FatalError("failed writing the report file", file.string());
}

std::string fieldLabelOf(const std::string& field)
{
    if (field == "nonOrthogonality") return "non-orthogonality (max over faces) [deg]";
    if (field == "skewness") return "skewness (max over faces)";
    return "cell size (cube root of volume)";
}
} // namespace

QualityReportSummary writeQualityReport(const PolyMesh& mesh, const fs::path& reportDir,
                                        const QualityReportOptions& options,
                                        const std::string& what)
{
    requireReportableMesh(mesh, what);
    CheckMeshOptions check;
    check.keepFields = true;
    const CheckMeshResults results = checkMeshQuality(mesh, check);
    return writeQualityReport(mesh, results, reportDir, options);
}

QualityReportSummary writeQualityReport(const PolyMesh& mesh, const CheckMeshResults& results,
                                        const fs::path& reportDir,
                                        const QualityReportOptions& options)
{
    requireReportableMesh(mesh, reportDir.string());
    const label nF = mesh.nFaces(), nIF = mesh.nInternalFaces(), nC = mesh.nCells();

    // Histograms.
    std::vector<std::pair<std::string, Histogram>> histograms;
    if (static_cast<label>(results.faceNonOrthogonality.size()) == nF && nIF > 0)
    {
        const std::span<const scalar> internal(results.faceNonOrthogonality.data(), nIF);
        const scalar top = std::max<scalar>(
            90, 5 * std::ceil(*std::max_element(internal.begin(), internal.end()) / 5));
        Histogram h = linearHistogram(internal, 0, top, static_cast<label>(top / 5));
        h.average = results.avgNonOrth; // checkMesh's: the angle of the mean cosine
        h.title = "Non-orthogonality (internal faces)";
        h.xLabel = "non-orthogonality [deg]";
        h.marker = 70;
        h.markerLabel = "70 deg (severe)";
        histograms.emplace_back("nonOrthogonality.svg", std::move(h));
    }
    if (static_cast<label>(results.faceSkewness.size()) == nF)
    {
        const scalar maxSkew =
            *std::max_element(results.faceSkewness.begin(), results.faceSkewness.end());
        const scalar step = niceStep(std::max<scalar>(5, maxSkew), 20);
        const auto nBins = static_cast<label>(std::ceil(std::max<scalar>(5, maxSkew) / step));
        Histogram h = linearHistogram(results.faceSkewness, 0, nBins * step, nBins);
        h.title = "Skewness (all faces)";
        h.xLabel = "skewness";
        h.marker = 4;
        h.markerLabel = "4 (high skewness)";
        histograms.emplace_back("skewness.svg", std::move(h));
    }
    if (static_cast<label>(results.cellVolume.size()) == nC)
    {
        std::vector<scalar> size(nC);
        for (label c = 0; c < nC; ++c)
            size[c] = results.cellVolume[c] > 0 ? std::cbrt(results.cellVolume[c]) : 0;
        Histogram h = logHistogram(size, 24);
        h.title = "Cell size";
        h.xLabel = "cube root of cell volume";
        histograms.emplace_back("cellSize.svg", std::move(h));
    }
    {
        std::vector<label> n(nF);
        for (label f = 0; f < nF; ++f) n[f] = mesh.faceSize(f);
        Histogram h = integerHistogram(n);
        h.title = "Vertices per face";
        h.xLabel = "vertices";
        histograms.emplace_back("verticesPerFace.svg", std::move(h));
    }
    {
        std::vector<label> n(nC, 0);
        for (label f = 0; f < nF; ++f)
        {
            ++n[mesh.owner[f]];
            if (f < nIF) ++n[mesh.neighbour[f]];
        }
        Histogram h = integerHistogram(n);
        h.title = "Faces per cell";
        h.xLabel = "faces";
        histograms.emplace_back("facesPerCell.svg", std::move(h));
    }

    // The cut, at the bounding-box centre unless told.
    BoundBox box;
    for (const Point& p : mesh.points) box.add(p);
    QualityReportSummary summary;
    summary.cutAt = options.cutAt ? *options.cutAt : box.centre()[options.cutAxis];
    const PlaneCut cut = cutMesh(mesh, options.cutAxis, summary.cutAt);
    const std::vector<scalar> cellValues = cellFieldForCut(mesh, results, options.field);
    summary.nCutCells = static_cast<label>(cut.cutCells.size());
    summary.nCutSegments = static_cast<label>(cut.segments.size());
    if (cut.segments.empty())
        warning("the cut plane " + std::string(1, "xyz"[options.cutAxis]) + " = " +
                num(summary.cutAt) + " misses the mesh (bounds " + num(box.min[options.cutAxis]) +
                " to " + num(box.max[options.cutAxis]) + "): the cut picture is empty");

    // Write everything into a temporary directory beside the target, then swap it in.
    const fs::path target = fs::absolute(reportDir);
    const std::string suffix = "." + std::to_string(::getpid());
    const fs::path tmp = target.string() + ".tmp" + suffix;
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    writeText(tmp / "cut.svg", cutSvg(cut, cellValues, fieldLabelOf(options.field)));
    for (const auto& [name, h] : histograms) writeText(tmp / name, histogramSvg(h));

    std::string html;
    html += "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Mesh quality: " +
            xmlEscape(options.title) +
            "</title>\n<style>body{font-family:sans-serif;margin:2em;background:#fafafa}"
            "table{border-collapse:collapse}td,th{padding:4px 12px;border-bottom:1px solid #ccc;"
            "text-align:left}.ok{color:#1a7f37;font-weight:bold}.bad{color:#c62828;font-weight:"
            "bold}figure{display:inline-block;margin:8px;vertical-align:top}img{border:1px solid "
            "#ccc;background:white}</style></head><body>\n";
    html += "<h1>Mesh quality: " + xmlEscape(options.title) + "</h1>\n";
    html += results.meshOK() ? "<p class=\"ok\">Mesh OK</p>\n"
                             : "<p class=\"bad\">Failed " +
                                   std::to_string(results.failedChecks.size()) + " mesh checks:";
    if (!results.meshOK())
    {
        for (const auto& f : results.failedChecks) html += " " + xmlEscape(f);
        html += "</p>\n";
    }
    auto row = [&](const std::string& name, const std::string& value)
    { html += "<tr><th>" + name + "</th><td>" + value + "</td></tr>\n"; };
    html += "<table>\n";
    row("cells", std::to_string(nC));
    row("faces", std::to_string(nF) + " (" + std::to_string(nIF) + " internal)");
    row("points", std::to_string(mesh.nPoints()));
    row("max non-orthogonality", num(results.maxNonOrth) + " deg");
    row("average non-orthogonality", num(results.avgNonOrth) + " deg");
    row("max skewness", num(results.maxSkewness));
    row("severely non-orthogonal faces (&gt; 70 deg)", std::to_string(results.nSevereNonOrth));
    row("highly skewed faces (&gt; 4)", std::to_string(results.nHighSkewFaces));
    row("cell volume", num(results.minVolume) + " to " + num(results.maxVolume) + ", total " +
                           num(results.totalVolume));
    for (const auto& w : results.warnings) row("warning", xmlEscape(w));
    html += "</table>\n";
    html +=
        "<h2>Cut " + std::string(1, "xyz"[options.cutAxis]) + " = " + num(summary.cutAt) +
        "</h2>\n<figure><img src=\"cut.svg\" width=\"800\" height=\"800\" alt=\"cut\"></figure>\n";
    html += "<h2>Histograms</h2>\n";
    for (const auto& [name, h] : histograms)
        html += "<figure><img src=\"" + name + "\" width=\"720\" height=\"420\" alt=\"" +
                xmlEscape(h.title) + "\"></figure>\n";
    html += "</body></html>\n";
    writeText(tmp / "index.html", html);

    // Swap: the old report (if any) is moved aside first, since rename cannot replace a
    // non-empty directory.
    const fs::path old = target.string() + ".old" + suffix;
    if (fs::exists(target)) fs::rename(target, old);
    fs::rename(tmp, target);
    fs::remove_all(old);

    summary.dir = target;
    summary.files.push_back(target / "index.html");
    summary.files.push_back(target / "cut.svg");
    for (const auto& [name, h] : histograms) summary.files.push_back(target / name);
    return summary;
}
} // namespace pm
