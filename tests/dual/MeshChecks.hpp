// Test oracles for polyhedral meshes, written independently of the code under test:
// OpenFOAM's face and cell centres (fan from the face's average point; volume-weighted
// pyramids from the average of face centres), closedness, the tet decomposition
// (face centre, edge, cell centre), face sharing, point usage, boundary manifoldness.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm::test
{
struct FaceGeom
{
    Point centre;
    Vector area;
};

inline FaceGeom faceGeom(const PolyMesh& m, label f)
{
    auto fv = m.face(f);
    const auto& p = m.points;
    if (fv.size() == 3)
    {
        return {(p[fv[0]] + p[fv[1]] + p[fv[2]]) / 3.0,
                0.5 * (p[fv[1]] - p[fv[0]]).cross(p[fv[2]] - p[fv[0]])};
    }
    Point avg = Point::Zero();
    for (label v : fv) avg += p[v];
    avg /= double(fv.size());
    Vector sumN = Vector::Zero();
    double sumA = 0;
    Point sumAc = Point::Zero();
    for (std::size_t i = 0; i < fv.size(); ++i)
    {
        const Point& a = p[fv[i]];
        const Point& b = p[fv[(i + 1) % fv.size()]];
        const Vector n = (b - a).cross(avg - a);
        const double mag = n.norm();
        sumN += n;
        sumA += mag;
        sumAc += mag * (a + b + avg);
    }
    return {sumA > VSMALL ? Point(sumAc / (3.0 * sumA)) : avg, 0.5 * sumN};
}

struct MeshReport
{
    label nCells = 0;
    double maxOpenness = 0;  // |sum Sf| / sum |Sf| over cells
    label nOpenCells = 0;    // topologically: an edge not used twice, oppositely, in a cell
    label nNegativeTets = 0; // tets (face centre, edge, cell centre) with volume <= 0
    label nNegativePyramids = 0;
    label nUnusedPoints = 0;
    label nDuplicateFaces = 0;
    label nBadOrder = 0;         // internal faces out of upper-triangular order
    label nBadBoundaryEdges = 0; // boundary edges not shared by exactly 2 boundary faces
    label eulerBoundary = 0;     // V - E + F of the boundary surface
    double volume = 0;           // sum of cell volumes
    double boundaryVolume = 0;   // enclosed by the boundary (divergence theorem)
    double minVolume = GREAT;
    std::vector<double> cellVolume;
    std::vector<Point> cellCentre;
};

inline MeshReport checkMesh(const PolyMesh& m)
{
    MeshReport r;
    const label nC = m.nCells(), nF = m.nFaces(), nI = m.nInternalFaces();
    r.nCells = nC;
    std::vector<FaceGeom> fg(nF);
    for (label f = 0; f < nF; ++f) fg[f] = faceGeom(m, f);
    std::vector<label> cfStart, cf;
    m.cellFaces(cfStart, cf);
    r.cellVolume.assign(nC, 0);
    r.cellCentre.assign(nC, Point::Zero());
    for (label c = 0; c < nC; ++c)
    {
        Vector sumS = Vector::Zero();
        double sumMag = 0;
        Point est = Point::Zero();
        const label n = cfStart[c + 1] - cfStart[c];
        for (label i = cfStart[c]; i < cfStart[c + 1]; ++i)
        {
            const label f = cf[i];
            const Vector s = m.owner[f] == c ? fg[f].area : Vector(-fg[f].area);
            sumS += s;
            sumMag += s.norm();
            est += fg[f].centre;
        }
        est /= double(n);
        r.maxOpenness = std::max(r.maxOpenness, sumS.norm() / std::max(sumMag, VSMALL));
        double vol = 0;
        Point vc = Point::Zero();
        for (label i = cfStart[c]; i < cfStart[c + 1]; ++i)
        {
            const label f = cf[i];
            const Vector s = m.owner[f] == c ? fg[f].area : Vector(-fg[f].area);
            const double pyr = s.dot(fg[f].centre - est) / 3.0;
            vol += pyr;
            vc += pyr * (0.75 * fg[f].centre + 0.25 * est);
        }
        r.cellVolume[c] = vol;
        r.cellCentre[c] = std::abs(vol) > VSMALL ? Point(vc / vol) : est;
        r.volume += vol;
        r.minVolume = std::min(r.minVolume, vol);
        // Topological closedness: each edge twice, in opposite directions.
        std::map<std::pair<label, label>, int> edges;
        for (label i = cfStart[c]; i < cfStart[c + 1]; ++i)
        {
            const label f = cf[i];
            auto fv = m.face(f);
            const bool out = m.owner[f] == c;
            for (std::size_t k = 0; k < fv.size(); ++k)
            {
                label a = fv[k], b = fv[(k + 1) % fv.size()];
                if (!out) std::swap(a, b);
                if (a < b)
                    edges[{a, b}] += 1;
                else
                    edges[{b, a}] += 100;
            }
        }
        for (const auto& [e, count] : edges)
        {
            if (count != 101)
            {
                ++r.nOpenCells;
                break;
            }
        }
    }
    for (label f = 0; f < nF; ++f)
    {
        auto fv = m.face(f);
        const label cells[2] = {m.owner[f], f < nI ? m.neighbour[f] : -1};
        for (int side = 0; side < 2; ++side)
        {
            const label c = cells[side];
            if (c < 0) continue;
            const double sign = side == 0 ? 1.0 : -1.0;
            if (sign * fg[f].area.dot(fg[f].centre - r.cellCentre[c]) <= 0) ++r.nNegativePyramids;
            for (std::size_t k = 0; k < fv.size(); ++k)
            {
                const Point& a = m.points[fv[k]];
                const Point& b = m.points[fv[(k + 1) % fv.size()]];
                const double v =
                    sign *
                    (a - fg[f].centre).cross(b - fg[f].centre).dot(fg[f].centre - r.cellCentre[c]);
                if (v <= 0) ++r.nNegativeTets;
            }
        }
    }
    std::vector<char> used(m.nPoints(), 0);
    for (label v : m.faceVertices) used[v] = 1;
    r.nUnusedPoints = static_cast<label>(std::count(used.begin(), used.end(), 0));
    std::set<std::vector<label>> keys;
    for (label f = 0; f < nF; ++f)
    {
        auto fv = m.face(f);
        std::vector<label> k(fv.begin(), fv.end());
        std::sort(k.begin(), k.end());
        if (!keys.insert(k).second) ++r.nDuplicateFaces;
    }
    for (label f = 0; f < nI; ++f)
    {
        if (m.owner[f] >= m.neighbour[f]) ++r.nBadOrder;
        if (f > 0 && (m.owner[f] < m.owner[f - 1] ||
                      (m.owner[f] == m.owner[f - 1] && m.neighbour[f] <= m.neighbour[f - 1])))
        {
            ++r.nBadOrder;
        }
    }
    std::map<std::pair<label, label>, int> bedges;
    std::set<label> bpoints;
    for (label f = nI; f < nF; ++f)
    {
        auto fv = m.face(f);
        for (std::size_t k = 0; k < fv.size(); ++k)
        {
            const label a = fv[k], b = fv[(k + 1) % fv.size()];
            bpoints.insert(a);
            if (a < b)
                bedges[{a, b}] += 1;
            else
                bedges[{b, a}] += 100;
        }
        r.boundaryVolume += fg[f].centre.dot(fg[f].area) / 3.0;
    }
    for (const auto& [e, count] : bedges)
    {
        if (count != 101) ++r.nBadBoundaryEdges;
    }
    r.eulerBoundary =
        static_cast<label>(bpoints.size()) - static_cast<label>(bedges.size()) + (nF - nI);
    return r;
}
} // namespace pm::test
