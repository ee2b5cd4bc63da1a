// How much of a feature curve the mesh follows: samples of the curve not covered by a
// boundary mesh edge whose two ends (and middle) lie on it. Shared by the fitting unit
// tests and the feature-capture integration tests.
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include "fitting/FeatureChains.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/Projection.hpp"

namespace pm::test
{
// The mean local size of the boundary points (boundaryPointSize): the scale of the
// coverage tolerance.
inline double meanBoundarySize(const PolyMesh& m, const MeshAddressing& addr)
{
    const std::vector<double> size = boundaryPointSize(m, addr);
    double meanSize = 0.0;
    for (label p : addr.boundaryPoints) meanSize += size[p];
    return meanSize / std::max<std::size_t>(addr.boundaryPoints.size(), 1);
}

inline int uncoveredOnCurve(const PolyMesh& m, const MeshAddressing& addr, const FeatureCurve& c,
                            double tol, int nSamples = 40)
{
    std::vector<std::pair<double, double>> spans;
    for (label p : addr.boundaryPoints)
    {
        double dp;
        const double sp = c.nearestParameter(m.points[p], dp);
        if (dp > tol) continue;
        for (label q : addr.boundaryPointPoints[p])
        {
            double dq;
            if (q < p) continue;
            const double sq = c.nearestParameter(m.points[q], dq);
            if (dq > tol) continue;
            // The edge's middle on the curve too (a chord across a bend is not on it).
            double dm;
            c.nearestParameter(0.5 * (m.points[p] + m.points[q]), dm);
            const double len = (m.points[p] - m.points[q]).norm();
            if (dm > tol + 0.05 * len) continue;
            spans.emplace_back(std::min(sp, sq), std::max(sp, sq));
        }
    }
    int uncovered = 0;
    for (int i = 1; i < nSamples; ++i)
    {
        const double s = c.length() * i / nSamples;
        bool covered = false;
        for (auto [lo, hi] : spans) covered = covered || (s >= lo - 1e-9 && s <= hi + 1e-9);
        uncovered += !covered;
    }
    return uncovered;
}
} // namespace pm::test
