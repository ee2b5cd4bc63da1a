#include "fitting/BoundaryFitter.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <optional>
#include <ostream>
#include <sstream>

#include <tbb/parallel_for.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "core/Log.hpp"
#include "fitting/CellGeometry.hpp"
#include "fitting/FittingBand.hpp"
#include "fitting/PatchAssignment.hpp"
#include "mesh/SymmetryPlanes.hpp"
#include "quality/MeshGeometry.hpp"

namespace pm
{
void logMeshStats(const char* step, const MeshStats& st)
{
    info() << "    " << std::left << std::setw(22) << step << std::right
           << " non-orthogonality max " << std::fixed << std::setprecision(2) << st.maxNonOrtho
           << " avg " << st.avgNonOrtho << ", skewness max " << st.maxSkewness << std::defaultfloat
           << std::setprecision(6) << ", inverted tets " << st.nInvertedTets << " in "
           << st.nBadCells << " cells\n";
}

namespace
{
// The figures of the mesh, computed again only when a point moved since the last time
// (a step that moved nothing, and the result after the last step, reuse them: a pass over
// every face of the mesh each).
struct StatsCache
{
    std::uint64_t version = 0;
    bool valid = false;
    MeshStats stats;
    const MeshStats& get(const PolyMesh& mesh, const MeshAddressing& addr,
                         const FittingGeometry& geom)
    {
        if (!valid || version != geom.version) stats = meshStats(mesh, addr, geom);
        valid = true;
        version = geom.version;
        return stats;
    }
};

void logStep(const char* step, const PolyMesh& mesh, const MeshAddressing& addr,
             const FittingGeometry& geom, const Timer& t, StatsCache& cache)
{
    logMeshStats(step, cache.get(mesh, addr, geom));
    info() << "        time " << std::fixed << std::setprecision(2) << t.seconds()
           << " s, peak memory " << formatBytes(peakMemoryBytes()) << std::defaultfloat
           << std::setprecision(6) << '\n';
}
} // namespace

// Fidelity: distance to the surface over the local size (mean boundary edge length).
void logFidelity(const ProjectionResult& d, const PolyMesh& mesh,
                 const std::function<std::string(const std::string&)>& names)
{
    info() << "    fidelity: " << d.nBoundaryPoints
           << " boundary points, distance to the surface / local size: max "
           << d.maxRelativeDistance << ", 99th percentile " << d.p99RelativeDistance << "; "
           << d.nAboveTolerance << " points above " << fidelityTolerance;
    if (d.nAboveTolerance > 0)
    {
        const Point& far = mesh.points[d.farthestPoint];
        info() << ", the farthest " << names("point " + std::to_string(d.farthestPoint)) << " at ("
               << far.x() << ' ' << far.y() << ' ' << far.z() << ')';
    }
    info() << '\n';
}

namespace
{
// Every step but the patches, on mesh (the whole mesh or a band of it): faces from
// boundaryEnd on close a band (-1: none; moved on where the feature capture splits
// boundary faces), and the points marked in fixed never move. names renumbers the points
// and cells of the release messages to the caller's mesh.
void fitPoints(PolyMesh& mesh, label& boundaryEnd, std::vector<char> fixed,
               const NearestSurface& surface, const BoundaryFitterOptions& options,
               PointJournal& templ, const std::function<std::string(const std::string&)>& names,
               BoundaryFitterResult& res)
{
    Timer t;
    MeshAddressing addr(mesh, boundaryEnd); // rebuilt where the feature capture edits faces
    info() << "    addressing: " << addr.boundaryPoints.size() << " boundary points\n";
    // Kept up to date with mesh.points by every step below.
    FittingGeometry geom(mesh, addr);
    StatsCache statsCache;
    geom.journals.push_back(&templ);
    logStep("template", mesh, addr, geom, t, statsCache);
    // Every later stage is held to the quality bound relative to where it started: the
    // journal keeps the start positions of the points the stage moves (not of all points).
    std::optional<PointJournal> stageStart;
    label nStageBlended = 0;
    auto startStage = [&]()
    {
        stageStart.emplace(mesh.nPoints());
        geom.journals.push_back(&*stageStart);
    };
    auto guardStage = [&]()
    {
        geom.journals.pop_back();
        if (options.guardQuality)
        {
            const QualityGuardResult g = guardQuality(mesh, addr, *stageStart, options.guard, geom);
            nStageBlended += g.nBlendedPoints;
        }
        stageStart.reset(); // not needed until the next stage
    };
    t.reset();
    // The stored neighbour rows near the boundary are set aside through the steps, and only
    // the feature capture reads them after it.
    ProjectionResult pr =
        projectBoundary(mesh, addr, surface, fixed, options.projection, geom, true);
    info() << "    projection: " << pr.nBoundaryPoints << " boundary points, " << pr.nOffSurface
           << " not on the surface, max distance " << pr.maxDistance << " ("
           << pr.maxRelativeDistance << " of the local size); time in moves " << std::fixed
           << std::setprecision(2) << pr.secondsMoves << " s, interior smoothing "
           << pr.secondsSmoothing << " s, quality guard " << pr.secondsGuard << " s, distances "
           << pr.secondsMeasure << " s\n"
           << std::defaultfloat << std::setprecision(6);
    logStep("projection", mesh, addr, geom, t, statsCache);

    if (options.captureFeatures)
    {
        t.reset();
        addr.restoreNearRows();
        startStage();
        res.features = captureFeatures(mesh, addr, surface, fixed, options.features, geom);
        if (boundaryEnd >= 0) boundaryEnd = addr.boundaryEnd;
        info() << "    features: " << res.features.nFeatureEdges << " surface feature edges, "
               << res.features.nCorners << " corners; " << res.features.nCornerPoints
               << " corner points, " << res.features.nEdgePoints << " edge points captured, "
               << res.features.nRejected << " moves refused\n";
        guardStage();
        logStep("feature capture", mesh, addr, geom, t, statsCache);
    }

    // Only the untangler's few bad cells read a point's neighbours from here on.
    addr.releaseNearRows();
    for (int cycle = 0; cycle < options.nOptimisationCycles; ++cycle)
    {
        t.reset();
        startStage();
        const UntanglerResult ur = untangle(mesh, addr, fixed, options.untangling, geom);
        guardStage();
        res.nReleasedBoundaryPoints += ur.nReleasedBoundaryPoints;
        for (const std::string& line : ur.releaseLog) warning("fitBoundary: " + names(line));
        info() << "    untangling: " << ur.nBadBefore << " bad cells -> " << ur.nBadAfter << " ("
               << ur.nInvertedAfter << " inverted), " << ur.nMovedPoints << " points moved, "
               << ur.nReleasedBoundaryPoints << " boundary points released\n";
        logStep("untangling", mesh, addr, geom, t, statsCache);
        t.reset();
        startStage();
        const SmootherResult sr = smoothMesh(mesh, addr, fixed, options.smoothing, &surface, geom);
        guardStage();
        info() << "    smoothing: " << sr.nMoved << " moves, " << sr.nRejected << " refused\n";
        logStep("smoothing", mesh, addr, geom, t, statsCache);
    }
    if (options.orthogonalise)
    {
        t.reset();
        OrthogonaliserOptions o = options.orthogonaliser;
        o.slideBoundary = true;
        const OrthogonaliserResult r = orthogonalise(mesh, addr, fixed, o, &surface, geom);
        info() << "    orthogonalising: " << r.nActivePoints << " points not orthogonal, "
               << r.nMoved << " moves in " << r.nIterations << " iterations, " << r.nUndone
               << " undone\n";
        logStep("orthogonalised", mesh, addr, geom, t, statsCache);
    }
    if (options.lowerWorstFaces)
    {
        t.reset();
        WorstFacesOptions o = options.worstFaces;
        o.slideBoundary = true;
        // Layers to come: the boundary edges count as the orthogonaliser's do.
        o.boundaryEdgeWeight = options.orthogonaliser.boundaryEdgeWeight;
        const WorstFacesResult r = lowerWorstFaces(mesh, addr, fixed, o, &surface, geom);
        info() << "    worst faces: " << r.nBadFacesBefore << " faces above " << o.threshold
               << " degrees -> " << r.nBadFacesAfter << ", " << r.nPoints << " points tried, "
               << r.nMoved << " moves, then " << r.nAverageMoved << " moves of " << r.nAveragePoints
               << " points around them for the average; worst " << r.worstBefore << " -> "
               << r.worstAfter << " degrees\n";
        logStep("worst faces", mesh, addr, geom, t, statsCache);
    }
    if (options.reproject)
    {
        t.reset();
        ReprojectionOptions o = options.reprojection;
        o.worstFaces = options.worstFaces;
        o.worstFaces.slideBoundary = true;
        o.worstFaces.boundaryEdgeWeight = options.orthogonaliser.boundaryEdgeWeight;
        o.guard = options.guard;
        const ReprojectionResult r = reprojectOffSurfacePoints(mesh, addr, fixed, surface, o, geom);
        if (r.nRounds > 0)
        {
            info() << "    reprojection: " << r.nAboveToleranceBefore << " points farther than "
                   << fidelityTolerance << " of the local size from the surface ("
                   << r.nOffSurfaceBefore << " off it) -> " << r.nAboveToleranceAfter << " in "
                   << r.nRounds << " rounds; " << r.nFull << " moves onto the surface, "
                   << r.nPartial << " part of the way, " << r.nBlended
                   << " points moved back for quality\n";
            logStep("reprojected", mesh, addr, geom, t, statsCache);
        }
    }
    t.reset();
    const UntanglerResult ur = untangle(mesh, addr, fixed, options.untangling, geom);
    for (const std::string& line : ur.releaseLog) warning("fitBoundary: " + names(line));
    res.nReleasedBoundaryPoints += ur.nReleasedBoundaryPoints;
    if (ur.nBadBefore > 0) logStep("final untangling", mesh, addr, geom, t, statsCache);

    // Every point the last guard moves was recorded before: it blends points back
    // towards their template positions only.
    geom.journals.pop_back();
    if (options.guardQuality)
    {
        t.reset();
        if (nStageBlended > 0)
            info() << "    quality bound held in the stages: " << nStageBlended
                   << " point moves cut back\n";
        res.guard = guardQuality(mesh, addr, templ, options.guard, geom);
        for (const std::string& line : res.guard.releaseLog) warning("fitBoundary: " + names(line));
        res.nReleasedBoundaryPoints += res.guard.nReleasedBoundaryPoints;
        info() << "    quality guard: " << res.guard.nBadFacesBefore << " faces above the bound"
               << " (non-orthogonality " << options.guard.maxNonOrtho << ", skewness "
               << options.guard.maxSkewness << ") -> " << res.guard.nBadFacesAfter << " in "
               << res.guard.nRounds << " rounds; " << res.guard.nBlendedPoints
               << " points moved back, " << res.guard.nReleasedBoundaryPoints
               << " of them boundary points\n";
        logStep("quality guard", mesh, addr, geom, t, statsCache);
    }

    // With the polish to come, measured after it instead.
    if (!options.polish) res.distance = measureBoundaryDistance(mesh, addr, surface);
    res.stats = statsCache.get(mesh, addr, geom);
    // The boundary points the fitting holds (captured features), for the polish after it.
    for (label p : addr.boundaryPoints)
        if (fixed[p]) res.heldPoints.push_back(p);
    if (!options.polish) logFidelity(res.distance, mesh, names);
}
} // namespace

namespace
{
// The polish over the fitted mesh's points near the boundary: the interior points within
// polishRings edges of it, and the boundary points on the surface that the fitting does not
// hold, sliding on the surface. The points it moves go in the template journal (the
// fallback to the template puts them back).
void polishFitted(PolyMesh& mesh, const NearestSurface& surface,
                  const BoundaryFitterOptions& options, BoundaryFitterResult& res)
{
    const label nP = mesh.nPoints();
    std::vector<label> points;
    std::vector<Vector> normals;
    std::vector<char> slides(nP, 0);
    {
        std::vector<char> onBoundary(nP, 0);
        for (label f = mesh.nInternalFaces(); f < mesh.nFaces(); ++f)
        {
            for (label v : mesh.face(f)) onBoundary[v] = 1;
        }
        const std::vector<signed char> ring =
            edgeRings(mesh, onBoundary, std::vector<char>(nP, 0), options.polishRings);
        if (options.polishBoundary)
        {
            for (label p : res.heldPoints) onBoundary[p] = 0;
        }
        for (label v = 0; v < nP; ++v)
        {
            if (ring[v] > 0 || (ring[v] == 0 && options.polishBoundary && onBoundary[v]))
                points.push_back(v);
        }
    }
    normals.assign(points.size(), Vector::Zero());
    if (options.polishBoundary)
    {
        // A boundary point slides in the plane normal to its faces' mean normal, then onto
        // the surface; one not on the surface (within a millionth of its mean edge) stays.
        std::vector<label> slot(nP, -1);
        for (std::size_t i = 0; i < points.size(); ++i) slot[points[i]] = static_cast<label>(i);
        std::vector<double> edge(points.size(), 0.0);
        std::vector<label> nEdges(points.size(), 0);
        for (label f = mesh.nInternalFaces(); f < mesh.nFaces(); ++f)
        {
            Point c;
            Vector a;
            faceCentreAndArea(mesh, f, c, a);
            const auto fv = mesh.face(f);
            for (std::size_t j = 0; j < fv.size(); ++j)
            {
                const label i = slot[fv[j]];
                if (i < 0) continue;
                normals[i] += a;
                edge[i] += (mesh.points[fv[(j + 1) % fv.size()]] - mesh.points[fv[j]]).norm();
                ++nEdges[i];
            }
        }
        std::vector<char> onSurface(points.size(), 0);
        tbb::parallel_for(std::size_t(0), points.size(),
                          [&](std::size_t i)
                          {
                              if (nEdges[i] == 0) return;
                              const double tol = 1e-6 * edge[i] / nEdges[i];
                              const NearestHit hit = surface.nearest(mesh.points[points[i]]);
                              onSurface[i] = hit.hit() && hit.distanceSqr <= tol * tol &&
                                             normals[i].norm() > VSMALL;
                          });
        label n = 0;
        for (std::size_t i = 0; i < points.size(); ++i)
        {
            if (nEdges[i] > 0 && !onSurface[i]) continue; // a boundary point off the surface
            points[n] = points[i];
            normals[n] = nEdges[i] > 0 ? Vector(normals[i].normalized()) : Vector::Zero();
            slides[points[n]] = nEdges[i] > 0;
            ++n;
        }
        points.resize(n);
        normals.resize(n);
    }
    std::vector<Point> before(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) before[i] = mesh.points[points[i]];
    OrthogonalityPolishSettings ps = options.polishSettings;
    ps.maxNonOrthogonality = std::min(ps.maxNonOrthogonality, options.guard.maxNonOrtho);
    ps.maxSkewness = std::min(ps.maxSkewness, options.guard.maxSkewness);
    const PlacePoint onto = [&](label p, Point& x)
    {
        if (!slides[p]) return true;
        const NearestHit hit = surface.nearest(x);
        if (!hit.hit()) return false;
        x = hit.point;
        return true;
    };
    res.polish = polishOrthogonality(mesh, points, normals, ps, onto);
    label nSlid = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        if (mesh.points[points[i]] == before[i]) continue;
        nSlid += slides[points[i]];
        if (options.templateJournal) options.templateJournal->record(points[i], before[i]);
    }
    const OrthogonalityPolishStats& r = res.polish;
    auto degrees = [&](double sum)
    { return std::acos(1.0 - sum / std::max<label>(1, r.nFaces)) * 180.0 / pi; };
    info() << "    orthogonality polish: " << r.nMoves << " moves of " << r.nTried << " of "
           << r.nPoints << " points within " << options.polishRings
           << " edges of the boundary (those with a face above " << ps.minAngle
           << " degrees around them), " << nSlid
           << " boundary points slid on the surface; their cells' " << r.nFaces
           << " internal faces: sum of 1 - cos " << r.sumBefore << " -> " << r.sumAfter
           << ", average " << std::fixed << std::setprecision(2) << degrees(r.sumBefore) << " -> "
           << degrees(r.sumAfter) << " degrees; " << r.seconds << " s\n"
           << std::defaultfloat << std::setprecision(6);
    // The slid points moved after the fitting measured its fidelity: measured again, on the
    // whole mesh's boundary.
    res.distance = measureBoundaryDistance(mesh, surface);
    logFidelity(res.distance, mesh, [](const std::string& line) { return line; });
}
} // namespace

