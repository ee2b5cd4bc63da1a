// checkMesh figures on hand-made cells whose answers are known on paper.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include <tbb/global_control.h>

#include "mesh/MeshBuilders.hpp"
#include "quality/MeshCheckReport.hpp"
#include "quality/MeshGeometry.hpp"
#include "quality/MeshQuality.hpp"

using namespace pm;

namespace
{
CheckMeshOptions allChecks()
{
    CheckMeshOptions o;
    o.allGeometry = true;
    o.allTopology = true;
    return o;
}

bool hasFailed(const CheckMeshResults& r, const std::string& id)
{
    for (const auto& f : r.failedChecks)
        if (f == id) return true;
    return false;
}

// One polyhedral cell from outward-oriented faces, all in one wall patch.
PolyMesh singleCell(const std::vector<Point>& points, const std::vector<std::vector<label>>& faces)
{
    PolyMesh m;
    m.points = points;
    for (const auto& f : faces) m.addFace(f, 0, -1);
    Patch p;
    p.name = "walls";
    p.type = "wall";
    p.start = 0;
    p.size = static_cast<label>(faces.size());
    m.patches.push_back(p);
    m.updateNCells();
    return m;
}

// L-shaped prism: the L = [0,2]x[0,1] + [0,1]x[1,2], extruded from z=0 to z=1.
PolyMesh lShapedPrism()
{
    const std::vector<std::array<double, 2>> l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
    std::vector<Point> pts;
    for (double z : {0.0, 1.0})
        for (const auto& q : l) pts.emplace_back(q[0], q[1], z);
    std::vector<std::vector<label>> faces;
    faces.push_back({0, 5, 4, 3, 2, 1});   // bottom, normal -z
    faces.push_back({6, 7, 8, 9, 10, 11}); // top, normal +z
    for (label i = 0; i < 6; ++i)
    {
        const label j = (i + 1) % 6;
        faces.push_back({i, j, j + 6, i + 6});
    }
    return singleCell(pts, faces);
}
} // namespace

TEST(MeshGeometry, UnitCube)
{
    const PolyMesh m = makeBoxMesh(1, 1, 1);
    const CellFaceAddressing cells = makeCellFaceAddressing(m);
    const MeshGeometry g = computeMeshGeometry(m, cells);
    ASSERT_EQ(g.cellVolumes.size(), 1u);
    EXPECT_NEAR(g.cellVolumes[0], 1.0, 1e-14);
    EXPECT_NEAR((g.cellCentres[0] - Point(0.5, 0.5, 0.5)).norm(), 0.0, 1e-14);
    for (label f = 0; f < m.nFaces(); ++f) EXPECT_NEAR(g.faceAreas[f].norm(), 1.0, 1e-14);
}

TEST(MeshQuality, UnitCubeBlockIsPerfect)
{
    const PolyMesh m = makeBoxMesh(2, 2, 2);
    const CheckMeshResults r = checkMeshQuality(m, allChecks());
    EXPECT_TRUE(r.meshOK());
    EXPECT_EQ(r.nHex, 8);
    EXPECT_EQ(r.nPoly, 0);
    EXPECT_NEAR(r.totalVolume, 1.0, 1e-14);
    EXPECT_NEAR(r.minVolume, 0.125, 1e-15);
    EXPECT_NEAR(r.maxNonOrth, 0.0, 1e-6);
    EXPECT_NEAR(r.avgNonOrth, 0.0, 1e-6);
    EXPECT_NEAR(r.maxSkewness, 0.0, 1e-12);
    EXPECT_NEAR(r.maxAspectRatio, 1.0, 1e-12);
    EXPECT_LT(r.maxCellOpenness, 1e-15);
    EXPECT_EQ(r.nRegions, 1);
    EXPECT_EQ(r.nConcaveCells, 0);
    EXPECT_NEAR(r.minWeight, 0.5, 1e-14);
    EXPECT_NEAR(r.minVolRatio, 1.0, 1e-14);
    EXPECT_NEAR(r.minFlatness, 1.0, 1e-14);
    EXPECT_EQ(r.nFaceTetErrors, 0);
    for (const auto& p : r.patches) EXPECT_EQ(p.topology, "ok (non-closed singly connected)");
}

