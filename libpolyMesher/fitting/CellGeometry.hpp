// CellGeometry: the face and cell figures the fitting needs while it moves points,
// with OpenFOAM v1912's definitions (face centre and area by a fan around the vertex
// average weighted by |n_i|; cell centre from the face pyramids), and the quality of
// the decomposition of a cell into tetrahedra (face centre, edge, cell centre).
// Kept small and private to the fitting; the full checkMesh figures are in quality/.
#pragma once

#include <span>
#include <vector>

#include "fitting/MeshAddressing.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
void faceCentreAndArea(const std::vector<Point>& points, std::span<const label> face, Point& centre,
                       Vector& area);

struct CellShape
{
    Point centre = Point::Zero();
    double volume = 0.0;
    // Smallest signed decomposition-tet volume divided by the mean |tet volume|
    // (1 for a regular cell, <= 0 when a tet is inverted or flat).
    double tetQuality = 0.0;
    double minTetVolume = 0.0;
};

// Centre, volume and tet quality of cell c with the given point positions.
CellShape cellShape(const PolyMesh& mesh, const MeshAddressing& addr,
                    const std::vector<Point>& points, label c);

// Centres only (OpenFOAM definition), for all cells, in parallel.
void cellCentres(const PolyMesh& mesh, const MeshAddressing& addr, const std::vector<Point>& points,
                 std::vector<Point>& centres);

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

// Cells whose tet quality is below minQuality, ascending.
std::vector<label> badCells(const PolyMesh& mesh, const MeshAddressing& addr, double minQuality);
} // namespace pm
