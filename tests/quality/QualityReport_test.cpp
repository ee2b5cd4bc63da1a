// The picture report on block meshes whose histograms and cuts are known on paper.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include <unistd.h>

#include "TestScratch.hpp"
#include "core/Error.hpp"
#include "mesh/MeshBuilders.hpp"
#include "quality/MeshQuality.hpp"
#include "quality/QualityReport.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
label sum(const std::vector<label>& v)
{
    return std::accumulate(v.begin(), v.end(), label(0));
}

CheckMeshResults checkWithFields(const PolyMesh& mesh)
{
    CheckMeshOptions o;
    o.keepFields = true;
    return checkMeshQuality(mesh, o);
}

// A small XML well-formedness check: every start tag is closed in order, comments
// and the <?xml ?> declaration are skipped, attributes are quoted. Returns "" or why.
std::string xmlProblem(const std::string& text)
{
    std::vector<std::string> open;
    std::size_t i = 0;
    while ((i = text.find('<', i)) != std::string::npos)
    {
        if (text.compare(i, 4, "<!--") == 0)
        {
            i = text.find("-->", i);
            if (i == std::string::npos) return "unterminated comment";
            continue;
        }
        const std::size_t e = text.find('>', i);
        if (e == std::string::npos) return "unterminated tag at " + std::to_string(i);
        const std::string tag = text.substr(i + 1, e - i - 1);
        i = e + 1;
        if (tag.empty()) return "empty tag";
        if (tag[0] == '?' || tag[0] == '!') continue;
        if (std::count(tag.begin(), tag.end(), '"') % 2) return "unbalanced quotes in <" + tag;
        if (tag[0] == '/')
        {
            const std::string name = tag.substr(1);
            if (open.empty() || open.back() != name) return "unexpected </" + name + ">";
            open.pop_back();
            continue;
        }
        if (tag.back() == '/') continue;
        open.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
    }
    if (!open.empty()) return "unclosed <" + open.back() + ">";
    return "";
}

std::string readAll(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

fs::path scratchDir(const std::string& name)
{
    const fs::path d = pm::test::scratchPath("report_" + name);
    fs::remove_all(d);
    return d;
}
} // namespace

TEST(QualityReport, histogramBinsSumToFacesAndCells)
{
    const PolyMesh mesh = makeBoxMesh(4, 3, 2);
    const CheckMeshResults r = checkWithFields(mesh);
    ASSERT_EQ(static_cast<label>(r.faceNonOrthogonality.size()), mesh.nFaces());

    const std::span<const scalar> internal(r.faceNonOrthogonality.data(), mesh.nInternalFaces());
    const Histogram nonOrth = linearHistogram(internal, 0, 90, 18);
    EXPECT_EQ(sum(nonOrth.counts), mesh.nInternalFaces());
    EXPECT_EQ(nonOrth.counts[0], mesh.nInternalFaces()); // a box is orthogonal
    EXPECT_NEAR(nonOrth.maxValue, 0, 1e-6);

    const Histogram skew = linearHistogram(r.faceSkewness, 0, 5, 20);
    EXPECT_EQ(sum(skew.counts), mesh.nFaces());

    std::vector<scalar> size(mesh.nCells());
    for (label c = 0; c < mesh.nCells(); ++c) size[c] = std::cbrt(r.cellVolume[c]);
    const Histogram cellSize = logHistogram(size, 24);
    EXPECT_EQ(sum(cellSize.counts) + cellSize.nExcluded, mesh.nCells());
    EXPECT_EQ(cellSize.nExcluded, 0);
    // Cells of 1/4 x 1/3 x 1/2: all the same size.
    EXPECT_NEAR(cellSize.maxValue, std::cbrt(1.0 / 24), 1e-12);

    std::vector<label> vertsPerFace(mesh.nFaces());
    for (label f = 0; f < mesh.nFaces(); ++f) vertsPerFace[f] = mesh.faceSize(f);
    const Histogram faceSizes = integerHistogram(vertsPerFace);
    ASSERT_EQ(faceSizes.counts.size(), 1u);
    EXPECT_EQ(faceSizes.counts[0], mesh.nFaces());
    EXPECT_DOUBLE_EQ(faceSizes.average, 4);
}

