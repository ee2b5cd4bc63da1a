#include "fitting/FittingBand.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "core/Error.hpp"
#include "fitting/CellGeometry.hpp"

namespace pm
{
std::vector<unsigned char> boundaryEdgeDistance(const PolyMesh& mesh, unsigned char cap)
{
    std::vector<unsigned char> dist(mesh.nPoints(), cap);
    for (label f = mesh.nInternalFaces(); f < mesh.nFaces(); ++f)
    {
        for (label v : mesh.face(f)) dist[v] = 0;
    }
    // Relax every face edge until nothing changes: each pass carries distances along the
    // edges in whatever order the threads take the faces, but the fixed point is the
    // exact edge distance (capped), so the result does not depend on that order.
    for (bool changed = true; changed;)
    {
        std::atomic<bool> any{false};
        tbb::parallel_for(tbb::blocked_range<label>(0, mesh.nFaces(), 4096),
                          [&](const tbb::blocked_range<label>& r)
                          {
                              bool local = false;
                              for (label f = r.begin(); f < r.end(); ++f)
                              {
                                  const auto fv = mesh.face(f);
                                  const std::size_t n = fv.size();
                                  for (std::size_t i = 0; i < n; ++i)
                                  {
                                      std::atomic_ref<unsigned char> a(dist[fv[i]]);
                                      std::atomic_ref<unsigned char> b(
                                          dist[fv[i + 1 == n ? 0 : i + 1]]);
                                      const unsigned char da = a.load(std::memory_order_relaxed);
                                      const unsigned char db = b.load(std::memory_order_relaxed);
                                      if (da + 1 < db)
                                      {
                                          b.store(da + 1, std::memory_order_relaxed);
                                          local = true;
                                      }
                                      else if (db + 1 < da)
                                      {
                                          a.store(db + 1, std::memory_order_relaxed);
                                          local = true;
                                      }
                                  }
                              }
                              if (local) any.store(true, std::memory_order_relaxed);
                          });
        changed = any.load();
    }
    return dist;
}

double nonOrthogonalityBeyond(const PolyMesh& mesh, const std::vector<unsigned char>& dist,
                              int depth)
{
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    const label nC = mesh.nCells();
    std::vector<char> deep(nC, 0);
    for (label f = 0; f < nF; ++f)
    {
        bool far = false;
        for (label v : mesh.face(f)) far = far || dist[v] > depth;
        if (!far) continue;
        deep[mesh.owner[f]] = 1;
        if (f < nI) deep[mesh.neighbour[f]] = 1;
    }
    // Cell centres as OpenFOAM makes them: pyramids on the faces from the mean of the face
    // centres. Face figures are worked out again in each pass, in parallel chunks (not held
    // for every face); the sums over cells go in face order.
    constexpr label chunk = label(1) << 16;
    std::vector<Point> chunkCentre(std::min(chunk, nF));
    std::vector<Vector> chunkArea(std::min(chunk, nF));
    // use(f, centre, area) for the faces wanted(f) says, in face order.
    auto eachFace = [&](auto&& wanted, auto&& use)
    {
        for (label f0 = 0; f0 < nF; f0 += chunk)
        {
            const label n = std::min(chunk, nF - f0);
            tbb::parallel_for(label(0), n,
                              [&](label i)
                              {
                                  if (!wanted(f0 + i)) return;
                                  faceCentreAndArea(mesh.points, mesh.face(f0 + i), chunkCentre[i],
                                                    chunkArea[i]);
                              });
            for (label i = 0; i < n; ++i)
                if (wanted(f0 + i)) use(f0 + i, chunkCentre[i], chunkArea[i]);
        }
    };
    const auto everyFace = [](label) { return true; };
    std::vector<Point> estimate(nC, Point::Zero()), centre(nC, Point::Zero());
    std::vector<double> volume(nC, 0.0);
    std::vector<label> nFacesOf(nC, 0);
    eachFace(everyFace,
             [&](label f, const Point& fc, const Vector&)
             {
                 estimate[mesh.owner[f]] += fc;
                 ++nFacesOf[mesh.owner[f]];
                 if (f < nI)
                 {
                     estimate[mesh.neighbour[f]] += fc;
                     ++nFacesOf[mesh.neighbour[f]];
                 }
             });
    for (label c = 0; c < nC; ++c) estimate[c] /= std::max<label>(nFacesOf[c], 1);
    std::vector<label>().swap(nFacesOf);
    eachFace(everyFace,
             [&](label f, const Point& fc, const Vector& fa)
             {
                 const label o = mesh.owner[f];
                 const double vo = fa.dot(fc - estimate[o]);
                 centre[o] += vo * (0.75 * fc + 0.25 * estimate[o]);
                 volume[o] += vo;
                 if (f < nI)
                 {
                     const label n = mesh.neighbour[f];
                     const double vn = fa.dot(estimate[n] - fc);
                     centre[n] += vn * (0.75 * fc + 0.25 * estimate[n]);
                     volume[n] += vn;
                 }
             });
    for (label c = 0; c < nC; ++c)
        centre[c] = volume[c] > VSMALL ? Point(centre[c] / volume[c]) : estimate[c];
    double minCos = 1.0;
    // The last pass works out the figures of the faces it judges only.
    eachFace([&](label f) { return f < nI && (deep[mesh.owner[f]] || deep[mesh.neighbour[f]]); },
             [&](label f, const Point&, const Vector& fa)
             {
                 const Vector d = centre[mesh.neighbour[f]] - centre[mesh.owner[f]];
                 minCos = std::min(minCos, d.dot(fa) / (d.norm() * fa.norm() + VSMALL));
             });
    return std::acos(std::clamp(minCos, -1.0, 1.0)) * 180.0 / pi;
}

std::optional<FittingBand> fittingBand(const PolyMesh& mesh, int depth, double maxNonOrthBeyond,
                                       double* beyond)
{
    if (depth < 1 || depth > 250) throw std::invalid_argument("fittingBand: depth out of range");
    const label nP = mesh.nPoints();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    const label nC = mesh.nCells();
    const unsigned char cap = static_cast<unsigned char>(depth + 1);
    const std::vector<unsigned char> dist = boundaryEdgeDistance(mesh, cap);

    // 1: a cell with a movable point; 2: the ring around those cells.
    std::vector<unsigned char> cellKind(nC, 0);
    for (label f = 0; f < nF; ++f)
    {
        bool movable = false;
        for (label v : mesh.face(f)) movable = movable || dist[v] <= depth;
        if (!movable) continue;
        cellKind[mesh.owner[f]] = 1;
        if (f < nI) cellKind[mesh.neighbour[f]] = 1;
    }
    for (label f = 0; f < nI; ++f)
    {
        const label o = mesh.owner[f], n = mesh.neighbour[f];
        if (cellKind[o] == 1 && cellKind[n] == 0) cellKind[n] = 2;
        if (cellKind[n] == 1 && cellKind[o] == 0) cellKind[o] = 2;
    }
    std::vector<label> bandCell(nC, noLabel);
    FittingBand band;
    band.depth = depth;
    band.nFullCells = nC;
    for (label c = 0; c < nC; ++c)
    {
        if (cellKind[c] == 0) continue;
        bandCell[c] = static_cast<label>(band.fullCell.size());
        band.fullCell.push_back(c);
    }
    if (beyond) *beyond = 0.0;
    if (static_cast<label>(band.fullCell.size()) == nC) return std::nullopt;
    std::vector<unsigned char>().swap(cellKind);
    if (maxNonOrthBeyond < 180.0)
    {
        const double outside = nonOrthogonalityBeyond(mesh, dist, depth);
        if (beyond) *beyond = outside;
        if (outside > maxNonOrthBeyond) return std::nullopt;
    }

    // Faces: internal faces of the band in the full mesh's (upper-triangular) order, which a
    // renumbering that keeps the cell order keeps; the boundary; then the band's edge.
    std::vector<label> bandPointOf(nP, noLabel);
    auto markPoints = [&](label f)
    {
        for (label v : mesh.face(f)) bandPointOf[v] = 0;
    };
    label nBandInternal = 0, nEdge = 0;
    std::size_t nVertices = 0;
    for (label f = 0; f < nI; ++f)
    {
        const bool o = bandCell[mesh.owner[f]] != noLabel;
        const bool n = bandCell[mesh.neighbour[f]] != noLabel;
        if (!o && !n) continue;
        (o && n ? nBandInternal : nEdge) += 1;
        nVertices += mesh.faceSize(f);
        markPoints(f);
    }
    for (label f = nI; f < nF; ++f)
    {
        nVertices += mesh.faceSize(f);
        markPoints(f);
    }
    for (label p = 0; p < nP; ++p)
    {
        if (bandPointOf[p] == noLabel) continue;
        bandPointOf[p] = static_cast<label>(band.fullPoint.size());
        band.fullPoint.push_back(p);
    }

    PolyMesh& m = band.mesh;
    const label nBandFaces = nBandInternal + (nF - nI) + nEdge;
    m.points.resize(band.fullPoint.size());
    band.frozen.resize(band.fullPoint.size());
    for (std::size_t i = 0; i < band.fullPoint.size(); ++i)
    {
        m.points[i] = mesh.points[band.fullPoint[i]];
        band.frozen[i] = dist[band.fullPoint[i]] > depth;
        band.nMovablePoints += !band.frozen[i];
    }
    // Room for the feature capture to split every fitted boundary face once (a face and two
    // vertices more each) without moving the arrays: pages never written cost no memory,
    // a move held the old and new arrays at once.
    const label nFitted = nF - nI;
    m.faceOffsets.reserve(nBandFaces + nFitted + 1);
    m.faceVertices.reserve(nVertices + 2 * std::size_t(nFitted));
    m.owner.reserve(nBandFaces + nFitted);
    m.neighbour.reserve(nBandInternal);
    auto addFace = [&](label f, bool reversed, label own)
    {
        const auto fv = mesh.face(f);
        m.faceVertices.push_back(bandPointOf[fv[0]]);
        for (std::size_t i = 1; i < fv.size(); ++i)
            m.faceVertices.push_back(bandPointOf[fv[reversed ? fv.size() - i : i]]);
        m.faceOffsets.push_back(static_cast<label>(m.faceVertices.size()));
        m.owner.push_back(own);
    };
    for (label f = 0; f < nI; ++f)
    {
        const label o = bandCell[mesh.owner[f]], n = bandCell[mesh.neighbour[f]];
        if (o == noLabel || n == noLabel) continue;
        addFace(f, false, o);
        m.neighbour.push_back(n);
    }
    for (label f = nI; f < nF; ++f) addFace(f, false, bandCell[mesh.owner[f]]);
    band.boundaryEnd = static_cast<label>(m.owner.size());
    for (label f = 0; f < nI; ++f)
    {
        const label o = bandCell[mesh.owner[f]], n = bandCell[mesh.neighbour[f]];
        if ((o == noLabel) == (n == noLabel)) continue;
        // The edge faces point out of the band, as boundary faces do.
        if (o != noLabel)
            addFace(f, false, o);
        else
            addFace(f, true, n);
    }
    m.setNCells(static_cast<label>(band.fullCell.size()));
    for (const Patch& p : mesh.patches)
    {
        Patch q = p;
        q.start = p.start - nI + nBandInternal;
        m.patches.push_back(q);
    }
    Patch edge;
    edge.name = FittingBand::bandPatchName;
    edge.start = band.boundaryEnd;
    edge.size = nEdge;
    m.patches.push_back(edge);
    return band;
}

void FittingBand::releasePoints(PolyMesh& full) const
{
    // In place, in point order: a kept point never moves forward (fullPoint is ascending).
    const label nP = full.nPoints();
    label kept = 0;
    std::size_t next = 0; // into fullPoint
    for (label p = 0; p < nP; ++p)
    {
        if (next < fullPoint.size() && fullPoint[next] == p)
        {
            ++next;
            continue;
        }
        full.points[kept++] = full.points[p];
    }
    full.points.resize(kept);
    full.points.shrink_to_fit();
}

void FittingBand::restorePoints(PolyMesh& full) const
{
    const std::size_t nP = full.points.size() + fullPoint.size();
    std::vector<Point> points(nP);
    std::size_t next = 0, outside = 0;
    for (std::size_t p = 0; p < nP; ++p)
    {
        if (next < fullPoint.size() && std::size_t(fullPoint[next]) == p)
            points[p] = mesh.points[next++];
        else
            points[p] = full.points[outside++];
    }
    full.points.swap(points);
}

namespace
{
std::vector<char> cellsIn(const std::vector<label>& cells, label nCells)
{
    std::vector<char> in(nCells, 0);
    for (label c : cells) in[c] = 1;
    return in;
}
} // namespace

void FittingBand::releaseFaces(PolyMesh& full)
{
    const std::vector<char> inBand = cellsIn(fullCell, nFullCells);
    const label nI = full.nInternalFaces();
    releasedNFaces = full.nFaces();
    releasedNInternalFaces = nI;
    releasedOrigin.resize(nI);
    releasedOuterCell.clear();
    // In place, in face order: a kept face never moves forward.
    label nKept = 0;
    std::size_t o = 0;
    for (label f = 0; f < nI; ++f)
    {
        const label own = full.owner[f], nei = full.neighbour[f];
        if (inBand[own] || inBand[nei])
        {
            releasedOrigin[f] = !inBand[nei]   ? closingFaceOwned
                                : !inBand[own] ? closingFaceNeighboured
                                               : bandFace;
            if (releasedOrigin[f] != bandFace) releasedOuterCell.push_back(inBand[own] ? nei : own);
            continue;
        }
        releasedOrigin[f] = outsideFace;
        const label first = full.faceOffsets[f], last = full.faceOffsets[f + 1];
        for (label k = first; k < last; ++k) full.faceVertices[o++] = full.faceVertices[k];
        full.owner[nKept] = own;
        full.neighbour[nKept] = nei;
        full.faceOffsets[++nKept] = static_cast<label>(o);
    }
    full.faceOffsets.resize(nKept + 1);
    full.faceOffsets.shrink_to_fit();
    full.faceVertices.resize(o);
    full.faceVertices.shrink_to_fit();
    full.owner.resize(nKept);
    full.owner.shrink_to_fit();
    full.neighbour.resize(nKept);
    full.neighbour.shrink_to_fit();
}

void FittingBand::restoreFaces(PolyMesh& full) const
{
    const label nI = releasedNInternalFaces;
    const label nF = releasedNFaces;
    const std::vector<label>& bandOffsets = mesh.faceOffsets;
    // The boundary as the band has it: the feature capture may have split faces (each
    // second half after its face, in its patch), so owners and patches come from the band.
    const label bandNI = mesh.nInternalFaces();
    const label nB = boundaryEnd - bandNI;
    std::vector<label> offsets, vertices, owner(nI + nB), neighbour(nI);
    offsets.reserve(nI + nB + 1);
    vertices.reserve(full.faceVertices.size() + mesh.faceVertices.size());
    offsets.push_back(0);
    label kept = 0, internal = 0, edge = boundaryEnd;
    std::size_t outer = 0;
    auto fromBand = [&](label bf, bool reversed)
    {
        const label first = bandOffsets[bf], n = bandOffsets[bf + 1] - first;
        vertices.push_back(fullPoint[mesh.faceVertices[first]]);
        for (label i = 1; i < n; ++i)
            vertices.push_back(fullPoint[mesh.faceVertices[first + (reversed ? n - i : i)]]);
    };
    for (label f = 0; f < nI; ++f)
    {
        if (releasedOrigin[f] == bandFace)
        {
            owner[f] = fullCell[mesh.owner[internal]];
            neighbour[f] = fullCell[mesh.neighbour[internal]];
            fromBand(internal++, false);
        }
        else if (releasedOrigin[f] == outsideFace)
        {
            owner[f] = full.owner[kept];
            neighbour[f] = full.neighbour[kept];
            const label first = full.faceOffsets[kept], last = full.faceOffsets[kept + 1];
            vertices.insert(vertices.end(), full.faceVertices.begin() + first,
                            full.faceVertices.begin() + last);
            ++kept;
        }
        else
        {
            // The band turned a closing face to point out of the band.
            const bool owned = releasedOrigin[f] == closingFaceOwned;
            const label bandCell = fullCell[mesh.owner[edge]];
            owner[f] = owned ? bandCell : releasedOuterCell[outer];
            neighbour[f] = owned ? releasedOuterCell[outer] : bandCell;
            ++outer;
            fromBand(edge++, !owned);
        }
        offsets.push_back(static_cast<label>(vertices.size()));
    }
    for (label b = 0; b < nB; ++b)
    {
        owner[nI + b] = fullCell[mesh.owner[bandNI + b]];
        fromBand(bandNI + b, false);
        offsets.push_back(static_cast<label>(vertices.size()));
    }
    if (internal != mesh.nInternalFaces() || edge != mesh.nFaces())
    {
        throw std::logic_error("FittingBand::restoreFaces: the band's faces do not match the "
                               "faces released from the full mesh");
    }
    full.faceOffsets.swap(offsets);
    full.faceVertices.swap(vertices);
    full.owner.swap(owner);
    full.neighbour.swap(neighbour);
    if (nB != nF - nI)
    {
        for (std::size_t p = 0; p < full.patches.size(); ++p)
        {
            full.patches[p].start = mesh.patches[p].start - bandNI + nI;
            full.patches[p].size = mesh.patches[p].size;
        }
        for (const Zone& z : full.faceZones)
            for (label f : z.items)
                if (f >= nI)
                    fatal("FittingBand::restoreFaces: boundary faces were split, but face zone " +
                          z.name + " holds boundary face " + std::to_string(f));
    }
}

void FittingBand::packPointMap()
{
    if (!packedPoints_.empty() || fullPoint.empty()) return;
    nPackedPoints_ = static_cast<label>(fullPoint.size());
    packedPoints_.assign(std::size_t(fullPoint.back()) / 64 + 1, 0);
    for (label p : fullPoint) packedPoints_[p >> 6] |= std::uint64_t(1) << (p & 63);
    std::vector<label>().swap(fullPoint);
}

void FittingBand::unpackPointMap()
{
    if (packedPoints_.empty()) return;
    fullPoint.clear();
    fullPoint.reserve(nPackedPoints_);
    for (std::size_t w = 0; w < packedPoints_.size(); ++w)
        for (std::uint64_t bits = packedPoints_[w]; bits != 0; bits &= bits - 1)
            fullPoint.push_back(static_cast<label>(64 * w + __builtin_ctzll(bits)));
    std::vector<std::uint64_t>().swap(packedPoints_);
    nPackedPoints_ = 0;
}

label FittingBand::fullPointOf(label n) const
{
    if (packedPoints_.empty())
        return n >= 0 && n < static_cast<label>(fullPoint.size()) ? fullPoint[n] : n;
    if (n < 0 || n >= nPackedPoints_) return n;
    // A message's few numbers: a pass over the words, counting, is quick enough.
    label before = 0;
    for (std::size_t w = 0;; ++w)
    {
        std::uint64_t bits = packedPoints_[w];
        const label inWord = static_cast<label>(__builtin_popcountll(bits));
        if (before + inWord <= n)
        {
            before += inWord;
            continue;
        }
        for (label k = before; k < n; ++k) bits &= bits - 1;
        return static_cast<label>(64 * w + __builtin_ctzll(bits));
    }
}

std::string FittingBand::fullNumbers(const std::string& message) const
{
    std::string out;
    std::size_t i = 0;
    while (i < message.size())
    {
        const bool isPoint = message.compare(i, 6, "point ") == 0;
        const bool isCell = message.compare(i, 5, "cell ") == 0;
        const bool wordStart = i == 0 || !std::isalpha(static_cast<unsigned char>(message[i - 1]));
        if (!(isPoint || isCell) || !wordStart)
        {
            out += message[i++];
            continue;
        }
        const std::size_t numberStart = i + (isPoint ? 6 : 5);
        std::size_t j = numberStart;
        while (j < message.size() && std::isdigit(static_cast<unsigned char>(message[j]))) ++j;
        out.append(message, i, numberStart - i);
        if (j == numberStart)
        {
            i = numberStart;
            continue;
        }
        const label n = static_cast<label>(std::stol(message.substr(numberStart, j - numberStart)));
        if (isPoint)
            out += std::to_string(fullPointOf(n));
        else
            out +=
                std::to_string(n >= 0 && n < static_cast<label>(fullCell.size()) ? fullCell[n] : n);
        i = j;
    }
    return out;
}
} // namespace pm
