// The VTK writer: arrays decoded back from the written XML (ascii and base64 binary)
// must describe the same closed, outward-oriented polyhedra as the mesh; with VTK's
// own Python reader when it is installed.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "MeshTestUtils.hpp"
#include "core/Error.hpp"
#include "mesh/MeshBuilders.hpp"
#include "mesh/VtkWriter.hpp"

namespace fs = std::filesystem;
using namespace pm;
using pm::test::readText;
using pm::test::scratchDir;
using pm::test::writeText;

namespace
{
std::string decodeBase64(const std::string& text)
{
    std::string out;
    std::uint32_t acc = 0;
    int bits = 0;
    for (char c : text)
    {
        int v;
        if (c >= 'A' && c <= 'Z')
            v = c - 'A';
        else if (c >= 'a' && c <= 'z')
            v = c - 'a' + 26;
        else if (c >= '0' && c <= '9')
            v = c - '0' + 52;
        else if (c == '+')
            v = 62;
        else if (c == '/')
            v = 63;
        else
            continue; // '=' and whitespace
        acc = (acc << 6) | v;
        bits += 6;
        if (bits >= 8)
        {
            bits -= 8;
            out += static_cast<char>((acc >> bits) & 0xff);
        }
    }
    return out;
}

// Every DataArray of a written file, by Name, as doubles.
std::map<std::string, std::vector<double>> readArrays(const std::string& xml)
{
    std::map<std::string, std::vector<double>> arrays;
    std::size_t pos = 0;
    while ((pos = xml.find("<DataArray", pos)) != std::string::npos)
    {
        const std::size_t tagEnd = xml.find('>', pos);
        const std::string tag = xml.substr(pos, tagEnd - pos);
        auto attr = [&](const std::string& key)
        {
            const std::size_t k = tag.find(key + "=\"");
            if (k == std::string::npos) return std::string();
            const std::size_t b = k + key.size() + 2;
            return tag.substr(b, tag.find('"', b) - b);
        };
        const std::size_t close = xml.find("</DataArray>", tagEnd);
        const std::string body = xml.substr(tagEnd + 1, close - tagEnd - 1);
        std::vector<double> values;
        const std::string type = attr("type");
        if (attr("format") == "binary")
        {
            const std::string raw = decodeBase64(body);
            std::uint64_t bytes = 0;
            std::memcpy(&bytes, raw.data(), 8);
            EXPECT_EQ(bytes + 8, raw.size()) << attr("Name");
            const char* d = raw.data() + 8;
            const std::size_t size = type == "Float64" || type == "Int64" ? 8
                                     : type == "Int32"                    ? 4
                                                                          : 1;
            for (std::size_t i = 0; i < bytes / size; ++i)
            {
                if (type == "Float64")
                {
                    double v;
                    std::memcpy(&v, d + 8 * i, 8);
                    values.push_back(v);
                }
                else if (type == "Int64")
                {
                    std::int64_t v;
                    std::memcpy(&v, d + 8 * i, 8);
                    values.push_back(double(v));
                }
                else if (type == "Int32")
                {
                    std::int32_t v;
                    std::memcpy(&v, d + 4 * i, 4);
                    values.push_back(v);
                }
                else
                    values.push_back(static_cast<unsigned char>(d[i]));
            }
        }
        else
        {
            std::istringstream is(body);
            double v;
            while (is >> v) values.push_back(v);
        }
        arrays[attr("Name")] = values;
        pos = close;
    }
    return arrays;
}

// Volume and closedness of each written polyhedron, from the faces stream.
void checkPolyhedra(const std::map<std::string, std::vector<double>>& a, std::size_t nCells,
                    double expectedVolume)
{
    const auto& pts = a.at("Points");
    const auto& faces = a.at("faces");
    const auto& faceOffsets = a.at("faceoffsets");
    ASSERT_EQ(faceOffsets.size(), nCells);
    std::size_t k = 0;
    for (std::size_t c = 0; c < nCells; ++c)
    {
        const int nF = static_cast<int>(faces[k++]);
        Vector areaSum = Vector::Zero();
        double volume = 0;
        for (int f = 0; f < nF; ++f)
        {
            const int n = static_cast<int>(faces[k++]);
            std::vector<Point> v;
            for (int i = 0; i < n; ++i)
            {
                const std::size_t p = static_cast<std::size_t>(faces[k++]);
                v.emplace_back(pts[3 * p], pts[3 * p + 1], pts[3 * p + 2]);
            }
            for (int i = 1; i + 1 < n; ++i)
            {
                const Vector tri = 0.5 * (v[i] - v[0]).cross(v[i + 1] - v[0]);
                areaSum += tri;
                volume += tri.dot(v[0]) / 3.0;
            }
        }
        EXPECT_EQ(static_cast<std::size_t>(faceOffsets[c]), k);
        EXPECT_LT(areaSum.norm(), 1e-12) << "cell " << c << " is not closed";
        EXPECT_NEAR(volume, expectedVolume, 1e-12) << "cell " << c << " (outward normals?)";
    }
    EXPECT_EQ(k, faces.size());
}
} // namespace