TEST(QualityReport, histogramsPutOutliersInTheEndBins)
{
    const std::vector<scalar> v{-1, 0, 0.5, 1, 2, 100};
    const Histogram h = linearHistogram(v, 0, 2, 4);
    EXPECT_EQ(sum(h.counts), 6);
    EXPECT_EQ(h.counts[0], 2); // -1 and 0
    EXPECT_EQ(h.counts[1], 1); // 0.5
    EXPECT_EQ(h.counts[2], 1); // 1
    EXPECT_EQ(h.counts[3], 2); // 2 and 100
    EXPECT_DOUBLE_EQ(h.maxValue, 100);

    const Histogram lg = logHistogram(v, 3); // -1 and 0 are excluded
    EXPECT_EQ(lg.nExcluded, 2);
    EXPECT_EQ(sum(lg.counts), 4);

    std::vector<label> many(100);
    std::iota(many.begin(), many.end(), 3);
    const Histogram ih = integerHistogram(many, 10);
    EXPECT_TRUE(ih.lastBinOpen);
    EXPECT_EQ(ih.counts.size(), 10u);
    EXPECT_EQ(ih.counts.back(), 91);
    EXPECT_EQ(sum(ih.counts), 100);
}

// An n x n x n block cut between layers k and k+1 (normal z): the x- and y-facing faces
// of layer k cross, (n+1) n of each, and each of the n^2 cells of the layer gives a
// square of 4 points.
TEST(QualityReport, cutOfABlockBetweenTwoLayers)
{
    const label n = 5;
    const PolyMesh mesh = makeBoxMesh(n, n, n);
    for (int axis = 0; axis < 3; ++axis)
    {
        const PlaneCut cut = cutMesh(mesh, axis, 2.5 / n);
        EXPECT_EQ(static_cast<label>(cut.segments.size()), 2 * n * (n + 1)) << "axis " << axis;
        EXPECT_EQ(static_cast<label>(cut.cutCells.size()), n * n);
        EXPECT_EQ(static_cast<label>(cut.polygonCell.size()), n * n);
        EXPECT_EQ(cut.nUnclosedCells, 0);
        for (std::size_t p = 0; p + 1 < cut.polygonOffsets.size(); ++p)
            EXPECT_EQ(cut.polygonOffsets[p + 1] - cut.polygonOffsets[p], 4);
        // Every cut cell is in layer 2 along the axis.
        for (label c : cut.cutCells)
        {
            const label ijk[3] = {c % n, (c / n) % n, c / (n * n)};
            EXPECT_EQ(ijk[axis], 2);
        }
        // The polygons tile the n x n square: their areas sum to 1.
        scalar area = 0;
        for (std::size_t p = 0; p + 1 < cut.polygonOffsets.size(); ++p)
        {
            scalar a = 0; // shoelace; the loops' orientation is arbitrary
            for (label i = cut.polygonOffsets[p]; i < cut.polygonOffsets[p + 1]; ++i)
            {
                const label j = i + 1 < cut.polygonOffsets[p + 1] ? i + 1 : cut.polygonOffsets[p];
                a += 0.5 * (cut.polygonPoints[i][0] * cut.polygonPoints[j][1] -
                            cut.polygonPoints[j][0] * cut.polygonPoints[i][1]);
            }
            EXPECT_NEAR(std::abs(a), 1.0 / (n * n), 1e-12);
            area += std::abs(a);
        }
        EXPECT_NEAR(area, 1.0, 1e-12);
    }
    // Outside the mesh: nothing.
    EXPECT_TRUE(cutMesh(mesh, 2, 1.5).segments.empty());
}

TEST(QualityReport, cellFieldsForTheCut)
{
    const PolyMesh mesh = makeBoxMesh(2, 2, 2);
    const CheckMeshResults r = checkWithFields(mesh);
    for (scalar x : cellFieldForCut(mesh, r, "size")) EXPECT_NEAR(x, 0.5, 1e-12);
    for (scalar x : cellFieldForCut(mesh, r, "nonOrthogonality")) EXPECT_NEAR(x, 0, 1e-6);
    EXPECT_THROW(cellFieldForCut(mesh, r, "temperature"), FatalError);
    EXPECT_THROW(axisFromName("w"), FatalError);
    EXPECT_EQ(axisFromName("y"), 1);
}

