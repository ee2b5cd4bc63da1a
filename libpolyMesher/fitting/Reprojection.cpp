#include "fitting/Reprojection.hpp"

#include "fitting/Projection.hpp"

namespace pm
{
ReprojectionResult reprojectOffSurfacePoints(PolyMesh& mesh, const MeshAddressing& addr,
                                             const std::vector<char>& fixed,
                                             const NearestSurface& surface,
                                             const ReprojectionOptions& options,
                                             FittingGeometry& geom)
{
    ReprojectionResult res;
    std::vector<label> points;
    std::vector<Point> trial;
    std::vector<char> held;
    PointJournal roundStart(mesh.nPoints()); // one for every round, cleared between them
    for (int round = 0; round < options.nRounds; ++round)
    {
        const ProjectionResult d = measureBoundaryDistance(mesh, addr, surface);
        if (round == 0)
        {
            res.nOffSurfaceBefore = d.nOffSurface;
            res.nAboveToleranceBefore = d.nAboveTolerance;
        }
        res.nAboveToleranceAfter = d.nAboveTolerance;
        if (d.nAboveTolerance == 0) break;
        points.clear();
        trial.clear();
        for (label p : d.offSurfacePoints) // ascending, as moveSafely wants them
        {
            if (!fixed.empty() && fixed[p]) continue;
            const NearestHit hit = surface.nearest(mesh.points[p]);
            if (!hit.hit()) continue;
            points.push_back(p);
            trial.push_back(hit.point);
        }
        if (points.empty()) break;
        ++res.nRounds;
        // The round's own reference for its guard: where the points it moves were.
        roundStart.clear();
        geom.journals.push_back(&roundStart);
        const SafeMoveResult sm = moveSafely(mesh, addr, points, trial, options.safe, geom);
        res.nFull += sm.nFull;
        res.nPartial += sm.nPartial;
        const bool moved = sm.nFull + sm.nPartial > 0;
        if (moved)
        {
            held = fixed;
            held.resize(mesh.nPoints(), 0);
            for (label p : points) held[p] = 1;
            res.worstAfter =
                lowerWorstFaces(mesh, addr, held, options.worstFaces, &surface, geom).worstAfter;
        }
        geom.journals.pop_back();
        if (!moved) break; // nothing could move: the next round would not either
        res.nBlended += guardQuality(mesh, addr, roundStart, options.guard, geom).nBlendedPoints;
        if (round + 1 == options.nRounds)
        {
            res.nAboveToleranceAfter = measureBoundaryDistance(mesh, addr, surface).nAboveTolerance;
        }
    }
    return res;
}
} // namespace pm
