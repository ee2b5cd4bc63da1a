#include "surface/SurfaceDiagnostics.hpp"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <iomanip>
#include <memory>
#include <mutex>
#include <numeric>
#include <ostream>
#include <sstream>
#include <tbb/parallel_for.h>

#include "core/DisjointSets.hpp"
#include "core/Log.hpp"
#include "surface/SurfaceEdges.hpp"
#include "surface/SurfaceSearch.hpp"
#include "surface/TriangleGeometry.hpp"

namespace pm
{
namespace
{
using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// Builds OpenMesh's half-edge mesh of the triangles it can take, in triangle order;
// accepted[t] says whether triangle t got in. OpenMesh refuses a face that would make
// a non-manifold edge or vertex, or reuse a half-edge (duplicates, flipped neighbours).
OMesh buildOpenMesh(const TriSurface& s, std::vector<char>& accepted)
{
    OMesh mesh;
    std::vector<OMesh::VertexHandle> vh(s.nPoints());
    for (label i = 0; i < s.nPoints(); ++i)
        vh[i] = mesh.add_vertex(OMesh::Point(s.points[i][0], s.points[i][1], s.points[i][2]));
    accepted.assign(s.nTriangles(), 0);
    // OpenMesh reports each refused face on its error stream; the count is reported instead.
    const bool wasEnabled = omerr().is_enabled();
    omerr().disable();
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        const auto& f = s.triangles[t];
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
        accepted[t] = mesh.add_face(vh[f[0]], vh[f[1]], vh[f[2]]).is_valid();
    }
    if (wasEnabled) omerr().enable();
    return mesh;
}
} // namespace

std::vector<std::array<label, 2>> selfIntersectingPairs(const TriSurface& s,
                                                        const SurfaceSearch* givenSearch)
{
    const label n = s.nTriangles();
    if (n == 0) return {};
    std::unique_ptr<SurfaceSearch> ownSearch;
    if (!givenSearch || &givenSearch->surface() != &s)
        ownSearch = std::make_unique<SurfaceSearch>(s);
    const SurfaceSearch& search = ownSearch ? *ownSearch : *givenSearch;
    const double scale = s.bounds().mag();
    Progress progress("Self-intersection test", n);
    // The pairs of each block of triangles, in order: a list per triangle was 24 bytes a
    // triangle, nearly all empty.
    constexpr label blockSize = 256;
    std::vector<std::vector<std::array<label, 2>>> blockPairs((n + blockSize - 1) / blockSize);
    tbb::parallel_for(
        tbb::blocked_range<label>(0, static_cast<label>(blockPairs.size())),
        [&](const tbb::blocked_range<label>& blocks)
        {
            std::vector<label> cand, partners;
            for (label b = blocks.begin(); b != blocks.end(); ++b)
            {
                const label first = b * blockSize, last = std::min(n, first + blockSize);
                for (label i = first; i != last; ++i)
                {
                    const auto& fi = s.triangles[i];
                    BoundBox bi;
                    for (label v : fi) bi.add(s.points[v]);
                    cand.clear();
                    partners.clear();
                    // Boxes only: the tests below decide, and a triangle that crosses this one
                    // overlaps its box.
                    search.trianglesNearBox(bi, cand);
                    const Point* A[3] = {&s.points[fi[0]], &s.points[fi[1]], &s.points[fi[2]]};
                    // Tolerance of the orientation signs: volumes below it are "flat".
                    const double len = std::max({(*A[1] - *A[0]).norm(), (*A[2] - *A[1]).norm(),
                                                 (*A[0] - *A[2]).norm(), 1e-300});
                    for (label j : cand)
                    {
                        if (j <= i) continue;
                        const auto& fj = s.triangles[j];
                        int shared = 0;
                        int sharedI = -1, sharedJ = -1;
                        for (int a = 0; a < 3; ++a)
                            for (int b = 0; b < 3; ++b)
                                if (fi[a] == fj[b])
                                {
                                    ++shared;
                                    sharedI = a;
                                    sharedJ = b;
                                }
                        if (shared >= 2) continue;
                        const Point* B[3] = {&s.points[fj[0]], &s.points[fj[1]], &s.points[fj[2]]};
                        const double lenJ =
                            std::max({(*B[1] - *B[0]).norm(), (*B[2] - *B[1]).norm(),
                                      (*B[0] - *B[2]).norm()});
                        const double l = std::max(len, lenJ);
                        const double tol = 1e-12 * l * l * std::max(l, 1e-3 * scale);
                        bool hit = false;
                        if (shared == 0)
                        {
                            for (int k = 0; k < 3 && !hit; ++k)
                                hit = tri::segmentCrossesTriangleStrict(*A[k], *A[(k + 1) % 3],
                                                                        *B[0], *B[1], *B[2], tol) ||
                                      tri::segmentCrossesTriangleStrict(*B[k], *B[(k + 1) % 3],
                                                                        *A[0], *A[1], *A[2], tol);
                        }
                        else
                        {
                            // The edge opposite the shared point, of each triangle.
                            hit = tri::segmentCrossesTriangleStrict(*A[(sharedI + 1) % 3],
                                                                    *A[(sharedI + 2) % 3], *B[0],
                                                                    *B[1], *B[2], tol) ||
                                  tri::segmentCrossesTriangleStrict(*B[(sharedJ + 1) % 3],
                                                                    *B[(sharedJ + 2) % 3], *A[0],
                                                                    *A[1], *A[2], tol);
                        }
                        if (hit) partners.push_back(j);
                    }
                    std::sort(partners.begin(), partners.end());
                    for (label j : partners) blockPairs[b].push_back({i, j});
                }
                progress.advance(static_cast<std::int64_t>(last - first));
            }
        });
    std::vector<std::array<label, 2>> pairs;
    for (const auto& bp : blockPairs) pairs.insert(pairs.end(), bp.begin(), bp.end());
    return pairs;
}

