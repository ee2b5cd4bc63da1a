// SurfaceIO: reading and writing TriSurface in the formats engineers bring: STL ascii
// (one patch per solid) and binary (one patch named after the file), OBJ (g/o groups
// become patches, polygons fan-triangulated), cfMesh FMS (patches with types, feature
// edges, subsets), legacy VTK polydata (ascii), each optionally gzip-compressed
// (name.stl.gz). Malformed input throws FatalError naming the file and the line (or
// the triangle for binary STL). The parse* functions work on bytes in memory so the
// fuzzers can drive them without files.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "surface/TriSurface.hpp"

namespace pm
{
enum class SurfaceFormat
{
    stl,
    obj,
    fms,
    vtk
};

struct SurfaceReadOptions
{
    // Points closer than this fraction of the bounding-box diagonal are merged.
    double mergeTolerance = 1e-9;
    bool mergePoints = true;
};

// Format from the extension, ignoring a trailing .gz (".stl", ".STL", ".stlb", ".obj",
// ".fms", ".vtk"); fatal for anything else.
SurfaceFormat surfaceFormatOf(const std::filesystem::path& file);
// The file name without directories, .gz and the format extension ("geom.stl.gz" -> "geom").
std::string surfaceStem(const std::filesystem::path& file);

// Whole file, inflated when it is gzip-compressed (detected by its magic bytes).
std::string readFileBytes(const std::filesystem::path& file);

TriSurface readSurface(const std::filesystem::path& file, const SurfaceReadOptions& options = {});

// In-memory parsers. sourceName is what messages call the input; they do not merge
// points (readSurface does that after parsing).
TriSurface parseStl(std::string_view bytes, const std::string& sourceName,
                    const std::string& binaryPatchName); // ascii or binary, detected
TriSurface parseStlAscii(std::string_view text, const std::string& sourceName);
TriSurface parseStlBinary(std::string_view bytes, const std::string& sourceName,
                          const std::string& patchName);
TriSurface parseObj(std::string_view text, const std::string& sourceName,
                    const std::string& defaultPatchName = "patch0");
TriSurface parseFms(std::string_view text, const std::string& sourceName);
TriSurface parseVtk(std::string_view text, const std::string& sourceName);

// Structural checks every reader ends with: indices in range, finite coordinates,
// one patch per triangle. Fatal, naming sourceName and the first offending entity.
void validateSurface(const TriSurface& s, const std::string& sourceName);

struct SurfaceWriteOptions
{
    bool binary = false; // STL only: binary (patches are lost) instead of ascii solids
};

// Writes by extension (.stl .obj .fms .vtk, + .gz compresses), atomically: to a
// temporary beside the target, then renamed.
void writeSurface(const std::filesystem::path& file, const TriSurface& s,
                  const SurfaceWriteOptions& options = {});

// The formatted bytes, for tests and for writeSurface.
std::string formatStlAscii(const TriSurface& s);
std::string formatStlBinary(const TriSurface& s);
std::string formatObj(const TriSurface& s);
std::string formatFms(const TriSurface& s);
std::string formatVtk(const TriSurface& s);

// Writes bytes to file atomically (temporary + rename), gzip-compressed if the name
// ends in .gz. Fatal on any I/O error.
void writeFileAtomically(const std::filesystem::path& file, std::string_view bytes);
} // namespace pm
