#include "octree/OctreeSettings.hpp"

#include <algorithm>
#include <set>
#include <sstream>

#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"

namespace pm
{
namespace
{
std::string where(const Dictionary& d, const Entry* e)
{
    std::ostringstream os;
    os << (e ? e->file() : d.file());
    const int line = e ? e->line() : d.line();
    if (line > 0) os << ":" << line;
    return os.str();
}

[[noreturn]] void bad(const Dictionary& d, const std::string& keyword, const std::string& message)
{
    const Entry* e = d.find(keyword);
    fatalIn(e ? e->file() : d.file(), e ? e->line() : d.line(),
            "'" + d.name() + "::" + keyword + "': " + message);
}

double positive(const Dictionary& d, const std::string& keyword)
{
    const double v = d.get<double>(keyword);
    if (!(v > 0.0))
    {
        std::ostringstream os;
        os << "expected a positive length, found " << v;
        bad(d, keyword, os.str());
    }
    return v;
}

double nonNegative(const Dictionary& d, const std::string& keyword, double deflt)
{
    if (!d.found(keyword)) return deflt;
    const double v = d.get<double>(keyword);
    if (!(v >= 0.0))
    {
        std::ostringstream os;
        os << "expected a length >= 0, found " << v;
        bad(d, keyword, os.str());
    }
    return v;
}

Point point(const Dictionary& d, const std::string& keyword)
{
    const auto v = d.get<std::array<double, 3>>(keyword);
    return {v[0], v[1], v[2]};
}

// Warns about the entries of d that are not in `known`.
void warnUnknownEntries(const Dictionary& d, const std::set<std::string>& known)
{
    for (const Entry& e : d.entries())
    {
        if (!known.count(e.keyword()))
        {
            warning("unknown keyword '" + e.keyword() + "' in '" + d.name() + "' (" + where(d, &e) +
                    "): ignored");
        }
    }
}

SizeRequest readSize(const Dictionary& d, bool warnUnknown, std::set<std::string> extraKnown = {})
{
    SizeRequest s;
    const bool hasLevels = d.found("additionalRefinementLevels");
    const bool hasSize = d.found("cellSize");
    if (hasLevels)
    {
        const label n = d.get<label>("additionalRefinementLevels");
        if (n < 0) bad(d, "additionalRefinementLevels", "expected a number >= 0");
        s.additionalLevels = n;
    }
    if (hasSize) s.cellSize = positive(d, "cellSize");
    if (!hasLevels && !hasSize)
    {
        fatalIn(d.file(), d.line(),
                "'" + d.name() +
                    "': expected cellSize or additionalRefinementLevels, found neither");
    }
    s.thickness = nonNegative(d, "refinementThickness", 0.0);
    if (warnUnknown)
    {
        extraKnown.insert({"cellSize", "additionalRefinementLevels", "refinementThickness"});
        warnUnknownEntries(d, extraKnown);
    }
    return s;
}

// Relative to the case directory (cfMesh); if not there, in constant/triSurface.
std::filesystem::path resolve(const std::filesystem::path& caseDir, const std::string& name)
{
    const std::filesystem::path p(name);
    if (p.is_absolute()) return p;
    const std::filesystem::path inCase = caseDir / p;
    const std::filesystem::path inTriSurface = caseDir / "constant" / "triSurface" / p;
    if (!std::filesystem::exists(inCase) && std::filesystem::exists(inTriSurface))
        return inTriSurface;
    return inCase;
}

void mustExist(const Dictionary& d, const std::string& keyword, const std::filesystem::path& file)
{
    if (!std::filesystem::is_regular_file(file))
    {
        bad(d, keyword, "file '" + file.string() + "' does not exist");
    }
}

ObjectRefinement readObject(const Dictionary& d, const std::string& name, bool warnUnknown)
{
    ObjectRefinement o;
    o.name = name;
    const std::string type = d.get<std::string>("type");
    std::set<std::string> known{"type"};
    auto radiusOf = [&](const std::string& k)
    {
        const double r = d.get<double>(k);
        if (!(r >= 0.0))
        {
            std::ostringstream os;
            os << "expected a radius >= 0, found " << r;
            bad(d, k, os.str());
        }
        known.insert(k);
        return r;
    };
    if (type == "box")
    {
        o.type = ObjectRefinement::Type::box;
        o.centre = point(d, "centre");
        o.lengths = Vector(positive(d, "lengthX"), positive(d, "lengthY"), positive(d, "lengthZ"));
        known.insert({"centre", "lengthX", "lengthY", "lengthZ"});
    }
    else if (type == "sphere")
    {
        o.type = ObjectRefinement::Type::sphere;
        o.centre = point(d, "centre");
        o.radius = radiusOf("radius");
        known.insert("centre");
    }
    else if (type == "cone")
    {
        o.type = ObjectRefinement::Type::cone;
        o.p0 = point(d, "p0");
        o.p1 = point(d, "p1");
        o.radius0 = radiusOf("radius0");
        o.radius1 = radiusOf("radius1");
        known.insert({"p0", "p1"});
    }
    else if (type == "line")
    {
        o.type = ObjectRefinement::Type::line;
        o.p0 = point(d, "p0");
        o.p1 = point(d, "p1");
        known.insert({"p0", "p1"});
    }
    else if (type == "hollowCone")
    {
        o.type = ObjectRefinement::Type::hollowCone;
        o.p0 = point(d, "p0");
        o.p1 = point(d, "p1");
        o.radius0Inner = radiusOf("radius0_Inner");
        o.radius0 = radiusOf("radius0_Outer");
        o.radius1Inner = radiusOf("radius1_Inner");
        o.radius1 = radiusOf("radius1_Outer");
        known.insert({"p0", "p1"});
        if (o.radius0Inner > o.radius0 || o.radius1Inner > o.radius1)
        {
            fatalIn(d.file(), d.line(),
                    "'" + d.name() + "': an inner radius is larger than the outer radius");
        }
    }
    else
    {
        bad(d, "type",
            "unknown object type '" + type + "' (expected box, sphere, cone, line or hollowCone)");
    }
    if ((o.type == ObjectRefinement::Type::cone || o.type == ObjectRefinement::Type::line ||
         o.type == ObjectRefinement::Type::hollowCone) &&
        (o.p1 - o.p0).norm() <= 0.0 && o.type != ObjectRefinement::Type::line)
    {
        fatalIn(d.file(), d.line(), "'" + d.name() + "': p0 and p1 coincide");
    }
    o.size = readSize(d, warnUnknown, known);
    return o;
}

std::vector<FileRefinement> readFileRefinements(const Dictionary& meshDict,
                                                const std::string& keyword,
                                                const std::string& fileKeyword,
                                                const std::filesystem::path& caseDir,
                                                bool warnUnknown)
{
    std::vector<FileRefinement> out;
    const Dictionary* d = meshDict.findDict(keyword);
    if (!d)
    {
        if (meshDict.found(keyword)) bad(meshDict, keyword, "expected a dictionary");
        return out;
    }
    for (const Entry& e : d->entries())
    {
        if (!e.isDict())
        {
            fatalIn(e.file(), e.line(),
                    "'" + d->name() + "::" + e.keyword() + "': expected a dictionary");
        }
        const Dictionary& sd = e.dict();
        FileRefinement r;
        r.name = e.keyword();
        r.file = resolve(caseDir, sd.get<std::string>(fileKeyword));
        mustExist(sd, fileKeyword, r.file);
        r.size = readSize(sd, warnUnknown, {fileKeyword});
        out.push_back(std::move(r));
    }
    return out;
}

void readPatchRefinements(const Dictionary& meshDict, const std::string& keyword, bool warnUnknown,
                          std::vector<PatchRefinement>& out)
{
    const Dictionary* d = meshDict.findDict(keyword);
    if (!d)
    {
        if (meshDict.found(keyword)) bad(meshDict, keyword, "expected a dictionary");
        return;
    }
    for (const Entry& e : d->entries())
    {
        if (!e.isDict())
        {
            fatalIn(e.file(), e.line(),
                    "'" + d->name() + "::" + e.keyword() + "': expected a dictionary");
        }
        PatchRefinement r;
        r.pattern = e.keyword();
        r.size = readSize(e.dict(), warnUnknown);
        r.file = e.file();
        r.line = e.line();
        out.push_back(std::move(r));
    }
}

const Dictionary* optionalDict(const Dictionary& meshDict, const std::string& keyword)
{
    const Dictionary* d = meshDict.findDict(keyword);
    if (!d && meshDict.found(keyword)) bad(meshDict, keyword, "expected a dictionary");
    return d;
}
} // namespace

const std::vector<std::string>& octreeMeshDictKeywords()
{
    static const std::vector<std::string> k{"FoamFile",
                                            "surfaceFile",
                                            "maxCellSize",
                                            "minCellSize",
                                            "boundaryCellSize",
                                            "boundaryCellSizeRefinementThickness",
                                            "localRefinement",
                                            "patchCellSize",
                                            "subsetCellSize",
                                            "objectRefinements",
                                            "surfaceMeshRefinement",
                                            "edgeMeshRefinement",
                                            "curvatureRefinement",
                                            "proximityRefinement",
                                            "locationInMesh",
                                            "keepCellsIntersectingBoundary"};
    return k;
}

const std::vector<std::string>& laterStageMeshDictKeywords()
{
    static const std::vector<std::string> k{"boundaryLayers",
                                            "renameBoundary",
                                            "workflowControls",
                                            "meshQualitySettings",
                                            "enforceGeometryConstraints",
                                            "edgeFile",
                                            "boundaryFitting",
                                            "featureAngle",
                                            "followSurfaceCrossings"};
    return k;
}

void OctreeSettings::check() const
{
    auto fail = [&](const std::string& m) { fatalIn(source, 0, m); };
    if (!(maxCellSize > 0.0)) fail("maxCellSize must be positive");
    if (minCellSize)
    {
        if (!(*minCellSize > 0.0)) fail("minCellSize must be positive");
        if (*minCellSize > maxCellSize)
        {
            std::ostringstream os;
            os << "minCellSize " << *minCellSize << " is larger than maxCellSize " << maxCellSize;
            fail(os.str());
        }
    }
    if (boundaryCellSize && !(*boundaryCellSize > 0.0)) fail("boundaryCellSize must be positive");
    if (!(boundaryThickness >= 0.0)) fail("boundaryCellSizeRefinementThickness must be >= 0");
    auto checkSize = [&](const SizeRequest& s, const std::string& what)
    {
        if (s.cellSize <= 0.0 && s.additionalLevels < 0)
            fail(what + ": expected cellSize > 0 or additionalRefinementLevels >= 0");
        if (!(s.thickness >= 0.0)) fail(what + ": refinementThickness must be >= 0");
    };
    for (const auto& r : localRefinement) checkSize(r.size, "localRefinement " + r.pattern);
    for (const auto& o : objects)
    {
        checkSize(o.size, "objectRefinements " + o.name);
        if (o.radius < 0.0 || o.radius0 < 0.0 || o.radius1 < 0.0 || o.radius0Inner < 0.0 ||
            o.radius1Inner < 0.0)
        {
            fail("objectRefinements " + o.name + ": negative radius");
        }
        if (o.type == ObjectRefinement::Type::box && (o.lengths.array() <= 0.0).any())
            fail("objectRefinements " + o.name + ": box lengths must be positive");
    }
    for (const auto& r : surfaceRefinement) checkSize(r.size, "surfaceMeshRefinement " + r.name);
    for (const auto& r : edgeRefinement) checkSize(r.size, "edgeMeshRefinement " + r.name);
    if ((automatic.curvature || automatic.proximity) && !(automatic.minCellSize > 0.0))
        fail("automatic refinement needs a positive minCellSize");
    if (!(automatic.cellsPerRadius > 0.0)) fail("curvatureRefinement: cellsPerRadius must be > 0");
    if (!(automatic.cellsAcrossGap > 0.0)) fail("proximityRefinement: cellsAcrossGap must be > 0");
}

OctreeSettings readOctreeSettings(const Dictionary& meshDict, const std::filesystem::path& caseDir,
                                  bool warnUnknown)
{
    OctreeSettings s;
    s.source = meshDict.file().empty() ? std::string("meshDict") : meshDict.file();

    // Sizes first: a missing or bad maxCellSize is the most common mistake.
    s.maxCellSize = positive(meshDict, "maxCellSize");
    if (meshDict.found("minCellSize"))
    {
        s.minCellSize = positive(meshDict, "minCellSize");
        if (*s.minCellSize > s.maxCellSize)
        {
            std::ostringstream os;
            os << "minCellSize " << *s.minCellSize << " is larger than maxCellSize "
               << s.maxCellSize;
            bad(meshDict, "minCellSize", os.str());
        }
    }
    if (meshDict.found("boundaryCellSize"))
        s.boundaryCellSize = positive(meshDict, "boundaryCellSize");
    if (meshDict.found("boundaryCellSizeRefinementThickness"))
    {
        // cfMesh takes the magnitude; a negative value is more likely a typo, so say so.
        s.boundaryThickness = nonNegative(meshDict, "boundaryCellSizeRefinementThickness", 0.0);
    }

    // Refinement sources.
    readPatchRefinements(meshDict, "localRefinement", warnUnknown, s.localRefinement);
    readPatchRefinements(meshDict, "patchCellSize", warnUnknown, s.localRefinement);
    readPatchRefinements(meshDict, "subsetCellSize", warnUnknown, s.localRefinement);

    if (const Dictionary* d = optionalDict(meshDict, "objectRefinements"))
    {
        for (const Entry& e : d->entries())
        {
            if (!e.isDict())
            {
                fatalIn(e.file(), e.line(),
                        "'" + d->name() + "::" + e.keyword() + "': expected a dictionary");
            }
            s.objects.push_back(readObject(e.dict(), e.keyword(), warnUnknown));
        }
    }
    s.surfaceRefinement =
        readFileRefinements(meshDict, "surfaceMeshRefinement", "surfaceFile", caseDir, warnUnknown);
    s.edgeRefinement =
        readFileRefinements(meshDict, "edgeMeshRefinement", "edgeFile", caseDir, warnUnknown);

    // Automatic refinement: minCellSize switches it on (cfMesh); the dictionaries tune it.
    AutomaticRefinement& a = s.automatic;
    a.curvature = a.proximity = s.minCellSize.has_value();
    a.minCellSize = s.minCellSize.value_or(0.0);
    if (const Dictionary* d = optionalDict(meshDict, "curvatureRefinement"))
    {
        a.curvature = d->getOrDefault<bool>("enabled", true);
        a.cellsPerRadius = d->getOrDefault<double>("cellsPerRadius", a.cellsPerRadius);
        a.curvatureFeatureAngle = d->getOrDefault<double>("featureAngle", a.curvatureFeatureAngle);
        if (d->found("minCellSize")) a.minCellSize = positive(*d, "minCellSize");
        if (warnUnknown)
            warnUnknownEntries(*d, {"enabled", "cellsPerRadius", "featureAngle", "minCellSize"});
    }
    if (const Dictionary* d = optionalDict(meshDict, "proximityRefinement"))
    {
        a.proximity = d->getOrDefault<bool>("enabled", true);
        a.cellsAcrossGap = d->getOrDefault<double>("cellsAcrossGap", a.cellsAcrossGap);
        if (d->found("minCellSize") && a.minCellSize <= 0.0)
            a.minCellSize = positive(*d, "minCellSize");
        else if (d->found("minCellSize"))
            a.minCellSize = std::min(a.minCellSize, positive(*d, "minCellSize"));
        if (warnUnknown) warnUnknownEntries(*d, {"enabled", "cellsAcrossGap", "minCellSize"});
    }
    if ((a.curvature || a.proximity) && !(a.minCellSize > 0.0))
    {
        fatalIn(s.source, 0,
                "automatic refinement (curvatureRefinement/proximityRefinement) is enabled but "
                "no minCellSize is given (at top level or in the dictionary)");
    }
    if (a.minCellSize > s.maxCellSize) a.minCellSize = s.maxCellSize;

    if (meshDict.found("locationInMesh")) s.locationInMesh = point(meshDict, "locationInMesh");

    // The surface last, so size errors come first; it must exist before any work.
    const std::string surfaceName = meshDict.get<std::string>("surfaceFile");
    s.surfaceFile = resolve(caseDir, surfaceName);
    mustExist(meshDict, "surfaceFile", s.surfaceFile);

    if (warnUnknown)
    {
        const auto& mine = octreeMeshDictKeywords();
        const auto& later = laterStageMeshDictKeywords();
        static const std::set<std::string> unimplemented{
            "anisotropicSources", "checkForGluedMesh", "removeCellsIntersectingPatches",
            "keepCellsIntersectingPatches", "nonManifoldMeshing"};
        for (const Entry& e : meshDict.entries())
        {
            const std::string& k = e.keyword();
            if (unimplemented.count(k))
            {
                warning("meshDict keyword '" + k + "' (" + where(meshDict, &e) +
                        ") is not implemented by polyMesher: ignored");
            }
            else if (std::find(mine.begin(), mine.end(), k) == mine.end() &&
                     std::find(later.begin(), later.end(), k) == later.end())
            {
                warning("unknown meshDict keyword '" + k + "' (" + where(meshDict, &e) +
                        "): ignored");
            }
        }
        if (meshDict.found("keepCellsIntersectingBoundary") &&
            !meshDict.get<bool>("keepCellsIntersectingBoundary"))
        {
            warning("keepCellsIntersectingBoundary 0: polyMesher always keeps the layer of "
                    "leaves intersected by the surface (the template needs it)");
        }
    }
    s.check();
    return s;
}
} // namespace pm
