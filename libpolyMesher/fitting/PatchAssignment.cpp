#include "fitting/PatchAssignment.hpp"

#include <algorithm>
#include <iomanip>
#include <map>
#include <sstream>

#include <tbb/parallel_for.h>

#include "fitting/CellGeometry.hpp"

namespace pm
{
std::vector<label> nearestFacePatches(const PolyMesh& mesh, const NearestSurface& surface)
{
    const label nI = mesh.nInternalFaces();
    const label nB = mesh.nBoundaryFaces();
    std::vector<label> patch(nB, 0);
    tbb::parallel_for(label(0), nB,
                      [&](label b)
                      {
                          Point cf;
                          Vector sf;
                          faceCentreAndArea(mesh.points, mesh.face(nI + b), cf, sf);
                          const NearestHit hit = surface.nearest(cf);
                          patch[b] = hit.hit() && hit.patch >= 0 ? hit.patch : 0;
                      });
    return patch;
}

void regroupBoundary(PolyMesh& mesh, const std::vector<label>& facePatch,
                     const std::vector<Patch>& patches)
{
    const label nI = mesh.nInternalFaces();
    const label nB = mesh.nBoundaryFaces();
    const label nPatches = static_cast<label>(patches.size());
    std::vector<label> count(nPatches + 1, 0);
    for (label b = 0; b < nB; ++b) ++count[facePatch[b] + 1];
    for (label p = 0; p < nPatches; ++p) count[p + 1] += count[p];
    std::vector<label> order(nB); // new boundary position -> old boundary face
    std::vector<label> fill(count.begin(), count.end() - 1);
    for (label b = 0; b < nB; ++b) order[fill[facePatch[b]]++] = b;

    std::vector<label> newOffsets(mesh.faceOffsets.begin(), mesh.faceOffsets.begin() + nI + 1);
    std::vector<label> newVertices(mesh.faceVertices.begin(),
                                   mesh.faceVertices.begin() + mesh.faceOffsets[nI]);
    std::vector<label> newOwner(mesh.owner.begin(), mesh.owner.begin() + nI);
    std::vector<label> oldToNew(mesh.nFaces());
    for (label f = 0; f < nI; ++f) oldToNew[f] = f;
    for (label i = 0; i < nB; ++i)
    {
        const label f = nI + order[i];
        const auto fv = mesh.face(f);
        newVertices.insert(newVertices.end(), fv.begin(), fv.end());
        newOffsets.push_back(static_cast<label>(newVertices.size()));
        newOwner.push_back(mesh.owner[f]);
        oldToNew[f] = nI + i;
    }
    mesh.faceOffsets = std::move(newOffsets);
    mesh.faceVertices = std::move(newVertices);
    mesh.owner = std::move(newOwner);
    for (Zone& z : mesh.faceZones)
    {
        for (label& f : z.items) f = oldToNew[f];
    }

    std::vector<Patch> kept;
    for (label p = 0; p < nPatches; ++p)
    {
        const label size = count[p + 1] - count[p];
        if (size == 0) continue;
        Patch np = patches[p];
        np.start = nI + count[p];
        np.size = size;
        kept.push_back(np);
    }
    mesh.patches = std::move(kept);
}

std::vector<label> assignPatchesFromSurface(PolyMesh& mesh, const NearestSurface& surface,
                                            std::vector<SparsePatch>* sparse, double minCoverage)
{
    const TriSurface& s = surface.surface();
    std::vector<Patch> patches;
    for (const SurfacePatch& sp : s.patches)
    {
        Patch p;
        p.name = sp.name;
        p.type = sp.type.empty() ? "patch" : sp.type;
        patches.push_back(p);
    }
    if (patches.empty())
    {
        Patch p;
        p.name = "walls";
        p.type = "wall";
        patches.push_back(p);
    }
    std::vector<label> fp = nearestFacePatches(mesh, surface);
    for (label& p : fp) p = std::clamp<label>(p, 0, static_cast<label>(patches.size()) - 1);
    std::vector<char> used(patches.size(), 0);
    for (label p : fp) used[p] = 1;
    if (sparse)
    {
        sparse->clear();
        const label nI = mesh.nInternalFaces();
        std::vector<double> meshArea(patches.size(), 0.0), surfaceArea(patches.size(), 0.0);
        for (std::size_t b = 0; b < fp.size(); ++b)
        {
            Point cf;
            Vector sf;
            faceCentreAndArea(mesh.points, mesh.face(nI + static_cast<label>(b)), cf, sf);
            meshArea[fp[b]] += sf.norm();
        }
        for (label t = 0; t < s.nTriangles(); ++t)
        {
            const label p = t < static_cast<label>(s.trianglePatch.size()) ? s.trianglePatch[t] : 0;
            if (p >= 0 && p < static_cast<label>(patches.size())) surfaceArea[p] += s.area(t);
        }
        for (std::size_t p = 0; p < s.patches.size(); ++p)
        {
            if (!used[p] || surfaceArea[p] <= 0.0) continue;
            const double covered = meshArea[p] / surfaceArea[p];
            if (covered < minCoverage) sparse->push_back({static_cast<label>(p), covered});
        }
    }
    regroupBoundary(mesh, fp, patches);
    std::vector<label> unused;
    const std::vector<label> sizes = s.patchSizes();
    for (std::size_t p = 0; p < s.patches.size(); ++p)
    {
        if (!used[p] && p < sizes.size() && sizes[p] > 0) unused.push_back(static_cast<label>(p));
    }
    return unused;
}

std::string unusedPatchesMessage(const TriSurface& surface, const std::vector<label>& unused)
{
    if (unused.empty()) return {};
    const std::vector<label> sizes = surface.patchSizes();
    std::ostringstream os;
    os << unused.size() << " surface patch" << (unused.size() > 1 ? "es" : "")
       << " got no boundary face and " << (unused.size() > 1 ? "are" : "is") << " not in the mesh:";
    constexpr std::size_t shown = 10;
    for (std::size_t i = 0; i < std::min(shown, unused.size()); ++i)
        os << ' ' << surface.patches[unused[i]].name << " (" << sizes[unused[i]] << " triangles)";
    if (unused.size() > shown) os << " and " << unused.size() - shown << " more";
    os << ". Such a part is smaller than the cells next to it, outside the meshed region, or "
          "open or zero-thickness with the fluid on both sides; refine there, check "
          "locationInMesh, or close the part";
    return os.str();
}

std::string sparsePatchesMessage(const TriSurface& surface, const std::vector<SparsePatch>& sparse)
{
    if (sparse.empty()) return {};
    std::ostringstream os;
    os << sparse.size() << " surface patch" << (sparse.size() > 1 ? "es are" : " is")
       << " mostly not in the mesh (boundary faces over the patch's area):";
    constexpr std::size_t shown = 10;
    for (std::size_t i = 0; i < std::min(shown, sparse.size()); ++i)
        os << ' ' << surface.patches[sparse[i].patch].name << " (" << std::fixed
           << std::setprecision(1) << 100.0 * sparse[i].covered << " %)";
    if (sparse.size() > shown) os << " and " << sparse.size() - shown << " more";
    os << ". Such a part is open or zero-thickness with the fluid on both sides (a baffle is "
          "not made), lies mostly outside the meshed region or inside another part, or is "
          "finer than the cells there; close or thicken it, or refine there";
    return os.str();
}

void renameBoundary(PolyMesh& mesh,
                    const std::function<std::optional<PatchRename>(const std::string&)>& match,
                    const std::optional<std::string>& defaultName,
                    const std::optional<std::string>& defaultType)
{
    const label nI = mesh.nInternalFaces();
    std::vector<Patch> merged;
    std::map<std::string, label> byName;
    std::vector<label> facePatch(mesh.nBoundaryFaces(), 0);
    for (const Patch& p : mesh.patches)
    {
        std::string name = p.name;
        std::string type = p.type;
        if (const auto rule = match(p.name))
        {
            if (rule->newName) name = *rule->newName;
            if (rule->newType) type = *rule->newType;
        }
        else
        {
            if (defaultName) name = *defaultName;
            if (defaultType) type = *defaultType;
        }
        auto it = byName.find(name);
        label idx;
        if (it == byName.end())
        {
            idx = static_cast<label>(merged.size());
            byName[name] = idx;
            Patch np;
            np.name = name;
            np.type = type;
            np.inGroups = p.inGroups;
            merged.push_back(np);
        }
        else
        {
            idx = it->second;
        }
        for (label f = p.start; f < p.start + p.size; ++f) facePatch[f - nI] = idx;
    }
    regroupBoundary(mesh, facePatch, merged);
}
} // namespace pm
