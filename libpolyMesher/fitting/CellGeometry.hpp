// CellGeometry: the face and cell figures the fitting needs while it moves points,
// with OpenFOAM v1912's definitions (face centre and area by a fan around the vertex
// average weighted by |n_i|; cell centre from the face pyramids), and the quality of
// the decomposition of a cell into tetrahedra (face centre, edge, cell centre).
// Kept small and private to the fitting; the full checkMesh figures are in quality/.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fitting/MeshAddressing.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
void faceCentreAndArea(const std::vector<Point>& points, std::span<const label> face, Point& centre,
                       Vector& area);

// The positions of points with one of them, moved, at a trial place: for figures of a trial
// move without writing it into mesh.points, which other trials read at the same time (the
// worst faces' parallel trials). The overloads taking it give the numbers of those taking
// the points with the move written in.
struct PointsWithOneAt
{
    const std::vector<Point>& points;
    label moved;
    const Point& at;
    const Point& operator()(label v) const { return v == moved ? at : points[v]; }
};
void faceCentreAndArea(const PointsWithOneAt& points, std::span<const label> face, Point& centre,
                       Vector& area);

struct CellFigures
{
    Point centre = Point::Zero();
    double volume = 0.0;
    // Smallest signed decomposition-tet volume divided by the mean |tet volume|
    // (1 for a regular cell, <= 0 when a tet is inverted or flat).
    double tetQuality = 0.0;
    double minTetVolume = 0.0;
};

// Centre, volume and tet quality of cell c with the given point positions.
CellFigures cellShape(const PolyMesh& mesh, const MeshAddressing& addr,
                      const std::vector<Point>& points, label c);

// The points that moved since the journal was opened and their positions then, in the
// order of their first move: a sparse reference for the quality guard, instead of a copy
// of every point. Every writer of mesh.points in the fitting records here (through
// FittingGeometry::recordStart) before it moves a point.
struct PointJournal
{
    std::vector<char> recorded; // by point
    std::vector<label> points;
    std::vector<Point> start;

    // No point is recorded twice, so nPoints entries are the most a journal can hold:
    // reserved at once, growing never copies the entries (the copies of the projection's
    // journals, old and new buffer at once, were peaks of the fitting on the saw), and
    // the pages of entries not written are never touched.
    explicit PointJournal(label nPoints) : recorded(nPoints, 0)
    {
        points.reserve(nPoints);
        start.reserve(nPoints);
    }
    void record(label p, const Point& x)
    {
        if (recorded[p]) return;
        recorded[p] = 1;
        points.push_back(p);
        start.push_back(x);
    }
    // Empty again, for the next set of moves, in the time of what was recorded (not of
    // every point).
    void clear()
    {
        for (label p : points) recorded[p] = 0;
        points.clear();
        start.clear();
    }
    // Every recorded point back at its start position.
    void restore(std::vector<Point>& positions) const
    {
        for (std::size_t i = 0; i < points.size(); ++i) positions[points[i]] = start[i];
    }
};

// Face centres and areas and the shape of every cell for one set of point positions. The
// fitting keeps one up to date while it moves points: only the faces with a moved point and
// the cells around them are recomputed, with the same arithmetic as cellShape, so the
// figures are bit for bit those a full recomputation would give. Each face is computed
// once, not once per cell: face centres were the top of the fitting's profile when every
// cell made its own.
struct FittingGeometry
{
    std::vector<Point> faceCentres;
    std::vector<Vector> faceAreas;
    std::vector<CellFigures> cells;
    // Open journals (innermost last); see JournalScope.
    std::vector<PointJournal*> journals;
    // Counts the builds and the updates that moved a point: figures derived from the
    // geometry (meshStats) stay valid while it is unchanged.
    std::uint64_t version = 0;

    // Before point p leaves position x (mesh.points[p]); serial callers only.
    void recordStart(label p, const Point& x)
    {
        for (PointJournal* j : journals) j->record(p, x);
    }

    FittingGeometry() = default;
    FittingGeometry(const PolyMesh& mesh, const MeshAddressing& addr) { build(mesh, addr); }
    FittingGeometry(const PolyMesh& mesh, const MeshAddressing& addr,
                    const std::vector<Point>& points)
    {
        build(mesh, addr, points);
    }
    // Everything from mesh.points, in parallel.
    void build(const PolyMesh& mesh, const MeshAddressing& addr);
    void build(const PolyMesh& mesh, const MeshAddressing& addr, const std::vector<Point>& points);
    // After the points in movedPoints changed in mesh.points: their faces and cells.
    void update(const PolyMesh& mesh, const MeshAddressing& addr,
                std::span<const label> movedPoints);
    bool valid(const PolyMesh& mesh) const
    {
        return static_cast<label>(cells.size()) == mesh.nCells() &&
               static_cast<label>(faceAreas.size()) == mesh.nFaces() &&
               static_cast<label>(faceCentres.size()) == mesh.nFaces();
    }
    const Point& faceCentre(label f) const { return faceCentres[f]; }

private:
    std::vector<char> pointMark_, faceMark_, cellMark_;
    std::vector<label> dirtyCells_;
};

