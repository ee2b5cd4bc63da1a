// MeshGeometry: face centres and area vectors, cell centres and volumes, computed
// exactly as OpenFOAM v1912's primitiveMesh does (same decomposition, same order of
// summation), so that every checkMesh figure agrees with OpenFOAM's to round-off.
#pragma once

#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
// Cell-to-face addressing in CSR form. Each cell lists the faces it owns (ascending)
// and then the faces it neighbours (ascending): the order in which OpenFOAM's
// sequential owner/neighbour loops accumulate into a cell.
struct CellFaceAddressing
{
    std::vector<label> offsets{0}; // cell c: faces[offsets[c] .. offsets[c+1])
    std::vector<label> faces;
    std::vector<label> nOwned; // the first nOwned[c] faces of cell c are owned by c

    bool owns(label c, const label* fp) const { return fp - begin(c) < nOwned[c]; }

    label size(label c) const { return offsets[c + 1] - offsets[c]; }
    const label* begin(label c) const { return faces.data() + offsets[c]; }
    const label* end(label c) const { return faces.data() + offsets[c + 1]; }
};

CellFaceAddressing makeCellFaceAddressing(const PolyMesh& mesh);

struct MeshGeometry
{
    std::vector<Point> faceCentres;
    std::vector<Vector> faceAreas; // area-weighted normals
    std::vector<Point> cellCentres;
    std::vector<scalar> cellVolumes; // signed: an inverted cell has a negative volume
};

// Scalar helpers written out component by component, in OpenFOAM's operation order.
inline scalar dotOf(const Vector& a, const Vector& b)
{
    return a.x() * b.x() + a.y() * b.y() + a.z() * b.z();
}
inline Vector crossOf(const Vector& a, const Vector& b)
{
    return Vector(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(),
                  a.x() * b.y() - a.y() * b.x());
}
inline scalar magSqrOf(const Vector& a)
{
    return a.x() * a.x() + a.y() * a.y() + a.z() * a.z();
}
inline scalar magOf(const Vector& a)
{
    return std::sqrt(magSqrOf(a));
}

// Face centre and area vector of one face (triangles directly, otherwise a fan of
// triangles around the vertex average, centres weighted by triangle area).
void faceCentreAndArea(const PolyMesh& mesh, label facei, Point& centre, Vector& area);

void computeFaceGeometry(const PolyMesh& mesh, std::vector<Point>& faceCentres,
                         std::vector<Vector>& faceAreas);
void computeCellGeometry(const PolyMesh& mesh, const CellFaceAddressing& cells,
                         const std::vector<Point>& faceCentres,
                         const std::vector<Vector>& faceAreas, std::vector<Point>& cellCentres,
                         std::vector<scalar>& cellVolumes);

MeshGeometry computeMeshGeometry(const PolyMesh& mesh, const CellFaceAddressing& cells);

// OpenFOAM v1912's skewness of face f (centre fc, area vector sf): the distance of the
// face centre from the line joining the cell centres, over the face's extent in that
// direction (at least 0.2 |d|). For a boundary face the line is the face normal through
// the owner centre (at least 0.4 |d|).
scalar faceSkewness(const PolyMesh& mesh, label f, const Point& fc, const Vector& sf,
                    const Point& ownerCentre, const Point& neighbourCentre);
scalar boundaryFaceSkewness(const PolyMesh& mesh, label f, const Point& fc, const Vector& sf,
                            const Point& ownerCentre);
} // namespace pm
