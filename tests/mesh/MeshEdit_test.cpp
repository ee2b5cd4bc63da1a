// Edge merges and point removal on small hex blocks: a merge leaves every cell closed
// (each of its edges in exactly two of its faces, its face area vectors summing to zero),
// is refused where it would not, and the edits undo to the identical mesh; a boundary face
// split along a chord keeps its cell closed and its patch in one piece.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "MeshTestUtils.hpp"
#include "core/Error.hpp"
#include "mesh/MeshBuilders.hpp"
#include "mesh/MeshEdit.hpp"

namespace pm
{
namespace
{
std::vector<label> allFaces(const PolyMesh& m)
{
    std::vector<label> f(m.nFaces());
    for (label i = 0; i < m.nFaces(); ++i) f[i] = i;
    return f;
}

label pointAt(const PolyMesh& m, const Point& x)
{
    for (label p = 0; p < m.nPoints(); ++p)
        if ((m.points[p] - x).norm() < 1e-12) return p;
    return noLabel;
}

// Empty when every cell is closed, else the first cell that is not.
std::string openCell(const PolyMesh& m)
{
    std::vector<std::map<std::pair<label, label>, int>> edgeUses(m.nCells());
    std::vector<Vector> areaSum(m.nCells(), Vector::Zero());
    for (label f = 0; f < m.nFaces(); ++f)
    {
        const auto fv = m.face(f);
        Vector a = Vector::Zero();
        for (std::size_t i = 0; i < fv.size(); ++i)
        {
            const label u = fv[i], v = fv[(i + 1) % fv.size()];
            a += 0.5 * Vector(m.points[u]).cross(Vector(m.points[v]));
            ++edgeUses[m.owner[f]][std::minmax(u, v)];
            if (f < m.nInternalFaces()) ++edgeUses[m.neighbour[f]][std::minmax(u, v)];
        }
        areaSum[m.owner[f]] += a;
        if (f < m.nInternalFaces()) areaSum[m.neighbour[f]] -= a;
    }
    for (label c = 0; c < m.nCells(); ++c)
    {
        for (const auto& [e, n] : edgeUses[c])
            if (n != 2) return "cell " + std::to_string(c) + " edge used " + std::to_string(n);
        if (areaSum[c].norm() > 1e-12) return "cell " + std::to_string(c) + " not closed";
    }
    return "";
}
} // namespace

TEST(MeshEdit, MergingABoundaryEdgeLeavesEveryCellClosed)
{
    PolyMesh m = makeBoxMesh(3, 3, 3);
    const label kept = pointAt(m, Point(1.0 / 3, 1.0 / 3, 1.0));
    const label removed = pointAt(m, Point(2.0 / 3, 1.0 / 3, 1.0));
    ASSERT_NE(kept, noLabel);
    ASSERT_NE(removed, noLabel);
    const std::vector<label> faces = allFaces(m);
    const auto before = mergeEdgePoints(m, faces, kept, removed);
    ASSERT_TRUE(before.has_value());
    // The edge is in two boundary faces and the internal face between its two cells: each
    // loses a corner and becomes a triangle.
    label nTriangles = 0;
    for (label f = 0; f < m.nFaces(); ++f) nTriangles += m.faceSize(f) == 3;
    EXPECT_EQ(nTriangles, 3);
    for (label v : m.faceVertices) EXPECT_NE(v, removed);
    EXPECT_EQ(openCell(m), "");
}

TEST(MeshEdit, MergeIsUndoneByTheFacesItReturns)
{
    const PolyMesh original = makeBoxMesh(3, 2, 2);
    PolyMesh m = original;
    const label kept = pointAt(m, Point(1.0 / 3, 0.5, 1.0));
    const label removed = pointAt(m, Point(1.0 / 3, 1.0, 1.0));
    const auto before = mergeEdgePoints(m, allFaces(m), kept, removed);
    ASSERT_TRUE(before.has_value());
    EXPECT_NE(test::meshDifference(m, original), "");
    replaceFaces(m, *before);
    EXPECT_EQ(test::meshDifference(m, original), "");
}

TEST(MeshEdit, RefusedWherePointsAreNotAnEdgeOrAFaceWouldDegenerate)
{
    PolyMesh m = makeBoxMesh(2, 2, 2);
    const PolyMesh original = m;
    // Diagonal of a face: not an edge, and the face would hold the point twice.
    const label a = pointAt(m, Point(0, 0, 1)), b = pointAt(m, Point(0.5, 0.5, 1));
    EXPECT_FALSE(mergeEdgePoints(m, allFaces(m), a, b).has_value());
    EXPECT_EQ(test::meshDifference(m, original), "");
    // An edge whose quads became triangles by a first merge: merging its next edge in
    // the same faces would leave a face of two corners.
    const label p = pointAt(m, Point(0, 0, 1)), q = pointAt(m, Point(0.5, 0, 1));
    const label r = pointAt(m, Point(0.5, 0.5, 1));
    ASSERT_TRUE(mergeEdgePoints(m, allFaces(m), p, q).has_value());
    EXPECT_EQ(openCell(m), "");
    const PolyMesh once = m;
    EXPECT_FALSE(mergeEdgePoints(m, allFaces(m), p, r).has_value());
    EXPECT_EQ(test::meshDifference(m, once), "");
    // The same point twice.
    EXPECT_FALSE(mergeEdgePoints(m, allFaces(m), p, p).has_value());
}

TEST(MeshEdit, UnusedPointsAreDroppedAndPutBack)
{
    PolyMesh m = makeBoxMesh(2, 2, 2);
    EXPECT_TRUE(removeUnusedPoints(m).empty()); // every point used: nothing changes
    const label kept = pointAt(m, Point(0.5, 0.5, 1)), removed = pointAt(m, Point(1, 0.5, 1));
    ASSERT_TRUE(mergeEdgePoints(m, allFaces(m), kept, removed).has_value());
    const PolyMesh merged = m;
    const Point gone = m.points[removed];
    const PointRemoval r = removeUnusedPoints(m);
    ASSERT_EQ(r.removed, std::vector<label>{removed});
    EXPECT_EQ(m.nPoints(), merged.nPoints() - 1);
    EXPECT_EQ(r.newIndex[removed], noLabel);
    EXPECT_EQ(r.newIndex[removed + 1], removed);
    for (label p = 0; p < merged.nPoints(); ++p)
    {
        if (p == removed) continue;
        EXPECT_EQ(m.points[r.newIndex[p]], merged.points[p]);
    }
    EXPECT_EQ(openCell(m), "");
    reinsertPoints(m, r);
    EXPECT_EQ(m.points[removed], gone);
    EXPECT_EQ(test::meshDifference(m, merged), "");
}
} // namespace pm

