// The Dictionary form of renameBoundary, apart so the core regrouping builds without
// the dictionary parser.
#include "core/Dictionary.hpp"
#include "fitting/PatchAssignment.hpp"

namespace pm
{
void renameBoundary(PolyMesh& mesh, const Dictionary& renameDict)
{
    std::optional<std::string> defaultName = renameDict.getOptional<std::string>("defaultName");
    std::optional<std::string> defaultType = renameDict.getOptional<std::string>("defaultType");
    const Dictionary* newNames = renameDict.findDict("newPatchNames");
    auto match = [&](const std::string& name) -> std::optional<PatchRename>
    {
        if (!newNames) return std::nullopt;
        const Entry* e = newNames->find(name);
        if (!e || !e->isDict()) return std::nullopt;
        const Dictionary& d = e->dict();
        PatchRename r;
        r.newName = d.getOptional<std::string>("newName");
        r.newType = d.getOptional<std::string>("type");
        if (!r.newType) r.newType = d.getOptional<std::string>("newType");
        return r;
    };
    renameBoundary(mesh, match, defaultName, defaultType);
}
} // namespace pm
