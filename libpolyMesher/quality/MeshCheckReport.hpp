// MeshCheckReport: prints CheckMeshResults as OpenFOAM v1912's checkMesh does (same
// sections, messages, order and number format, so parse_checkmesh.py reads it), and
// as JSON in the schema of parse_checkmesh.py / reference.json. Also writes the sets
// (constant/polyMesh/sets, OpenFOAM cellSet/faceSet/pointSet files).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include "quality/MeshQuality.hpp"

namespace pm
{
struct ReportOptions
{
    int precision = 6;      // significant digits (controlDict writePrecision)
    bool writeSets = false; // print the "<<Writing ..." lines as having written them
};

// The part of the log from "Mesh stats" to "Failed N mesh checks." / "Mesh OK.".
void writeCheckMeshLog(std::ostream& os, const CheckMeshResults& r, const ReportOptions& opt);

// Every figure, in the reference.json schema (the plain-run keys at the top level).
std::string checkMeshJson(const CheckMeshResults& r);

// Writes every non-empty set to <polyMeshDir>/sets/<name> (atomically, one file each).
void writeCheckMeshSets(const CheckMeshResults& r, const std::filesystem::path& polyMeshDir);
} // namespace pm
