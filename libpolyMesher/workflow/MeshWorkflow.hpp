// MeshWorkflow: the whole chain in one process, as the polyMesher utility runs it:
// surface and features, octree, tetrahedral template, polyhedral dual, boundary morph
// and boundary fitting, without intermediate files. workflowControls { stopAfter S; }
// (cfMesh's stage names) ends the chain after stage S.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/Dictionary.hpp"
#include "mesh/PolyMesh.hpp"
#include "workflow/MeshVerdict.hpp"

namespace pm
{
// cfMesh's stage names, in order; each maps onto polyMesher's steps:
//   templateGeneration       octree, tetrahedral template, polyhedral dual
//   surfaceTopology          boundary morph (one boundary face per boundary cell)
//   surfaceProjection        stair smoothing and projection onto the surface
//   patchAssignment          patches from the surface, renameBoundary
//   edgeExtraction           feature edge and corner capture
//   boundaryLayerGeneration  prism layers (meshDict boundaryLayers), inserted after
//                            fitting; kept only if the layered mesh passes checkMesh
//   meshOptimisation         smoothing and untangling (run before the layers)
//   boundaryLayerRefinement  part of boundaryLayerGeneration (made with nLayers at once)
const std::vector<std::string>& workflowStageNames();

struct WorkflowSummary
{
    std::string lastStage; // the stage the run stopped after
    double seconds = 0.0;
    std::int64_t peakMemoryBytes = 0;
    // The fitted mesh failed checkMesh, so the unfitted morphed template was kept.
    bool fittingRejected = false;
    MeshVerdict verdict; // checkMesh's verdict on the returned mesh
};

// Runs the chain on the case: reads the surface named by meshDict (relative to caseDir)
// and returns the mesh of the last stage run. Bad settings are fatal before any work.
PolyMesh runMeshWorkflow(const std::filesystem::path& caseDir, const Dictionary& meshDict,
                         WorkflowSummary* summary = nullptr);

// The stage named by workflowControls/stopAfter ("" = run everything); fatal for an
// unknown name, listing the valid ones.
std::string stopAfterStage(const Dictionary& meshDict);
} // namespace pm
