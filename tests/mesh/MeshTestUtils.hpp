// Helpers shared by the mesh tests: a scratch directory per test, file writing,
// and a field-by-field mesh comparison that names the first difference.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "TestScratch.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm::test
{
inline std::filesystem::path scratchDir(const std::string& name)
{
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::filesystem::path dir =
        scratchPath(std::string(info->test_suite_name()) + "." + info->name() + "." + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

inline void writeText(const std::filesystem::path& file, const std::string& text)
{
    std::filesystem::create_directories(file.parent_path());
    std::ofstream os(file, std::ios::binary);
    os << text;
}

inline std::string readText(const std::filesystem::path& file)
{
    std::ifstream is(file, std::ios::binary);
    std::stringstream ss;
    ss << is.rdbuf();
    return ss.str();
}

// Empty when equal, else the first difference. tol = 0 compares points exactly.
inline std::string meshDifference(const PolyMesh& a, const PolyMesh& b, double tol = 0)
{
    if (a.points.size() != b.points.size()) return "number of points";
    for (std::size_t i = 0; i < a.points.size(); ++i)
    {
        const double d = (a.points[i] - b.points[i]).cwiseAbs().maxCoeff();
        const double scale = std::max(1.0, a.points[i].cwiseAbs().maxCoeff());
        if (d > tol * scale) return "point " + std::to_string(i);
    }
    if (a.faceOffsets != b.faceOffsets) return "faceOffsets";
    if (a.faceVertices != b.faceVertices) return "faceVertices";
    if (a.owner != b.owner) return "owner";
    if (a.neighbour != b.neighbour) return "neighbour";
    if (a.nCells() != b.nCells()) return "nCells";
    if (a.patches.size() != b.patches.size()) return "number of patches";
    for (std::size_t p = 0; p < a.patches.size(); ++p)
    {
        const Patch& x = a.patches[p];
        const Patch& y = b.patches[p];
        if (x.name != y.name || x.type != y.type || x.start != y.start || x.size != y.size ||
            x.inGroups != y.inGroups || x.extraEntries != y.extraEntries)
            return "patch " + x.name;
    }
    auto zonesDiffer = [](const std::vector<Zone>& x, const std::vector<Zone>& y)
    {
        if (x.size() != y.size()) return true;
        for (std::size_t i = 0; i < x.size(); ++i)
        {
            if (x[i].name != y[i].name || x[i].items != y[i].items) return true;
            // An empty flipMap means all false.
            for (std::size_t k = 0; k < x[i].items.size(); ++k)
            {
                const bool fx = k < x[i].flipMap.size() && x[i].flipMap[k];
                const bool fy = k < y[i].flipMap.size() && y[i].flipMap[k];
                if (fx != fy) return true;
            }
        }
        return false;
    };
    if (zonesDiffer(a.cellZones, b.cellZones)) return "cellZones";
    if (zonesDiffer(a.faceZones, b.faceZones)) return "faceZones";
    if (zonesDiffer(a.pointZones, b.pointZones)) return "pointZones";
    return {};
}
} // namespace pm::test
