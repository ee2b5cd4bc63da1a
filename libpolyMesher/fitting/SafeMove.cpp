#include "fitting/SafeMove.hpp"

#include <algorithm>

#include <tbb/parallel_for.h>

namespace pm
{
SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr, std::vector<Point>& trial,
                          const SafeMoveOptions& options)
{
    FittingGeometry geom(mesh, addr);
    return moveSafely(mesh, addr, trial, options, geom);
}

SafeMoveResult moveSafely(PolyMesh& mesh, const MeshAddressing& addr, std::vector<Point>& trial,
                          const SafeMoveOptions& options, FittingGeometry& geom)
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

    // Every cell touching a moved point, with the quality it may not fall below.
    std::vector<double> limit(nC, -GREAT);
    std::vector<char> cellFlag(nC, 0);
    for (label p : moved)
    {
        for (label c : addr.pointCells[p]) cellFlag[c] = 1;
    }
    std::vector<label> affected;
    for (label c = 0; c < nC; ++c)
    {
        if (cellFlag[c]) affected.push_back(c);
    }
    tbb::parallel_for(std::size_t(0), affected.size(),
                      [&](std::size_t i)
                      {
                          const label c = affected[i];
                          limit[c] = std::min(options.minTetQuality, geom.cells[c].tetQuality);
                      });

    std::vector<Point> oldPos(moved.size());
    std::vector<double> scale(nP, 0.0);
    std::vector<label> movedIndex(nP, noLabel);
    for (std::size_t i = 0; i < moved.size(); ++i)
    {
        const label p = moved[i];
        oldPos[i] = mesh.points[p];
        scale[p] = 1.0;
        movedIndex[p] = static_cast<label>(i);
        mesh.points[p] = trial[p];
    }
    geom.update(mesh, addr, moved);

    std::vector<label> toCheck = std::move(affected);
    std::vector<char> bad;
    std::vector<char> changed(nP, 0);
    std::vector<label> changedPoints;
    for (int round = 0;; ++round)
    {
        const label nCheck = static_cast<label>(toCheck.size());
        bad.assign(nCheck, 0);
        tbb::parallel_for(label(0), nCheck,
                          [&](label i)
                          {
                              const label c = toCheck[i];
                              bad[i] = geom.cells[c].tetQuality < limit[c];
                          });
        changedPoints.clear();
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
        geom.update(mesh, addr, changedPoints);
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
    changedPoints.clear();
    for (label p : moved)
    {
        if (scale[p] == 1.0)
            ++res.nFull;
        else if (scale[p] > 0.0)
            ++res.nPartial;
        else
        {
            ++res.nReverted;
            if (mesh.points[p] != oldPos[movedIndex[p]])
            {
                mesh.points[p] = oldPos[movedIndex[p]];
                changedPoints.push_back(p);
            }
        }
        trial[p] = mesh.points[p];
    }
    geom.update(mesh, addr, changedPoints);
    return res;
}
} // namespace pm
