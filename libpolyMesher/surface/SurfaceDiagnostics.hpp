// SurfaceDiagnostics: what is wrong with a surface, in figures: points, triangles,
// patches, bounding box, open and non-manifold edges, duplicate and degenerate
// triangles, orientation disagreements, connected parts and self-intersecting triangle
// pairs. The surfaceCheck utility and surfaceFeatureEdges -check print the same report.
// Where OpenFOAM's surfaceCheck computes the same figure (triangles, vertices, regions,
// illegal triangles, open/non-manifold edges, unconnected parts, zones) ours follows its
// definition.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "surface/SurfaceSearch.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
struct SurfaceDiagnosticsOptions
{
    bool selfIntersections = true;
    // A triangle is degenerate when its area is below this fraction of the square of
    // the bounding-box diagonal (or two of its corners are the same point).
    double degenerateAreaFraction = 1e-14;
};

struct SurfaceDiagnostics
{
    label nPoints = 0;
    label nTriangles = 0;
    std::vector<std::string> patchNames;
    std::vector<label> patchSizes;
    BoundBox bounds;

    label nEdges = 0;
    label openEdges = 0;          // one triangle
    label nonManifoldEdges = 0;   // more than two triangles
    label collapsedTriangles = 0; // two corners are the same point
    // Triangle sides whose two ends are the same point (not edges; OpenFOAM's
    // surfaceCheck counts each as an edge "connected to one face").
    label collapsedSides = 0;
    label degenerateTriangles = 0; // zero area (collapsed ones included)
    label duplicateTriangles = 0;  // same three points as an earlier triangle (copies counted)
    // OpenFOAM's "illegal triangles": collapsed, or a duplicate of a triangle it shares
    // an edge with (triSurface::checkTriangles).
    label illegalTriangles = 0;
    label orientationDisagreements = 0; // manifold edges run the same way by both triangles
    label connectedParts = 0;           // triangles joined across any shared edge
    label consistentZones = 0;          // split also at non-manifold and disagreeing edges
    bool selfIntersectionsChecked = false;
    label selfIntersectingPairs = 0;
    label selfIntersectingTriangles = 0;

    // What OpenMesh's half-edge structure could take (manifold part) and not take.
    label openMeshFaces = 0;
    label openMeshRejectedFaces = 0;

    // Per-triangle flags for writing problem sets.
    std::vector<label> problemTriangles; // degenerate, duplicate, non-manifold, intersecting

    bool closed() const { return openEdges == 0 && nonManifoldEdges == 0; }
    bool clean() const
    {
        return closed() && degenerateTriangles == 0 && duplicateTriangles == 0 &&
               orientationDisagreements == 0 && selfIntersectingPairs == 0;
    }
};

SurfaceDiagnostics diagnoseSurface(const TriSurface& s,
                                   const SurfaceDiagnosticsOptions& options = {});

// The OpenFOAM-like report.
void printDiagnostics(std::ostream& os, const SurfaceDiagnostics& d);

// Self-intersecting pairs (i < j), found with SurfaceSearch and an orientation-predicate
// test: triangles sharing no point cross when an edge of one passes strictly through
// the other; triangles sharing one point when an edge opposite the shared point does;
// triangles sharing an edge are not tested (only a coplanar fold could intersect them).
// Sorted, independent of the thread count.
// search (may be null): a SurfaceSearch of s to use instead of building one.
std::vector<std::array<label, 2>> selfIntersectingPairs(const TriSurface& s,
                                                        const SurfaceSearch* search = nullptr);

// Area-weighted vertex normals: OpenMesh's on the manifold part it can hold, the flat
// arrays' sums elsewhere (points of rejected triangles). nRejected returns how many
// triangles OpenMesh refused.
std::vector<Vector> vertexNormals(const TriSurface& s, label* nRejected = nullptr);
} // namespace pm
