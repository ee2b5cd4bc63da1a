#include "fitting/SafeMove.hpp"

#include <algorithm>

#include <tbb/parallel_for.h>

#include "fitting/CellGeometry.hpp"

namespace pm
{
SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr, std::vector<Point>& trial,
                          const SafeMoveOptions& options)
{
    const label nP = mesh.nPoints();
    const label nC = mesh.nCells();
    SafeMoveResult res;
    std::vector<label> moved;
    for (label p = 0; p < nP; ++p)
    {
        if (trial[p] != mesh.points[p]) moved.push_back(p);
    }
    res.nRequested = static_cast<label>(moved.size());
    if (moved.empty()) return res;

    std::vector<char> cellFlag(nC, 0);
    std::vector<label> affected;
    for (label p : moved)
    {
        for (label c : addr.pointCells[p])
        {
            if (!cellFlag[c])
            {
                cellFlag[c] = 1;
                affected.push_back(c);
            }
        }
    }
    std::sort(affected.begin(), affected.end());
    const label nA = static_cast<label>(affected.size());
    std::vector<double> limit(nA);
    tbb::parallel_for(label(0), nA,
                      [&](label i)
                      {
                          const double q =
                              cellShape(mesh, addr, mesh.points, affected[i]).tetQuality;
                          limit[i] = std::min(options.minTetQuality, q);
                      });
    // Local index of affected cells, to find their limits.
    std::vector<label> affectedIndex(nC, noLabel);
    for (label i = 0; i < nA; ++i) affectedIndex[affected[i]] = i;

    std::vector<Point> oldPos(moved.size());
    std::vector<double> scale(nP, 0.0);
    for (std::size_t i = 0; i < moved.size(); ++i)
    {
        oldPos[i] = mesh.points[moved[i]];
        scale[moved[i]] = 1.0;
        mesh.points[moved[i]] = trial[moved[i]];
    }
    std::vector<label> movedIndex(nP, noLabel);
    for (std::size_t i = 0; i < moved.size(); ++i) movedIndex[moved[i]] = static_cast<label>(i);

    std::vector<label> toCheck = affected;
    std::vector<char> bad;
    std::vector<char> changed(nP, 0);
    for (int round = 0;; ++round)
    {
        const label nCheck = static_cast<label>(toCheck.size());
        bad.assign(nCheck, 0);
        tbb::parallel_for(label(0), nCheck,
                          [&](label i)
                          {
                              const label c = toCheck[i];
                              bad[i] = cellShape(mesh, addr, mesh.points, c).tetQuality <
                                       limit[affectedIndex[c]];
                          });
        std::vector<label> changedPoints;
        for (label i = 0; i < nCheck; ++i)
        {
            if (!bad[i]) continue;
            for (label f : addr.cellFaces[toCheck[i]])
            {
                for (label v : mesh.face(f))
                {
                    if (scale[v] > 0.0 && !changed[v])
                    {
                        changed[v] = 1;
                        changedPoints.push_back(v);
                    }
                }
            }
        }
        if (changedPoints.empty()) break;
        std::sort(changedPoints.begin(), changedPoints.end());
        for (label v : changedPoints)
        {
            changed[v] = 0;
            scale[v] = round < options.maxHalvings ? 0.5 * scale[v] : 0.0;
            const label i = movedIndex[v];
            mesh.points[v] = oldPos[i] + scale[v] * (trial[v] - oldPos[i]);
        }
        toCheck.clear();
        for (label v : changedPoints)
        {
            for (label c : addr.pointCells[v])
            {
                if (cellFlag[c] != 2)
                {
                    cellFlag[c] = 2;
                    toCheck.push_back(c);
                }
            }
        }
        for (label c : toCheck) cellFlag[c] = 1;
        std::sort(toCheck.begin(), toCheck.end());
    }
    for (label p : moved)
    {
        if (scale[p] == 1.0)
            ++res.nFull;
        else if (scale[p] > 0.0)
            ++res.nPartial;
        else
        {
            ++res.nReverted;
            mesh.points[p] = oldPos[movedIndex[p]];
        }
        trial[p] = mesh.points[p];
    }
    return res;
}
} // namespace pm
