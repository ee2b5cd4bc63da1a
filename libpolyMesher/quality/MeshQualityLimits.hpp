// MeshQualityLimits: the quality bounds the later stages hold the mesh to, from the
// meshDict's meshQualitySettings (cfMesh's keywords): the boundary fitting's quality
// guard and the boundary layers both refuse what would exceed them. The default
// non-orthogonality bound is 60, below snappyHexMesh's 65: on dirty surfaces (motorBike,
// buildings) the guard then holds the maximum at 60 for about 1 % more points off the surface.
#pragma once

namespace pm
{
class Dictionary;

struct MeshQualityLimits
{
    double maxNonOrthogonality = 60.0; // degrees, in (0, 90)
    double maxSkewness = 3.0;          // OpenFOAM's checkMesh fails above 4
};

// meshQualitySettings { maxNonOrthogonality 60; maxSkewness 3; } from meshDict, when it is
// there. A value out of range is a fatal error naming file and line; a keyword polyMesher
// does not implement is warned about by name.
MeshQualityLimits readMeshQualityLimits(const Dictionary& meshDict);
} // namespace pm
