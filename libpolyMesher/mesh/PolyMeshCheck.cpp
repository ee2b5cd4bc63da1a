#include "mesh/PolyMeshCheck.hpp"

#include "core/Error.hpp"
#include "mesh/PolyMeshIO.hpp"

namespace pm::polyMeshIO
{
namespace
{
std::string rangeText(label n)
{
    return "0.." + std::to_string(n - 1);
}

std::optional<MeshIssue> checkZones(const std::vector<Zone>& zones, const char* file, label nItems,
                                    const char* items)
{
    for (const Zone& z : zones)
    {
        for (std::size_t i = 0; i < z.items.size(); ++i)
        {
            const label v = z.items[i];
            if (v < 0 || v >= nItems)
            {
                return MeshIssue{file, "zone '" + z.name + "': entry " + std::to_string(i) + " = " +
                                           std::to_string(v) + " is out of range " +
                                           rangeText(nItems) + " (" + items + ")"};
            }
        }
        if (!z.flipMap.empty() && z.flipMap.size() != z.items.size())
        {
            return MeshIssue{
                file, "zone '" + z.name + "': flipMap has " + std::to_string(z.flipMap.size()) +
                          " entries but the zone has " + std::to_string(z.items.size()) + " faces"};
        }
    }
    return std::nullopt;
}
} // namespace

std::optional<MeshIssue> findInconsistency(const PolyMesh& mesh, bool strict)
{
    const label nF = mesh.nFaces();
    const label nI = mesh.nInternalFaces();
    const label nP = mesh.nPoints();
    const label nC = mesh.nCells();
    const auto& off = mesh.faceOffsets;

    if (off.empty() || off.front() != 0)
        return MeshIssue{"faces", "the face offsets must start with 0"};
    if (static_cast<label>(off.size()) != nF + 1)
    {
        return MeshIssue{"owner", "owner has " + std::to_string(nF) + " entries but faces has " +
                                      std::to_string(off.size() - 1) + " faces"};
    }
    if (off.back() != static_cast<label>(mesh.faceVertices.size()))
    {
        return MeshIssue{"faces", "the last face offset is " + std::to_string(off.back()) +
                                      " but there are " + std::to_string(mesh.faceVertices.size()) +
                                      " face vertices"};
    }
    for (label f = 0; f < nF; ++f)
    {
        const label n = off[f + 1] - off[f];
        if (n < 3)
        {
            return MeshIssue{"faces", "face " + std::to_string(f) + " has " + std::to_string(n) +
                                          " vertices (at least 3 are needed)"};
        }
    }
    for (label f = 0; f < nF; ++f)
    {
        for (label k = off[f]; k < off[f + 1]; ++k)
        {
            const label v = mesh.faceVertices[k];
            if (v < 0 || v >= nP)
            {
                return MeshIssue{"faces", "face " + std::to_string(f) + ", vertex " +
                                              std::to_string(k - off[f]) + " = " +
                                              std::to_string(v) + " is out of range " +
                                              rangeText(nP) + " (points)"};
            }
        }
    }
    if (nI > nF)
    {
        return MeshIssue{"neighbour", "neighbour has " + std::to_string(nI) +
                                          " entries but there are only " + std::to_string(nF) +
                                          " faces"};
    }
    const std::string cellHint =
        nC == 0 && nF > 0 ? " (nCells is 0: was updateNCells() called?)" : "";
    for (label f = 0; f < nF; ++f)
    {
        const label c = mesh.owner[f];
        if (c < 0 || c >= nC)
        {
            return MeshIssue{"owner", "entry " + std::to_string(f) + " = " + std::to_string(c) +
                                          " is out of range " + rangeText(nC) + cellHint};
        }
    }
    for (label f = 0; f < nI; ++f)
    {
        const label c = mesh.neighbour[f];
        if (c < 0 || c >= nC)
        {
            return MeshIssue{"neighbour", "entry " + std::to_string(f) + " = " + std::to_string(c) +
                                              " is out of range " + rangeText(nC) + cellHint};
        }
    }
    if (strict)
    {
        for (label f = 0; f < nI; ++f)
        {
            if (mesh.owner[f] >= mesh.neighbour[f])
            {
                return MeshIssue{"neighbour", "internal face " + std::to_string(f) + ": owner " +
                                                  std::to_string(mesh.owner[f]) +
                                                  " is not lower than neighbour " +
                                                  std::to_string(mesh.neighbour[f])};
            }
        }
    }
    label next = nI;
    for (const Patch& p : mesh.patches)
    {
        const std::string name = "patch '" + p.name + "'";
        if (p.size < 0 || p.start < 0 || static_cast<std::int64_t>(p.start) + p.size > nF)
        {
            return MeshIssue{"boundary", name + ": faces " + std::to_string(p.start) + ".." +
                                             std::to_string(std::int64_t(p.start) + p.size - 1) +
                                             " are outside the face range " + rangeText(nF)};
        }
        if (strict && p.start != next)
        {
            return MeshIssue{"boundary", name + " starts at face " + std::to_string(p.start) +
                                             " but the previous patch (or the internal faces) "
                                             "end at face " +
                                             std::to_string(next)};
        }
        next = p.start + p.size;
    }
    if (strict && next != nF)
    {
        return MeshIssue{"boundary", "the patches end at face " + std::to_string(next) +
                                         " but there are " + std::to_string(nF) +
                                         " faces: boundary faces " + std::to_string(next) + ".." +
                                         std::to_string(nF - 1) + " belong to no patch"};
    }
    if (auto i = checkZones(mesh.cellZones, "cellZones", nC, "cells")) return i;
    if (auto i = checkZones(mesh.faceZones, "faceZones", nF, "faces")) return i;
    if (auto i = checkZones(mesh.pointZones, "pointZones", nP, "points")) return i;
    return std::nullopt;
}
} // namespace pm::polyMeshIO

namespace pm
{
void checkPolyMeshConsistency(const PolyMesh& mesh, const std::string& what)
{
    if (auto issue = polyMeshIO::findInconsistency(mesh, true))
    {
        throw FatalError("inconsistent mesh (" + issue->file + "): " + issue->message, what);
    }
}
} // namespace pm
