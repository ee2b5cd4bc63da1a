// PatchAssignment: each boundary face takes the patch of the surface triangle nearest
// its centre; the boundary faces are then regrouped so each patch is one contiguous
// range (OpenFOAM layout), empty patches dropped. renameBoundary applies cfMesh's
// renameBoundary dictionary (defaultName, defaultType, newPatchNames with regex keys,
// each with newName and type) and merges patches that end up with the same name.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fitting/NearestSurface.hpp"
#include "mesh/PolyMesh.hpp"

namespace pm
{
class Dictionary;

// Surface patch index per boundary face (index f - nInternalFaces), in parallel.
std::vector<label> nearestFacePatches(const PolyMesh& mesh, const NearestSurface& surface);

// Rebuilds the boundary part of the mesh: face b (boundary-local index) goes to
// patches[facePatch[b]]; faces stay in their old relative order inside a patch;
// patches without faces are not kept. Face zones are renumbered.
void regroupBoundary(PolyMesh& mesh, const std::vector<label>& facePatch,
                     const std::vector<Patch>& patches);

// Assign from the surface and regroup; patch names and types are the surface's. Returns
// the surface patches that have triangles but got no boundary face (dropped, as empty
// patches are): a part smaller than the cells there, outside the meshed region, or open
// or zero-thickness inside it with the fluid on both sides. The user should hear of them.
// sparse, if given, gets the surface patches that did get faces but whose faces cover less
// than minCoverage of the patch's area, with the fraction covered: a zero-thickness baffle in
// the fluid keeps a few faces where it meets a wall, the rest of it is not in the mesh.
struct SparsePatch
{
    label patch = 0;
    double covered = 0.0; // boundary face area over the patch's surface area
};
std::vector<label> assignPatchesFromSurface(PolyMesh& mesh, const NearestSurface& surface,
                                            std::vector<SparsePatch>* sparse = nullptr,
                                            double minCoverage = 0.25);

// The warning for those patches: their names and triangle counts, why, and what to do.
std::string unusedPatchesMessage(const TriSurface& surface, const std::vector<label>& unused);
// The warning for the sparse ones.
std::string sparsePatchesMessage(const TriSurface& surface, const std::vector<SparsePatch>& sparse);

struct PatchRename
{
    std::optional<std::string> newName;
    std::optional<std::string> newType;
};

// match(name) gives the rule for a patch, or nothing; unmatched patches get
// defaultName/defaultType where given. Patches with equal final names are merged (the
// first one's type wins).
void renameBoundary(PolyMesh& mesh,
                    const std::function<std::optional<PatchRename>(const std::string&)>& match,
                    const std::optional<std::string>& defaultName,
                    const std::optional<std::string>& defaultType);

// From a meshDict renameBoundary sub-dictionary; accepts "type" or "newType".
void renameBoundary(PolyMesh& mesh, const Dictionary& renameDict);
} // namespace pm
