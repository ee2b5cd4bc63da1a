// Octree: the refined, 2:1 balanced octree of the inside-out method, held as flat
// arrays of leaves in Morton order (integer coordinates + level, no pointer tree).
// Leaves that touch the surface carry the triangles they touch (CSR), inherited from
// their parent when split, so no global search is needed while refining.
//
// build() runs the stages: root cube (cfMesh's rule: side maxCellSize * 2^g around the
// surface box grown by maxCellSize/2), refinement to the surface sizes (boundary,
// localRefinement, automatic curvature/proximity, refinement surfaces and edge
// meshes), inside/outside by flood fill over the leaves that do not touch the surface,
// refinement of the kept region to maxCellSize and the objectRefinements, 2:1 balance
// across vertices, and a final inside/outside. Every stage is parallel (oneTBB) with
// positional writes only, so the result does not depend on the number of threads.
//
// Inside/outside without locationInMesh: the regions reached from the root box are
// outside; one enclosed region is the domain; of several, the surface's orientation
// (normals out of the domain, the vote weighted by area) chooses, but of two neighbouring
// regions both chosen the one deeper inside is not kept (a body whose normals point out of
// it, as CAD writes them, inside a far-field box is solid all the same).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/Types.hpp"
#include "geometry/Vector.hpp"
#include "octree/OctreeLeaves.hpp"
#include "octree/OctreeSettings.hpp"
#include "surface/TriSurface.hpp"

namespace pm
{
// Feature edges as OpenFOAM's .eMesh: points and point pairs.
struct EdgeMesh
{
    std::vector<Point> points;
    std::vector<std::array<label, 2>> edges;
};

// Reads an OpenFOAM .eMesh (FoamFile header, a point list and an edge list). Fatal,
// naming the file and line, on malformed input or out-of-range point indices.
EdgeMesh readEdgeMesh(const std::filesystem::path& file);

// The geometry of surfaceMeshRefinement and edgeMeshRefinement, in the order of the
// settings' lists.
struct RefinementGeometry
{
    std::vector<TriSurface> surfaces;
    std::vector<EdgeMesh> edgeMeshes;
};
RefinementGeometry loadRefinementGeometry(const OctreeSettings& settings);

// The finest cell any refinement source of the settings asks for (maxCellSize, the
// boundary, patch, object and file sizes, automatic refinement's floor), not below
// minCellSize.
double finestCellSize(const OctreeSettings& settings);

// The surface every meshing stage works on: settings.surfaceFile read, and the hairline
// cracks between its faces (open-edge points under a tenth of the finest cell apart)
// welded (surface/SeamWelding), saying so in the log.
TriSurface readMeshSurface(const OctreeSettings& settings);

// Level at which leaves are no larger than cellSize (cfMesh: the first n with
// maxCellSize / 2^n <= cellSize), counted from the root.
int levelForCellSize(double cellSize, double maxCellSize, int globalLevel);

class Octree
{
public:
    // Leaf state bits.
    static constexpr std::uint8_t wallBit = 1;      // touches a surface triangle (closed box)
    static constexpr std::uint8_t discardedBit = 2; // outside the chosen region
    static constexpr std::uint8_t dirtyBit = 4;     // to be (re)examined this round
    static constexpr std::uint8_t keptBit = 8;      // kept for the template
    static constexpr int maxDepth = 21;             // 3 x 21 bits in a 64-bit Morton key
    // Deepest level refinement may ask for (the tet template's limit, maxTemplateLevel).
    static constexpr int maxRefinementLevel = 20;

    // surface and extra must outlive the Octree.
    Octree(const TriSurface& surface, const OctreeSettings& settings,
           const RefinementGeometry& extra = {});

    // All stages; logs what each made.
    void build();

    // The kept leaves (inside + boundary) for the tetrahedral template.
    OctreeLeaves keptLeaves() const;

