// File side of the octree: the .eMesh reader for edgeMeshRefinement, loading the
// refinement geometry named in the settings, and the VTK view of the leaves.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "octree/Octree.hpp"
#include "surface/SeamWelding.hpp"
#include "surface/SurfaceIO.hpp"

namespace pm
{
namespace
{
// Tokens of an OpenFOAM list file: numbers, words and ( ) { } ; with line numbers.
struct ListScanner
{
    std::string text;
    std::string file;
    std::size_t pos = 0;
    int line = 1;

    void skipSpace()
    {
        while (pos < text.size())
        {
            const char c = text[pos];
            if (c == '\n')
            {
                ++line;
                ++pos;
            }
            else if (std::isspace(static_cast<unsigned char>(c)))
            {
                ++pos;
            }
            else if (c == '/' && pos + 1 < text.size() && text[pos + 1] == '/')
            {
                while (pos < text.size() && text[pos] != '\n') ++pos;
            }
            else if (c == '/' && pos + 1 < text.size() && text[pos + 1] == '*')
            {
                pos += 2;
                while (pos + 1 < text.size() && !(text[pos] == '*' && text[pos + 1] == '/'))
                {
                    if (text[pos] == '\n') ++line;
                    ++pos;
                }
                pos += 2;
            }
            else
            {
                break;
            }
        }
    }
    bool atEnd()
    {
        skipSpace();
        return pos >= text.size();
    }
    std::string next()
    {
        skipSpace();
        if (pos >= text.size()) fatalIn(file, line, "unexpected end of file");
        const char c = text[pos];
        if (std::string("(){};").find(c) != std::string::npos)
        {
            ++pos;
            return std::string(1, c);
        }
        const std::size_t b = pos;
        while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos])) &&
               std::string("(){};").find(text[pos]) == std::string::npos)
            ++pos;
        return text.substr(b, pos - b);
    }
    std::string peek()
    {
        const std::size_t p = pos;
        const int l = line;
        std::string t = next();
        pos = p;
        line = l;
        return t;
    }
    void expect(const std::string& what)
    {
        const std::string t = next();
        if (t != what) fatalIn(file, line, "expected '" + what + "', found '" + t + "'");
    }
    double number()
    {
        const std::string t = next();
        char* end = nullptr;
        const double v = std::strtod(t.c_str(), &end);
        if (t.empty() || *end != '\0') fatalIn(file, line, "expected a number, found '" + t + "'");
        return v;
    }
    // "N ( item item ... )" or "( item ... )"; item() reads one element.
    template <class Item> void list(Item&& item)
    {
        long expected = -1;
        if (peek() != "(") expected = long(number());
        expect("(");
        long n = 0;
        while (peek() != ")")
        {
            item();
            ++n;
        }
        expect(")");
        if (expected >= 0 && n != expected)
        {
            std::ostringstream os;
            os << "list announces " << expected << " entries but has " << n;
            fatalIn(file, line, os.str());
        }
    }
};
} // namespace

EdgeMesh readEdgeMesh(const std::filesystem::path& file)
{
    if (!std::filesystem::is_regular_file(file))
        fatal("edge mesh file '" + file.string() + "' does not exist");
    ListScanner s{readFileBytes(file), file.string()};
    if (s.peek() == "FoamFile")
    {
        s.next();
        s.expect("{");
        int depth = 1;
        while (depth > 0)
        {
            const std::string t = s.next();
            if (t == "{") ++depth;
            if (t == "}") --depth;
        }
    }
    EdgeMesh em;
    s.list(
        [&]
        {
            s.expect("(");
            Point p;
            for (int d = 0; d < 3; ++d) p[d] = s.number();
            s.expect(")");
            em.points.push_back(p);
        });
    s.list(
        [&]
        {
            s.expect("(");
            const double a = s.number(), b = s.number();
            s.expect(")");
            const double np = double(em.points.size());
            if (a < 0 || b < 0 || a >= np || b >= np || a != std::floor(a) || b != std::floor(b))
            {
                std::ostringstream os;
                os << "edge " << em.edges.size() << " (" << a << " " << b
                   << ") refers to a point outside 0.." << em.points.size() - 1;
                fatalIn(s.file, s.line, os.str());
            }
            em.edges.push_back({label(a), label(b)});
        });
    if (!s.atEnd()) fatalIn(s.file, s.line, "unexpected text after the edge list");
    return em;
}

