// Reading and writing constant/polyMesh as OpenFOAM v1912 does: ascii or binary
// (faces as faceCompactList), optionally gzip-compressed (.gz), with the FoamFile
// header. Reading checks consistency (sizes, index ranges, truncation) and fails with
// a FatalError naming the file and the first bad entry. Writing is atomic: a
// temporary directory beside the target is filled, then renamed over it.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm
{
struct PolyMeshWriteOptions
{
    bool binary = true;
    bool compress = false;
    int precision = 12;       // ascii significant digits; 0 = shortest exact round trip
    int compressionLevel = 1; // zlib level 1..9 when compress is set (1: fastest)
};

// dir is the polyMesh directory itself (e.g. case/constant/polyMesh).
PolyMesh readPolyMesh(const std::filesystem::path& polyMeshDir);
void writePolyMesh(const PolyMesh& mesh, const std::filesystem::path& polyMeshDir,
                   const PolyMeshWriteOptions& options = {});

// Throws a FatalError naming the first inconsistency (face vertex out of range, owner
// or neighbour out of range, patches not contiguous or not covering the boundary...).
void checkPolyMeshConsistency(const PolyMesh& mesh, const std::string& what);

// ---------------------------------------------------------------------------------
// In-memory parsing of single polyMesh files (used by readPolyMesh, the fuzzer and
// tests). `content` is the whole (already decompressed) file, header included;
// `fileName` is what error messages call it. Each throws FatalError on bad input.
namespace polyMeshIO
{
// The FoamFile header entries that matter for reading.
struct FoamHeader
{
    bool present = false; // a FoamFile { } block was found
    bool binary = false;
    std::string className; // vectorField, faceList, faceCompactList, labelList...
    std::string object;
    std::string location;
    std::string note;
    int labelBits = 32;
    int scalarBits = 64;
};

FoamHeader parseHeader(std::string_view content, const std::string& fileName);

std::vector<Point> parsePoints(std::string_view content, const std::string& fileName);
// Faces as faceList (ascii `n(v0 v1 ...)`) or faceCompactList (offsets, then vertices).
void parseFaces(std::string_view content, const std::string& fileName,
                std::vector<label>& faceOffsets, std::vector<label>& faceVertices);
std::vector<label> parseLabelList(std::string_view content, const std::string& fileName);
std::vector<Patch> parseBoundary(std::string_view content, const std::string& fileName);
// kind is "cell", "face" or "point" (cellZones, faceZones, pointZones).
std::vector<Zone> parseZones(std::string_view content, const std::string& fileName,
                             std::string_view kind);

// The bytes of a file, gunzipped if it is gzip-compressed (by content, not by name).
std::string readFileContent(const std::filesystem::path& file);
// Gunzip a buffer if it starts with the gzip magic, else return it unchanged.
std::string maybeGunzip(std::string_view bytes, const std::string& fileName);
} // namespace polyMeshIO
} // namespace pm