namespace pm
{
// A boundary quad split along its diagonal: two triangles, both boundary faces of the same
// cell, the second right after the first in the same patch; the later patches move on by one
// and the cell stays closed.
TEST(MeshEdit, SplitBoundaryFaceGoesIntoItsPatchAfterIt)
{
    PolyMesh m = makeBoxMesh(2, 2, 2);
    const label nF = m.nFaces();
    const Patch yMin = m.patches[2];
    const label f = yMin.start + 1; // a face of patch yMin
    const auto fv = m.face(f);
    const std::vector<label> corners(fv.begin(), fv.end());
    const label cell = m.owner[f];
    const std::vector<Patch> before = m.patches;
    const std::vector<label> oldToNew = splitBoundaryFaces(m, {{f, corners[0], corners[2]}});
    ASSERT_EQ(m.nFaces(), nF + 1);
    EXPECT_EQ(oldToNew[f], f);
    EXPECT_EQ(oldToNew[f + 1], f + 2);
    EXPECT_EQ(m.faceSize(f), 3);
    EXPECT_EQ(m.faceSize(f + 1), 3);
    EXPECT_EQ(m.owner[f], cell);
    EXPECT_EQ(m.owner[f + 1], cell);
    // The two halves keep the quad's orientation: their area vectors add up to its own.
    const auto first = m.face(f), second = m.face(f + 1);
    EXPECT_EQ(std::vector<label>(first.begin(), first.end()),
              (std::vector<label>{corners[0], corners[1], corners[2]}));
    EXPECT_EQ(std::vector<label>(second.begin(), second.end()),
              (std::vector<label>{corners[2], corners[3], corners[0]}));
    for (std::size_t p = 0; p < m.patches.size(); ++p)
    {
        EXPECT_EQ(m.patches[p].size, before[p].size + (p == 2 ? 1 : 0)) << p;
        EXPECT_EQ(m.patches[p].start, before[p].start + (p > 2 ? 1 : 0)) << p;
    }
    EXPECT_EQ(openCell(m), "");
}

TEST(MeshEdit, SplitAlongAFaceEdgeIsRefused)
{
    PolyMesh m = makeBoxMesh(1, 1, 1);
    const label f = m.nInternalFaces();
    const auto fv = m.face(f);
    const label a = fv[0], b = fv[1];
    EXPECT_THROW(splitBoundaryFaces(m, {{f, a, b}}), FatalError);
}
} // namespace pm