// Opens a journal on geom for the life of the scope.
class JournalScope
{
public:
    JournalScope(FittingGeometry& geom, PointJournal& journal) : geom_(geom)
    {
        geom_.journals.push_back(&journal);
    }
    ~JournalScope() { geom_.journals.pop_back(); }
    JournalScope(const JournalScope&) = delete;
    JournalScope& operator=(const JournalScope&) = delete;

private:
    FittingGeometry& geom_;
};

// Shape of cell c with the given point positions, the i-th face of addr.cellFaces[c] taken
// from geom where same[i] is non-zero (the caller knows it has the same figures there: no
// point of it differs), the others computed; the numbers of cellShape.
CellFigures cellShapeReusing(const PolyMesh& mesh, const MeshAddressing& addr,
                             const std::vector<Point>& points, label c, const FittingGeometry& geom,
                             const char* same);

// Shape of cell c from the figures of its faces given by slot: the i-th face of
// addr.cellFaces[c] has centre centres[slots[i]] and area areas[slots[i]]; the numbers of
// cellShape. withTets false: centre and volume only (tetQuality, minTetVolume left 0), for
// trial moves that need no more.
CellFigures cellShapeFromSlots(const PolyMesh& mesh, const MeshAddressing& addr,
                               const std::vector<Point>& points, label c, const label* slots,
                               const Point* centres, const Vector* areas, bool withTets);
CellFigures cellShapeFromSlots(const PolyMesh& mesh, const MeshAddressing& addr,
                               const PointsWithOneAt& points, label c, const label* slots,
                               const Point* centres, const Vector* areas, bool withTets);

// Shape of cell c from face centres and areas already computed for points.
CellFigures cellShapeFromFaces(const PolyMesh& mesh, const MeshAddressing& addr,
                               const std::vector<Point>& points,
                               const std::vector<Point>& faceCentres,
                               const std::vector<Vector>& faceAreas, label c);

// Centres only (OpenFOAM definition), for all cells, in parallel.
void cellCentres(const PolyMesh& mesh, const MeshAddressing& addr, const std::vector<Point>& points,
                 std::vector<Point>& centres);

// Skewness of face f (OpenFOAM v1912 definition) from its centre and area and the
// centres of its cells (neighbourCentre null for a boundary face).
double faceSkewness(const PolyMesh& mesh, const std::vector<Point>& points, label f,
                    const Point& cf, const Vector& sf, const Point& ownerCentre,
                    const Point* neighbourCentre);

// max(faceSkewness(...), floor), with the same arithmetic; the loop over the face's points
// is skipped when the skewness cannot pass floor (its denominator is at least the part from
// the cell centres): the callers compare skewness against a bound only.
double faceSkewnessAbove(const PolyMesh& mesh, const std::vector<Point>& points, label f,
                         const Point& cf, const Vector& sf, const Point& ownerCentre,
                         const Point* neighbourCentre, double floor);
double faceSkewnessAbove(const PolyMesh& mesh, const PointsWithOneAt& points, label f,
                         const Point& cf, const Vector& sf, const Point& ownerCentre,
                         const Point* neighbourCentre, double floor);

// The figures every fitting step logs.
struct MeshStats
{
    double maxNonOrtho = 0.0; // degrees
    double avgNonOrtho = 0.0; // degrees, acos(mean cos) as checkMesh
    double maxSkewness = 0.0;
    label nInvertedTets = 0; // decomposition tets with volume <= 0
    label nBadCells = 0;     // cells with at least one such tet
    double minTetQuality = 1.0;
};
MeshStats meshStats(const PolyMesh& mesh, const MeshAddressing& addr);
// The same from a geometry that is up to date with mesh.points.
MeshStats meshStats(const PolyMesh& mesh, const MeshAddressing& addr, const FittingGeometry& geom);

// Cells whose tet quality is below minQuality, ascending.
std::vector<label> badCells(const PolyMesh& mesh, const MeshAddressing& addr, double minQuality);
std::vector<label> badCells(const FittingGeometry& geom, double minQuality);
} // namespace pm