// Two unit cubes stacked in y; the upper one sheared so its top face moves by +1 in x.
// Upper centroid (1, 1.5, 0.5), lower (0.5, 0.5, 0.5): d = (0.5, 1, 0), S = (0, 1, 0).
// Non-orthogonality atan(0.5); the line P-N crosses the face at x = 0.75, 0.25 from
// the face centre, normalised by the face half-width 0.5: skewness 0.5.
TEST(MeshQuality, SkewedHexahedron)
{
    PolyMesh m = makeBoxMesh(1, 2, 1, BoundBox(Point(0, 0, 0), Point(1, 2, 1)));
    for (Point& p : m.points)
        if (p.y() > 1.5) p.x() += 1.0;
    const CheckMeshResults r = checkMeshQuality(m, allChecks());
    EXPECT_EQ(r.nHex, 2);
    EXPECT_NEAR(r.totalVolume, 2.0, 1e-14);
    EXPECT_NEAR(r.maxNonOrth, std::atan(0.5) * 180 / pi, 1e-9);
    EXPECT_NEAR(r.avgNonOrth, std::atan(0.5) * 180 / pi, 1e-9);
    const CellFaceAddressing cells = makeCellFaceAddressing(m);
    const MeshGeometry g = computeMeshGeometry(m, cells);
    EXPECT_NEAR((g.cellCentres[1] - Point(1.0, 1.5, 0.5)).norm(), 0.0, 1e-14);
    EXPECT_NEAR(g.cellVolumes[1], 1.0, 1e-14);
    // Face 0 is the one internal face.
    CheckMeshOptions o = allChecks();
    o.keepFields = true;
    const CheckMeshResults rf = checkMeshQuality(m, o);
    EXPECT_NEAR(rf.faceSkewness[0], 0.5, 1e-12);
    EXPECT_NEAR(rf.faceNonOrthogonality[0], std::atan(0.5) * 180 / pi, 1e-9);
    // A cell with a single internal face has a singular area tensor: with
    // -allGeometry OpenFOAM fails the cell determinant check, and only that.
    ASSERT_EQ(r.failedChecks.size(), 1u);
    EXPECT_EQ(r.failedChecks[0], "cellDeterminant");
    EXPECT_TRUE(checkMeshQuality(m).meshOK());
}

