// FittingBand: the cells the boundary fitting can change, cut out as a mesh of their own,
// so that the fitting's addressing, geometry and work arrays cover the band along the
// boundary and not the whole mesh (on a sphere in a large box three quarters of the
// points never move, and the fitting's arrays were over half of the peak memory).
//
// A point is movable when it is at most `depth` face edges from the boundary. The band
// holds every cell with a movable point (its figures can change) and one ring of cells
// around them (their centres give the non-orthogonality of the changing cells' faces).
// The ring's outer faces close the band: they are boundary faces of the band after the
// real boundary faces ([boundaryEnd, nFaces)), and no point of them moves.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm
{
struct FittingBand
{
    PolyMesh mesh;
    // Band faces [nInternalFaces, boundaryEnd) are the full mesh's boundary faces, in its
    // order and patches; the faces after them close the band (patch bandPatchName).
    label boundaryEnd = 0;
    std::vector<label> fullPoint; // full-mesh point of each band point, ascending
    std::vector<label> fullCell;  // full-mesh cell of each band cell, ascending
    std::vector<char> frozen;     // band points farther than depth edges from the boundary
    label nMovablePoints = 0;
    label nFullCells = 0;
    int depth = 0;

    // Kept by releaseFaces for restoreFaces: for each internal face of the full mesh where
    // it comes back from (FaceOrigin), the outside cell of each closing face, in face order,
    // and the full mesh's face counts.
    enum FaceOrigin : unsigned char
    {
        bandFace,
        closingFaceOwned,       // the band cell is the full mesh's owner
        closingFaceNeighboured, // the band cell is its neighbour; the band turned the face
        outsideFace
    };
    std::vector<FaceOrigin> releasedOrigin;
    std::vector<label> releasedOuterCell;
    label releasedNFaces = 0, releasedNInternalFaces = 0;

    static constexpr const char* bandPatchName = "fittingBandEdge";
    // While the band is fitted the full mesh need not hold the band's points either (its
    // points were a fifth of the fitting's peak on the saw): releasePoints keeps only the
    // points outside the band, in point order; restorePoints puts the band's points, as
    // the band has them now, back between them.
    void releasePoints(PolyMesh& full) const;
    void restorePoints(PolyMesh& full) const;
    // While the band is fitted the full mesh need not hold the band's faces too (they were
    // a sixth of the peak on a sphere in a large box): releaseFaces keeps only the faces
    // between cells outside the band, with their owners and neighbours (those of the others
    // were 3 % of the saw's peak); restoreFaces puts the others back from the band, in their
    // places and orientation, and the band's boundary with its patches (the feature capture
    // may have split faces there).
    void releaseFaces(PolyMesh& full);
    void restoreFaces(PolyMesh& full) const;
    // "point N" and "cell N" in a message about the band renumbered to the full mesh.
    std::string fullNumbers(const std::string& message) const;
    // While the band is fitted its point map is held as a bit per full-mesh point (fullPoint
    // ascends: band point i is the full point of the i-th bit set), not 4 bytes per band point
    // (19 MB of the saw's fitting peak); unpackPointMap gives fullPoint back. The messages
    // (fullNumbers) read either.
    void packPointMap();
    void unpackPointMap();

private:
    std::vector<std::uint64_t> packedPoints_;
    label nPackedPoints_ = 0;
    label fullPointOf(label bandPoint) const;
};

// Edge distance of every point from the boundary, capped at cap (0 on the boundary).
// Deterministic: the fixed point of a relaxation, whatever the thread count.
std::vector<unsigned char> boundaryEdgeDistance(const PolyMesh& mesh, unsigned char cap);

// Largest non-orthogonality (degrees, OpenFOAM's cell centres) of the internal faces of
// the cells that have a point farther than depth edges from the boundary (dist as from
// boundaryEdgeDistance). 0 for a regular BCC lattice.
double nonOrthogonalityBeyond(const PolyMesh& mesh, const std::vector<unsigned char>& dist,
                              int depth);

// The band of points within depth edges of the boundary (1 <= depth <= 250); nullopt when
// the band would hold every cell, or when the cells beyond it have faces less orthogonal
// than maxNonOrthBeyond degrees: the orthogonaliser would move points there (a stretched
// lattice in a long box, a deep refinement), so the whole mesh is fitted. beyond, if given,
// gets that figure (0 when it was not needed).
std::optional<FittingBand> fittingBand(const PolyMesh& mesh, int depth,
                                       double maxNonOrthBeyond = 180.0, double* beyond = nullptr);
} // namespace pm
