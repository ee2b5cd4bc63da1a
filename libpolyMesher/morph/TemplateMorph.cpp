#include "morph/TemplateMorph.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>

#include "core/Error.hpp"
#include "core/Log.hpp"

namespace pm
{
PolyMesh dualAndMorph(const TetMesh& tm, const PolyDualOptions& dualOptions,
                      const TemplateMorphOptions& options, TemplateMorphStats* stats)
{
    Timer timer;
    TemplateMorphStats s;
    PolyDualOptions dualOpts = dualOptions;
    std::vector<char>& cellVertex = dualOpts.cellVertex;
    PolyMesh result;
    for (int round = 1;; ++round)
    {
        s.rounds = round;
        if (options.peel)
        {
            MorphableCellsStats ls;
            peelUnmorphableCells(tm, cellVertex, &ls, options.refillPits);
            s.links.nInternal = ls.nInternal;
            s.links.nPeeled = ls.nPeeled;
            s.links.nSeveralPieces += ls.nSeveralPieces;
            s.links.nTooFew += ls.nTooFew;
            s.links.nRefilled += ls.nRefilled;
            s.links.rounds += ls.rounds;
        }
        if (options.peel && s.links.nPeeled == s.links.nInternal)
        {
            fatal("dual and morph: all " + std::to_string(s.links.nInternal) +
                  " internal vertices of the tet mesh had to be peeled, no cell has a single "
                  "boundary face: the domain is nowhere thicker than about two cells (refine it)");
        }
        result = PolyMesh(); // the last round's result is not held beside the new dual
        const PolyMesh dual = polyDual(tm, dualOpts, &s.dual);
        const bool last = !options.peel || round >= options.maxRounds;
        BoundaryMorphOptions mo = options.morph;
        if (!last) mo.maxPasses = 1; // report bad cells instead of splitting them back
        s.morph = BoundaryMorphStats();
        result = morphBoundary(dual, mo, &s.morph);

        // Cells to peel: bad merged faces, and any cell left with several boundary faces.
        std::vector<label> nBoundary(result.nCells(), 0);
        for (label f = result.nInternalFaces(); f < result.nFaces(); ++f)
        {
            ++nBoundary[result.owner[f]];
        }
        std::vector<label> bad = s.morph.stillBadCells;
        s.nMultiFaceCells = 0;
        for (label c = 0; c < result.nCells(); ++c)
        {
            if (nBoundary[c] > 1)
            {
                ++s.nMultiFaceCells;
                if (!options.morph.splitByPatch) bad.push_back(c);
            }
        }
        if (last || bad.empty()) break;
        std::sort(bad.begin(), bad.end());
        bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
        const std::vector<label> vertexOf = dualCellVertices(tm, cellVertex);
        if (cellVertex.empty()) cellVertex.assign(tm.nPoints(), 1);
        for (label c : bad) cellVertex[vertexOf[c]] = 0;
        s.nPeeledWarped += static_cast<label>(bad.size());
        info() << "    morph round " << round << ": " << bad.size()
               << " cells with a bad or several boundary faces peeled, morphing again\n";
    }
    // The morph copied every point of the dual and dropped the unused ones after: without
    // the dual, the room of those goes too (a fifth of the points on the saw), before the
    // fitting's arrays are taken.
    result.points.shrink_to_fit();
    s.seconds = timer.seconds();
    if (stats) *stats = std::move(s);
    return result;
}

std::string histogramText(const std::vector<label>& counts)
{
    std::ostringstream os;
    for (std::size_t n = 0; n < counts.size(); ++n)
    {
        if (counts[n] > 0) os << "        " << std::setw(3) << n << " : " << counts[n] << '\n';
    }
    return os.str();
}

void printTemplateMorphStats(const TemplateMorphStats& s, std::ostream& os)
{
    const BoundaryMorphStats& m = s.morph;
    os << "    peeled cells: " << s.links.nPeeled << " of " << s.links.nInternal
       << " internal vertices (boundary in several pieces " << s.links.nSeveralPieces
       << ", too few neighbours " << s.links.nTooFew << ", bad merged face " << s.nPeeledWarped
       << "), " << s.links.nRefilled << " pit vertices given their cell back; " << s.links.rounds
       << " peel rounds, " << s.rounds << " morph rounds\n";
    os << "    boundary cells " << m.nBoundaryCells << ", merged faces " << m.nMergedFaces << " in "
       << m.nMergedCells << " cells, edge points removed " << m.nEdgePoints << ", worst warp "
       << m.maxWarpAngle << " deg; " << m.nMultiEdgeContacts
       << " merged faces share several edges with one face\n";
    os << "    Boundary faces per cell (before morph):\n" << histogramText(m.facesPerCellBefore);
    os << "    Boundary faces per cell (after morph):\n" << histogramText(m.facesPerCellAfter);
    if (s.nMultiFaceCells > 0 || m.nSplitBack > 0 || m.nStillBad > 0)
    {
        os << "    cells with more than one boundary face: " << s.nMultiFaceCells << " (split back "
           << m.nSplitBack << ", still bad " << m.nStillBad << ")\n";
    }
    os << "    time " << s.seconds << " s\n";
}
} // namespace pm