class VtkCells : public ::testing::TestWithParam<bool>
{
};

TEST_P(VtkCells, AllCellsArePolyhedraWithFields)
{
    const PolyMesh m = makeBoxMesh(2, 2, 1, BoundBox(Point(0, 0, 0), Point(2, 2, 0.5)));
    VtkField nonOrth{"nonOrthogonality", {0.0, 1.5, 3.0, 4.5}, 1};
    VtkField vec{"centre", {}, 3};
    for (label c = 0; c < 4; ++c)
        vec.values.insert(vec.values.end(), {0.5 + c % 2, 0.5 + c / 2, 0.25});
    const fs::path file = scratchDir("vtu") / "mesh.vtu";
    VtkWriteOptions opt;
    opt.binary = GetParam();
    writeVtkCells(m, file, {nonOrth, vec}, {}, opt);
    const std::string xml = readText(file);
    EXPECT_NE(xml.find("NumberOfPoints=\"18\" NumberOfCells=\"4\""), std::string::npos);
    const auto a = readArrays(xml);
    EXPECT_EQ(a.at("types"), std::vector<double>(4, 42.0));
    EXPECT_EQ(a.at("cellID"), (std::vector<double>{0, 1, 2, 3}));
    EXPECT_EQ(a.at("nonOrthogonality"), nonOrth.values);
    EXPECT_EQ(a.at("centre"), vec.values);
    EXPECT_EQ(a.at("offsets"), (std::vector<double>{8, 16, 24, 32}));
    EXPECT_EQ(a.at("Points").size(), 18u * 3);
    checkPolyhedra(a, 4, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Formats, VtkCells, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "binary" : "ascii"; });

TEST(VtkCells, SubsetCompactsPointsAndSelectsFields)
{
    const PolyMesh m = makeBoxMesh(3, 1, 1, BoundBox(Point(0, 0, 0), Point(3, 1, 1)));
    const fs::path file = scratchDir("sub") / "bad.vtu";
    const std::vector<label> cells{2, 0};
    writeVtkCells(m, file, {{"perMeshCell", {10, 11, 12}, 1}, {"perWritten", {7, 8}, 1}}, cells);
    const auto a = readArrays(readText(file));
    EXPECT_EQ(a.at("cellID"), (std::vector<double>{2, 0}));
    EXPECT_EQ(a.at("perMeshCell"), (std::vector<double>{12, 10}));
    EXPECT_EQ(a.at("perWritten"), (std::vector<double>{7, 8}));
    EXPECT_EQ(a.at("Points").size(), 16u * 3); // two disjoint cubes
    checkPolyhedra(a, 2, 1.0);
    EXPECT_THROW(writeVtkCells(m, file, {{"wrong", {1, 2, 3, 4}, 1}}, cells), FatalError);
    const std::vector<label> bad{5};
    EXPECT_THROW(writeVtkCells(m, file, {}, bad), FatalError);
}

