// PolyMesh: the one mesh type, in OpenFOAM's own layout. Points; faces as one flat
// vertex array with offsets; owner and neighbour per face; patches as contiguous
// ranges of boundary faces. Internal faces come first in upper-triangular order (by
// owner, then neighbour), internal face normals point from owner to neighbour,
// boundary faces point out of the domain.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"

namespace pm
{
struct Patch
{
    std::string name;
    std::string type = "patch"; // patch, wall, symmetryPlane, symmetry, empty, wedge, cyclic, ...
    label start = 0;
    label size = 0;
    std::vector<std::string> inGroups;
    // Any further entries of the boundary file (neighbourPatch, transform, ...),
    // kept verbatim as "keyword value" text so they round-trip.
    std::vector<std::pair<std::string, std::string>> extraEntries;
};

struct Zone
{
    std::string name;
    std::vector<label> items;  // cells, faces or points
    std::vector<bool> flipMap; // faceZones only
};

class PolyMesh
{
public:
    std::vector<Point> points;
    std::vector<label> faceOffsets{0}; // face f is faceVertices[faceOffsets[f] .. faceOffsets[f+1])
    std::vector<label> faceVertices;
    std::vector<label> owner;     // one per face
    std::vector<label> neighbour; // one per internal face
    std::vector<Patch> patches;
    std::vector<Zone> cellZones;
    std::vector<Zone> faceZones;
    std::vector<Zone> pointZones;

    label nPoints() const { return static_cast<label>(points.size()); }
    label nFaces() const { return static_cast<label>(owner.size()); }
    label nInternalFaces() const { return static_cast<label>(neighbour.size()); }
    label nBoundaryFaces() const { return nFaces() - nInternalFaces(); }
    label nCells() const { return nCells_; }
    void setNCells(label n) { nCells_ = n; }
    // nCells = 1 + max(owner, neighbour); call after filling owner and neighbour.
    void updateNCells();

    std::span<const label> face(label f) const
    {
        return {faceVertices.data() + faceOffsets[f],
                static_cast<std::size_t>(faceOffsets[f + 1] - faceOffsets[f])};
    }
    label faceSize(label f) const { return faceOffsets[f + 1] - faceOffsets[f]; }
    void addFace(std::span<const label> vertices, label own, label nei);
    void clear();

    // The patch index of boundary face f (f >= nInternalFaces), or -1.
    label whichPatch(label f) const;

    // Cell-to-face addressing in CSR form (cellFaces[cellFaceOffsets[c]..[c+1]]),
    // built on demand; faces in increasing order.
    void cellFaces(std::vector<label>& cellFaceOffsets, std::vector<label>& cellFaceList) const;
    // The same for the cells marked in selected only (by cell); other rows are empty. The
    // morph needs the boundary cells' faces alone, a tenth of the full table.
    void cellFaces(std::vector<label>& cellFaceOffsets, std::vector<label>& cellFaceList,
                   const std::vector<char>& selected) const;

private:
    label nCells_ = 0;
};
} // namespace pm
