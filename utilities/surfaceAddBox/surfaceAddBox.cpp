// surfaceAddBox: puts an axis-aligned far-field box around a body surface (external
// flow), optionally merging more surfaces first, and writes the result. It prints a
// locationInMesh point between the body and the box, so the fluid region is chosen
// whatever the orientation of a dirty body surface.
#include <array>
#include <sstream>
#include <string>
#include <vector>

#include "core/ArgList.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfacePrimitives.hpp"

using namespace pm;

namespace
{
// "a,b,c" -> {"a", "b", "c"}
std::vector<std::string> splitList(const std::string& s)
{
    std::vector<std::string> out;
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

// "(a b c d e f)", "(a b c) (d e f)" or, with oneAllowed, a single number for all six.
std::array<double, 6> parseNumbers(const std::string& s, const std::string& what,
                                   bool oneAllowed = false)
{
    std::string t = s;
    for (char& c : t)
        if (c == '(' || c == ')' || c == ',') c = ' ';
    std::stringstream in(t);
    std::vector<double> v;
    double x;
    while (in >> x) v.push_back(x);
    if (!in.eof() || !(v.size() == 6 || (oneAllowed && v.size() == 1)))
        fatal(what + " '" + s + "': expected " + (oneAllowed ? "one number or " : "") + "six");
    std::array<double, 6> m;
    for (int i = 0; i < 6; ++i) m[i] = v.size() == 1 ? v[0] : v[i];
    return m;
}
} // namespace

int main(int argc, char** argv)
{
    ArgList args("surfaceAddBox",
                 "Add an axis-aligned far-field box around a surface (external flow)");
    args.addArgument("input", "body surface to read (stl, obj, fms, vtk, + .gz)");
    args.addArgument("output", "surface to write (body + box); the format follows the extension");
    args.addOption("add", "file,file", "more surfaces merged with the input before the box");
    args.addOption("margins", "m | (x0 x1 y0 y1 z0 z1)",
                   "box margins as fractions of the body's largest span (default 1)");
    args.addOption("bounds", "(x0 y0 z0) (x1 y1 z1)",
                   "the box itself, instead of margins (it may cut through the body)");
    args.addOption("patch", "name", "patch name of the box (default farField)");
    args.addOption("divisions", "n", "quads per box side and direction (default 1)");
    args.addFlag("patchPerSide", "one patch per box side: <patch>xMin ... <patch>zMax");
    args.addFlag("noBox", "only merge the surfaces (no box)");
    return runUtility(
        argc, argv, args,
        [](const ArgList& a)
        {
            TriSurface surface = readSurface(a.arguments().at(0));
            if (const auto more = a.option("add"))
            {
                for (const std::string& f : splitList(*more))
                {
                    const TriSurface part = readSurface(f);
                    info() << "    added " << f << ": " << part.nTriangles() << " triangles\n";
                    appendSurface(surface, part);
                }
                mergeCoincidentPoints(surface);
            }
            if (surface.nTriangles() == 0) fatal(a.arguments().at(0) + ": no triangles");
            const BoundBox body = surface.bounds();
            const Vector span = body.max - body.min;
            info() << "    body: " << surface.nTriangles() << " triangles, bounds ("
                   << body.min.transpose() << ") (" << body.max.transpose() << ")\n";
            if (!a.found("noBox"))
            {
                Point lo, hi;
                if (const auto b = a.option("bounds"))
                {
                    const std::array<double, 6> v = parseNumbers(*b, "-bounds");
                    lo = Point(v[0], v[1], v[2]);
                    hi = Point(v[3], v[4], v[5]);
                }
                else
                {
                    const std::array<double, 6> m =
                        parseNumbers(a.option("margins").value_or("1"), "-margins", true);
                    for (double mi : m)
                        if (!(mi > 0)) fatal("-margins: every margin must be positive");
                    const double L = span.maxCoeff();
                    lo = body.min - L * Vector(m[0], m[2], m[4]);
                    hi = body.max + L * Vector(m[1], m[3], m[5]);
                }
                const TriSurface box =
                    makeBox(lo, hi, static_cast<int>(a.optionLabel("divisions", 1)),
                            a.option("patch").value_or("farField"), a.found("patchPerSide"));
                appendSurface(surface, box);
                // On the side with the widest gap between the body's bounding box and the
                // box, halfway across it: outside the body, as far from both as possible.
                int side = 0; // 2 d + (0: below the body, 1: above)
                for (int k = 1; k < 6; ++k)
                {
                    auto gap = [&](int q)
                    { return q % 2 ? hi[q / 2] - body.max[q / 2] : body.min[q / 2] - lo[q / 2]; };
                    if (gap(k) > gap(side)) side = k;
                }
                Point inside = 0.5 * (body.min + body.max);
                const int d = side / 2;
                inside[d] = side % 2 ? 0.5 * (hi[d] + body.max[d]) : 0.5 * (lo[d] + body.min[d]);
                info() << "    far-field box (" << lo.transpose() << ") (" << hi.transpose()
                       << ")\n"
                       << "    locationInMesh (" << inside.transpose() << ");\n";
            }
            writeSurface(a.arguments().at(1), surface);
            info() << "Wrote " << a.arguments().at(1) << ": " << surface.nPoints() << " points, "
                   << surface.nTriangles() << " triangles, " << surface.patches.size()
                   << " patches\n";
            return 0;
        });
}
