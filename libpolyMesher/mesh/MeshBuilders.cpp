#include "mesh/MeshBuilders.hpp"

#include <array>

#include "core/Error.hpp"

namespace pm
{
PolyMesh makeBoxMesh(label nx, label ny, label nz, const BoundBox& box)
{
    if (nx < 1 || ny < 1 || nz < 1) fatal("makeBoxMesh: every cell count must be at least 1");
    PolyMesh mesh;
    const label px = nx + 1, py = ny + 1;
    auto pointId = [&](label i, label j, label k) { return i + px * (j + py * k); };
    auto cellId = [&](label i, label j, label k) { return i + nx * (j + ny * k); };
    const Vector d = box.span();
    for (label k = 0; k <= nz; ++k)
        for (label j = 0; j <= ny; ++j)
            for (label i = 0; i <= nx; ++i)
                mesh.points.emplace_back(box.min.x() + d.x() * i / nx, box.min.y() + d.y() * j / ny,
                                         box.min.z() + d.z() * k / nz);

    // The face on the plane normal to `axis` through point (i,j,k), with its normal
    // along +axis (or -axis when flipped).
    auto face = [&](int axis, label i, label j, label k, bool flip)
    {
        std::array<label, 4> v;
        if (axis == 0)
            v = {pointId(i, j, k), pointId(i, j + 1, k), pointId(i, j + 1, k + 1),
                 pointId(i, j, k + 1)};
        else if (axis == 1)
            v = {pointId(i, j, k), pointId(i, j, k + 1), pointId(i + 1, j, k + 1),
                 pointId(i + 1, j, k)};
        else
            v = {pointId(i, j, k), pointId(i + 1, j, k), pointId(i + 1, j + 1, k),
                 pointId(i, j + 1, k)};
        if (flip) std::swap(v[1], v[3]);
        return v;
    };

    // Internal faces: per cell in order, towards +x, +y, +z (increasing neighbour).
    for (label k = 0; k < nz; ++k)
        for (label j = 0; j < ny; ++j)
            for (label i = 0; i < nx; ++i)
            {
                const label c = cellId(i, j, k);
                if (i + 1 < nx) mesh.addFace(face(0, i + 1, j, k, false), c, cellId(i + 1, j, k));
                if (j + 1 < ny) mesh.addFace(face(1, i, j + 1, k, false), c, cellId(i, j + 1, k));
                if (k + 1 < nz) mesh.addFace(face(2, i, j, k + 1, false), c, cellId(i, j, k + 1));
            }
    auto addPatch = [&](const char* name, auto&& loop)
    {
        Patch p;
        p.name = name;
        p.start = mesh.nFaces();
        loop();
        p.size = mesh.nFaces() - p.start;
        mesh.patches.push_back(p);
    };
    addPatch("xMin",
             [&]
             {
                 for (label k = 0; k < nz; ++k)
                     for (label j = 0; j < ny; ++j)
                         mesh.addFace(face(0, 0, j, k, true), cellId(0, j, k), -1);
             });
    addPatch("xMax",
             [&]
             {
                 for (label k = 0; k < nz; ++k)
                     for (label j = 0; j < ny; ++j)
                         mesh.addFace(face(0, nx, j, k, false), cellId(nx - 1, j, k), -1);
             });
    addPatch("yMin",
             [&]
             {
                 for (label k = 0; k < nz; ++k)
                     for (label i = 0; i < nx; ++i)
                         mesh.addFace(face(1, i, 0, k, true), cellId(i, 0, k), -1);
             });
    addPatch("yMax",
             [&]
             {
                 for (label k = 0; k < nz; ++k)
                     for (label i = 0; i < nx; ++i)
                         mesh.addFace(face(1, i, ny, k, false), cellId(i, ny - 1, k), -1);
             });
    addPatch("zMin",
             [&]
             {
                 for (label j = 0; j < ny; ++j)
                     for (label i = 0; i < nx; ++i)
                         mesh.addFace(face(2, i, j, 0, true), cellId(i, j, 0), -1);
             });
    addPatch("zMax",
             [&]
             {
                 for (label j = 0; j < ny; ++j)
                     for (label i = 0; i < nx; ++i)
                         mesh.addFace(face(2, i, j, nz, false), cellId(i, j, nz - 1), -1);
             });
    mesh.setNCells(nx * ny * nz);
    return mesh;
}
} // namespace pm