    // Inspection (tests, statistics).
    label nLeaves() const { return static_cast<label>(coords_.size()); }
    const std::vector<LeafCoord>& coords() const { return coords_; }
    const std::vector<std::uint64_t>& keys() const { return keys_; }
    std::uint8_t state(label leaf) const { return state_[leaf]; }
    bool isWall(label leaf) const { return state_[leaf] & wallBit; }
    bool isKept(label leaf) const { return state_[leaf] & keptBit; }
    BoundBox leafBox(label leaf) const;
    double leafSize(int level) const { return rootSize_ / double(std::uint64_t(1) << level); }
    // Triangles of the main surface touching the closed box of the leaf.
    std::vector<label> wallTriangles(label leaf) const;
    // Index of the leaf containing the point (must be inside the root box).
    label findLeaf(const Point& p) const;

    const Point& origin() const { return origin_; }
    double rootSize() const { return rootSize_; }
    int globalLevel() const { return globalLevel_; } // leaves of maxCellSize
    int boundaryLevel() const { return boundaryLevel_; }
    // Level a triangle of the main surface asks for where the leaf touches it.
    int triangleLevel(label triangle) const { return primExact_[triangle]; }
    std::vector<label> leavesPerLevel(bool keptOnly) const;
    int maxLevel() const;

private:
    struct ObjectRule
    {
        ObjectRefinement object;
        std::uint8_t level;
        double thickness;
    };

    void setUpRoot();
    void setUpPrimitives(const RefinementGeometry& extra);
    void automaticRefinementLevels(std::vector<std::uint8_t>& autoLevel) const;
    void initRootLeaf();

    std::uint8_t requiredLevel(label leaf, bool volumeSources) const;
    bool primitiveOverlaps(std::uint32_t prim, const Point& centre, double half) const;
    bool objectTouches(const ObjectRule& o, const Point& centre, double half) const;
    // One refinement round over dirty leaves; false when nothing was split.
    bool refineRound(bool volumeSources);
    label refine(bool volumeSources, const char* what);
    void balance();
    void split(const std::vector<std::uint8_t>& flag);
    // Inside/outside; returns the number of kept leaves that were discarded before.
    label classify(bool verbose);

    label findLeaf(int level, std::int64_t i, std::int64_t j, std::int64_t k,
                   label hint = noLabel) const;
    Point leafCentre(label leaf, double& half) const;

    const TriSurface& surface_;
    OctreeSettings settings_;

    Point origin_ = Point::Zero();
    double rootSize_ = 1.0;
    int globalLevel_ = 0;
    int boundaryLevel_ = 0;
    int autoFloorLevel_ = 0;
    bool depthWarned_ = false;

    // Refinement primitives: the main surface's triangles first (the walls), then the
    // triangles of refinement surfaces, then edge segments (as triangles a, b, b).
    std::vector<Point> primPoints_;
    std::vector<std::array<label, 3>> prims_;
    std::vector<std::uint8_t> primExact_; // level wanted by a leaf touching it
    std::vector<label> primRuleSet_;      // thick rules (noLabel: none)
    std::vector<double> primMargin_;      // largest refinementThickness of its rules
    std::vector<std::vector<std::pair<std::uint8_t, double>>> ruleSets_;
    label nWallPrims_ = 0;
    std::vector<ObjectRule> objects_;

    // Leaves, sorted by Morton key of their lowest corner at maxDepth.
    std::vector<LeafCoord> coords_;
    std::vector<std::uint64_t> keys_;
    std::vector<std::uint8_t> state_;
    bool regionWarningsGiven_ = false;    // classify runs more than once: warn once
    std::vector<std::int64_t> itemStart_; // CSR into items_
    std::vector<std::uint32_t> items_;    // primitive | exactBit (touches the closed box)
};

// Legacy VTK (ascii) of the leaves as voxels with cell data level and status
// (0 inside, 1 boundary); written atomically.
void writeOctreeVTK(const OctreeLeaves& leaves, const std::filesystem::path& file);
} // namespace pm
