#include "quality/MeshGeometry.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace pm
{
CellFaceAddressing makeCellFaceAddressing(const PolyMesh& mesh)
{
    CellFaceAddressing a;
    const label nC = mesh.nCells();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    a.offsets.assign(nC + 1, 0);
    a.nOwned.assign(nC, 0);
    for (label f = 0; f < nF; ++f) ++a.nOwned[mesh.owner[f]];
    for (label f = 0; f < nF; ++f) ++a.offsets[mesh.owner[f] + 1];
    for (label f = 0; f < nI; ++f) ++a.offsets[mesh.neighbour[f] + 1];
    for (label c = 0; c < nC; ++c) a.offsets[c + 1] += a.offsets[c];
    a.faces.resize(a.offsets[nC]);
    std::vector<label> fill(a.offsets.begin(), a.offsets.end() - 1);
    // Owned faces first, then neighboured faces: OpenFOAM's accumulation order.
    for (label f = 0; f < nF; ++f) a.faces[fill[mesh.owner[f]]++] = f;
    for (label f = 0; f < nI; ++f) a.faces[fill[mesh.neighbour[f]]++] = f;
    return a;
}

void faceCentreAndArea(const PolyMesh& mesh, label facei, Point& centre, Vector& area)
{
    const auto f = mesh.face(facei);
    const auto& p = mesh.points;
    const label n = static_cast<label>(f.size());
    if (n == 3)
    {
        centre = (1.0 / 3.0) * (p[f[0]] + p[f[1]] + p[f[2]]);
        area = 0.5 * crossOf(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
        return;
    }
    if (n == 0)
    {
        centre = Point::Zero();
        area = Vector::Zero();
        return;
    }
    Point fCentre = p[f[0]];
    for (label i = 1; i < n; ++i) fCentre += p[f[i]];
    fCentre /= scalar(n);

    Vector sumN = Vector::Zero();
    scalar sumA = 0.0;
    Vector sumAc = Vector::Zero();
    for (label i = 0; i < n; ++i)
    {
        const Point& thisPoint = p[f[i]];
        const Point& nextPoint = p[f[i + 1 < n ? i + 1 : 0]];
        const Vector c = thisPoint + nextPoint + fCentre;
        const Vector nv = crossOf(nextPoint - thisPoint, fCentre - thisPoint);
        const scalar a = magOf(nv);
        sumN += nv;
        sumA += a;
        sumAc += a * c;
    }
    if (sumA < ROOTVSMALL)
    {
        centre = fCentre;
        area = Vector::Zero();
    }
    else
    {
        centre = ((1.0 / 3.0) * sumAc) / sumA;
        area = 0.5 * sumN;
    }
}

void computeFaceGeometry(const PolyMesh& mesh, std::vector<Point>& faceCentres,
                         std::vector<Vector>& faceAreas)
{
    const label nF = mesh.nFaces();
    faceCentres.resize(nF);
    faceAreas.resize(nF);
    tbb::parallel_for(tbb::blocked_range<label>(0, nF, 4096),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          for (label f = r.begin(); f < r.end(); ++f)
                              faceCentreAndArea(mesh, f, faceCentres[f], faceAreas[f]);
                      });
}

void computeCellGeometry(const PolyMesh& mesh, const CellFaceAddressing& cells,
                         const std::vector<Point>& faceCentres,
                         const std::vector<Vector>& faceAreas, std::vector<Point>& cellCentres,
                         std::vector<scalar>& cellVolumes)
{
    const label nC = mesh.nCells();
    cellCentres.resize(nC);
    cellVolumes.resize(nC);
    tbb::parallel_for(tbb::blocked_range<label>(0, nC, 2048),
                      [&](const tbb::blocked_range<label>& r)
                      {
                          for (label c = r.begin(); c < r.end(); ++c)
                          {
                              const label nCf = cells.size(c);
                              Point cEst = Point::Zero();
                              for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                                  cEst += faceCentres[*fp];
                              cEst /= scalar(nCf);

                              Vector sumC = Vector::Zero();
                              scalar sumV = 0.0;
                              for (const label* fp = cells.begin(c); fp != cells.end(c); ++fp)
                              {
                                  const label f = *fp;
                                  // 3 x face-pyramid volume, positive for a face pointing out of c.
                                  const scalar pyr3Vol =
                                      cells.owns(c, fp)
                                          ? dotOf(faceAreas[f], faceCentres[f] - cEst)
                                          : dotOf(faceAreas[f], cEst - faceCentres[f]);
                                  const Vector pc =
                                      (3.0 / 4.0) * faceCentres[f] + (1.0 / 4.0) * cEst;
                                  sumC += pyr3Vol * pc;
                                  sumV += pyr3Vol;
                              }
                              cellCentres[c] = std::abs(sumV) > VSMALL ? Point(sumC / sumV) : cEst;
                              cellVolumes[c] = sumV * (1.0 / 3.0);
                          }
                      });
}

MeshGeometry computeMeshGeometry(const PolyMesh& mesh, const CellFaceAddressing& cells)
{
    MeshGeometry g;
    computeFaceGeometry(mesh, g.faceCentres, g.faceAreas);
    computeCellGeometry(mesh, cells, g.faceCentres, g.faceAreas, g.cellCentres, g.cellVolumes);
    return g;
}
namespace
{
scalar skewnessAlong(const PolyMesh& mesh, label f, const Point& fc, const Vector& sf,
                     const Vector& cpf, const Vector& d, scalar minExtent)
{
    const Vector sv = cpf - (dotOf(sf, cpf) / (dotOf(sf, d) + ROOTVSMALL)) * d;
    const Vector svHat = sv / (magOf(sv) + ROOTVSMALL);
    scalar fd = minExtent * magOf(d) + ROOTVSMALL;
    for (label v : mesh.face(f)) fd = std::max(fd, std::abs(dotOf(svHat, mesh.points[v] - fc)));
    return magOf(sv) / fd;
}
} // namespace

scalar faceSkewness(const PolyMesh& mesh, label f, const Point& fc, const Vector& sf,
                    const Point& ownerCentre, const Point& neighbourCentre)
{
    return skewnessAlong(mesh, f, fc, sf, fc - ownerCentre, neighbourCentre - ownerCentre, 0.2);
}

scalar boundaryFaceSkewness(const PolyMesh& mesh, label f, const Point& fc, const Vector& sf,
                            const Point& ownerCentre)
{
    const Vector cpf = fc - ownerCentre;
    const Vector normal = sf / (magOf(sf) + ROOTVSMALL);
    return skewnessAlong(mesh, f, fc, sf, cpf, normal * dotOf(normal, cpf), 0.4);
}
} // namespace pm
