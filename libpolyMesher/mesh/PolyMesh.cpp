#include "mesh/PolyMesh.hpp"

#include <algorithm>

namespace pm
{
void PolyMesh::updateNCells()
{
    label n = 0;
    for (label c : owner) n = std::max(n, c + 1);
    for (label c : neighbour) n = std::max(n, c + 1);
    nCells_ = n;
}

void PolyMesh::addFace(std::span<const label> vertices, label own, label nei)
{
    faceVertices.insert(faceVertices.end(), vertices.begin(), vertices.end());
    faceOffsets.push_back(static_cast<label>(faceVertices.size()));
    owner.push_back(own);
    if (nei >= 0) neighbour.push_back(nei);
}

void PolyMesh::clear()
{
    *this = PolyMesh();
}

label PolyMesh::whichPatch(label f) const
{
    for (label p = 0; p < static_cast<label>(patches.size()); ++p)
    {
        if (f >= patches[p].start && f < patches[p].start + patches[p].size) return p;
    }
    return -1;
}

void PolyMesh::cellFaces(std::vector<label>& cellFaceOffsets,
                         std::vector<label>& cellFaceList) const
{
    const label nC = nCells();
    cellFaceOffsets.assign(nC + 1, 0);
    for (label c : owner) ++cellFaceOffsets[c + 1];
    for (label c : neighbour) ++cellFaceOffsets[c + 1];
    for (label c = 0; c < nC; ++c) cellFaceOffsets[c + 1] += cellFaceOffsets[c];
    cellFaceList.resize(cellFaceOffsets[nC]);
    std::vector<label> fill(cellFaceOffsets.begin(), cellFaceOffsets.end() - 1);
    // Faces visited in increasing order, so each cell's list comes out sorted.
    const label nF = nFaces();
    const label nI = nInternalFaces();
    for (label f = 0; f < nF; ++f)
    {
        cellFaceList[fill[owner[f]]++] = f;
        if (f < nI) cellFaceList[fill[neighbour[f]]++] = f;
    }
}

void PolyMesh::cellFaces(std::vector<label>& cellFaceOffsets, std::vector<label>& cellFaceList,
                         const std::vector<char>& selected) const
{
    const label nC = nCells();
    const label nF = nFaces();
    const label nI = nInternalFaces();
    cellFaceOffsets.assign(nC + 1, 0);
    for (label f = 0; f < nF; ++f)
    {
        if (selected[owner[f]]) ++cellFaceOffsets[owner[f] + 1];
        if (f < nI && selected[neighbour[f]]) ++cellFaceOffsets[neighbour[f] + 1];
    }
    for (label c = 0; c < nC; ++c) cellFaceOffsets[c + 1] += cellFaceOffsets[c];
    cellFaceList.resize(cellFaceOffsets[nC]);
    std::vector<label> fill(cellFaceOffsets.begin(), cellFaceOffsets.end() - 1);
    for (label f = 0; f < nF; ++f)
    {
        if (selected[owner[f]]) cellFaceList[fill[owner[f]]++] = f;
        if (f < nI && selected[neighbour[f]]) cellFaceList[fill[neighbour[f]]++] = f;
    }
}
} // namespace pm
