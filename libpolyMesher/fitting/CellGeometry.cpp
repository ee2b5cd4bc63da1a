#include "fitting/CellGeometry.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace pm
{
namespace
{
// Positions straight from a vector, for the templates below.
struct PlainPoints
{
    const std::vector<Point>& points;
    const Point& operator()(label v) const { return points[v]; }
};

template <class Points>
void centreAndArea(const Points& points, std::span<const label> face, Point& centre, Vector& area)
{
    const std::size_t n = face.size();
    if (n == 3)
    {
        const Point& a = points(face[0]);
        const Point& b = points(face[1]);
        const Point& c = points(face[2]);
        centre = (a + b + c) / 3.0;
        area = 0.5 * (b - a).cross(c - a);
        return;
    }
    Point avg = Point::Zero();
    for (label v : face) avg += points(v);
    avg /= static_cast<double>(n);
    Vector sumN = Vector::Zero();
    double sumA = 0.0;
    Point sumAc = Point::Zero();
    for (std::size_t i = 0; i < n; ++i)
    {
        const Point& p = points(face[i]);
        const Point& q = points(face[i + 1 == n ? 0 : i + 1]);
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

} // namespace

void faceCentreAndArea(const std::vector<Point>& points, std::span<const label> face, Point& centre,
                       Vector& area)
{
    centreAndArea(PlainPoints{points}, face, centre, area);
}

void faceCentreAndArea(const PointsWithOneAt& points, std::span<const label> face, Point& centre,
                       Vector& area)
{
    centreAndArea(points, face, centre, area);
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

// Cell centre from the face pyramids; centre(i), area(i): figures of the i-th face.
template <class FaceCentre, class FaceArea>
Point centreFromFaces(const PolyMesh& mesh, std::span<const label> faces, label c,
                      const FaceCentre& centre, const FaceArea& area, double& volume)
{
    Point cEst = Point::Zero();
    for (std::size_t i = 0; i < faces.size(); ++i) cEst += centre(i);
    cEst /= static_cast<double>(faces.size());
    double sumV = 0.0;
    Point sumVc = Point::Zero();
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        double v3 = area(i).dot(centre(i) - cEst);
        if (mesh.owner[faces[i]] != c) v3 = -v3;
        sumV += v3;
        sumVc += v3 * (0.75 * centre(i) + 0.25 * cEst);
    }
    volume = sumV / 3.0;
    return std::abs(sumV) > VSMALL ? Point(sumVc / sumV) : cEst;
}

template <class Points, class FaceCentre, class FaceArea>
CellFigures shapeFromFaces(const PolyMesh& mesh, std::span<const label> faces, label c,
                           const Points& points, const FaceCentre& centre, const FaceArea& area)
{
    CellFigures s;
    s.centre = centreFromFaces(mesh, faces, c, centre, area, s.volume);
    double minV = GREAT;
    double sumAbs = 0.0;
    label nTets = 0;
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        const label f = faces[i];
        const double sign = mesh.owner[f] == c ? -1.0 : 1.0;
        const auto fv = mesh.face(f);
        const Point& cf = centre(i);
        const Vector dc = s.centre - cf;
        const std::size_t n = fv.size();
        // Each edge's second end is the next edge's first: one difference per vertex.
        const Vector first = points(fv[0]) - cf;
        Vector a = first;
        for (std::size_t k = 0; k < n; ++k)
        {
            const Vector b = k + 1 == n ? first : Vector(points(fv[k + 1]) - cf);
            const double v = sign * a.cross(b).dot(dc) / 6.0;
            a = b;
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
} // namespace

CellFigures cellShape(const PolyMesh& mesh, const MeshAddressing& addr,
                      const std::vector<Point>& points, label c)
{
    const auto faces = addr.cellFaces[c];
    FaceBuffer fb(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        faceCentreAndArea(points, mesh.face(faces[i]), fb.centre[i], fb.area[i]);
    }
    return shapeFromFaces(
        mesh, faces, c, PlainPoints{points},
        [&](std::size_t i) -> const Point& { return fb.centre[i]; },
        [&](std::size_t i) -> const Vector& { return fb.area[i]; });
}

CellFigures cellShapeReusing(const PolyMesh& mesh, const MeshAddressing& addr,
                             const std::vector<Point>& points, label c, const FittingGeometry& geom,
                             const char* same)
{
    const auto faces = addr.cellFaces[c];
    FaceBuffer fb(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        const label f = faces[i];
        if (same[i])
        {
            fb.centre[i] = geom.faceCentres[f];
            fb.area[i] = geom.faceAreas[f];
        }
        else
            faceCentreAndArea(points, mesh.face(f), fb.centre[i], fb.area[i]);
    }
    return shapeFromFaces(
        mesh, faces, c, PlainPoints{points},
        [&](std::size_t i) -> const Point& { return fb.centre[i]; },
        [&](std::size_t i) -> const Vector& { return fb.area[i]; });
}

namespace
{
template <class Points>
CellFigures shapeFromSlots(const PolyMesh& mesh, const MeshAddressing& addr, const Points& points,
                           label c, const label* slots, const Point* centres, const Vector* areas,
                           bool withTets)
{
    const auto faces = addr.cellFaces[c];
    auto centre = [&](std::size_t i) -> const Point& { return centres[slots[i]]; };
    auto area = [&](std::size_t i) -> const Vector& { return areas[slots[i]]; };
    if (withTets) return shapeFromFaces(mesh, faces, c, points, centre, area);
    CellFigures s;
    s.centre = centreFromFaces(mesh, faces, c, centre, area, s.volume);
    return s;
}
} // namespace

CellFigures cellShapeFromSlots(const PolyMesh& mesh, const MeshAddressing& addr,
                               const std::vector<Point>& points, label c, const label* slots,
                               const Point* centres, const Vector* areas, bool withTets)
{
    return shapeFromSlots(mesh, addr, PlainPoints{points}, c, slots, centres, areas, withTets);
}

CellFigures cellShapeFromSlots(const PolyMesh& mesh, const MeshAddressing& addr,
                               const PointsWithOneAt& points, label c, const label* slots,
                               const Point* centres, const Vector* areas, bool withTets)
{
    return shapeFromSlots(mesh, addr, points, c, slots, centres, areas, withTets);
}

CellFigures cellShapeFromFaces(const PolyMesh& mesh, const MeshAddressing& addr,
                               const std::vector<Point>& points,
                               const std::vector<Point>& faceCentres,
                               const std::vector<Vector>& faceAreas, label c)
{
    const auto faces = addr.cellFaces[c];
    return shapeFromFaces(
        mesh, faces, c, PlainPoints{points},
        [&](std::size_t i) -> const Point& { return faceCentres[faces[i]]; },
        [&](std::size_t i) -> const Vector& { return faceAreas[faces[i]]; });
}

void FittingGeometry::build(const PolyMesh& mesh, const MeshAddressing& addr)
{
    build(mesh, addr, mesh.points);
}

void FittingGeometry::build(const PolyMesh& mesh, const MeshAddressing& addr,
                            const std::vector<Point>& points)
{
    const label nF = mesh.nFaces();
    const label nC = mesh.nCells();
    ++version;
    // Every figure is worked out again: the old ones go first, so that a mesh with more
    // faces (the feature capture's splits) holds no old and new arrays at once, nor twice
    // the room the growth of a vector would reserve.
    auto sized = [](auto& v, label n)
    {
        if (v.size() == std::size_t(n)) return;
        std::remove_reference_t<decltype(v)>().swap(v);
        v.resize(n);
    };
    sized(faceCentres, nF);
    sized(faceAreas, nF);
    sized(cells, nC);
    tbb::parallel_for(label(0), nF,
                      [&](label f)
                      { faceCentreAndArea(points, mesh.face(f), faceCentres[f], faceAreas[f]); });
    tbb::parallel_for(label(0), nC,
                      [&](label c) {
                          cells[c] =
                              cellShapeFromFaces(mesh, addr, points, faceCentres, faceAreas, c);
                      });
}

void FittingGeometry::update(const PolyMesh& mesh, const MeshAddressing& addr,
                             std::span<const label> movedPoints)
{
    if (movedPoints.empty()) return;
    ++version;
    const std::vector<Point>& points = mesh.points;
    pointMark_.resize(mesh.nPoints(), 0);
    for (label p : movedPoints) pointMark_[p] = 1;
    faceMark_.resize(mesh.nFaces(), 0);
    // Many points moved: a pass over all faces and cells is cheaper than collecting them.
    if (movedPoints.size() * 8 > mesh.points.size())
    {
        tbb::parallel_for(label(0), mesh.nFaces(),
                          [&](label f)
                          {
                              char moved = 0;
                              for (label v : mesh.face(f)) moved |= pointMark_[v];
                              faceMark_[f] = moved;
                              if (moved)
                                  faceCentreAndArea(points, mesh.face(f), faceCentres[f],
                                                    faceAreas[f]);
                          });
        tbb::parallel_for(label(0), mesh.nCells(),
                          [&](label c)
                          {
                              char moved = 0;
                              for (label f : addr.cellFaces[c]) moved |= faceMark_[f];
                              if (moved)
                                  cells[c] = cellShapeFromFaces(mesh, addr, points, faceCentres,
                                                                faceAreas, c);
                          });
        std::fill(faceMark_.begin(), faceMark_.end(), 0);
    }
    else
    {
        // The cells of the moved points hold every face that changed. Each face is left to
        // one of its cells (its owner if that is dirty, else its neighbour), so the faces are
        // found and computed in parallel, each once.
        cellMark_.resize(mesh.nCells(), 0);
        dirtyCells_.clear();
        for (label p : movedPoints)
        {
            for (label c : addr.pointCells[p])
            {
                if (cellMark_[c]) continue;
                cellMark_[c] = 1;
                dirtyCells_.push_back(c);
            }
        }
        // Ascending, so the cells and their faces are read in mesh order: that took the
        // figures of a few thousand scattered cells (SafeMove's halvings, the guards) 40 %
        // less time than in the order the points found them.
        // Many of them: by a pass over the marks, cheaper than sorting them.
        if (dirtyCells_.size() * 16 > std::size_t(mesh.nCells()))
        {
            dirtyCells_.clear();
            for (label c = 0; c < mesh.nCells(); ++c)
                if (cellMark_[c]) dirtyCells_.push_back(c);
        }
        else
            std::sort(dirtyCells_.begin(), dirtyCells_.end());
        auto faces = [&](std::size_t i)
        {
            const label c = dirtyCells_[i];
            for (label f : addr.cellFaces[c])
            {
                if (mesh.owner[f] != c && cellMark_[mesh.owner[f]]) continue;
                char moved = 0;
                for (label v : mesh.face(f)) moved |= pointMark_[v];
                if (moved) faceCentreAndArea(points, mesh.face(f), faceCentres[f], faceAreas[f]);
            }
        };
        auto shape = [&](std::size_t i)
        {
            const label c = dirtyCells_[i];
            cells[c] = cellShapeFromFaces(mesh, addr, points, faceCentres, faceAreas, c);
        };
        // Few cells (a single point's move: the worst faces' and the guards' many calls) in
        // this thread: two parallel loops over a handful of cells cost more than the figures.
        if (dirtyCells_.size() < 64)
        {
            for (std::size_t i = 0; i < dirtyCells_.size(); ++i) faces(i);
            for (std::size_t i = 0; i < dirtyCells_.size(); ++i) shape(i);
        }
        else
        {
            tbb::parallel_for(std::size_t(0), dirtyCells_.size(), faces);
            tbb::parallel_for(std::size_t(0), dirtyCells_.size(), shape);
        }
        for (label c : dirtyCells_) cellMark_[c] = 0;
    }
    for (label p : movedPoints) pointMark_[p] = 0;
}

void cellCentres(const PolyMesh& mesh, const MeshAddressing& addr, const std::vector<Point>& points,
                 std::vector<Point>& centres)
{
    const label nC = mesh.nCells();
    centres.resize(nC);
    tbb::parallel_for(
        label(0), nC,
        [&](label c)
        {
            const auto faces = addr.cellFaces[c];
            FaceBuffer fb(faces.size());
            for (std::size_t i = 0; i < faces.size(); ++i)
            {
                faceCentreAndArea(points, mesh.face(faces[i]), fb.centre[i], fb.area[i]);
            }
            double v;
            centres[c] = centreFromFaces(
                mesh, faces, c, [&](std::size_t i) -> const Point& { return fb.centre[i]; },
                [&](std::size_t i) -> const Vector& { return fb.area[i]; }, v);
        });
}

double faceSkewness(const PolyMesh& mesh, const std::vector<Point>& points, label f,
                    const Point& cf, const Vector& sf, const Point& ownerCentre,
                    const Point* neighbourCentre)
{
    return faceSkewnessAbove(mesh, points, f, cf, sf, ownerCentre, neighbourCentre, -GREAT);
}

namespace
{
template <class Points>
double skewnessAbove(const PolyMesh& mesh, const Points& points, label f, const Point& cf,
                     const Vector& sf, const Point& ownerCentre, const Point* neighbourCentre,
                     double floor)
{
    const Vector cpf = cf - ownerCentre;
    Vector sv;
    double fd;
    if (neighbourCentre)
    {
        const Vector d = *neighbourCentre - ownerCentre;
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
    // fd only grows below, and a division by a larger number is not larger.
    if (sv.norm() / fd <= floor) return floor;
    const Vector svHat = sv / (sv.norm() + VSMALL);
    for (label v : mesh.face(f)) fd = std::max(fd, std::abs(svHat.dot(points(v) - cf)));
    return std::max(sv.norm() / fd, floor);
}

} // namespace

double faceSkewnessAbove(const PolyMesh& mesh, const std::vector<Point>& points, label f,
                         const Point& cf, const Vector& sf, const Point& ownerCentre,
                         const Point* neighbourCentre, double floor)
{
    return skewnessAbove(mesh, PlainPoints{points}, f, cf, sf, ownerCentre, neighbourCentre, floor);
}

double faceSkewnessAbove(const PolyMesh& mesh, const PointsWithOneAt& points, label f,
                         const Point& cf, const Vector& sf, const Point& ownerCentre,
                         const Point* neighbourCentre, double floor)
{
    return skewnessAbove(mesh, points, f, cf, sf, ownerCentre, neighbourCentre, floor);
}

MeshStats meshStats(const PolyMesh& mesh, const MeshAddressing& addr)
{
    return meshStats(mesh, addr, FittingGeometry(mesh, addr));
}

MeshStats meshStats(const PolyMesh& mesh, const MeshAddressing& addr, const FittingGeometry& geom)
{
    const label nC = mesh.nCells();
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    const std::vector<CellFigures>& shapes = geom.cells;
    MeshStats st;
    double minCos = 1.0;
    double sumCos = 0.0;
    double maxSkew = 0.0;
    // The faces go in chunks (figures in parallel, then summed in face order, so the
    // figures do not depend on the thread count) and no per-face array is held.
    constexpr label chunk = label(1) << 16;
    std::vector<double> cosine(std::min(chunk, nF)), skewness(std::min(chunk, nF));
    for (label f0 = 0; f0 < nF; f0 += chunk)
    {
        const label n = std::min(chunk, nF - f0);
        // Only the maximum is kept: a face's skewness is worked out in full only where it
        // can pass that of the chunks before (the same maximum, the loops over the points
        // of most faces skipped).
        const double skewFloor = maxSkew;
        tbb::parallel_for(label(0), n,
                          [&](label i)
                          {
                              const label f = f0 + i;
                              const Point& cf = geom.faceCentres[f];
                              const Vector& sf = geom.faceAreas[f];
                              const Point& cp = shapes[mesh.owner[f]].centre;
                              if (f < nI)
                              {
                                  const Point& cn = shapes[mesh.neighbour[f]].centre;
                                  const Vector d = cn - cp;
                                  cosine[i] = d.dot(sf) / (d.norm() * sf.norm() + ROOTVSMALL);
                                  skewness[i] = faceSkewnessAbove(mesh, mesh.points, f, cf, sf, cp,
                                                                  &cn, skewFloor);
                              }
                              else
                              {
                                  skewness[i] = faceSkewnessAbove(mesh, mesh.points, f, cf, sf, cp,
                                                                  nullptr, skewFloor);
                              }
                          });
        for (label i = 0; i < n && f0 + i < nI; ++i)
        {
            minCos = std::min(minCos, cosine[i]);
            sumCos += cosine[i];
        }
        // Faces closing a fitting band are not boundary faces of the mesh: left out.
        for (label i = 0; i < n && f0 + i < addr.boundaryEnd; ++i)
            maxSkew = std::max(maxSkew, skewness[i]);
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
            const Point& cf = geom.faceCentres[f];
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
    return badCells(FittingGeometry(mesh, addr), minQuality);
}

std::vector<label> badCells(const FittingGeometry& geom, double minQuality)
{
    std::vector<label> out;
    const label nC = static_cast<label>(geom.cells.size());
    for (label c = 0; c < nC; ++c)
    {
        if (geom.cells[c].tetQuality < minQuality) out.push_back(c);
    }
    return out;
}
} // namespace pm
