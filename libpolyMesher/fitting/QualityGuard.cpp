#include "fitting/QualityGuard.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <tbb/parallel_for.h>

#include "fitting/CellGeometry.hpp"

namespace pm
{
double faceSkewness(const PolyMesh& mesh, const std::vector<Point>& points,
                    const std::vector<Point>& cellCentres, label f)
{
    Point cf;
    Vector sf;
    faceCentreAndArea(points, mesh.face(f), cf, sf);
    const Point& cp = cellCentres[mesh.owner[f]];
    const Vector cpf = cf - cp;
    Vector sv;
    double fd;
    if (f < mesh.nInternalFaces())
    {
        const Vector d = cellCentres[mesh.neighbour[f]] - cp;
        sv = cpf - (sf.dot(cpf) / (sf.dot(d) + ROOTVSMALL)) * d;
        fd = 0.2 * d.norm() + ROOTVSMALL;
    }
    else
    {
        const Vector nHat = sf / (sf.norm() + VSMALL);
        const Vector d = nHat * nHat.dot(cpf);
        sv = cpf - d;
        fd = 0.4 * d.norm() + ROOTVSMALL;
    }
    const Vector svHat = sv / (sv.norm() + VSMALL);
    for (label v : mesh.face(f)) fd = std::max(fd, std::abs(svHat.dot(points[v] - cf)));
    return sv.norm() / fd;
}

namespace
{
struct FaceFigures
{
    double cosNonOrtho = 1.0;
    double skewness = 0.0;
    bool pyramidsOk = true;
    bool cellsInverted = false; // a decomposition tet of a cell of the face is not positive
};

FaceFigures faceFigures(const PolyMesh& mesh, const std::vector<Point>& points,
                        const std::vector<Point>& centres, const std::vector<char>& inverted,
                        label f)
{
    FaceFigures r;
    r.cellsInverted =
        inverted[mesh.owner[f]] || (f < mesh.nInternalFaces() && inverted[mesh.neighbour[f]]);
    Point cf;
    Vector sf;
    faceCentreAndArea(points, mesh.face(f), cf, sf);
    const Point& co = centres[mesh.owner[f]];
    r.pyramidsOk = sf.dot(cf - co) > 0.0;
    if (f < mesh.nInternalFaces())
    {
        const Point& cn = centres[mesh.neighbour[f]];
        const Vector d = cn - co;
        r.cosNonOrtho = d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
        r.pyramidsOk = r.pyramidsOk && sf.dot(cn - cf) > 0.0;
    }
    r.skewness = faceSkewness(mesh, points, centres, f);
    return r;
}

// A face fails if it is worse than the bound and than it was in the reference mesh.
bool failsBound(const FaceFigures& now, const FaceFigures& ref, double cosBound, double maxSkew)
{
    if (now.cellsInverted && !ref.cellsInverted) return true;
    if (!now.pyramidsOk && ref.pyramidsOk) return true;
    if (now.cosNonOrtho < std::min(cosBound, ref.cosNonOrtho - 1e-9)) return true;
    return now.skewness > std::max(maxSkew, ref.skewness + 1e-9);
}
} // namespace

QualityGuardResult guardQuality(PolyMesh& mesh, const MeshAddressing& addr,
                                const std::vector<Point>& reference,
                                const QualityGuardOptions& options)
{
    QualityGuardResult res;
    const label nP = mesh.nPoints();
    const label nC = mesh.nCells();
    const label nF = mesh.nFaces();
    const double cosBound = std::cos(options.maxNonOrtho * pi / 180.0);

    std::vector<Point> refCentres(nC), centres(nC);
    std::vector<char> refInverted(nC), inverted(nC);
    tbb::parallel_for(label(0), nC,
                      [&](label c)
                      {
                          const CellShape r = cellShape(mesh, addr, reference, c);
                          const CellShape s = cellShape(mesh, addr, mesh.points, c);
                          refCentres[c] = r.centre;
                          refInverted[c] = r.minTetVolume <= 0.0;
                          centres[c] = s.centre;
                          inverted[c] = s.minTetVolume <= 0.0;
                      });
    std::vector<FaceFigures> refFig(nF);
    std::vector<char> bad(nF, 0);
    tbb::parallel_for(label(0), nF,
                      [&](label f)
                      {
                          refFig[f] = faceFigures(mesh, reference, refCentres, refInverted, f);
                          bad[f] = failsBound(faceFigures(mesh, mesh.points, centres, inverted, f),
                                              refFig[f], cosBound, options.maxSkewness);
                      });
    std::vector<label> badFaces;
    for (label f = 0; f < nF; ++f)
    {
        if (bad[f]) badFaces.push_back(f);
    }
    res.nBadFacesBefore = static_cast<label>(badFaces.size());
    if (badFaces.empty()) return res;

    const std::vector<Point> fitted = mesh.points;
    std::vector<double> alpha(nP, 1.0); // 1: fitted position, 0: reference position
    std::vector<char> pointMark(nP, 0), cellMark(nC, 0), faceMark(nF, 0);
    std::vector<label> changed, dirtyCells, checkFaces;
    for (int round = 0; round < options.maxRounds && !badFaces.empty(); ++round)
    {
        res.nRounds = round + 1;
        // Points of the cells on both sides of every failing face step back.
        changed.clear();
        for (label f : badFaces)
        {
            const label cells[2] = {mesh.owner[f],
                                    f < mesh.nInternalFaces() ? mesh.neighbour[f] : noLabel};
            for (label c : cells)
            {
                if (c == noLabel) continue;
                for (label cfi : addr.cellFaces[c])
                {
                    for (label v : mesh.face(cfi))
                    {
                        if (!pointMark[v] && alpha[v] > 0.0)
                        {
                            pointMark[v] = 1;
                            changed.push_back(v);
                        }
                    }
                }
            }
        }
        if (changed.empty()) break; // every failing face is back at its reference shape
        std::sort(changed.begin(), changed.end());
        dirtyCells.clear();
        for (label v : changed)
        {
            pointMark[v] = 0;
            alpha[v] = alpha[v] > 0.2 ? alpha[v] - 0.25 : 0.0;
            mesh.points[v] = reference[v] + alpha[v] * (fitted[v] - reference[v]);
            for (label c : addr.pointCells[v])
            {
                if (!cellMark[c])
                {
                    cellMark[c] = 1;
                    dirtyCells.push_back(c);
                }
            }
        }
        std::sort(dirtyCells.begin(), dirtyCells.end());
        checkFaces.clear();
        for (label c : dirtyCells)
        {
            cellMark[c] = 0;
            for (label f : addr.cellFaces[c])
            {
                if (!faceMark[f])
                {
                    faceMark[f] = 1;
                    checkFaces.push_back(f);
                }
            }
        }
        std::sort(checkFaces.begin(), checkFaces.end());
        tbb::parallel_for(std::size_t(0), dirtyCells.size(),
                          [&](std::size_t i)
                          {
                              const label c = dirtyCells[i];
                              const CellShape s = cellShape(mesh, addr, mesh.points, c);
                              centres[c] = s.centre;
                              inverted[c] = s.minTetVolume <= 0.0;
                          });
        tbb::parallel_for(std::size_t(0), checkFaces.size(),
                          [&](std::size_t i)
                          {
                              const label f = checkFaces[i];
                              bad[f] =
                                  failsBound(faceFigures(mesh, mesh.points, centres, inverted, f),
                                             refFig[f], cosBound, options.maxSkewness);
                          });
        for (label f : checkFaces) faceMark[f] = 0;
        badFaces.clear();
        for (label f = 0; f < nF; ++f)
        {
            if (bad[f]) badFaces.push_back(f);
        }
    }
    res.nBadFacesAfter = static_cast<label>(badFaces.size());

    // Report the points that gave up (part of) their fitted position.
    BoundBox box;
    label nLogged = 0;
    for (label p = 0; p < nP; ++p)
    {
        if (alpha[p] >= 1.0) continue;
        ++res.nBlendedPoints;
        if (!addr.isBoundaryPoint[p]) continue;
        ++res.nReleasedBoundaryPoints;
        box.add(fitted[p]);
        if (nLogged < 10)
        {
            ++nLogged;
            std::ostringstream os;
            os << "point " << p << " at (" << fitted[p].x() << ' ' << fitted[p].y() << ' '
               << fitted[p].z() << ") moved back " << 1.0 - alpha[p]
               << " of the way to its template position: a face of its cells was above the"
               << " quality bound (non-orthogonality " << options.maxNonOrtho << ", skewness "
               << options.maxSkewness << ") or had a negative pyramid";
            res.releaseLog.push_back(os.str());
        }
    }
    if (res.nReleasedBoundaryPoints > 0)
    {
        std::ostringstream os;
        os << res.nReleasedBoundaryPoints << " boundary points gave up the surface constraint "
           << "for quality, in the box (" << box.min.x() << ' ' << box.min.y() << ' ' << box.min.z()
           << ") (" << box.max.x() << ' ' << box.max.y() << ' ' << box.max.z() << ")";
        res.releaseLog.insert(res.releaseLog.begin(), os.str());
    }
    return res;
}
} // namespace pm
