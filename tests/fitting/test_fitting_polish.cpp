// fitBoundary's last orthogonality polish on a cube block fitted to a sphere: checkMesh's
// average falls, the maxima do not rise, the decomposition tets stay positive, the boundary
// stays on the surface and the points the fitting holds stay.
#include <gtest/gtest.h>

#include <cmath>

#include "TestMeshes.hpp"
#include "fitting/BoundaryFitter.hpp"
#include "fitting/CellGeometry.hpp"
#include "quality/MeshQuality.hpp"

using namespace pm;

TEST(FitBoundaryPolish, SphereBlockAverageFallsBoundaryStaysOnTheSurface)
{
    const TriSurface sphere = test::icosphere(3, 1.25);
    const BruteForceNearest nearest(sphere);
    const PolyMesh start = test::hexBlock(10, -1.0, 1.0);
    BoundaryFitterOptions options;
    options.polish = false;
    PolyMesh plain = start;
    fitBoundary(plain, nearest, options);
    options.polish = true;
    PolyMesh polished = start;
    PointJournal journal(start.nPoints());
    options.templateJournal = &journal;
    const BoundaryFitterResult r = fitBoundary(polished, nearest, options);

    const CheckMeshResults a = checkMeshQuality(plain), b = checkMeshQuality(polished);
    std::cout << "    average non-orthogonality " << a.avgNonOrth << " -> " << b.avgNonOrth
              << ", max " << a.maxNonOrth << " -> " << b.maxNonOrth << ", skewness "
              << a.maxSkewness << " -> " << b.maxSkewness << std::endl;
    EXPECT_GT(r.polish.nMoves, 0);
    EXPECT_LT(b.avgNonOrth, a.avgNonOrth - 0.5);
    EXPECT_LE(b.maxNonOrth, a.maxNonOrth + 1e-9);
    EXPECT_LE(b.maxSkewness, a.maxSkewness + 1e-9);
    EXPECT_TRUE(b.meshOK());
    const MeshAddressing addr(polished);
    EXPECT_EQ(meshStats(polished, addr).nInvertedTets, 0);

    // The boundary points on the sphere's triangles, some of them slid along it.
    label nSlid = 0;
    for (label p : addr.boundaryPoints)
    {
        EXPECT_LT(std::sqrt(nearest.nearest(polished.points[p]).distanceSqr), 1e-9)
            << "point " << p;
        nSlid += polished.points[p] != plain.points[p];
    }
    EXPECT_GT(nSlid, 0);
    for (label p : r.heldPoints) EXPECT_EQ(polished.points[p], plain.points[p]) << "point " << p;
    // The journal puts the polished points back too: the template is what it was.
    PolyMesh back = polished;
    journal.restore(back.points);
    EXPECT_EQ(back.points, start.points);
}