double finestCellSize(const OctreeSettings& settings)
{
    double finest = settings.maxCellSize;
    auto take = [&](const SizeRequest& r)
    {
        if (r.additionalLevels >= 0)
            finest = std::min(finest, settings.maxCellSize / std::ldexp(1.0, r.additionalLevels));
        else if (r.cellSize > 0.0)
            finest = std::min(finest, r.cellSize);
    };
    if (settings.boundaryCellSize) finest = std::min(finest, *settings.boundaryCellSize);
    for (const auto& r : settings.localRefinement) take(r.size);
    for (const auto& r : settings.objects) take(r.size);
    for (const auto& r : settings.surfaceRefinement) take(r.size);
    for (const auto& r : settings.edgeRefinement) take(r.size);
    if ((settings.automatic.curvature || settings.automatic.proximity) &&
        settings.automatic.minCellSize > 0.0)
        finest = std::min(finest, settings.automatic.minCellSize);
    if (settings.minCellSize) finest = std::max(finest, *settings.minCellSize);
    return finest;
}

TriSurface readMeshSurface(const OctreeSettings& settings)
{
    TriSurface s = readSurface(settings.surfaceFile);
    SeamWeldOptions o;
    o.maxGap = 0.1 * finestCellSize(settings);
    const SeamWeldResult w = weldOpenSeams(s, o);
    if (w.nWelded > 0)
        info() << "    welded " << w.nWelded << " points along open seams (cracks up to "
               << w.widestGap << " wide; a tenth of the finest cell, " << o.maxGap
               << ", is the most closed): open edges " << w.nOpenEdgesBefore << " -> "
               << w.nOpenEdgesAfter << "\n";
    return s;
}

RefinementGeometry loadRefinementGeometry(const OctreeSettings& settings)
{
    RefinementGeometry g;
    for (const FileRefinement& r : settings.surfaceRefinement)
        g.surfaces.push_back(readSurface(r.file));
    for (const FileRefinement& r : settings.edgeRefinement)
        g.edgeMeshes.push_back(readEdgeMesh(r.file));
    return g;
}

void writeOctreeVTK(const OctreeLeaves& leaves, const std::filesystem::path& file)
{
    std::ostringstream os;
    os.precision(12);
    const std::size_t n = leaves.leaves.size();
    os << "# vtk DataFile Version 3.0\npolyMesher octree leaves\nASCII\nDATASET UNSTRUCTURED_GRID\n"
       << "POINTS " << 8 * n << " double\n";
    for (const LeafCoord& c : leaves.leaves)
    {
        const BoundBox b = leaves.leafBox(c);
        for (int v = 0; v < 8; ++v)
        {
            os << ((v & 1) ? b.max.x() : b.min.x()) << ' ' << ((v & 2) ? b.max.y() : b.min.y())
               << ' ' << ((v & 4) ? b.max.z() : b.min.z()) << '\n';
        }
    }
    os << "CELLS " << n << ' ' << 9 * n << '\n';
    for (std::size_t a = 0; a < n; ++a)
    {
        os << 8;
        for (int v = 0; v < 8; ++v) os << ' ' << 8 * a + v;
        os << '\n';
    }
    os << "CELL_TYPES " << n << '\n';
    for (std::size_t a = 0; a < n; ++a) os << "11\n"; // VTK_VOXEL
    os << "CELL_DATA " << n << "\nSCALARS level int 1\nLOOKUP_TABLE default\n";
    for (const LeafCoord& c : leaves.leaves) os << int(c.level) << '\n';
    os << "SCALARS status int 1\nLOOKUP_TABLE default\n";
    for (std::size_t a = 0; a < n; ++a)
        os << (a < leaves.status.size() ? int(leaves.status[a]) : 0) << '\n';
    writeFileAtomically(file, os.str());
}
} // namespace pm
