// The topology edits at reflex nodes are undone exactly: what the workflow needs to give the
// morphed template back when the fitted mesh fails checkMesh (the merges, the points dropped
// after them, the boundary faces regrouped in between).
#include <gtest/gtest.h>

#include <algorithm>

#include "TestMeshes.hpp"
#include "fitting/ReflexNodes.hpp"

namespace pm
{
namespace
{
label pointAt(const PolyMesh& m, const Point& x)
{
    for (label p = 0; p < m.nPoints(); ++p)
        if ((m.points[p] - x).norm() < 1e-12) return p;
    return noLabel;
}

EdgeMerge merge(PolyMesh& m, label kept, label removed)
{
    std::vector<label> faces(m.nFaces());
    for (label f = 0; f < m.nFaces(); ++f) faces[f] = f;
    auto before = mergeEdgePoints(m, faces, kept, removed);
    EXPECT_TRUE(before.has_value());
    EdgeMerge e{kept, removed, before ? *before : std::vector<FaceEdit>{}, {}};
    for (const FaceEdit& fe : e.before)
    {
        const auto fv = m.face(fe.face);
        e.after.push_back({fe.face, std::vector<label>(fv.begin(), fv.end())});
    }
    return e;
}
} // namespace

TEST(ReflexNodes, MergesAndDroppedPointsAreUndoneToTheTemplate)
{
    const PolyMesh original = test::hexBlock(4, 0.0, 1.0);
    PolyMesh m = original;
    // Two merges on the top, the second next to the first (it edits a face the first
    // changed), then the unused points dropped and the last boundary faces reversed in
    // order (as the patch assignment regroups them).
    std::vector<EdgeMerge> merges;
    merges.push_back(merge(m, pointAt(m, Point(0.25, 0.25, 1)), pointAt(m, Point(0.5, 0.25, 1))));
    merges.push_back(merge(m, pointAt(m, Point(0.5, 0.5, 1)), pointAt(m, Point(0.75, 0.5, 1))));
    const PointRemoval removal = removeUnusedPoints(m);
    ASSERT_EQ(removal.removed.size(), 2u);
    std::vector<FaceEdit> reordered;
    const label nI = m.nInternalFaces(), nF = m.nFaces();
    for (label f = nI; f < nF; ++f)
    {
        const auto fv = m.face(nF - 1 - (f - nI));
        reordered.push_back({f, std::vector<label>(fv.begin(), fv.end())});
    }
    replaceFaces(m, reordered);

    reinsertPoints(m, removal);
    ASSERT_TRUE(undoEdgeMerges(m, merges));
    // The internal faces are the template's again, the boundary ones as a set.
    const label nIV = original.faceOffsets[nI];
    EXPECT_TRUE(std::equal(original.faceVertices.begin(), original.faceVertices.begin() + nIV,
                           m.faceVertices.begin(), m.faceVertices.begin() + nIV));
    EXPECT_EQ(m.faceVertices.size(), original.faceVertices.size());
    EXPECT_EQ(m.points, original.points);
    std::vector<std::vector<label>> a, b;
    for (label f = nI; f < nF; ++f)
    {
        const auto fa = original.face(f), fb = m.face(f);
        a.emplace_back(fa.begin(), fa.end());
        b.emplace_back(fb.begin(), fb.end());
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
}

TEST(ReflexNodes, UndoFailsWhereAMergedFaceIsGone)
{
    PolyMesh m = test::hexBlock(3, 0.0, 1.0);
    std::vector<EdgeMerge> merges;
    merges.push_back(
        merge(m, pointAt(m, Point(1.0 / 3, 1.0 / 3, 1)), pointAt(m, Point(2.0 / 3, 1.0 / 3, 1))));
    // Another edit of one of the merged faces: the undo cannot find it.
    std::vector<FaceEdit> other{merges[0].after[0]};
    std::reverse(other[0].vertices.begin(), other[0].vertices.end());
    replaceFaces(m, other);
    EXPECT_FALSE(undoEdgeMerges(m, merges));
}
} // namespace pm
