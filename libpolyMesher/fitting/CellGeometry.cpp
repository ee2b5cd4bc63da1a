#include "fitting/CellGeometry.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace pm
{
void faceCentreAndArea(const std::vector<Point>& points, std::span<const label> face, Point& centre,
                       Vector& area)
{
    const std::size_t n = face.size();
    if (n == 3)
    {
        const Point& a = points[face[0]];
        const Point& b = points[face[1]];
        const Point& c = points[face[2]];
        centre = (a + b + c) / 3.0;
        area = 0.5 * (b - a).cross(c - a);
        return;
    }
    Point avg = Point::Zero();
    for (label v : face) avg += points[v];
    avg /= static_cast<double>(n);
    Vector sumN = Vector::Zero();
    double sumA = 0.0;
    Point sumAc = Point::Zero();
    for (std::size_t i = 0; i < n; ++i)
    {
        const Point& p = points[face[i]];
        const Point& q = points[face[(i + 1) % n]];
        const Vector ni = (q - p).cross(avg - p);
        const double a = ni.norm();
        sumN += ni;
        sumA += a;
        sumAc += a * (p + q + avg);
    }
    if (sumA < ROOTVSMALL)
    {
        centre = avg;
        area = Vector::Zero();
    }
    else
    {
        centre = sumAc / (3.0 * sumA);
        area = 0.5 * sumN;
    }
}

namespace
{
// Face centres of one cell's faces, on the stack for ordinary cells.
struct FaceBuffer
{
    static constexpr int nLocal = 48;
    Point localCentre[nLocal];
    Vector localArea[nLocal];
    std::vector<Point> heapCentre;
    std::vector<Vector> heapArea;
    Point* centre = localCentre;
    Vector* area = localArea;
    explicit FaceBuffer(std::size_t n)
    {
        if (n > nLocal)
        {
            heapCentre.resize(n);
            heapArea.resize(n);
            centre = heapCentre.data();
            area = heapArea.data();
        }
    }
};

Point centreFromFaces(const PolyMesh& mesh, std::span<const label> faces, label c,
                      const FaceBuffer& fb, double& volume)
{
    Point cEst = Point::Zero();
    for (std::size_t i = 0; i < faces.size(); ++i) cEst += fb.centre[i];
    cEst /= static_cast<double>(faces.size());
    double sumV = 0.0;
    Point sumVc = Point::Zero();
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        double v3 = fb.area[i].dot(fb.centre[i] - cEst);
        if (mesh.owner[faces[i]] != c) v3 = -v3;
        sumV += v3;
        sumVc += v3 * (0.75 * fb.centre[i] + 0.25 * cEst);
    }
    volume = sumV / 3.0;
    return std::abs(sumV) > VSMALL ? Point(sumVc / sumV) : cEst;
}
} // namespace

CellShape cellShape(const PolyMesh& mesh, const MeshAddressing& addr,
                    const std::vector<Point>& points, label c)
{
    const auto faces = addr.cellFaces[c];
    FaceBuffer fb(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        faceCentreAndArea(points, mesh.face(faces[i]), fb.centre[i], fb.area[i]);
    }
    CellShape s;
    s.centre = centreFromFaces(mesh, faces, c, fb, s.volume);
    double minV = GREAT;
    double sumAbs = 0.0;
    label nTets = 0;
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        const label f = faces[i];
        const double sign = mesh.owner[f] == c ? -1.0 : 1.0;
        const auto fv = mesh.face(f);
        const Point& cf = fb.centre[i];
        const Vector dc = s.centre - cf;
        for (std::size_t k = 0; k < fv.size(); ++k)
        {
            const Vector a = points[fv[k]] - cf;
            const Vector b = points[fv[(k + 1) % fv.size()]] - cf;
            const double v = sign * a.cross(b).dot(dc) / 6.0;
            minV = std::min(minV, v);
            sumAbs += std::abs(v);
            ++nTets;
        }
    }
    s.minTetVolume = minV;
    const double mean = sumAbs / std::max<label>(nTets, 1);
    s.tetQuality = mean > VSMALL ? minV / mean : -1.0;
    return s;
}