// Right-angled tetrahedron with unit legs: volume 1/6, centroid (1/4, 1/4, 1/4);
// componentwise |S| sums are (1, 1, 1) so the aspect ratio is the hydraulic one,
// (1/6)*3 / (1/6)^(2/3) = 0.5 * 6^(2/3).
TEST(MeshQuality, Tetrahedron)
{
    const PolyMesh m = singleCell({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                                  {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
    const CellFaceAddressing cells = makeCellFaceAddressing(m);
    const MeshGeometry g = computeMeshGeometry(m, cells);
    EXPECT_NEAR(g.cellVolumes[0], 1.0 / 6.0, 1e-15);
    EXPECT_NEAR((g.cellCentres[0] - Point(0.25, 0.25, 0.25)).norm(), 0.0, 1e-15);
    const CheckMeshResults r = checkMeshQuality(m, allChecks());
    EXPECT_EQ(r.nTet, 1);
    EXPECT_EQ(r.nHex + r.nPrism + r.nPyr + r.nPoly, 0);
    EXPECT_NEAR(r.maxAspectRatio, 0.5 * std::pow(6.0, 2.0 / 3.0), 1e-12);
    EXPECT_EQ(r.nPyramidErrors, 0);
    EXPECT_EQ(r.patches[0].topology, "ok (closed singly connected)");
    EXPECT_FALSE(r.haveFlatness); // only triangles
    EXPECT_EQ(r.nFaceTetErrors, 0);
}

TEST(MeshQuality, TetQualityOfRegularTetrahedron)
{
    const Point a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
    // (b-a) x (c-a) . (d-a) = (4, 4, -4) . (-2, -2, 0) < 0 for this order.
    EXPECT_NEAR(tetQuality(a, b, c, d), -1.0, 1e-12);
    EXPECT_NEAR(tetQuality(a, c, b, d), 1.0, 1e-12);
    // Flat tetrahedron: zero quality.
    EXPECT_NEAR(tetQuality(Point(0, 0, 0), Point(1, 0, 0), Point(0, 1, 0), Point(1, 1, 0)), 0.0,
                1e-15);
}

// L-shaped prism: 8 faces, two hexagonal faces with a reflex (270 degree) corner.
// Volume 3, centroid (2.5/3, 2.5/3, 0.5); the concave angle is 90 degrees; the
// cell is concave (face planes of the reflex corner cut it).
TEST(MeshQuality, PolyhedronWithConcaveFace)
{
    const PolyMesh m = lShapedPrism();
    const CellFaceAddressing cells = makeCellFaceAddressing(m);
    const MeshGeometry g = computeMeshGeometry(m, cells);
    EXPECT_NEAR(g.cellVolumes[0], 3.0, 1e-14);
    EXPECT_NEAR((g.cellCentres[0] - Point(2.5 / 3, 2.5 / 3, 0.5)).norm(), 0.0, 1e-14);
    EXPECT_NEAR((g.faceCentres[1] - Point(2.5 / 3, 2.5 / 3, 1.0)).norm(), 0.0, 1e-14);
    EXPECT_NEAR((g.faceAreas[1] - Vector(0, 0, 3)).norm(), 0.0, 1e-14);

    const CheckMeshResults r = checkMeshQuality(m, allChecks());
    EXPECT_EQ(r.nPoly, 1);
    EXPECT_EQ(r.polyhedraByFaces.at(8), 1);
    EXPECT_EQ(r.nConcaveFaces, 2);
    EXPECT_NEAR(r.maxConcaveAngle, 90.0, 1e-9);
    EXPECT_EQ(r.nConcaveCells, 1);
    EXPECT_TRUE(hasFailed(r, "concaveCells"));
    EXPECT_NEAR(r.minFlatness, 1.0, 1e-14);
    EXPECT_LT(r.maxCellOpenness, 1e-15);
    EXPECT_EQ(r.nPyramidErrors, 0);
}

// The unit cube mirrored in x without renumbering its faces: every face now points
// into the cell, the volume is -1, and each of the 6 owner pyramids is negative.
TEST(MeshQuality, InvertedCell)
{
    PolyMesh m = makeBoxMesh(1, 1, 1);
    for (Point& p : m.points) p.x() = -p.x();
    const CheckMeshResults r = checkMeshQuality(m, allChecks());
    EXPECT_NEAR(r.minVolume, -1.0, 1e-14);
    EXPECT_EQ(r.nNegativeVolumeCells, 1);
    EXPECT_EQ(r.nPyramidErrors, 6);
    EXPECT_TRUE(hasFailed(r, "cellVolume"));
    EXPECT_TRUE(hasFailed(r, "facePyramids"));
    // max(ROOTVSMALL, V) in the aspect ratio gives OpenFOAM's absurd figure.
    EXPECT_GT(r.maxAspectRatio, 1e90);
    EXPECT_TRUE(hasFailed(r, "aspectRatio"));
    EXPECT_GT(r.nFaceTetErrors, 0);
    EXPECT_FALSE(r.meshOK());

    std::ostringstream log;
    writeCheckMeshLog(log, r, ReportOptions{12, false});
    EXPECT_NE(log.str().find(" ***Error in face pyramids: 6 faces are incorrectly oriented."),
              std::string::npos);
    EXPECT_NE(
        log.str().find("\nFailed " + std::to_string(r.failedChecks.size()) + " mesh checks.\n"),
        std::string::npos);
    EXPECT_NE(checkMeshJson(r).find("\"meshOK\": false"), std::string::npos);
}

// A face with its vertex order reversed: the boundary is no longer closed and both
// cells beside it are open; its non-orthogonality is 180 degrees.
TEST(MeshQuality, FlippedInternalFace)
{
    PolyMesh m = makeBoxMesh(2, 1, 1, BoundBox(Point(0, 0, 0), Point(2, 1, 1)));
    ASSERT_EQ(m.nInternalFaces(), 1);
    std::reverse(m.faceVertices.begin() + m.faceOffsets[0] + 1,
                 m.faceVertices.begin() + m.faceOffsets[1]);
    const CheckMeshResults r = checkMeshQuality(m, allChecks());
    EXPECT_EQ(r.nOpenCells, 2);
    EXPECT_NEAR(r.maxNonOrth, 180.0, 1e-9);
    EXPECT_EQ(r.nNonOrthErrors, 1);
    EXPECT_TRUE(hasFailed(r, "cellOpenness"));
    EXPECT_TRUE(hasFailed(r, "nonOrthogonality"));
    EXPECT_FALSE(hasFailed(r, "aspectRatio")); // not reported when cells are open
}

TEST(MeshQuality, TwoRegions)
{
    // Two separate unit cubes in one mesh.
    PolyMesh a = makeBoxMesh(1, 1, 1);
    PolyMesh m;
    m.points = a.points;
    for (const Point& p : a.points) m.points.push_back(p + Vector(3, 0, 0));
    Patch walls;
    walls.name = "walls";
    walls.type = "wall";
    for (label c = 0; c < 2; ++c)
        for (label f = 0; f < a.nFaces(); ++f)
        {
            std::vector<label> fv(a.face(f).begin(), a.face(f).end());
            for (label& v : fv) v += c * a.nPoints();
            m.addFace(fv, c, -1);
        }
    walls.size = m.nFaces();
    m.patches.push_back(walls);
    m.updateNCells();
    CheckMeshOptions o;
    o.allTopology = true;
    const CheckMeshResults r = checkMeshQuality(m, o);
    EXPECT_EQ(r.nRegions, 2);
    EXPECT_TRUE(r.meshOK()); // multiple regions is a warning only
    EXPECT_EQ(r.warnings, std::vector<std::string>{"multipleRegions"});
    EXPECT_EQ(r.patches[0].topology, "ok (closed singly connected)");
    ASSERT_EQ(r.regionDisconnected.size(), 2u);
    EXPECT_TRUE(r.regionDisconnected[0] && r.regionDisconnected[1]);
}

// The figures must not depend on the number of threads.
TEST(MeshQuality, ThreadCountIndependent)
{
    PolyMesh m = makeBoxMesh(24, 20, 18);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.3 / 24, 0.3 / 24);
    for (Point& p : m.points)
    {
        const bool boundary = (p.array() < 1e-12).any() || (p.array() > 1 - 1e-12).any();
        if (!boundary) p += Vector(jitter(rng), jitter(rng), jitter(rng));
    }
    CheckMeshResults r1, r2;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        r1 = checkMeshQuality(m, allChecks());
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        r2 = checkMeshQuality(m, allChecks());
    }
    EXPECT_EQ(r1.totalVolume, r2.totalVolume);
    EXPECT_EQ(r1.avgNonOrth, r2.avgNonOrth);
    EXPECT_EQ(r1.maxSkewness, r2.maxSkewness);
    EXPECT_EQ(r1.avgDeterminant, r2.avgDeterminant);
    EXPECT_EQ(checkMeshJson(r1), checkMeshJson(r2));
    EXPECT_NEAR(r1.totalVolume, 1.0, 1e-12); // the jitter keeps the boundary fixed
}