TEST(QualityReport, svgIsWellFormed)
{
    PolyMesh mesh = makeBoxMesh(4, 4, 4);
    // Shear the top points a little so the fields are not all equal.
    for (Point& p : mesh.points) p.x() += 0.2 * p.z() * p.y();
    const CheckMeshResults r = checkWithFields(mesh);
    const PlaneCut cut = cutMesh(mesh, 2, 0.6);
    const std::string svg =
        cutSvg(cut, cellFieldForCut(mesh, r, "nonOrthogonality"), "non-orthogonality <deg>");
    EXPECT_EQ(xmlProblem(svg), "");
    EXPECT_NE(svg.find("&lt;deg&gt;"), std::string::npos); // labels are escaped

    Histogram h = linearHistogram(r.faceSkewness, 0, 5, 20);
    h.title = "Skewness & co";
    h.marker = 4;
    h.markerLabel = "4";
    const std::string hist = histogramSvg(h);
    EXPECT_EQ(xmlProblem(hist), "");
    EXPECT_NE(xmlProblem("<svg><g></svg>"), ""); // the checker itself can fail

    const fs::path dir = scratchDir("svg");
    QualityReportOptions options;
    options.field = "skewness";
    const QualityReportSummary s = writeQualityReport(mesh, dir, options);
    ASSERT_GE(s.files.size(), 7u);
    for (const fs::path& f : s.files)
    {
        ASSERT_TRUE(fs::exists(f)) << f;
        if (f.extension() == ".svg")
        {
            EXPECT_EQ(xmlProblem(readAll(f)), "") << f;
        }
    }
    if (fs::exists("/usr/bin/xmllint"))
    {
        for (const fs::path& f : s.files)
        {
            if (f.extension() != ".svg") continue;
            const std::string command = "/usr/bin/xmllint --noout '" + f.string() + "'";
            EXPECT_EQ(std::system(command.c_str()), 0) << f;
        }
    }
    const std::string html = readAll(dir / "index.html");
    EXPECT_NE(html.find("Mesh OK"), std::string::npos);
    EXPECT_NE(html.find("cut.svg"), std::string::npos);
    fs::remove_all(dir);
}

TEST(QualityReport, reportReplacesTheOldOneAtomically)
{
    const PolyMesh mesh = makeBoxMesh(3, 3, 3);
    const fs::path dir = scratchDir("atomic");
    fs::create_directories(dir);
    std::ofstream(dir / "stale.txt") << "old";
    const QualityReportSummary s = writeQualityReport(mesh, dir, {});
    EXPECT_FALSE(fs::exists(dir / "stale.txt"));
    EXPECT_TRUE(fs::exists(dir / "index.html"));
    EXPECT_EQ(s.nCutCells, 9); // the centre plane z = 0.5 cuts the middle layer
    EXPECT_EQ(s.nCutSegments, 2 * 3 * 4);
    for (const auto& e : fs::directory_iterator(dir.parent_path()))
        EXPECT_EQ(e.path().string().find(dir.string() + "."), std::string::npos)
            << "left behind: " << e.path();
    fs::remove_all(dir);
}

TEST(QualityReport, emptyMeshIsAClearFatalError)
{
    const PolyMesh empty;
    const fs::path dir = scratchDir("empty");
    try
    {
        writeQualityReport(empty, dir, {}, "case/constant/polyMesh");
        FAIL() << "no FatalError for an empty mesh";
    }
    catch (const FatalError& e)
    {
        EXPECT_NE(e.message().find("empty mesh"), std::string::npos) << e.message();
        EXPECT_NE(e.message().find("0 cells"), std::string::npos) << e.message();
        EXPECT_EQ(e.file(), "case/constant/polyMesh");
    }
    EXPECT_FALSE(fs::exists(dir));
}

// One cell, no internal faces: no non-orthogonality histogram, but still a report.
TEST(QualityReport, singleCellMesh)
{
    const PolyMesh mesh = makeBoxMesh(1, 1, 1);
    const fs::path dir = scratchDir("single");
    const QualityReportSummary s = writeQualityReport(mesh, dir, {});
    EXPECT_EQ(s.nCutCells, 1);
    EXPECT_EQ(s.nCutSegments, 4);
    EXPECT_TRUE(fs::exists(dir / "cut.svg"));
    EXPECT_TRUE(fs::exists(dir / "facesPerCell.svg"));
    fs::remove_all(dir);
}
