// QualityReport: the mesh quality as pictures a person can look at in a browser.
// Histograms (non-orthogonality, skewness, cell size, vertices per face, faces per
// cell) and a planar cut through the mesh coloured by a cell field, as hand-written
// SVG, plus an index.html with the headline figures. The figures come from
// checkMeshQuality() (keepFields), so they are checkMesh's own.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/Types.hpp"
#include "mesh/PolyMesh.hpp"
#include "quality/MeshQuality.hpp"

namespace pm
{
// Counts of values in bins; counts[i] is for [edges[i], edges[i+1]). Values beyond
// the range go into the first or last bin; excluded values (non-positive ones in a
// log histogram) are counted in nExcluded and not drawn.
struct Histogram
{
    std::string title; // "Non-orthogonality (internal faces)"; max/avg are appended
    std::string xLabel;
    std::vector<scalar> edges;
    std::vector<label> counts;
    bool logX = false;
    bool integerBins = false; // bin i is the integer edges[i] + 0.5
    bool lastBinOpen = false; // integer bins: the last one also holds larger values
    label nValues = 0;        // values binned (excluded ones not included)
    label nExcluded = 0;
    scalar minValue = 0, maxValue = 0, average = 0;
    std::optional<scalar> marker; // a threshold drawn as a dashed line
    std::string markerLabel;
};

Histogram linearHistogram(std::span<const scalar> values, scalar lo, scalar hi, label nBins);
// Geometric bins between the smallest and largest positive value (one more bin, an odd
// number, when they are equal to round-off).
Histogram logHistogram(std::span<const scalar> values, label nBins);
// One bin per integer from the smallest value; at most maxBins (the last is open).
Histogram integerHistogram(std::span<const label> values, label maxBins = 40);

std::string histogramSvg(const Histogram& h);

// The cut of a mesh by the plane x[axis] = at. Each face with vertices on both sides
// gives a segment (a vertex exactly on the plane counts as above it); the segments of
// one cell, chained by the mesh edges they end on, give the cell's polygon(s).
struct PlaneCut
{
    int axis = 2;
    scalar at = 0;
    int u = 0, v = 1; // the in-plane axes drawn as horizontal and vertical
    std::vector<std::array<scalar, 4>> segments; // u0, v0, u1, v1
    std::vector<label> segmentFace;
    std::vector<label> cutCells; // ascending: cells with at least one segment
    // Closed polygons: polygon p has points[polygonOffsets[p] .. polygonOffsets[p+1])
    std::vector<label> polygonOffsets{0};
    std::vector<std::array<scalar, 2>> polygonPoints;
    std::vector<label> polygonCell;
    label nUnclosedCells = 0; // cells whose segments did not chain into loops
};

PlaneCut cutMesh(const PolyMesh& mesh, int axis, scalar at);

// "x", "y", "z" -> 0, 1, 2; anything else is a FatalError naming the option.
int axisFromName(const std::string& name);

// A per-cell field for colouring the cut: "nonOrthogonality" (max over the cell's
// faces, degrees), "skewness" (max over faces), "size" (cube root of the volume).
std::vector<scalar> cellFieldForCut(const PolyMesh& mesh, const CheckMeshResults& results,
                                    const std::string& field);

// The cut drawn into an 800 x 800 SVG: one filled path per colour bucket, the face
// segments as one stroked path, a colour bar and a title.
std::string cutSvg(const PlaneCut& cut, const std::vector<scalar>& cellValues,
                   const std::string& fieldLabel);

struct QualityReportOptions
{
    int cutAxis = 2;
    std::optional<scalar> cutAt; // default: the bounding-box centre
    std::string field = "nonOrthogonality";
    std::string title = "mesh"; // shown in index.html
};

struct QualityReportSummary
{
    std::filesystem::path dir;
    std::vector<std::filesystem::path> files; // index.html first
    label nCutCells = 0;
    label nCutSegments = 0;
    scalar cutAt = 0;
};

// Throws a FatalError naming `what` when the mesh has no cells or no faces.
void requireReportableMesh(const PolyMesh& mesh, const std::string& what);

// Checks the mesh (checkMeshQuality with keepFields) and writes the report into
// reportDir (a temporary directory beside it is filled, then renamed over it).
QualityReportSummary writeQualityReport(const PolyMesh& mesh,
                                        const std::filesystem::path& reportDir,
                                        const QualityReportOptions& options,
                                        const std::string& what = "mesh");
// The same from results already computed with keepFields.
QualityReportSummary writeQualityReport(const PolyMesh& mesh, const CheckMeshResults& results,
                                        const std::filesystem::path& reportDir,
                                        const QualityReportOptions& options);
} // namespace pm
