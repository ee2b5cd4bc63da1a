// surfaceGenerate: makes a tutorial's surface from system/surfaceGenerateDict: a list
// of parts (box, sphere, cylinder, torus, bentPipe, extrudedPolygon), optionally made dirty on
// purpose (holes, flipped triangles), written as one multi-patch surface.
#include <filesystem>

#include "core/ArgList.hpp"
#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfacePrimitives.hpp"

using namespace pm;

namespace
{
Point toPoint(const std::array<double, 3>& a)
{
    return {a[0], a[1], a[2]};
}

TriSurface makePart(const std::string& name, const Dictionary& d)
{
    const std::string type = d.get<std::string>("type");
    const std::string patch = d.getOrDefault<std::string>("patch", name);
    TriSurface part;
    if (type == "box")
    {
        part = makeBox(toPoint(d.get<std::array<double, 3>>("min")),
                       toPoint(d.get<std::array<double, 3>>("max")),
                       d.getOrDefault<label>("divisions", 1), patch,
                       d.getOrDefault<bool>("patchPerSide", false));
    }
    else if (type == "sphere")
    {
        part = makeSphere(toPoint(d.get<std::array<double, 3>>("centre")), d.get<double>("radius"),
                          d.getOrDefault<label>("levels", 3), patch);
    }
    else if (type == "cylinder")
    {
        part = makeCylinder(toPoint(d.get<std::array<double, 3>>("point0")),
                            toPoint(d.get<std::array<double, 3>>("point1")),
                            d.get<double>("radius"), d.getOrDefault<label>("segments", 48), patch);
    }
    else if (type == "torus")
    {
        part = makeTorus(toPoint(d.getOrDefault<std::array<double, 3>>("centre", {0, 0, 0})),
                         d.get<double>("majorRadius"), d.get<double>("minorRadius"),
                         d.getOrDefault<label>("majorSegments", 64),
                         d.getOrDefault<label>("minorSegments", 24), patch);
    }
    else if (type == "bentPipe")
    {
        part = makeBentPipe(d.get<double>("radius"), d.get<double>("legLength"),
                            d.get<double>("bendRadius"), d.getOrDefault<double>("bendAngle", 90.0),
                            d.getOrDefault<label>("segments", 48));
    }
    else if (type == "extrudedPolygon")
    {
        // outline: x-y points given as (x y 0) vectors.
        std::vector<std::array<double, 2>> outline;
        for (const auto& p : d.get<std::vector<std::array<double, 3>>>("outline"))
        {
            outline.push_back({p[0], p[1]});
        }
        part = makeExtrudedPolygon(outline, d.get<double>("z0"), d.get<double>("z1"), patch);
    }
    else
    {
        throw FatalError("part '" + name + "': unknown type '" + type +
                             "' (expected box, sphere, cylinder, torus, bentPipe or "
                             "extrudedPolygon)",
                         d.file(), d.line());
    }
    if (d.getOrDefault<bool>("flip", false)) flipAll(part);
    return part;
}
} // namespace

int main(int argc, char** argv)
{
    ArgList args("surfaceGenerate",
                 "Make a surface from the parts listed in system/surfaceGenerateDict");
    args.addOption("dict", "file", "dictionary to read (default: system/surfaceGenerateDict)");
    return runUtility(
        argc, argv, args,
        [](const ArgList& a)
        {
            const std::filesystem::path dictFile = a.option("dict").value_or(
                (a.caseDir() / "system" / "surfaceGenerateDict").string());
            const Dictionary dict = Dictionary::readFile(dictFile);
            const std::filesystem::path output = a.caseDir() / dict.get<std::string>("output");

            TriSurface surface;
            for (const Entry& e : dict.subDict("parts").entries())
            {
                TriSurface part = makePart(e.keyword(), e.dict());
                info() << "    part " << e.keyword() << ": " << part.nTriangles() << " triangles\n";
                appendSurface(surface, part);
            }
            if (const Dictionary* dirty = dict.findDict("dirty"))
            {
                const unsigned seed = dirty->getOrDefault<label>("seed", 1);
                const label nHoles = dirty->getOrDefault<label>("holes", 0);
                if (nHoles > 0)
                {
                    punchHoles(surface, nHoles, dirty->get<double>("holeRadius"), seed);
                }
                const double flipped = dirty->getOrDefault<double>("flipFraction", 0.0);
                if (flipped > 0) flipRandomTriangles(surface, flipped, seed + 1);
            }
            std::filesystem::create_directories(output.parent_path());
            writeSurface(output, surface);
            info() << "Wrote " << output.string() << ": " << surface.nPoints() << " points, "
                   << surface.nTriangles() << " triangles, " << surface.patches.size()
                   << " patches\n";
            return 0;
        });
}
