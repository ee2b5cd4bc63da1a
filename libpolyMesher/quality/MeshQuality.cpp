// The checkMesh figures. Per-face and per-cell values are computed in parallel into
// flat arrays; every reduction (sum, min, max, count) is then a sequential loop over
// those arrays, so the figures do not depend on the number of threads and sums are
// accumulated in OpenFOAM's own order.
#include "quality/MeshQuality.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numeric>
#include <sstream>

#include "core/Log.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

namespace pm
{
namespace
{
constexpr scalar closedThreshold = 1e-6;
constexpr scalar aspectThreshold = 1000;
constexpr scalar nonOrthThresholdDeg = 70;
constexpr scalar skewThreshold = 4;
constexpr scalar planarCosAngle = 1e-6;
constexpr scalar minTetQuality = 1e-15;
constexpr scalar VGREAT = 1e300;
constexpr scalar ROOTSMALL = 3.16227766016838e-08;

scalar radToDeg(scalar r)
{
    return r * 180.0 / pi;
}

template <class Fn> void parallelRange(label n, label grain, Fn&& fn)
{
    tbb::parallel_for(tbb::blocked_range<label>(0, n, grain),
                      [&](const tbb::blocked_range<label>& r) { fn(r.begin(), r.end()); });
}

std::vector<label> indicesWhere(const std::vector<char>& flag)
{
    std::vector<label> out;
    for (label i = 0; i < static_cast<label>(flag.size()); ++i)
        if (flag[i]) out.push_back(i);
    return out;
}

void addSet(CheckMeshResults& r, const std::string& name, MeshSet::Kind kind,
            std::vector<label> items)
{
    std::sort(items.begin(), items.end());
    items.erase(std::unique(items.begin(), items.end()), items.end());
    r.sets[name] = MeshSet{kind, std::move(items)};
}

std::string trimEntry(std::string s)
{
    while (!s.empty() && (s.back() == ';' || std::isspace(static_cast<unsigned char>(s.back()))))
        s.pop_back();
    std::size_t b = 0;
    while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    s = s.substr(b);
    if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
    return s;
}

std::string patchEntry(const Patch& p, const std::string& key)
{
    for (const auto& [k, v] : p.extraEntries)
        if (k == key) return trimEntry(v);
    return {};
}

// Coupled (cyclic) boundary faces: for boundary face b, the face on the other side
// and the translation that brings the other side's positions to this side.
struct Coupling
{
    std::vector<label> nbrFace;     // per boundary face, -1 if not coupled
    std::vector<Vector> separation; // add to a neighbour-side position
    std::vector<char> patchCoupled;
    std::vector<char> patchOwner; // the owner side of a cyclic pair
    std::vector<label> nbrPatch;
    std::vector<scalar> matchTolerance;
    bool any = false;
};

Coupling findCoupling(const PolyMesh& mesh, const std::vector<Point>& fc)
{
    Coupling cp;
    const label nI = mesh.nInternalFaces();
    const label nP = static_cast<label>(mesh.patches.size());
    cp.nbrFace.assign(mesh.nBoundaryFaces(), -1);
    cp.separation.assign(mesh.nBoundaryFaces(), Vector::Zero());
    cp.patchCoupled.assign(nP, 0);
    cp.patchOwner.assign(nP, 0);
    cp.nbrPatch.assign(nP, -1);
    cp.matchTolerance.assign(nP, 1e-4);
    for (label p = 0; p < nP; ++p)
    {
        const Patch& pp = mesh.patches[p];
        if (pp.type != "cyclic") continue;
        const std::string nbrName = patchEntry(pp, "neighbourPatch");
        label q = -1;
        for (label k = 0; k < nP; ++k)
            if (mesh.patches[k].name == nbrName) q = k;
        if (q < 0 || mesh.patches[q].size != pp.size) continue;
        const std::string tol = patchEntry(pp, "matchTolerance");
        if (!tol.empty()) cp.matchTolerance[p] = std::atof(tol.c_str());
        cp.patchCoupled[p] = 1;
        cp.patchOwner[p] = p < q;
        cp.nbrPatch[p] = q;
        cp.any = true;
        const Patch& qq = mesh.patches[q];
        // Translation from the face centres; one vector when they all agree, as
        // OpenFOAM collapses a uniform separation.
        std::vector<Vector> sep(pp.size);
        bool same = true;
        for (label i = 0; i < pp.size; ++i)
        {
            sep[i] = fc[pp.start + i] - fc[qq.start + i];
            if (i > 0 && (sep[i] - sep[0]).norm() > 1e-4 * std::max(sep[0].norm(), VSMALL))
                same = false;
        }
        for (label i = 0; i < pp.size; ++i)
        {
            const label b = pp.start + i - nI;
            cp.nbrFace[b] = qq.start + i;
            cp.separation[b] = same ? sep[0] : sep[i];
        }
    }
    return cp;
}

// Union-find with path halving.
label findRoot(std::vector<label>& parent, label i)
{
    while (parent[i] != i)
    {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}
void unite(std::vector<label>& parent, label a, label b)
{
    a = findRoot(parent, a);
    b = findRoot(parent, b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[a] = b;
}

struct EdgeKey
{
    label a, b; // a < b
    label face;
    label slotA, slotB; // positions of a and b in the face's vertex list (global slot)
    bool operator<(const EdgeKey& o) const
    {
        return a < o.a || (a == o.a && (b < o.b || (b == o.b && face < o.face)));
    }
};
} // namespace

const MeshSet* CheckMeshResults::set(const std::string& name) const
{
    auto it = sets.find(name);
    return it == sets.end() ? nullptr : &it->second;
}

scalar tetQuality(const Point& pa, const Point& pb, const Point& pc, const Point& pd)
{
    const Vector a = pb - pa;
    const Vector b = pc - pa;
    const Vector c = pd - pa;
    const scalar vol = (1.0 / 6.0) * dotOf(crossOf(a, b), c);

    const scalar lambda = magSqrOf(c) - dotOf(a, c);
    const scalar mu = magSqrOf(b) - dotOf(a, b);
    const Vector ba = crossOf(b, a);
    const Vector ca = crossOf(c, a);
    const Vector num = lambda * ba - mu * ca;
    const scalar denom = dotOf(c, ba);
    scalar radius = GREAT;
    if (std::abs(denom) >= ROOTVSMALL) radius = magOf(0.5 * (a + num / denom));
    radius = std::min(radius, GREAT);
    return vol / (8.0 / (9.0 * std::sqrt(3.0)) * radius * radius * radius + ROOTVSMALL);
}

CellShape cellShape(const PolyMesh& mesh, const CellFaceAddressing& cells, label c,
                    std::vector<label>& work)
{
    const label nCf = cells.size(c);
    if (nCf < 4 || nCf > 6) return CellShape::polyhedron;
    int nTri = 0, nQuad = 0;
    for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
    {
        const label s = mesh.faceSize(*fp);
        if (s == 3)
            ++nTri;
        else if (s == 4)
            ++nQuad;
        else
            return CellShape::polyhedron;
    }
    CellShape candidate = CellShape::polyhedron;
    label nPts = 0;
    if (nCf == 6 && nQuad == 6)
        candidate = CellShape::hex, nPts = 8;
    else if (nCf == 4 && nTri == 4)
        candidate = CellShape::tet, nPts = 4;
    else if (nCf == 5 && nTri == 4 && nQuad == 1)
        candidate = CellShape::pyramid, nPts = 5;
    else if (nCf == 5 && nTri == 2 && nQuad == 3)
        candidate = CellShape::prism, nPts = 6;
    else if (nCf == 6 && nTri == 2 && nQuad == 4)
        candidate = CellShape::wedge, nPts = 7;
    else if (nCf == 4 && nTri == 2 && nQuad == 2)
        candidate = CellShape::tetWedge, nPts = 5;
    if (candidate == CellShape::polyhedron) return candidate;
    // Count distinct vertices with a short linear scan (at most 8 of them).
    work.clear();
    for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
    {
        for (label v : mesh.face(*fp))
        {
            if (std::find(work.begin(), work.end(), v) != work.end()) continue;
            if (static_cast<label>(work.size()) == nPts) return CellShape::polyhedron;
            work.push_back(v);
        }
    }
    return static_cast<label>(work.size()) == nPts ? candidate : CellShape::polyhedron;
}

namespace
{
class Checker
{
public:
    Checker(const PolyMesh& mesh, const CheckMeshOptions& opt, CheckMeshResults& r)
        : mesh_(mesh), opt_(opt), r_(r), nI_(mesh.nInternalFaces()), nF_(mesh.nFaces()),
          nC_(mesh.nCells()), nP_(mesh.nPoints())
    {
    }

    void run()
    {
        r_.options = opt_;
        // PM_CHECKMESH_TIMING=1 prints the time of each phase on stderr.
        const bool timing = std::getenv("PM_CHECKMESH_TIMING") != nullptr;
        Timer t;
        auto phase = [&](const char* what)
        {
            if (timing) std::cerr << "    checkMesh " << what << ": " << t.seconds() << " s\n";
            t.reset();
        };
        tbb::parallel_invoke([&] { cells_ = makeCellFaceAddressing(mesh_); },
                             [&] { computeFaceGeometry(mesh_, fc_, fa_); });
        computeCellGeometry(mesh_, cells_, fc_, fa_, cc_, vol_);
        coupling_ = findCoupling(mesh_, fc_);
        neighbourCellData();
        phase("geometry");
        stats();
        phase("stats");
        cellTypes();
        phase("cell types");
        topology();
        phase("topology");
        patchTopology();
        phase("patch topology");
        geometry();
        phase("geometry checks");
        if (opt_.allGeometry) allGeometry();
        phase("all geometry");
    }

private:
    const PolyMesh& mesh_;
    const CheckMeshOptions& opt_;
    CheckMeshResults& r_;
    const label nI_, nF_, nC_, nP_;
    CellFaceAddressing cells_;
    std::vector<Point> fc_;
    std::vector<Vector> fa_;
    std::vector<Point> cc_;
    std::vector<scalar> vol_;
    Coupling coupling_;
    std::vector<Point> nbrCc_; // per boundary face: coupled neighbour's centre, this side
    std::vector<scalar> nbrVol_;
    std::vector<char> boundaryPoint_;

    void fail(const std::string& id) { r_.failedChecks.push_back(id); }
    void warn(const std::string& id) { r_.warnings.push_back(id); }

    bool coupled(label f) const { return f >= nI_ && coupling_.nbrFace[f - nI_] >= 0; }
    bool internalOrCoupled(label f) const { return f < nI_ || coupled(f); }
    bool internalOrMaster(label f) const
    {
        if (f < nI_) return true;
        if (!coupled(f)) return false;
        return coupling_.patchOwner[mesh_.whichPatch(f)] != 0;
    }
    // All faces except the slave side of coupled pairs.
    bool masterFace(label f) const
    {
        if (!coupled(f)) return true;
        return coupling_.patchOwner[mesh_.whichPatch(f)] != 0;
    }

    void neighbourCellData()
    {
        const label nB = mesh_.nBoundaryFaces();
        nbrCc_.assign(nB, Point::Zero());
        nbrVol_.assign(nB, 0.0);
        for (label b = 0; b < nB; ++b)
        {
            const label g = coupling_.nbrFace[b];
            if (g < 0) continue;
            nbrCc_[b] = cc_[mesh_.owner[g]] + coupling_.separation[b];
            nbrVol_[b] = vol_[mesh_.owner[g]];
        }
        // whichPatch() is linear in the patches; cache it for the face loops.
        patchOfFace_.assign(nB, -1);
        for (label p = 0; p < static_cast<label>(mesh_.patches.size()); ++p)
        {
            const Patch& pp = mesh_.patches[p];
            for (label f = pp.start; f < pp.start + pp.size; ++f)
                if (f >= nI_ && f < nF_) patchOfFace_[f - nI_] = p;
        }
        masterFlag_.assign(nF_, 1);
        internalOrMasterFlag_.assign(nF_, 0);
        for (label f = 0; f < nI_; ++f) internalOrMasterFlag_[f] = 1;
        for (label f = nI_; f < nF_; ++f)
        {
            const label p = patchOfFace_[f - nI_];
            if (coupling_.nbrFace[f - nI_] >= 0)
            {
                const bool owner = p >= 0 && coupling_.patchOwner[p];
                masterFlag_[f] = owner;
                internalOrMasterFlag_[f] = owner;
            }
        }
    }
    std::vector<label> patchOfFace_;
    std::vector<char> masterFlag_;
    std::vector<char> internalOrMasterFlag_;

    // ---------------------------------------------------------------- stats
    void stats()
    {
        r_.nPoints = nP_;
        r_.nFaces = nF_;
        r_.nInternalFaces = nI_;
        r_.nCells = nC_;
        r_.facesPerCell = scalar(nF_ + nI_) / std::max<label>(1, nC_);
        r_.nPatches = static_cast<label>(mesh_.patches.size());
        r_.nPointZones = static_cast<label>(mesh_.pointZones.size());
        r_.nFaceZones = static_cast<label>(mesh_.faceZones.size());
        r_.nCellZones = static_cast<label>(mesh_.cellZones.size());

        // Point ordering as primitiveMesh::calcPointOrder: boundary points numbered
        // in order of first use by a boundary face, after all internal ones.
        boundaryPoint_.assign(nP_, 0);
        for (label f = nI_; f < nF_; ++f)
            for (label v : mesh_.face(f)) boundaryPoint_[v] = 1;
        label nBoundaryPoints = 0;
        for (char b : boundaryPoint_) nBoundaryPoints += b;
        const label nInternalPoints = nP_ - nBoundaryPoints;
        bool ordered = true;
        for (label f = 0; f < nI_ && ordered; ++f)
            for (label v : mesh_.face(f))
                if (!boundaryPoint_[v] && v >= nInternalPoints) ordered = false;
        r_.nInternalPoints = ordered ? nInternalPoints : -1;

        if (opt_.allTopology && ordered) edgeStats();
    }

    void edgeStats()
    {
        std::vector<std::pair<label, label>> edges;
        edges.reserve(mesh_.faceVertices.size());
        for (label f = 0; f < nF_; ++f)
        {
            const auto fv = mesh_.face(f);
            const label n = static_cast<label>(fv.size());
            for (label i = 0; i < n; ++i)
            {
                label a = fv[i], b = fv[(i + 1) % n];
                if (a > b) std::swap(a, b);
                edges.emplace_back(a, b);
            }
        }
        tbb::parallel_sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        std::vector<std::pair<label, label>> bEdges;
        for (label f = nI_; f < nF_; ++f)
        {
            const auto fv = mesh_.face(f);
            const label n = static_cast<label>(fv.size());
            for (label i = 0; i < n; ++i)
            {
                label a = fv[i], b = fv[(i + 1) % n];
                if (a > b) std::swap(a, b);
                bEdges.emplace_back(a, b);
            }
        }
        std::sort(bEdges.begin(), bEdges.end());
        bEdges.erase(std::unique(bEdges.begin(), bEdges.end()), bEdges.end());
        r_.nEdges = static_cast<label>(edges.size());
        label n0 = 0, n1 = 0, n2 = 0;
        for (const auto& e : edges)
        {
            if (std::binary_search(bEdges.begin(), bEdges.end(), e)) continue;
            const int nb = boundaryPoint_[e.first] + boundaryPoint_[e.second];
            if (nb == 0)
                ++n0;
            else if (nb == 1)
                ++n1;
            else
                ++n2;
        }
        r_.nInternal0Edges = n0;
        r_.nInternal1Edges = n0 + n1;
        r_.nInternalEdges = n0 + n1 + n2;
    }

    // ---------------------------------------------------------------- cell types
    void cellTypes()
    {
        std::vector<unsigned char> shape(nC_);
        tbb::parallel_for(tbb::blocked_range<label>(0, nC_, 4096),
                          [&](const tbb::blocked_range<label>& rg)
                          {
                              std::vector<label> work;
                              for (label c = rg.begin(); c < rg.end(); ++c)
                                  shape[c] =
                                      static_cast<unsigned char>(cellShape(mesh_, cells_, c, work));
                          });
        for (label c = 0; c < nC_; ++c)
        {
            switch (static_cast<CellShape>(shape[c]))
            {
            case CellShape::hex:
                ++r_.nHex;
                break;
            case CellShape::prism:
                ++r_.nPrism;
                break;
            case CellShape::wedge:
                ++r_.nWedge;
                break;
            case CellShape::pyramid:
                ++r_.nPyr;
                break;
            case CellShape::tetWedge:
                ++r_.nTetWedge;
                break;
            case CellShape::tet:
                ++r_.nTet;
                break;
            case CellShape::polyhedron:
                ++r_.nPoly;
                ++r_.polyhedraByFaces[cells_.size(c)];
                break;
            }
        }
    }

    // ---------------------------------------------------------------- topology
    void topology()
    {
        // Boundary definition: patches contiguous, starting after the internal faces.
        label next = nI_;
        for (const Patch& p : mesh_.patches)
        {
            if (p.start != next)
            {
                r_.boundaryDefinitionOK = false;
                r_.boundaryMessages.push_back("Problem with boundary patch " + p.name +
                                              ": starts at face " + std::to_string(p.start) +
                                              ", expected " + std::to_string(next));
            }
            next = p.start + p.size;
        }
        if (next != nF_)
        {
            r_.boundaryDefinitionOK = false;
            r_.boundaryMessages.push_back("The patches end at face " + std::to_string(next) +
                                          " but the mesh has " + std::to_string(nF_) + " faces");
        }
        if (!r_.boundaryDefinitionOK) warn("boundaryDefinition");

        label nEmpty = 0;
        for (const Patch& p : mesh_.patches)
            if (p.type == "empty") nEmpty += p.size;
        if (nC_ && (nEmpty % nC_))
        {
            r_.emptyNot1Dor2D = true;
            warn("emptyPatchesNot1Dor2D");
        }

        // Cells with fewer than 4 faces.
        {
            std::vector<label> bad;
            for (label c = 0; c < nC_; ++c)
                if (cells_.size(c) <= 3) bad.push_back(c);
            if (!bad.empty()) fail("illegalCells");
            addSet(r_, "illegalCells", MeshSet::Kind::cell, bad);
        }

        // Point usage.
        {
            std::vector<char> used(nP_, 0);
            for (label v : mesh_.faceVertices) used[v] = 1;
            std::vector<label> unused;
            for (label p = 0; p < nP_; ++p)
                if (!used[p]) unused.push_back(p);
            r_.nUnusedByFaces = r_.nUnusedByCells = static_cast<label>(unused.size());
            if (!unused.empty()) fail("pointUsage");
            addSet(r_, "unusedPoints", MeshSet::Kind::point, unused);
        }

        upperTriangular();

        // Face vertices: in range and not repeated within a face.
        {
            std::vector<unsigned char> nErrFace(nF_, 0);
            parallelRange(nF_, 8192,
                          [&](label b, label e)
                          {
                              std::vector<label> work;
                              for (label f = b; f < e; ++f)
                              {
                                  const auto fv = mesh_.face(f);
                                  label n = 0;
                                  for (label v : fv)
                                  {
                                      if (v < 0 || v > nP_) // OpenFOAM's test: > nPoints
                                      {
                                          ++n;
                                          break;
                                      }
                                  }
                                  if (fv.size() <= 16)
                                  {
                                      // Repeated vertices, pairwise for small faces.
                                      for (std::size_t i = 1; i < fv.size(); ++i)
                                          n += std::find(fv.begin(), fv.begin() + i, fv[i]) !=
                                               fv.begin() + i;
                                  }
                                  else
                                  {
                                      work.assign(fv.begin(), fv.end());
                                      std::sort(work.begin(), work.end());
                                      for (std::size_t i = 1; i < work.size(); ++i)
                                          n += work[i] == work[i - 1];
                                  }
                                  nErrFace[f] = static_cast<unsigned char>(std::min<label>(n, 255));
                              }
                          });
            std::vector<label> bad;
            label nErr = 0;
            for (label f = 0; f < nF_; ++f)
                if (nErrFace[f]) nErr += nErrFace[f], bad.push_back(f);
            r_.nFaceVertexErrors = nErr;
            if (nErr) fail("faceVertices");
            addSet(r_, "outOfRangeFaces", MeshSet::Kind::face, bad);
        }

        if (opt_.allTopology)
        {
            zipUp();
            faceFaces();
            internalFaceCounts();
        }
        regions();
    }

    void upperTriangular()
    {
        std::vector<char> badFace(nI_, 0);
        for (label f = 0; f < nI_; ++f)
            if (mesh_.owner[f] >= mesh_.neighbour[f]) badFace[f] = 1;
        std::vector<label> nMultiple(nC_, 0);
        tbb::parallel_for(tbb::blocked_range<label>(0, nC_, 4096),
                          [&](const tbb::blocked_range<label>& rg)
                          {
                              std::vector<std::pair<label, label>> nbr; // (neighbour cell, face)
                              for (label c = rg.begin(); c < rg.end(); ++c)
                              {
                                  nbr.clear();
                                  for (const label* fp = cells_.begin(c); fp != cells_.end(c); ++fp)
                                  {
                                      const label f = *fp;
                                      if (f >= nI_) continue;
                                      label other = mesh_.neighbour[f] == c ? mesh_.owner[f]
                                                                            : mesh_.neighbour[f];
                                      if (c < other) nbr.emplace_back(other, f);
                                  }
                                  // Faces sorted by neighbour must come in increasing face order.
                                  std::stable_sort(nbr.begin(), nbr.end(),
                                                   [](const auto& a, const auto& b)
                                                   { return a.first < b.first; });
                                  label prevFace = -1;
                                  for (std::size_t i = 0; i < nbr.size(); ++i)
                                  {
                                      if (nbr[i].second <= prevFace) badFace[nbr[i].second] = 1;
                                      prevFace = nbr[i].second;
                                      if (i > 0 && nbr[i].first == nbr[i - 1].first) ++nMultiple[c];
                                  }
                              }
                          });
        std::vector<label> bad = indicesWhere(badFace);
        r_.nMultipleInbetween = 0;
        for (label n : nMultiple) r_.nMultipleInbetween += n;
        r_.upperTriangularOK = bad.empty();
        if (!bad.empty()) fail("upperTriangular");
        addSet(r_, "upperTriangularFace", MeshSet::Kind::face, bad);
    }

    void zipUp()
    {
        std::vector<char> inSet(nC_, 0), open(nC_, 0);
        tbb::parallel_for(tbb::blocked_range<label>(0, nC_, 2048),
                          [&](const tbb::blocked_range<label>& rg)
                          {
                              std::vector<std::pair<label, label>> e;
                              for (label c = rg.begin(); c < rg.end(); ++c)
                              {
                                  e.clear();
                                  for (const label* fp = cells_.begin(c); fp != cells_.end(c); ++fp)
                                  {
                                      const auto fv = mesh_.face(*fp);
                                      const label n = static_cast<label>(fv.size());
                                      for (label i = 0; i < n; ++i)
                                      {
                                          label a = fv[i], b = fv[(i + 1) % n];
                                          if (a > b) std::swap(a, b);
                                          e.emplace_back(a, b);
                                      }
                                  }
                                  std::sort(e.begin(), e.end());
                                  for (std::size_t i = 0; i < e.size();)
                                  {
                                      std::size_t j = i;
                                      while (j < e.size() && e[j] == e[i]) ++j;
                                      const std::size_t use = j - i;
                                      if (use == 1)
                                          open[c] = inSet[c] = 1;
                                      else if (use != 2)
                                          inSet[c] = 1;
                                      i = j;
                                  }
                              }
                          });
        r_.nZipUpOpenCells = 0;
        for (char o : open) r_.nZipUpOpenCells += o;
        if (r_.nZipUpOpenCells) fail("zipUp");
        addSet(r_, "zipUpCells", MeshSet::Kind::cell, indicesWhere(inSet));
    }

    void faceFaces()
    {
        // point -> faces
        std::vector<label> pfOff(nP_ + 1, 0), pf;
        for (label v : mesh_.faceVertices) ++pfOff[v + 1];
        for (label p = 0; p < nP_; ++p) pfOff[p + 1] += pfOff[p];
        pf.resize(pfOff[nP_]);
        {
            std::vector<label> fill(pfOff.begin(), pfOff.end() - 1);
            for (label f = 0; f < nF_; ++f)
                for (label v : mesh_.face(f)) pf[fill[v]++] = f;
        }
        std::vector<label> nBaffle(nF_, 0);
        std::vector<char> dupErr(nF_, 0), orderErr(nF_, 0), inSet(nF_, 0);
        // inSet marks are written for both faces of a pair; use a per-face list of
        // partners and merge afterwards so no two threads write the same slot.
        std::vector<std::vector<label>> partners(nF_);
        tbb::parallel_for(tbb::blocked_range<label>(0, nF_, 2048),
                          [&](const tbb::blocked_range<label>& rg)
                          {
                              std::vector<label> nb;
                              std::vector<std::pair<label, label>> common; // (nbFace, nCommon)
                              for (label f = rg.begin(); f < rg.end(); ++f)
                              {
                                  nb.clear();
                                  for (label v : mesh_.face(f))
                                      for (label k = pfOff[v]; k < pfOff[v + 1]; ++k)
                                          if (pf[k] > f) nb.push_back(pf[k]);
                                  std::sort(nb.begin(), nb.end());
                                  common.clear();
                                  for (std::size_t i = 0; i < nb.size();)
                                  {
                                      std::size_t j = i;
                                      while (j < nb.size() && nb[j] == nb[i]) ++j;
                                      common.emplace_back(nb[i], static_cast<label>(j - i));
                                      i = j;
                                  }
                                  const auto cur = mesh_.face(f);
                                  const label nCur = static_cast<label>(cur.size());
                                  for (const auto& [g, nCommon] : common)
                                  {
                                      const auto other = mesh_.face(g);
                                      const label nOther = static_cast<label>(other.size());
                                      if (nCommon == nOther || nCommon == nCur)
                                      {
                                          if (nOther != nCur)
                                              dupErr[f] = 1;
                                          else
                                              ++nBaffle[f];
                                          partners[f].push_back(g);
                                          inSet[f] = 1;
                                      }
                                  }
                                  for (const auto& [g, nCommon] : common)
                                  {
                                      const auto nbFace = mesh_.face(g);
                                      const label nNb = static_cast<label>(nbFace.size());
                                      if (nCommon < 2 || nCommon == nNb || nCommon == nCur)
                                          continue;
                                      if (!commonOrderOK(cur, nbFace, nCommon))
                                      {
                                          orderErr[f] = 1;
                                          partners[f].push_back(g);
                                          inSet[f] = 1;
                                      }
                                  }
                              }
                          });
        for (label f = 0; f < nF_; ++f)
        {
            r_.nBaffleFaces += nBaffle[f];
            r_.nDuplicateFaces += dupErr[f];
            r_.nNonConsecutiveFaces += orderErr[f];
            for (label g : partners[f]) inSet[g] = 1;
        }
        addSet(r_, "edgeFaces", MeshSet::Kind::face, indicesWhere(inSet));
    }

    // Shared vertices of two faces must be consecutive on both (walk them as
    // primitiveMesh::checkCommonOrder does).
    static bool commonOrderOK(std::span<const label> cur, std::span<const label> nbFace,
                              label nCommon)
    {
        const label nc = static_cast<label>(cur.size());
        const label nn = static_cast<label>(nbFace.size());
        auto findIn = [&](label v) -> label
        {
            for (label i = 0; i < nn; ++i)
                if (nbFace[i] == v) return i;
            return -1;
        };
        for (label fp = 0; fp < nc; ++fp)
        {
            const label nb = findIn(cur[fp]);
            if (nb < 0) continue;
            const label fpPlus1 = (fp + 1) % nc, fpMin1 = (fp + nc - 1) % nc;
            const label nbPlus1 = (nb + 1) % nn, nbMin1 = (nb + nn - 1) % nn;
            label curInc, nbInc;
            if (nbFace[nbPlus1] == cur[fpPlus1])
                curInc = 1, nbInc = 1;
            else if (nbFace[nbPlus1] == cur[fpMin1])
                curInc = -1, nbInc = 1;
            else if (nbFace[nbMin1] == cur[fpMin1])
                curInc = -1, nbInc = -1;
            else
                curInc = 1, nbInc = -1;
            label curFp = fp, curNb = nb;
            auto step = [](label& i, label inc, label n)
            {
                i += inc;
                if (i >= n)
                    i = 0;
                else if (i < 0)
                    i = n - 1;
            };
            label guard = 0;
            do
            {
                step(curFp, curInc, nc);
                step(curNb, nbInc, nn);
            } while (cur[curFp] == nbFace[curNb] && ++guard < nc + nn);
            curInc = -curInc;
            nbInc = -nbInc;
            for (label k = 0; k < nCommon; ++k)
            {
                step(curFp, curInc, nc);
                step(curNb, nbInc, nn);
                if (cur[curFp] != nbFace[curNb]) return false;
            }
            return true;
        }
        return true;
    }

    void internalFaceCounts()
    {
        std::vector<label> n(nC_, 0);
        for (label f = 0; f < nI_; ++f) ++n[mesh_.owner[f]], ++n[mesh_.neighbour[f]];
        for (label f = nI_; f < nF_; ++f)
            if (coupled(f)) ++n[mesh_.owner[f]];
        std::vector<label> one, two;
        for (label c = 0; c < nC_; ++c)
        {
            if (n[c] <= 1)
                one.push_back(c);
            else if (n[c] == 2)
                two.push_back(c);
        }
        addSet(r_, "oneInternalFaceCells", MeshSet::Kind::cell, one);
        addSet(r_, "twoInternalFacesCells", MeshSet::Kind::cell, two);
    }

    void regions()
    {
        std::vector<label> parent(nC_);
        std::iota(parent.begin(), parent.end(), 0);
        for (label f = 0; f < nI_; ++f) unite(parent, mesh_.owner[f], mesh_.neighbour[f]);
        for (label f = nI_; f < nF_; ++f)
        {
            const label g = coupling_.nbrFace[f - nI_];
            if (g >= 0) unite(parent, mesh_.owner[f], mesh_.owner[g]);
        }
        r_.cellToRegion.assign(nC_, -1);
        std::vector<label> rootRegion(nC_, -1);
        label nRegions = 0;
        for (label c = 0; c < nC_; ++c)
        {
            const label root = findRoot(parent, c);
            if (rootRegion[root] < 0) rootRegion[root] = nRegions++;
            r_.cellToRegion[c] = rootRegion[root];
        }
        r_.nRegions = nRegions;
        r_.regionSizes.assign(nRegions, 0);
        for (label c = 0; c < nC_; ++c) ++r_.regionSizes[r_.cellToRegion[c]];
        if (nRegions > 1)
        {
            warn("multipleRegions");
            r_.regionDisconnected.assign(nRegions, 1);
            std::vector<label> multi;
            if (opt_.allTopology)
            {
                std::vector<label> pointRegion(nP_, -1);
                for (label f = nI_; f < nF_; ++f)
                {
                    const label reg = r_.cellToRegion[mesh_.owner[f]];
                    for (label v : mesh_.face(f))
                    {
                        label& pr = pointRegion[v];
                        if (pr == -1)
                            pr = reg;
                        else if (pr == -2)
                            r_.regionDisconnected[reg] = 0;
                        else if (pr != reg)
                        {
                            r_.regionDisconnected[reg] = 0;
                            r_.regionDisconnected[pr] = 0;
                            pr = -2;
                            multi.push_back(v);
                        }
                    }
                }
            }
            addSet(r_, "multiRegionPoints", MeshSet::Kind::point, multi);
        }
        else
        {
            r_.cellToRegion.clear();
        }
    }

    // ---------------------------------------------------------------- patches
    void patchTopology()
    {
        std::vector<label> conflicting;
        for (label p = 0; p < static_cast<label>(mesh_.patches.size()); ++p)
        {
            const Patch& pp = mesh_.patches[p];
            PatchTopology t;
            t.name = pp.name;
            t.type = pp.type;
            t.nFaces = pp.size;
            // Edges of the patch faces with the face-vertex slots of their ends.
            std::vector<EdgeKey> edges;
            std::vector<label> pts;
            for (label f = pp.start; f < pp.start + pp.size; ++f)
            {
                const auto fv = mesh_.face(f);
                const label n = static_cast<label>(fv.size());
                const label off = mesh_.faceOffsets[f];
                for (label i = 0; i < n; ++i)
                {
                    const label j = (i + 1) % n;
                    label a = fv[i], b = fv[j], sa = off + i, sb = off + j;
                    if (a > b) std::swap(a, b), std::swap(sa, sb);
                    edges.push_back({a, b, f, sa, sb});
                    pts.push_back(fv[i]);
                }
            }
            std::sort(pts.begin(), pts.end());
            pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
            t.nPoints = static_cast<label>(pts.size());
            std::sort(edges.begin(), edges.end());
            if (pp.size == 0)
            {
                t.topology = "ok (empty)";
            }
            else
            {
                bool open = false, illegal = false;
                for (std::size_t i = 0; i < edges.size();)
                {
                    std::size_t j = i;
                    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b)
                        ++j;
                    if (j - i > 2)
                    {
                        illegal = true;
                        conflicting.push_back(edges[i].a);
                        conflicting.push_back(edges[i].b);
                    }
                    else if (j - i == 1)
                    {
                        open = true;
                    }
                    i = j;
                }
                if (illegal)
                    t.topology = "multiply connected (shared edge)";
                else if (open)
                    t.topology = "ok (non-closed singly connected)";
                else
                {
                    const std::vector<label> bad = nonManifoldPoints(pp, edges, t.messages);
                    conflicting.insert(conflicting.end(), bad.begin(), bad.end());
                    t.topology = bad.empty() ? "ok (closed singly connected)"
                                             : "multiply connected (shared point)";
                }
            }
            if (!pts.empty())
            {
                t.hasBox = true;
                for (label v : pts) t.box.add(mesh_.points[v]);
            }
            r_.patches.push_back(std::move(t));
        }
        if (!conflicting.empty())
            addSet(r_, "nonManifoldPoints", MeshSet::Kind::point, conflicting);
    }

    // Points of a closed patch whose faces are not all connected through edges
    // that use the point.
    std::vector<label> nonManifoldPoints(const Patch& pp, const std::vector<EdgeKey>& edges,
                                         std::vector<std::string>& messages)
    {
        const label off0 = mesh_.faceOffsets[pp.start];
        const label nSlots = mesh_.faceOffsets[pp.start + pp.size] - off0;
        std::vector<label> parent(nSlots);
        std::iota(parent.begin(), parent.end(), 0);
        for (std::size_t i = 0; i + 1 < edges.size(); ++i)
        {
            const EdgeKey& e = edges[i];
            const EdgeKey& g = edges[i + 1];
            if (e.a != g.a || e.b != g.b) continue;
            unite(parent, e.slotA - off0, g.slotA - off0);
            unite(parent, e.slotB - off0, g.slotB - off0);
        }
        std::vector<std::pair<label, label>> pointRoot; // (point, root)
        for (label s = 0; s < nSlots; ++s)
            pointRoot.emplace_back(mesh_.faceVertices[off0 + s], findRoot(parent, s));
        std::sort(pointRoot.begin(), pointRoot.end());
        std::vector<label> bad;
        for (std::size_t i = 1; i < pointRoot.size(); ++i)
        {
            if (pointRoot[i].first == pointRoot[i - 1].first &&
                pointRoot[i].second != pointRoot[i - 1].second &&
                (bad.empty() || bad.back() != pointRoot[i].first))
            {
                bad.push_back(pointRoot[i].first);
                messages.push_back("Point " + std::to_string(pointRoot[i].first) +
                                   " uses faces which are not connected through an edge\n"
                                   "This means that the surface formed by this patched is "
                                   "multiply connected at this point");
            }
        }
        return bad;
    }

    // ---------------------------------------------------------------- geometry
    void geometry()
    {
        for (const Point& p : mesh_.points) r_.bounds.add(p);
        if (mesh_.points.empty()) r_.bounds = BoundBox(Point::Zero(), Point::Zero());
        directions();
        if (r_.nGeometricD < 3)
        {
            std::vector<label> nonAligned;
            const bool wedgeRun = r_.geometricD != r_.solutionD;
            if (wedgeRun) checkWedges(nonAligned);
            if (r_.wedgeError.empty()) checkEdgeAlignment(nonAligned);
            if (!r_.wedgeError.empty())
                fail("wedges");
            else if (r_.nNonAlignedEdges)
                fail("edgeAlignment");
            addSet(r_, "nonAlignedEdges", MeshSet::Kind::point, nonAligned);
        }
        faceFigures();
        closedBoundary();
        closedCells();
        faceAreas();
        cellVolumes();
        orthogonality();
        pyramids();
        skewness();
        coupledPoints();
    }

    void directions()
    {
        Vector emptyDir = Vector::Zero(), wedgeDir = Vector::Zero();
        label nEmpty = 0, nWedge = 0;
        for (label p = 0; p < static_cast<label>(mesh_.patches.size()); ++p)
        {
            const Patch& pp = mesh_.patches[p];
            if (pp.size == 0) continue;
            if (pp.type == "empty")
            {
                ++nEmpty;
                Vector s = Vector::Zero();
                for (label f = pp.start; f < pp.start + pp.size; ++f) s += fa_[f].cwiseAbs();
                emptyDir += s;
            }
            else if (pp.type == "wedge")
            {
                ++nWedge;
                wedgeDir += wedgeGeometry(pp).centreNormal.cwiseAbs();
            }
        }
        std::array<int, 3> sol{1, 1, 1};
        if (nEmpty)
        {
            emptyDir /= magOf(emptyDir);
            for (int k = 0; k < 3; ++k) sol[k] = emptyDir[k] > 1e-6 ? 0 : 1;
        }
        std::array<int, 3> geo = sol;
        if (nWedge)
        {
            wedgeDir /= magOf(wedgeDir);
            for (int k = 0; k < 3; ++k) geo[k] = wedgeDir[k] > 1e-6 ? 0 : 1;
        }
        r_.solutionD = sol;
        r_.geometricD = geo;
        r_.nSolutionD = sol[0] + sol[1] + sol[2];
        r_.nGeometricD = geo[0] + geo[1] + geo[2];
    }

    struct WedgeGeom
    {
        Vector n = Vector::Zero(); // average unit normal
        Vector centreNormal = Vector::Zero();
        Vector axis = Vector::Zero();
        scalar cosAngle = 1;
    };
    WedgeGeom wedgeGeometry(const Patch& pp) const
    {
        WedgeGeom w;
        if (pp.size == 0) return w;
        for (label f = pp.start; f < pp.start + pp.size; ++f)
            w.n += fa_[f] / (magOf(fa_[f]) + VSMALL);
        w.n /= scalar(pp.size);
        auto cmpt = [](scalar x)
        { return (x > 0 ? 1.0 : (x < 0 ? -1.0 : 1.0)) * (std::max(std::abs(x), 0.5) - 0.5); };
        w.centreNormal = Vector(cmpt(w.n.x()), cmpt(w.n.y()), cmpt(w.n.z()));
        const scalar m = magOf(w.centreNormal);
        if (m > VSMALL) w.centreNormal /= m;
        w.cosAngle = dotOf(w.centreNormal, w.n);
        w.axis = crossOf(w.centreNormal, w.n);
        const scalar ma = magOf(w.axis);
        if (ma > VSMALL) w.axis /= ma;
        return w;
    }

    void checkWedges(std::vector<label>& nonAligned)
    {
        std::vector<std::pair<label, label>> wedgeEdges;
        const label nPatches = static_cast<label>(mesh_.patches.size());
        for (label p = 0; p < nPatches; ++p)
        {
            const Patch& pp = mesh_.patches[p];
            if (pp.size == 0 || pp.type != "wedge") continue;
            const WedgeGeom w = wedgeGeometry(pp);
            r_.wedges.push_back(
                {pp.name, radToDeg(std::acos(std::min(1.0, std::max(-1.0, w.cosAngle))))});
            label opposite = -1;
            for (label q = 0; q < nPatches && opposite < 0; ++q)
            {
                const Patch& qq = mesh_.patches[q];
                if (q == p || qq.size == 0 || qq.type != "wedge") continue;
                const WedgeGeom wq = wedgeGeometry(qq);
                const scalar qCos = dotOf(w.centreNormal, wq.n);
                if (qq.size == pp.size && std::abs(dotOf(wq.axis, w.axis)) >= 1 - 1e-3 &&
                    std::abs(qCos - w.cosAngle) >= 1e-3)
                    opposite = q;
            }
            if (opposite < 0)
            {
                r_.wedgeError = " ***Cannot find opposite wedge for wedge " + pp.name;
                return;
            }
            for (label f = pp.start; f < pp.start + pp.size; ++f)
            {
                const auto fv = mesh_.face(f);
                for (std::size_t i = 0; i < fv.size(); ++i)
                {
                    label a = fv[i], b = fv[(i + 1) % fv.size()];
                    if (a > b) std::swap(a, b);
                    wedgeEdges.emplace_back(a, b);
                }
            }
            // Planarity of the wedge patch.
            const Point& p0 = mesh_.points[mesh_.face(pp.start)[0]];
            for (label f = pp.start; f < pp.start + pp.size; ++f)
            {
                for (label v : mesh_.face(f))
                {
                    const scalar d = std::abs(dotOf(mesh_.points[v] - p0, w.n));
                    if (d > ROOTSMALL)
                    {
                        std::ostringstream os;
                        os.precision(12);
                        os << " ***Wedge patch " << pp.name << " not planar. Point " << v
                           << " is not in patch plane by " << d << " metre.";
                        r_.wedgeError = os.str();
                        return;
                    }
                }
            }
        }
        std::sort(wedgeEdges.begin(), wedgeEdges.end());
        wedgeEdges_ = std::move(wedgeEdges);
        (void)nonAligned;
    }
    std::vector<std::pair<label, label>> wedgeEdges_;

    void checkEdgeAlignment(std::vector<label>& nonAligned)
    {
        const std::array<int, 3>& dirs = r_.geometricD;
        if (dirs[0] + dirs[1] + dirs[2] == 3) return;
        r_.edgeAlignmentChecked = true;
        std::vector<std::pair<label, label>> bad;
        for (label f = 0; f < nF_; ++f)
        {
            const auto fv = mesh_.face(f);
            const label n = static_cast<label>(fv.size());
            for (label i = 0; i < n; ++i)
            {
                const label p0 = fv[i], p1 = fv[(i + 1) % n];
                if (p0 >= p1) continue;
                Vector d = mesh_.points[p1] - mesh_.points[p0];
                const scalar magD = magOf(d);
                if (magD <= ROOTVSMALL) continue;
                d /= magD;
                int nEmptyDirs = 0, nNonEmptyDirs = 0;
                for (int k = 0; k < 3; ++k)
                {
                    if (std::abs(d[k]) > 1e-6)
                    {
                        if (dirs[k])
                            ++nNonEmptyDirs;
                        else
                            ++nEmptyDirs;
                    }
                }
                if ((nEmptyDirs == 1 && nNonEmptyDirs > 0) || nEmptyDirs > 1)
                    bad.emplace_back(p0, p1);
            }
        }
        std::sort(bad.begin(), bad.end());
        bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
        if (!wedgeEdges_.empty())
        {
            // Edges of the wedge patches themselves are not errors.
            std::vector<std::pair<label, label>> kept;
            for (const auto& e : bad)
                if (!std::binary_search(wedgeEdges_.begin(), wedgeEdges_.end(), e))
                    kept.push_back(e);
            bad.swap(kept);
        }
        r_.nNonAlignedEdges = static_cast<label>(bad.size());
        for (const auto& e : bad) nonAligned.push_back(e.first), nonAligned.push_back(e.second);
    }

    void closedBoundary()
    {
        Vector sumClosed = Vector::Zero();
        scalar sumMag = 0;
        for (label f = nI_; f < nF_; ++f)
        {
            if (coupled(f)) continue;
            sumClosed += fa_[f];
            sumMag += magOf(fa_[f]);
        }
        r_.boundaryOpenness = sumClosed / (sumMag + VSMALL);
        r_.boundaryOpennessOK = r_.boundaryOpenness.cwiseAbs().maxCoeff() <= closedThreshold;
        if (!r_.boundaryOpennessOK) fail("boundaryOpenness");
    }

    void closedCells()
    {
        std::vector<scalar> openness(nC_), aratio(nC_);
        const std::array<int, 3>& meshD = r_.geometricD;
        const int nDims = meshD[0] + meshD[1] + meshD[2];
        parallelRange(nC_, 4096,
                      [&](label b, label e)
                      {
                          for (label c = b; c < e; ++c)
                          {
                              Vector sumClosed = Vector::Zero(), sumMag = Vector::Zero();
                              for (const label* fp = cells_.begin(c); fp != cells_.end(c); ++fp)
                              {
                                  const Vector& a = fa_[*fp];
                                  if (cells_.owns(c, fp))
                                      sumClosed += a;
                                  else
                                      sumClosed -= a;
                                  sumMag += a.cwiseAbs();
                              }
                              scalar maxOpen = 0;
                              for (int k = 0; k < 3; ++k)
                                  maxOpen = std::max(maxOpen, std::abs(sumClosed[k]) /
                                                                  (sumMag[k] + ROOTVSMALL));
                              openness[c] = maxOpen;
                              scalar minC = VGREAT, maxC = -VGREAT;
                              for (int k = 0; k < 3; ++k)
                              {
                                  if (meshD[k] == 1)
                                  {
                                      minC = std::min(minC, sumMag[k]);
                                      maxC = std::max(maxC, sumMag[k]);
                                  }
                              }
                              scalar ar = maxC / (minC + ROOTVSMALL);
                              if (nDims == 3)
                              {
                                  const scalar v = std::max(ROOTVSMALL, vol_[c]);
                                  ar =
                                      std::max(ar, 1.0 / 6.0 * (sumMag[0] + sumMag[1] + sumMag[2]) /
                                                       std::pow(v, 2.0 / 3.0));
                              }
                              aratio[c] = ar;
                          }
                      });
        std::vector<label> open, high;
        scalar maxOpen = nC_ ? -VGREAT : 0, maxAr = nC_ ? -VGREAT : 0;
        for (label c = 0; c < nC_; ++c)
        {
            maxOpen = std::max(maxOpen, openness[c]);
            maxAr = std::max(maxAr, aratio[c]);
            if (openness[c] > closedThreshold) open.push_back(c);
            if (aratio[c] > aspectThreshold) high.push_back(c);
        }
        r_.maxCellOpenness = maxOpen;
        r_.maxAspectRatio = maxAr;
        r_.nOpenCells = static_cast<label>(open.size());
        r_.nHighAspectCells = static_cast<label>(high.size());
        if (!open.empty())
            fail("cellOpenness");
        else if (!high.empty())
            fail("aspectRatio");
        addSet(r_, "nonClosedCells", MeshSet::Kind::cell, open);
        addSet(r_, "highAspectRatioCells", MeshSet::Kind::cell, high);
        if (opt_.keepFields)
        {
            r_.cellOpenness = std::move(openness);
            r_.cellAspectRatio = std::move(aratio);
        }
    }

    void faceAreas()
    {
        scalar minA = GREAT, maxA = -GREAT;
        std::vector<label> zero;
        for (label f = 0; f < nF_; ++f)
        {
            const scalar m = magOf(fa_[f]);
            if (m < VSMALL) zero.push_back(f);
            minA = std::min(minA, m);
            maxA = std::max(maxA, m);
        }
        r_.minFaceArea = minA;
        r_.maxFaceArea = maxA;
        if (minA < VSMALL) fail("faceArea");
        addSet(r_, "zeroAreaFaces", MeshSet::Kind::face, zero);
    }

    void cellVolumes()
    {
        scalar minV = GREAT, maxV = -GREAT, sum = 0;
        std::vector<label> neg;
        for (label c = 0; c < nC_; ++c)
        {
            if (vol_[c] < VSMALL) neg.push_back(c);
            minV = std::min(minV, vol_[c]);
            maxV = std::max(maxV, vol_[c]);
            sum += vol_[c];
        }
        r_.minVolume = minV;
        r_.maxVolume = maxV;
        r_.totalVolume = sum;
        r_.nNegativeVolumeCells = static_cast<label>(neg.size());
        if (minV < VSMALL) fail("cellVolume");
        addSet(r_, "zeroVolumeCells", MeshSet::Kind::cell, neg);
        if (opt_.keepFields) r_.cellVolume = vol_;
    }

    // Neighbour centre of an internal or coupled face, on this side.
    const Point& neighbourCentre(label f) const
    {
        return f < nI_ ? cc_[mesh_.neighbour[f]] : nbrCc_[f - nI_];
    }

    // Non-orthogonality (cos), skewness and pyramid errors of every face in one pass. The
    // per-face cosines and skewness are held only when the fields are kept; otherwise
    // the checks work them out again chunk by chunk (the same arithmetic), as two arrays
    // per face were a tenth of the peak memory of polyMesher's last check on large meshes.
    std::vector<scalar> ortho_, skew_;
    std::vector<char> pyrErr_;
    scalar orthoOf(label f) const
    {
        if (!internalOrCoupled(f)) return 1.0;
        const Vector d = neighbourCentre(f) - cc_[mesh_.owner[f]];
        const Vector& s = fa_[f];
        return dotOf(d, s) / (magOf(d) * magOf(s) + ROOTVSMALL);
    }
    scalar skewOf(label f) const
    {
        const Point& own = cc_[mesh_.owner[f]];
        return internalOrCoupled(f) ? faceSkew(f, own, neighbourCentre(f))
                                    : boundaryFaceSkew(f, own);
    }
    void faceFigures()
    {
        if (opt_.keepFields)
        {
            ortho_.assign(nF_, 1.0);
            skew_.resize(nF_);
        }
        pyrErr_.resize(nF_);
        parallelRange(nF_, 4096,
                      [&](label b, label e)
                      {
                          for (label f = b; f < e; ++f)
                          {
                              const Point& own = cc_[mesh_.owner[f]];
                              const Vector& s = fa_[f];
                              const scalar ownPyr = dotOf(s, fc_[f] - own) / 3.0;
                              char nBad = ownPyr < -SMALL;
                              if (f < nI_)
                                  nBad += dotOf(s, cc_[mesh_.neighbour[f]] - fc_[f]) / 3.0 < -SMALL;
                              pyrErr_[f] = nBad;
                              if (opt_.keepFields)
                              {
                                  ortho_[f] = orthoOf(f);
                                  skew_[f] = skewOf(f);
                              }
                          }
                      });
    }
    // Calls use(f, value) for every face in face order, value from the held array or
    // worked out by figure(f) in parallel chunks.
    template <class Figure, class Use>
    void eachFaceFigure(const std::vector<scalar>& held, Figure&& figure, Use&& use) const
    {
        if (!held.empty())
        {
            for (label f = 0; f < nF_; ++f) use(f, held[f]);
            return;
        }
        constexpr label chunk = label(1) << 16;
        std::vector<scalar> value(std::min(chunk, nF_));
        for (label f0 = 0; f0 < nF_; f0 += chunk)
        {
            const label n = std::min(chunk, nF_ - f0);
            parallelRange(n, 4096,
                          [&](label b, label e)
                          {
                              for (label i = b; i < e; ++i) value[i] = figure(f0 + i);
                          });
            for (label i = 0; i < n; ++i) use(f0 + i, value[i]);
        }
    }

    void orthogonality()
    {
        const std::vector<scalar>& ortho = ortho_;
        const scalar severe = std::cos(nonOrthThresholdDeg * pi / 180.0);
        scalar minDDotS = GREAT, sumDDotS = 0;
        label nSummed = 0;
        std::vector<label> set;
        eachFaceFigure(
            ortho_, [&](label f) { return orthoOf(f); },
            [&](label f, scalar cosine)
            {
                if (cosine < severe)
                {
                    if (cosine > SMALL)
                        ++r_.nSevereNonOrth;
                    else
                        ++r_.nNonOrthErrors;
                    set.push_back(f);
                }
                if (internalOrMasterFlag_[f])
                {
                    minDDotS = std::min(minDDotS, cosine);
                    sumDDotS += cosine;
                    ++nSummed;
                }
            });
        if (nSummed > 0)
        {
            r_.haveNonOrth = true;
            r_.maxNonOrth = radToDeg(std::acos(std::min(1.0, std::max(-1.0, minDDotS))));
            r_.avgNonOrth = radToDeg(std::acos(std::min(1.0, std::max(-1.0, sumDDotS / nSummed))));
        }
        if (r_.nSevereNonOrth) warn("severeNonOrthogonality");
        if (r_.nNonOrthErrors) fail("nonOrthogonality");
        addSet(r_, "nonOrthoFaces", MeshSet::Kind::face, set);
        if (opt_.keepFields)
        {
            r_.faceNonOrthogonality.resize(nF_);
            for (label f = 0; f < nF_; ++f)
                r_.faceNonOrthogonality[f] =
                    internalOrCoupled(f)
                        ? radToDeg(std::acos(std::min(1.0, std::max(-1.0, ortho[f]))))
                        : 0.0;
        }
    }

    void pyramids()
    {
        const std::vector<char>& errs = pyrErr_;
        std::vector<label> set;
        for (label f = 0; f < nF_; ++f)
            if (errs[f]) r_.nPyramidErrors += errs[f], set.push_back(f);
        if (r_.nPyramidErrors) fail("facePyramids");
        addSet(r_, "wrongOrientedFaces", MeshSet::Kind::face, set);
    }

    scalar faceSkew(label f, const Point& ownCc, const Point& neiCc) const
    {
        return faceSkewness(mesh_, f, fc_[f], fa_[f], ownCc, neiCc);
    }
    scalar boundaryFaceSkew(label f, const Point& ownCc) const
    {
        return boundaryFaceSkewness(mesh_, f, fc_[f], fa_[f], ownCc);
    }

    void skewness()
    {
        std::vector<scalar>& skew = skew_;
        scalar maxSkew = nF_ ? -VGREAT : 0;
        std::vector<label> set;
        eachFaceFigure(
            skew_, [&](label f) { return skewOf(f); },
            [&](label f, scalar value)
            {
                maxSkew = std::max(maxSkew, value);
                if (value > skewThreshold)
                {
                    set.push_back(f);
                    if (masterFlag_[f]) ++r_.nHighSkewFaces;
                }
            });
        r_.maxSkewness = maxSkew;
        if (r_.nHighSkewFaces) fail("skewness");
        addSet(r_, "skewFaces", MeshSet::Kind::face, set);
        if (opt_.keepFields) r_.faceSkewness = std::move(skew);
    }

    void coupledPoints()
    {
        scalar sumMismatch = 0;
        label nCoupledPoints = 0;
        std::vector<label> set;
        for (label p = 0; p < static_cast<label>(mesh_.patches.size()); ++p)
        {
            if (!coupling_.patchCoupled[p] || !coupling_.patchOwner[p]) continue;
            const Patch& pp = mesh_.patches[p];
            for (label f = pp.start; f < pp.start + pp.size; ++f)
            {
                const label b = f - nI_;
                const label g = coupling_.nbrFace[b];
                const auto fv = mesh_.face(f);
                const auto gv = mesh_.face(g);
                const label n = static_cast<label>(fv.size());
                if (static_cast<label>(gv.size()) != n)
                {
                    ++r_.nCoupledPointErrorFaces;
                    set.push_back(f);
                    continue;
                }
                // Typical size of the face: the largest distance of a vertex from its centre.
                scalar maxLenSqr = -GREAT, maxCmpt = -GREAT;
                for (label v : fv)
                {
                    maxLenSqr = std::max(maxLenSqr, magSqrOf(mesh_.points[v] - fc_[f]));
                    maxCmpt = std::max(maxCmpt, mesh_.points[v].cwiseAbs().maxCoeff());
                }
                const scalar smallDist =
                    coupling_.matchTolerance[p] *
                    std::max(SMALL, std::max(SMALL * maxCmpt, std::sqrt(maxLenSqr)));
                label fp = 0;
                for (label j = 0; j < n; ++j)
                {
                    const Point nbrPt = mesh_.points[gv[j]] + coupling_.separation[b];
                    const scalar d = magOf(mesh_.points[fv[fp]] - nbrPt);
                    if (d > smallDist)
                    {
                        ++r_.nCoupledPointErrorFaces;
                        set.push_back(f);
                        break;
                    }
                    sumMismatch += d;
                    ++nCoupledPoints;
                    fp = (fp + n - 1) % n;
                }
            }
        }
        r_.coupledAvgMismatch = nCoupledPoints ? sumMismatch / nCoupledPoints : 0.0;
        if (r_.nCoupledPointErrorFaces) fail("coupledPoints");
        addSet(r_, "coupledFaces", MeshSet::Kind::face, set);
    }

    // ---------------------------------------------------------------- allGeometry
    void allGeometry()
    {
        faceTets();
        edgeLengths();
        faceAngles();
        faceFlatness();
        cellDeterminant();
        concaveCells();
        faceWeights();
        volumeRatios();
    }

    // Lowest tet quality over the face's triangles from base point `base`, with the
    // triangles oriented for the owner (own=true) or the neighbour.
    scalar minBaseQuality(std::span<const label> f, label base, const Point& cellC, bool own) const
    {
        const label n = static_cast<label>(f.size());
        const Point& basePt = mesh_.points[f[base]];
        scalar q = VGREAT;
        for (label t = 1; t < n - 1; ++t)
        {
            const label i = (t + base) % n;
            const label j = (i + 1) % n;
            const Point& pA = mesh_.points[own ? f[i] : f[j]];
            const Point& pB = mesh_.points[own ? f[j] : f[i]];
            q = std::min(q, tetQuality(cellC, basePt, pA, pB));
        }
        return q;
    }

    bool hasSharedBasePoint(std::span<const label> f, const Point& oCc, const Point& nCc) const
    {
        const label n = static_cast<label>(f.size());
        for (label base = 0; base < n; ++base)
        {
            const Point& basePt = mesh_.points[f[base]];
            scalar q = VGREAT;
            for (label t = 1; t < n - 1; ++t)
            {
                const label i = (t + base) % n;
                const label j = (i + 1) % n;
                const scalar qo = tetQuality(oCc, basePt, mesh_.points[f[i]], mesh_.points[f[j]]);
                const scalar qn = tetQuality(nCc, basePt, mesh_.points[f[j]], mesh_.points[f[i]]);
                q = std::min(q, std::min(qo, qn));
            }
            if (q > minTetQuality) return true;
        }
        return false;
    }

    void faceTets()
    {
        std::vector<char> errs(nF_, 0);
        parallelRange(nF_, 2048,
                      [&](label b, label e)
                      {
                          for (label f = b; f < e; ++f)
                          {
                              const auto fv = mesh_.face(f);
                              const label n = static_cast<label>(fv.size());
                              const Point& oCc = cc_[mesh_.owner[f]];
                              char nErr = 0;
                              for (label i = 0; i < n; ++i)
                              {
                                  if (tetQuality(mesh_.points[fv[i]], mesh_.points[fv[(i + 1) % n]],
                                                 fc_[f], oCc) > -minTetQuality)
                                  {
                                      ++nErr;
                                      break;
                                  }
                              }
                              if (f < nI_)
                              {
                                  const Point& nCc = cc_[mesh_.neighbour[f]];
                                  for (label i = 0; i < n; ++i)
                                  {
                                      if (tetQuality(mesh_.points[fv[i]],
                                                     mesh_.points[fv[(i + 1) % n]], fc_[f],
                                                     nCc) < minTetQuality)
                                      {
                                          ++nErr;
                                          break;
                                      }
                                  }
                                  if (!hasSharedBasePoint(fv, oCc, nCc)) ++nErr;
                              }
                              else if (coupled(f))
                              {
                                  if (!hasSharedBasePoint(fv, oCc, nbrCc_[f - nI_])) ++nErr;
                              }
                              else
                              {
                                  bool found = false;
                                  for (label base = 0; base < n && !found; ++base)
                                      found = minBaseQuality(fv, base, oCc, true) > minTetQuality;
                                  if (!found) ++nErr;
                              }
                              errs[f] = nErr;
                          }
                      });
        std::vector<label> set;
        for (label f = 0; f < nF_; ++f)
            if (errs[f]) r_.nFaceTetErrors += errs[f], set.push_back(f);
        if (r_.nFaceTetErrors) fail("faceTets");
        addSet(r_, "lowQualityTetFaces", MeshSet::Kind::face, set);
    }

    void edgeLengths()
    {
        const Vector span = r_.bounds.span();
        const scalar minDistSqr = magSqrOf(1e-6 * span);
        r_.nearDistance = std::sqrt(minDistSqr);
        scalar minLenSqr = GREAT * GREAT, maxLenSqr = -GREAT * GREAT;
        std::vector<label> shortPts;
        for (label f = 0; f < nF_; ++f)
        {
            const auto fv = mesh_.face(f);
            const label n = static_cast<label>(fv.size());
            for (label i = 0; i < n; ++i)
            {
                const label a = fv[i], b = fv[(i + 1) % n];
                const scalar l = magSqrOf(mesh_.points[a] - mesh_.points[b]);
                if (l < minDistSqr) shortPts.push_back(a), shortPts.push_back(b);
                minLenSqr = std::min(minLenSqr, l);
                maxLenSqr = std::max(maxLenSqr, l);
            }
        }
        std::sort(shortPts.begin(), shortPts.end());
        shortPts.erase(std::unique(shortPts.begin(), shortPts.end()), shortPts.end());
        r_.minEdgeLength = std::sqrt(minLenSqr);
        r_.maxEdgeLength = std::sqrt(maxLenSqr);
        r_.nShortEdgePoints = static_cast<label>(shortPts.size());
        if (r_.nShortEdgePoints) warn("edgeLength");
        addSet(r_, "shortEdges", MeshSet::Kind::point, shortPts);

        // Point nearness (OpenFOAM sorts by |p| and compares with the squared distance).
        std::vector<std::pair<scalar, label>> sorted(nP_);
        for (label p = 0; p < nP_; ++p) sorted[p] = {magOf(mesh_.points[p]), p};
        std::sort(sorted.begin(), sorted.end());
        std::vector<label> near = shortPts;
        for (label i = 1; i < nP_; ++i)
        {
            const label pi = sorted[i].second;
            for (label j = i - 1; j >= 0 && sorted[j].first > sorted[i].first - minDistSqr; --j)
            {
                const label pj = sorted[j].second;
                if (magSqrOf(mesh_.points[pi] - mesh_.points[pj]) < minDistSqr)
                    near.push_back(pi), near.push_back(pj);
            }
        }
        std::sort(near.begin(), near.end());
        near.erase(std::unique(near.begin(), near.end()), near.end());
        if (near.size() > shortPts.size())
        {
            r_.nNearPoints = static_cast<label>(near.size());
            addSet(r_, "nearPoints", MeshSet::Kind::point, near);
        }
    }

    void faceAngles()
    {
        const scalar maxSin = std::sin(10.0 * pi / 180.0);
        std::vector<scalar> angle(nF_, 0.0);
        parallelRange(nF_, 4096,
                      [&](label b, label e)
                      {
                          for (label f = b; f < e; ++f)
                          {
                              const auto fv = mesh_.face(f);
                              const label n = static_cast<label>(fv.size());
                              Vector normal = fa_[f] / (magOf(fa_[f]) + VSMALL);
                              Vector ePrev = mesh_.points[fv[0]] - mesh_.points[fv[n - 1]];
                              scalar magEPrev = magOf(ePrev);
                              ePrev /= magEPrev + VSMALL;
                              scalar maxEdgeSin = 0;
                              for (label i = 0; i < n; ++i)
                              {
                                  Vector e10 = mesh_.points[fv[(i + 1) % n]] - mesh_.points[fv[i]];
                                  const scalar magE10 = magOf(e10);
                                  e10 /= magE10 + VSMALL;
                                  if (magEPrev > SMALL && magE10 > SMALL)
                                  {
                                      Vector edgeNormal = crossOf(ePrev, e10);
                                      const scalar magEdgeNormal = magOf(edgeNormal);
                                      if (magEdgeNormal >= maxSin)
                                      {
                                          edgeNormal /= magEdgeNormal;
                                          if (dotOf(edgeNormal, normal) < SMALL)
                                              maxEdgeSin = std::max(maxEdgeSin, magEdgeNormal);
                                      }
                                  }
                                  ePrev = e10;
                                  magEPrev = magE10;
                              }
                              angle[f] = maxEdgeSin;
                          }
                      });
        scalar maxEdgeSin = 0;
        std::vector<label> set;
        for (label f = 0; f < nF_; ++f)
        {
            maxEdgeSin = std::max(maxEdgeSin, angle[f]);
            if (angle[f] > SMALL) set.push_back(f);
        }
        r_.nConcaveFaces = static_cast<label>(set.size());
        r_.maxConcaveAngle = radToDeg(std::asin(std::min(1.0, maxEdgeSin)));
        if (r_.nConcaveFaces) warn("faceAngles");
        addSet(r_, "concaveFaces", MeshSet::Kind::face, set);
    }

    void faceFlatness()
    {
        std::vector<scalar> flat(nF_, 1.0);
        parallelRange(nF_, 4096,
                      [&](label b, label e)
                      {
                          for (label f = b; f < e; ++f)
                          {
                              const auto fv = mesh_.face(f);
                              const label n = static_cast<label>(fv.size());
                              const scalar magA = magOf(fa_[f]);
                              if (n <= 3 || magA <= ROOTVSMALL) continue;
                              scalar sumA = 0;
                              for (label i = 0; i < n; ++i)
                              {
                                  const Point& thisPt = mesh_.points[fv[i]];
                                  const Point& nextPt = mesh_.points[fv[(i + 1) % n]];
                                  sumA += magOf(0.5 * crossOf(nextPt - thisPt, fc_[f] - thisPt));
                              }
                              flat[f] = magA / (sumA + ROOTVSMALL);
                          }
                      });
        scalar minF = GREAT, sumF = 0;
        label nSummed = 0;
        std::vector<label> set;
        for (label f = 0; f < nF_; ++f)
        {
            if (mesh_.faceSize(f) > 3 && magOf(fa_[f]) > VSMALL)
            {
                sumF += flat[f];
                ++nSummed;
                minF = std::min(minF, flat[f]);
                if (flat[f] < 0.8) set.push_back(f);
            }
        }
        if (nSummed)
        {
            r_.haveFlatness = true;
            r_.minFlatness = minF;
            r_.avgFlatness = sumF / nSummed;
        }
        r_.nWarpedFaces = static_cast<label>(set.size());
        if (r_.nWarpedFaces) warn("faceFlatness");
        addSet(r_, "warpedFaces", MeshSet::Kind::face, set);
    }

    void cellDeterminant()
    {
        const std::array<int, 3>& meshD = r_.geometricD;
        const int nDims = meshD[0] + meshD[1] + meshD[2];
        int twoD = -1;
        for (int k = 0; k < 3; ++k)
            if (meshD[k] != 1) twoD = k;
        std::vector<scalar> det(nC_, 1.0);
        if (nDims != 1)
        {
            parallelRange(nC_, 4096,
                          [&](label b, label e)
                          {
                              for (label c = b; c < e; ++c)
                              {
                                  scalar avgArea = 0;
                                  label nInt = 0;
                                  for (const label* fp = cells_.begin(c); fp != cells_.end(c); ++fp)
                                  {
                                      if (!internalOrCoupled(*fp)) continue;
                                      avgArea += magOf(fa_[*fp]);
                                      ++nInt;
                                  }
                                  if (nInt == 0 || avgArea < VSMALL)
                                  {
                                      det[c] = 0;
                                      continue;
                                  }
                                  avgArea /= nInt;
                                  scalar t[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
                                  for (const label* fp = cells_.begin(c); fp != cells_.end(c); ++fp)
                                  {
                                      if (!internalOrCoupled(*fp)) continue;
                                      const Vector s = fa_[*fp] / avgArea;
                                      for (int i = 0; i < 3; ++i)
                                          for (int j = 0; j < 3; ++j) t[i][j] += s[i] * s[j];
                                  }
                                  if (nDims == 2) t[twoD][twoD] = 1;
                                  const scalar d =
                                      t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1]) -
                                      t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0]) +
                                      t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]);
                                  det[c] = std::abs(d) / 8.0;
                              }
                          });
        }
        scalar minDet = nC_ ? GREAT : 0, sumDet = 0;
        std::vector<label> set;
        for (label c = 0; c < nC_; ++c)
        {
            minDet = std::min(minDet, det[c]);
            sumDet += det[c];
            if (det[c] < 1e-3) set.push_back(c);
        }
        r_.minDeterminant = minDet;
        r_.avgDeterminant = nC_ ? sumDet / nC_ : 0;
        r_.nUnderdeterminedCells = static_cast<label>(set.size());
        if (r_.nUnderdeterminedCells) fail("cellDeterminant");
        addSet(r_, "underdeterminedCells", MeshSet::Kind::cell, set);
        if (opt_.keepFields) r_.cellDeterminant = std::move(det);
    }

    void concaveCells()
    {
        std::vector<char> concave(nC_, 0);
        parallelRange(nC_, 2048,
                      [&](label b, label e)
                      {
                          for (label c = b; c < e; ++c)
                          {
                              bool found = false;
                              for (const label* fi = cells_.begin(c); fi != cells_.end(c) && !found;
                                   ++fi)
                              {
                                  Vector n = fa_[*fi] / std::max(magOf(fa_[*fi]), VSMALL);
                                  if (!cells_.owns(c, fi)) n = -n;
                                  for (const label* fj = cells_.begin(c); fj != cells_.end(c); ++fj)
                                  {
                                      if (fj == fi) continue;
                                      Vector pc = fc_[*fj] - fc_[*fi];
                                      pc /= std::max(magOf(pc), VSMALL);
                                      if (dotOf(pc, n) > -planarCosAngle)
                                      {
                                          found = true;
                                          break;
                                      }
                                  }
                              }
                              concave[c] = found;
                          }
                      });
        std::vector<label> set = indicesWhere(concave);
        r_.nConcaveCells = static_cast<label>(set.size());
        if (r_.nConcaveCells) fail("concaveCells");
        addSet(r_, "concaveCells", MeshSet::Kind::cell, set);
    }

    void faceWeights()
    {
        scalar minW = GREAT, sumW = 0;
        label nSummed = 0;
        std::vector<label> set;
        for (label f = 0; f < nF_; ++f)
        {
            scalar w = 1.0;
            if (internalOrCoupled(f))
            {
                const scalar dOwn = std::abs(dotOf(fa_[f], fc_[f] - cc_[mesh_.owner[f]]));
                const scalar dNei = std::abs(dotOf(fa_[f], neighbourCentre(f) - fc_[f]));
                w = std::min(dNei, dOwn) / (dNei + dOwn + VSMALL);
            }
            if (w < 0.05) set.push_back(f);
            if (internalOrMasterFlag_[f])
            {
                minW = std::min(minW, w);
                sumW += w;
                ++nSummed;
            }
        }
        if (nSummed)
        {
            r_.haveWeights = true;
            r_.minWeight = minW;
            r_.avgWeight = sumW / nSummed;
        }
        r_.nLowWeightFaces = static_cast<label>(set.size());
        if (r_.nLowWeightFaces) fail("faceWeight");
        addSet(r_, "lowWeightFaces", MeshSet::Kind::face, set);
    }

    void volumeRatios()
    {
        scalar minR = GREAT, sumR = 0;
        label nSummed = 0;
        std::vector<label> set;
        for (label f = 0; f < nF_; ++f)
        {
            scalar ratio = 1.0;
            if (internalOrCoupled(f))
            {
                const scalar vo = vol_[mesh_.owner[f]];
                const scalar vn = f < nI_ ? vol_[mesh_.neighbour[f]] : nbrVol_[f - nI_];
                ratio = std::min(vo, vn) / (std::max(vo, vn) + VSMALL);
            }
            if (ratio < 0.01) set.push_back(f);
            if (internalOrMasterFlag_[f])
            {
                minR = std::min(minR, ratio);
                sumR += ratio;
                ++nSummed;
            }
        }
        if (nSummed)
        {
            r_.minVolRatio = minR;
            r_.avgVolRatio = sumR / nSummed;
        }
        r_.nLowVolRatioFaces = static_cast<label>(set.size());
        if (r_.nLowVolRatioFaces) fail("volRatio");
        addSet(r_, "lowVolRatioFaces", MeshSet::Kind::face, set);
    }
};
} // namespace

CheckMeshResults checkMeshQuality(const PolyMesh& mesh, const CheckMeshOptions& options)
{
    CheckMeshResults r;
    Checker(mesh, options, r).run();
    return r;
}
} // namespace pm