TEST(VtkFaces, BoundarySubsetAsPolygons)
{
    const PolyMesh m = makeBoxMesh(2, 1, 1);
    const fs::path file = scratchDir("vtp") / "faces.vtp";
    // Internal face 0 and the two xMax faces... xMax has one face here (ny = nz = 1).
    const label xMax = m.patches[1].start;
    const std::vector<label> faces{0, xMax};
    writeVtkFaces(m, file, faces, {{"area", {1.0, 2.0}, 1}});
    const std::string xml = readText(file);
    EXPECT_NE(xml.find("NumberOfPolys=\"2\""), std::string::npos);
    const auto a = readArrays(xml);
    EXPECT_EQ(a.at("faceID"), (std::vector<double>{0, double(xMax)}));
    EXPECT_EQ(a.at("patchID"), (std::vector<double>{-1, 1}));
    EXPECT_EQ(a.at("offsets"), (std::vector<double>{4, 8}));
    EXPECT_EQ(a.at("area"), (std::vector<double>{1, 2}));
    EXPECT_EQ(a.at("Points").size(), 8u * 3);
}

// VTK itself (python3-vtk9) reads the file: 42-type cells, 6 faces each, volumes.
TEST(VtkCells, ReadByVtk)
{
    if (std::system("/usr/bin/python3 -c 'import vtk' >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "python3 vtk module not installed (apt-get install python3-vtk9)";
    const PolyMesh m = makeBoxMesh(3, 2, 2, BoundBox(Point(0, 0, 0), Point(3, 2, 4)));
    const fs::path dir = scratchDir("vtk");
    std::vector<double> field(m.nCells());
    for (label c = 0; c < m.nCells(); ++c) field[c] = 0.5 * c;
    std::vector<std::string> files;
    for (bool binary : {false, true})
    {
        const fs::path file = dir / (binary ? "b.vtu" : "a.vtu");
        VtkWriteOptions opt;
        opt.binary = binary;
        writeVtkCells(m, file, {{"nonOrthogonality", field, 1}}, {}, opt);
        files.push_back(file.string());
    }
    const fs::path script = dir / "check.py";
    writeText(script,
              "import sys, vtk\n"
              "for name in sys.argv[1:]:\n"
              "    r = vtk.vtkXMLUnstructuredGridReader()\n"
              "    r.SetFileName(name); r.Update()\n"
              "    g = r.GetOutput()\n"
              "    s = vtk.vtkCellSizeFilter(); s.SetInputData(g); s.Update()\n"
              "    vol = s.GetOutput().GetCellData().GetArray('Volume')\n"
              "    f = g.GetCellData().GetArray('nonOrthogonality')\n"
              "    n = g.GetNumberOfCells()\n"
              "    print(n, g.GetNumberOfPoints(),\n"
              "          sum(1 for i in range(n) if g.GetCellType(i) == 42),\n"
              "          sum(g.GetCell(i).GetNumberOfFaces() for i in range(n)),\n"
              "          '%.9f' % sum(vol.GetValue(i) for i in range(vol.GetNumberOfTuples())),\n"
              "          '%.3f' % f.GetValue(11))\n");
    const fs::path out = dir / "out.txt";
    const std::string cmd = "/usr/bin/python3 " + script.string() + " " + files[0] + " " +
                            files[1] + " > " + out.string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << readText(out);
    // ascii, then binary: 12 polyhedra with 6 faces each filling 3 x 2 x 4.
    EXPECT_EQ(readText(out), "12 36 12 72 24.000000000 5.500\n12 36 12 72 24.000000000 5.500\n");
}