void cellCentres(const PolyMesh& mesh, const MeshAddressing& addr, const std::vector<Point>& points,
                 std::vector<Point>& centres)
{
    const label nC = mesh.nCells();
    centres.resize(nC);
    tbb::parallel_for(label(0), nC,
                      [&](label c)
                      {
                          const auto faces = addr.cellFaces[c];
                          FaceBuffer fb(faces.size());
                          for (std::size_t i = 0; i < faces.size(); ++i)
                          {
                              faceCentreAndArea(points, mesh.face(faces[i]), fb.centre[i],
                                                fb.area[i]);
                          }
                          double v;
                          centres[c] = centreFromFaces(mesh, faces, c, fb, v);
                      });
}

MeshStats meshStats(const PolyMesh& mesh, const MeshAddressing& addr)
{
    const label nC = mesh.nCells();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    std::vector<CellShape> shapes(nC);
    tbb::parallel_for(label(0), nC,
                      [&](label c) { shapes[c] = cellShape(mesh, addr, mesh.points, c); });

    MeshStats st;
    double minCos = 1.0;
    double sumCos = 0.0;
    double maxSkew = 0.0;
    // Sequential sums keep the figures independent of the thread count.
    for (label f = 0; f < nF; ++f)
    {
        Point cf;
        Vector sf;
        faceCentreAndArea(mesh.points, mesh.face(f), cf, sf);
        const Point& cp = shapes[mesh.owner[f]].centre;
        const Vector cpf = cf - cp;
        double skew;
        if (f < nI)
        {
            const Vector d = shapes[mesh.neighbour[f]].centre - cp;
            const double cosT = d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
            minCos = std::min(minCos, cosT);
            sumCos += cosT;
            const Vector sv = cpf - (sf.dot(cpf) / (sf.dot(d) + ROOTVSMALL)) * d;
            double fd = 0.2 * d.norm() + ROOTVSMALL;
            const Vector svHat = sv / (sv.norm() + VSMALL);
            for (label v : mesh.face(f))
                fd = std::max(fd, std::abs(svHat.dot(mesh.points[v] - cf)));
            skew = sv.norm() / fd;
        }
        else
        {
            const Vector nHat = sf / (sf.norm() + VSMALL);
            const Vector d = nHat * nHat.dot(cpf);
            const Vector sv = cpf - d;
            double fd = 0.4 * d.norm() + ROOTVSMALL;
            const Vector svHat = sv / (sv.norm() + VSMALL);
            for (label v : mesh.face(f))
                fd = std::max(fd, std::abs(svHat.dot(mesh.points[v] - cf)));
            skew = sv.norm() / fd;
        }
        maxSkew = std::max(maxSkew, skew);
    }
    auto deg = [](double c) { return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / pi; };
    st.maxNonOrtho = nI > 0 ? deg(minCos) : 0.0;
    st.avgNonOrtho = nI > 0 ? deg(sumCos / nI) : 0.0;
    st.maxSkewness = maxSkew;
    for (label c = 0; c < nC; ++c)
    {
        st.minTetQuality = std::min(st.minTetQuality, shapes[c].tetQuality);
        if (shapes[c].minTetVolume <= 0.0) ++st.nBadCells;
    }
    // Count inverted tets exactly (only in bad cells, which are few).
    for (label c = 0; c < nC; ++c)
    {
        if (shapes[c].minTetVolume > 0.0) continue;
        for (label f : addr.cellFaces[c])
        {
            Point cf;
            Vector sf;
            faceCentreAndArea(mesh.points, mesh.face(f), cf, sf);
            const double sign = mesh.owner[f] == c ? -1.0 : 1.0;
            const auto fv = mesh.face(f);
            for (std::size_t k = 0; k < fv.size(); ++k)
            {
                const Vector a = mesh.points[fv[k]] - cf;
                const Vector b = mesh.points[fv[(k + 1) % fv.size()]] - cf;
                if (sign * a.cross(b).dot(shapes[c].centre - cf) <= 0.0) ++st.nInvertedTets;
            }
        }
    }
    return st;
}

std::vector<label> badCells(const PolyMesh& mesh, const MeshAddressing& addr, double minQuality)
{
    const label nC = mesh.nCells();
    std::vector<char> bad(nC, 0);
    tbb::parallel_for(label(0), nC,
                      [&](label c)
                      { bad[c] = cellShape(mesh, addr, mesh.points, c).tetQuality < minQuality; });
    std::vector<label> out;
    for (label c = 0; c < nC; ++c)
    {
        if (bad[c]) out.push_back(c);
    }
    return out;
}
} // namespace pm