SurfaceDiagnostics diagnoseSurface(const TriSurface& s, const SurfaceDiagnosticsOptions& options)
{
    SurfaceDiagnostics d;
    d.nPoints = s.nPoints();
    d.nTriangles = s.nTriangles();
    for (const auto& p : s.patches) d.patchNames.push_back(p.name);
    d.patchSizes = s.patchSizes();
    d.bounds = s.bounds();

    const SurfaceEdges edges(s);
    d.nEdges = edges.nEdges();
    std::vector<char> problem(s.nTriangles(), 0);

    // Degenerate and collapsed triangles.
    const double minArea = options.degenerateAreaFraction * d.bounds.mag() * d.bounds.mag();
    std::vector<char> collapsed(s.nTriangles(), 0);
    for (label t = 0; t < s.nTriangles(); ++t)
    {
        const auto& f = s.triangles[t];
        collapsed[t] = f[0] == f[1] || f[1] == f[2] || f[0] == f[2];
        for (int k = 0; k < 3; ++k) d.collapsedSides += f[k] == f[(k + 1) % 3];
        d.collapsedTriangles += collapsed[t];
        if (collapsed[t] || s.area(t) <= minArea)
        {
            ++d.degenerateTriangles;
            problem[t] = 1;
        }
    }

    // Duplicates: same sorted point triple as an earlier triangle.
    {
        std::vector<std::pair<std::array<label, 3>, label>> keys(s.nTriangles());
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            auto f = s.triangles[t];
            std::sort(f.begin(), f.end());
            keys[t] = {f, t};
        }
        std::sort(keys.begin(), keys.end());
        for (size_t i = 1; i < keys.size(); ++i)
            if (keys[i].first == keys[i - 1].first)
            {
                ++d.duplicateTriangles;
                problem[keys[i].second] = 1;
            }
    }

    // OpenFOAM's illegal triangles: collapsed ones, and a triangle with the same points
    // as a neighbour across one of its edges (the later of the two is counted).
    {
        std::vector<char> illegal(collapsed);
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            if (illegal[t]) continue;
            auto ft = s.triangles[t];
            std::sort(ft.begin(), ft.end());
            for (int k = 0; k < 3 && !illegal[t]; ++k)
            {
                const label e = edges.triangleEdges[t][k];
                if (e == noLabel) continue;
                for (const label* it = edges.facesBegin(e); it != edges.facesEnd(e); ++it)
                {
                    if (*it >= t || illegal[*it]) continue;
                    auto fo = s.triangles[*it];
                    std::sort(fo.begin(), fo.end());
                    if (fo == ft)
                    {
                        illegal[t] = 1;
                        break;
                    }
                }
            }
        }
        d.illegalTriangles = static_cast<label>(std::count(illegal.begin(), illegal.end(), 1));
    }

    // Edge topology, orientation, parts and zones.
    DisjointSets parts(s.nTriangles()), zones(s.nTriangles());
    for (label e = 0; e < edges.nEdges(); ++e)
    {
        const label nf = edges.nFaces(e);
        const label* f = edges.facesBegin(e);
        if (nf == 1) ++d.openEdges;
        if (nf > 2)
        {
            ++d.nonManifoldEdges;
            for (label k = 0; k < nf; ++k) problem[f[k]] = 1;
        }
        for (label k = 1; k < nf; ++k) parts.join(f[0], f[k]);
        if (nf == 2)
        {
            const int d0 = SurfaceEdges::direction(s, f[0], edges.edges[e]);
            const int d1 = SurfaceEdges::direction(s, f[1], edges.edges[e]);
            if (d0 == d1)
                ++d.orientationDisagreements;
            else
                zones.join(f[0], f[1]);
        }
    }
    d.connectedParts = parts.count();
    d.consistentZones = zones.count();

    // OpenMesh: what the half-edge structure could hold.
    {
        std::vector<char> accepted;
        const OMesh mesh = buildOpenMesh(s, accepted);
        d.openMeshFaces = static_cast<label>(mesh.n_faces());
        d.openMeshRejectedFaces = s.nTriangles() - d.openMeshFaces;
    }

    if (options.selfIntersections)
    {
        d.selfIntersectionsChecked = true;
        const auto pairs = selfIntersectingPairs(s);
        d.selfIntersectingPairs = static_cast<label>(pairs.size());
        std::vector<char> inPair(s.nTriangles(), 0);
        for (const auto& p : pairs) inPair[p[0]] = inPair[p[1]] = 1;
        for (label t = 0; t < s.nTriangles(); ++t)
            if (inPair[t])
            {
                ++d.selfIntersectingTriangles;
                problem[t] = 1;
            }
    }
    for (label t = 0; t < s.nTriangles(); ++t)
        if (problem[t]) d.problemTriangles.push_back(t);
    return d;
}