BoundaryFitterResult fitBoundary(PolyMesh& mesh, const NearestSurface& surface,
                                 const BoundaryFitterOptions& optionsIn,
                                 const Dictionary* renameDict)
{
    BoundaryFitterOptions options = optionsIn;
    // A split boundary face could not say which half a face zone holds: with such zones
    // the chains' detours stay.
    for (const Zone& z : mesh.faceZones)
        for (label f : z.items)
            if (f >= mesh.nInternalFaces()) options.features.splitWrappedFaces = false;
    BoundaryFitterResult res;
    Timer total;
#ifdef __GLIBC__
    // The steps take and give back arrays of tens to hundreds of MB each. glibc raises its
    // mmap threshold to the size of a freed mapping (up to 32 MiB), so the arrays below it
    // go to the heap, whose freed pages stay resident: 230 MB of the saw's peak (the
    // smoothing's). A fixed threshold gives every array of 4 MiB or more back when freed;
    // the free heap the earlier stages left (about 90 MB on the saw) goes back now.
    mallopt(M_MMAP_THRESHOLD, 4 << 20);
    malloc_trim(0);
#endif
    info() << "Boundary fitting: " << mesh.nCells() << " cells, " << mesh.nFaces() << " faces ("
           << mesh.nBoundaryFaces() << " boundary), " << mesh.nPoints() << " points\n";
    std::optional<FittingBand> band;
    if (options.bandDepth > 0)
    {
        Timer t;
        // Beyond the band nothing moves: worth it only where the template is orthogonal
        // there, as the orthogonaliser would otherwise work on those cells too.
        const double activeAngle =
            options.orthogonalise ? options.orthogonaliser.activeAngle : 180.0;
        double beyond = 0.0;
        band = fittingBand(mesh, options.bandDepth, activeAngle, &beyond);
        if (!band && beyond > activeAngle)
        {
            info() << "    band: not used, the cells deeper than " << options.bandDepth
                   << " edges are not orthogonal (up to " << beyond
                   << " degrees): the whole mesh is fitted\n";
        }
        if (band)
        {
            info() << "    band: " << band->mesh.nCells() << " of " << mesh.nCells()
                   << " cells within " << options.bandDepth << " edges of the boundary ("
                   << band->nMovablePoints << " of " << mesh.nPoints()
                   << " points may move); the figures below are the band's; " << std::fixed
                   << std::setprecision(2) << t.seconds() << " s\n"
                   << std::defaultfloat << std::setprecision(6);
        }
    }
    // The template is valid and of good quality: the quality guard falls back on it. The
    // journal keeps the template positions of the points that move, not of every point.
    // The connectivity and geometry of the fitting go with fitPoints, before the patch
    // assignment copies the boundary faces.
    if (band)
    {
        band->releaseFaces(mesh);
        band->releasePoints(mesh);
#ifdef __GLIBC__
        malloc_trim(0); // the full mesh's arrays held before the release, in the heap
#endif
        band->packPointMap(); // until the fitting's own arrays are gone
        {
            PointJournal templ(band->mesh.nPoints());
            fitPoints(
                band->mesh, band->boundaryEnd, std::move(band->frozen), surface, options, templ,
                [&](const std::string& line) { return band->fullNumbers(line); }, res);
            res.nBandCells = band->mesh.nCells();
            band->unpackPointMap();
            for (label& p : res.heldPoints) p = band->fullPoint[p];
            band->restorePoints(mesh);
            if (options.templateJournal)
            {
                for (std::size_t i = 0; i < templ.points.size(); ++i)
                    options.templateJournal->record(band->fullPoint[templ.points[i]],
                                                    templ.start[i]);
            }
        }
        // The band's points and the journal go before the full mesh's faces are remade.
        std::vector<Point>().swap(band->mesh.points);
        band->restoreFaces(mesh);
        for (EdgeMerge m : res.features.merges)
        {
            auto toFull = [&](label& p) { p = band->fullPoint[p]; };
            toFull(m.kept);
            toFull(m.removed);
            for (auto* edits : {&m.before, &m.after})
                for (FaceEdit& e : *edits)
                {
                    e.face = noLabel; // the band's numbering
                    for (label& v : e.vertices) toFull(v);
                }
            res.merges.push_back(std::move(m));
        }
        band.reset();
    }
    else
    {
        std::optional<PointJournal> ownTemplate;
        PointJournal& templ = options.templateJournal ? *options.templateJournal
                                                      : ownTemplate.emplace(mesh.nPoints());
        label allFaces = -1;
        fitPoints(
            mesh, allFaces, std::vector<char>(mesh.nPoints(), 0), surface, options, templ,
            [](const std::string& line) { return line; }, res);
        res.nBandCells = mesh.nCells();
        res.merges = res.features.merges;
    }
    if (options.polish) polishFitted(mesh, surface, options, res);
    // The points merged away at reflex nodes are used by no face now.
    if (!res.merges.empty()) res.removedPoints = removeUnusedPoints(mesh);

    Timer t;
    if (options.assignPatches)
    {
        t.reset();
        std::vector<SparsePatch> sparse;
        const std::vector<label> unused = assignPatchesFromSurface(mesh, surface, &sparse);
        if (!unused.empty())
            warning("fitBoundary: " + unusedPatchesMessage(surface.surface(), unused));
        if (!sparse.empty())
            warning("fitBoundary: " + sparsePatchesMessage(surface.surface(), sparse));
        if (renameDict) renameBoundary(mesh, *renameDict);
        demoteNonPlanarSymmetryPlanesWithWarning(mesh);
        info() << "    patches:";
        for (const Patch& p : mesh.patches)
            info() << ' ' << p.name << " (" << p.type << ", " << p.size << ")";
        info() << '\n';
    }
    // The fidelity line alone is easily missed: points left off the surface are worth a
    // warning (on OpenFOAM's motorBike 1632 of them said nothing once no point was released).
    const ProjectionResult& d = res.distance;
    if (d.nAboveTolerance > 0 && d.farthestPoint >= 0 && d.farthestPoint < mesh.nPoints())
    {
        const Point& far = mesh.points[d.farthestPoint];
        std::ostringstream os;
        os << "fitBoundary: " << d.nAboveTolerance << " of " << d.nBoundaryPoints
           << " boundary points lie farther than " << fidelityTolerance
           << " of the local cell size from the surface, the farthest " << d.maxRelativeDistance
           << " of it, at (" << far.x() << ' ' << far.y() << ' ' << far.z()
           << "): moving them onto it would leave cells invalid or beyond the quality bounds";
        warning(os.str());
    }
    info() << "Boundary fitting done: max distance to the surface " << res.distance.maxDistance
           << " (" << res.distance.maxRelativeDistance << " of the local size), "
           << res.nReleasedBoundaryPoints << " boundary points released, " << std::fixed
           << std::setprecision(2) << total.seconds() << " s, peak memory "
           << formatBytes(peakMemoryBytes()) << std::defaultfloat << std::setprecision(6) << '\n';
    return res;
}
} // namespace pm
