// MeshVerdict: the checkMesh verdict on a mesh in memory, for the workflow's decision to
// keep or reject a stage's result (kept apart so that the workflow needs only this).
#pragma once

#include <string>
#include <vector>

#include "mesh/PolyMesh.hpp"

namespace pm
{
struct MeshVerdict
{
    std::vector<std::string> failedChecks; // checkMesh's names; empty = "Mesh OK."
    double maxNonOrthogonality = 0, avgNonOrthogonality = 0, maxSkewness = 0;
    bool ok() const { return failedChecks.empty(); }
};

MeshVerdict meshVerdict(const PolyMesh& mesh);
} // namespace pm