void printDiagnostics(std::ostream& os, const SurfaceDiagnostics& d)
{
    auto point = [](const Point& p)
    {
        std::ostringstream ss;
        ss << '(' << p[0] << ' ' << p[1] << ' ' << p[2] << ')';
        return ss.str();
    };
    os << "Statistics:\n";
    os << "    Triangles    : " << d.nTriangles << " in " << d.patchNames.size() << " patch(es)\n";
    os << "    Points       : " << d.nPoints << '\n';
    os << "    Edges        : " << d.nEdges << '\n';
    if (!d.bounds.empty())
        os << "    Bounding box : " << point(d.bounds.min) << ' ' << point(d.bounds.max) << '\n';
    os << "\n    Patch                          Triangles\n";
    for (size_t p = 0; p < d.patchNames.size(); ++p)
        os << "    " << std::left << std::setw(30) << d.patchNames[p] << ' ' << std::right
           << (p < d.patchSizes.size() ? d.patchSizes[p] : 0) << '\n';
    os << "\nTopology:\n";
    os << "    open edges (one triangle)          : " << d.openEdges << '\n';
    os << "    non-manifold edges (> 2 triangles) : " << d.nonManifoldEdges << '\n';
    os << "    orientation disagreements (edges)  : " << d.orientationDisagreements << '\n';
    os << "    connected parts                    : " << d.connectedParts << '\n';
    os << "    zones with consistent orientation  : " << d.consistentZones << '\n';
    os << "Triangles:\n";
    os << "    degenerate (zero area)             : " << d.degenerateTriangles << " ("
       << d.collapsedTriangles << " with a repeated point, " << d.collapsedSides
       << " collapsed sides)\n";
    os << "    duplicate (same points)            : " << d.duplicateTriangles << '\n';
    os << "    illegal (OpenFOAM's definition)    : " << d.illegalTriangles << '\n';
    if (d.selfIntersectionsChecked)
        os << "    self-intersecting pairs            : " << d.selfIntersectingPairs << " ("
           << d.selfIntersectingTriangles << " triangles)\n";
    else
        os << "    self-intersecting pairs            : not checked\n";
    os << "Half-edge structure (OpenMesh):\n";
    os << "    triangles taken                    : " << d.openMeshFaces << '\n';
    os << "    triangles refused (non-manifold, duplicate, flipped or collapsed): "
       << d.openMeshRejectedFaces << " (kept in the flat arrays)\n";
    os << '\n';
    if (d.clean())
        os << "Surface is closed, manifold, consistently oriented and free of defects.\n";
    else
    {
        os << "Surface is ";
        os << (d.closed() ? "closed" : "not closed");
        os << (d.orientationDisagreements ? ", not consistently oriented" : "");
        os << (d.degenerateTriangles + d.duplicateTriangles
                   ? ", has degenerate or duplicate triangles"
                   : "");
        os << (d.selfIntersectingPairs ? ", self-intersecting" : "");
        os << ".\n";
    }
}

std::vector<Vector> vertexNormals(const TriSurface& s, label* nRejected)
{
    std::vector<char> accepted;
    OMesh mesh = buildOpenMesh(s, accepted);
    mesh.request_face_normals();
    mesh.request_vertex_normals();
    mesh.update_face_normals();
    mesh.update_vertex_normals();
    std::vector<Vector> normals(s.nPoints(), Vector::Zero());
    std::vector<char> fromFlat(s.nPoints(), 0);
    label rejected = 0;
    for (label t = 0; t < s.nTriangles(); ++t)
        if (!accepted[t])
        {
            ++rejected;
            for (label v : s.triangles[t]) fromFlat[v] = 1;
        }
    for (label i = 0; i < s.nPoints(); ++i)
    {
        if (fromFlat[i]) continue;
        const auto n = mesh.normal(OMesh::VertexHandle(i));
        normals[i] = Vector(n[0], n[1], n[2]);
    }
    // Points touched by a refused triangle: area-weighted sum over all their triangles.
    if (rejected > 0)
    {
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            const Vector a = s.areaNormal(t);
            for (label v : s.triangles[t])
                if (fromFlat[v]) normals[v] += a;
        }
        for (label i = 0; i < s.nPoints(); ++i)
            if (fromFlat[i])
            {
                const double m = normals[i].norm();
                if (m > VSMALL) normals[i] /= m;
            }
    }
    if (nRejected) *nRejected = rejected;
    return normals;
}
} // namespace pm
