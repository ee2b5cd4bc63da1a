#!/usr/bin/env python3
"""Dirty variants of clean surfaces, as CAD exports make them, each meshed by polyMesher and
judged by OpenFOAM's own checkMesh.

Bases: the sphereInBox tutorial (external, surfaceGenerate; no locationInMesh), the
machinedPart tutorial's T-block (internal, surfaceGenerate), OpenFOAM's flange (internal) and
motorBike (external, in a far-field box) read by path from Debian's openfoam-examples. Each
variant changes the base's triangles (and the meshDict where sizes or positions must follow),
writes STL, runs polyMesher with a timeout and, when it wrote a mesh, /usr/bin/checkMesh. One
markdown row per variant: exit status, verdict, cells, max/avg non-orthogonality, points off
the surface (fidelity line), warnings, patches with under half of their clean face count, and
a judgement against what the variant should give. Everything is written under the work dir.

    bench/robustness/dirty.py [-bin build/bin] [-work /tmp/pm_dirty] [-only base/variant,base]
                              [-timeout s] [-list]
"""
import argparse
import gzip
import math
import os
import random
import re
import shutil
import signal
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
EX = "/usr/share/doc/openfoam-examples/examples"
GEO = EX + "/resources/geometry"

CONTROLDICT = """FoamFile
{
    version 2.0; format ascii; class dictionary; location "system"; object controlDict;
}
application simpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime 1;
deltaT 1; writeControl timeStep; writeInterval 1; writeFormat binary; writePrecision 12;
writeCompression off; timeFormat general; runTimeModifiable false;
"""

HEADER = """FoamFile
{
    version 2.0; format ascii; class dictionary; location "system"; object meshDict;
}
"""


# ---------------------------------------------------------------------------------------
# Surfaces: a list of (patch, (p0, p1, p2)) with points as 3-tuples.

def opener(path):
    return gzip.open(path, "rt", errors="replace") if path.endswith(".gz") else \
        open(path, errors="replace")


def readStlAscii(path):
    tris, patch, loop = [], "patch0", []
    with opener(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            k = w[0].lower()
            if k == "solid":
                patch = w[1] if len(w) > 1 else "patch0"
            elif k == "vertex":
                loop.append(tuple(float(x) for x in w[1:4]))
            elif k == "endloop":
                tris.append((patch, tuple(loop)))
                loop = []
    return tris


def readObj(path):
    pts, tris, patch = [], [], "patch0"
    with opener(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "v":
                pts.append(tuple(float(x) for x in w[1:4]))
            elif w[0] in ("g", "o") and len(w) > 1:
                patch = w[1]
            elif w[0] == "f":
                ids = [int(x.split("/")[0]) for x in w[1:]]
                ids = [i - 1 if i > 0 else len(pts) + i for i in ids]
                for j in range(1, len(ids) - 1):  # fan: OBJ faces may be polygons
                    tris.append((patch, (pts[ids[0]], pts[ids[j]], pts[ids[j + 1]])))
    return tris


def writeStl(tris, path, binary=False, blocks=None):
    """ASCII: one solid per patch run in order (blocks: a list of (name, triangles) written
    as given, names may repeat). Binary: one unnamed solid (STL binary has no names)."""
    if binary:
        with open(path, "wb") as f:
            f.write(b"dirty.py binary STL".ljust(80, b" "))
            f.write(struct.pack("<I", len(tris)))
            for _, t in tris:
                n = normal(t)
                f.write(struct.pack("<12fH", *n, *t[0], *t[1], *t[2], 0))
        return
    if blocks is None:
        blocks, cur = [], None
        for p, t in tris:
            if cur is None or cur[0] != p:
                cur = (p, [])
                blocks.append(cur)
            cur[1].append(t)
    with open(path, "w") as f:
        for name, ts in blocks:
            f.write("solid %s\n" % name)
            for t in ts:
                n = normal(t)
                f.write("  facet normal %.9g %.9g %.9g\n    outer loop\n" % n)
                for p in t:
                    f.write("      vertex %.12g %.12g %.12g\n" % p)
                f.write("    endloop\n  endfacet\n")
            f.write("endsolid %s\n" % name)


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normal(t):
    n = cross(sub(t[1], t[0]), sub(t[2], t[0]))
    m = math.sqrt(n[0] ** 2 + n[1] ** 2 + n[2] ** 2)
    return (0.0, 0.0, 0.0) if m == 0 else (n[0] / m, n[1] / m, n[2] / m)


def centroid(t):
    return tuple((t[0][i] + t[1][i] + t[2][i]) / 3 for i in range(3))


def bounds(tris):
    lo = [min(p[i] for _, t in tris for p in t) for i in range(3)]
    hi = [max(p[i] for _, t in tris for p in t) for i in range(3)]
    return lo, hi


def boxTris(lo, hi, patch, n=2, inward=False):
    """An axis-aligned box, n x n squares a side, normals out of the box (in: inward)."""
    tris = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side, val in ((0, lo[axis]), (1, hi[axis])):
            for i in range(n):
                for j in range(n):
                    def P(a, b):
                        p = [0.0] * 3
                        p[axis] = val
                        p[u] = lo[u] + (hi[u] - lo[u]) * a / n
                        p[v] = lo[v] + (hi[v] - lo[v]) * b / n
                        return tuple(p)
                    q = [P(i, j), P(i + 1, j), P(i + 1, j + 1), P(i, j + 1)]
                    # u x v is +axis: counter-clockwise in (u, v) faces +axis.
                    out = side == 1
                    if out == (not inward):
                        tris += [(patch, (q[0], q[1], q[2])), (patch, (q[0], q[2], q[3]))]
                    else:
                        tris += [(patch, (q[0], q[2], q[1])), (patch, (q[0], q[3], q[2]))]
    return tris


# ---------------------------------------------------------------------------------------
# Bases. Each gives the triangles, the body patches (what the variants dirty), the body's
# size L, the body's cell size h and the meshDict as a dict of entries (text values).

def generated(tutorial, work, binDir):
    """Runs surfaceGenerate on a copy of a tutorial's system/ and reads its surface."""
    d = os.path.join(work, "_gen_" + tutorial)
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(os.path.join(REPO, "tutorials", tutorial, "system"),
                    os.path.join(d, "system"))
    os.makedirs(os.path.join(d, "constant", "triSurface"))
    subprocess.run([os.path.join(binDir, "surfaceGenerate"), "-case", d], check=True,
                   stdout=subprocess.DEVNULL)
    stl = [f for f in os.listdir(os.path.join(d, "constant", "triSurface"))
           if f.endswith(".stl")][0]
    return readStlAscii(os.path.join(d, "constant", "triSurface", stl))


def baseSphere(work, binDir):
    tris = generated("sphereInBox", work, binDir)
    md = dict(maxCellSize=0.4,
              localRefinement="{ sphere { cellSize 0.08; refinementThickness 0.2; } }",
              objectRefinements="{ wake { type box; centre (2.5 0 0); lengthX 5; lengthY 1.5;"
                                " lengthZ 1.5; cellSize 0.2; } }")
    return dict(tris=tris, body={"sphere"}, L=1.0, h=0.08, md=md, loc=(-2.0, 0.1, 0.1),
                external=True)


def basePart(work, binDir):
    tris = generated("machinedPart", work, binDir)
    md = dict(maxCellSize=0.1, boundaryCellSize=0.05, featureAngle=45)
    return dict(tris=tris, body={p for p, _ in tris}, L=3.0, h=0.05, md=md,
                loc=(0.5, 0.5, 0.5), external=False)


def baseFlange(work, binDir):
    tris = readStlAscii(GEO + "/flange.stl.gz")
    lo, hi = bounds(tris)
    return dict(tris=tris, body={p for p, _ in tris}, L=max(h - l for l, h in zip(lo, hi)),
                h=0.0008, md=dict(maxCellSize=0.0008), loc=None, external=False)


def baseMotorBike(work, binDir):
    body = readObj(GEO + "/motorBike.obj.gz")
    lo, hi = bounds(body)
    L = max(h - l for l, h in zip(lo, hi))
    m = (1, 2, 1, 1, 0.2, 1)  # x-, x+, y-, y+, z-, z+ in units of L (as the sweep)
    blo = (lo[0] - m[0] * L, lo[1] - m[2] * L, lo[2] - m[4] * L)
    bhi = (hi[0] + m[1] * L, hi[1] + m[3] * L, hi[2] + m[5] * L)
    tris = body + boxTris(blo, bhi, "farField")
    md = dict(maxCellSize=0.4, localRefinement='{ "(?!farField).*" { cellSize 0.025; } }')
    loc = (lo[0] - 0.5 * L, 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]))
    return dict(tris=tris, body={p for p, _ in body}, L=L, h=0.025, md=md, loc=loc,
                external=True, locAlways=True)


BASES = dict(sphere=baseSphere, part=basePart, flange=baseFlange, motorBike=baseMotorBike)


# ---------------------------------------------------------------------------------------
# Variants: f(base, rng) -> (triangles, meshDict changes, writer options, expectation).
# Expectation: "ok" (Mesh OK, clean patches kept, few points off), "warn" (a clear warning
# is the right answer: a hole wider than the cells leaks), "fail" (broken input: non-zero
# exit, a message, no polyMesh).

def isBody(b, p):
    return p in b["body"]


def vFlip(frac):
    def f(b, rng):
        out = []
        for p, t in b["tris"]:
            if isBody(b, p) and rng.random() < frac:
                t = (t[0], t[2], t[1])
            out.append((p, t))
        return out, {}, {}, "ok"
    return f


def vFlipAll(b, rng):
    """Every normal reversed. Internal: one closed region, meshed all the same. External: by
    the orientation only the body's inside is the domain; without locationInMesh that is
    what is meshed, and the right answer is a warning that the far field is not."""
    out = [(p, (t[0], t[2], t[1])) for p, t in b["tris"]]
    return out, {}, {}, "warn" if b["external"] and not b.get("locAlways") else "ok"


def vDupTris(b, rng):
    out = []
    for p, t in b["tris"]:
        out.append((p, t))
        if isBody(b, p) and rng.random() < 0.1:
            out.append((p, t))
    return out, {}, {}, "ok"


def vDupOffset(b, rng):
    """The body again, shifted by 1e-3 of its size (an assembly exported twice)."""
    d = 1e-3 * b["L"]
    extra = [(p, tuple(add(q, (d, 0.5 * d, 0.0)) for q in t)) for p, t in b["tris"]
             if isBody(b, p)]
    return b["tris"] + extra, {}, {}, "ok"


def vJitter(b, rng):
    """Every triangle with its own corners, each moved by up to 1e-4 of the body's size:
    no vertex is welded, so the tessellation has hairline gaps everywhere."""
    e = 1e-4 * b["L"]
    out = []
    for p, t in b["tris"]:
        if isBody(b, p):
            t = tuple(add(q, (rng.uniform(-e, e), rng.uniform(-e, e), rng.uniform(-e, e)))
                      for q in t)
        out.append((p, t))
    return out, {}, {}, "ok"


def vSlit(b, rng):
    """The body's triangles beyond its mid x in the upper half in y shifted by 1e-3 of the
    size along x: a slit (an unwelded seam) along the edges at mid x."""
    lo, hi = bounds([x for x in b["tris"] if isBody(b, x[0])])
    cx, cy = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
    d = 1e-3 * b["L"]
    out = []
    for p, t in b["tris"]:
        c = centroid(t)
        if isBody(b, p) and c[0] > cx and c[1] > cy:
            t = tuple(add(q, (d, 0.0, 0.0)) for q in t)
        out.append((p, t))
    return out, {}, {}, "ok"


def vTJunction(b, rng):
    """A fifth of the body's triangles split at the middle of one edge into two; the
    neighbour across that edge is not split (a T-junction)."""
    out = []
    for p, t in b["tris"]:
        if isBody(b, p) and rng.random() < 0.2:
            k = rng.randrange(3)
            a, c, e = t[k], t[(k + 1) % 3], t[(k + 2) % 3]
            m = mul(add(a, c), 0.5)
            out += [(p, (a, m, e)), (p, (m, c, e))]
        else:
            out.append((p, t))
    return out, {}, {}, "ok"


def bodyTriangles(b):
    return [i for i, (p, _) in enumerate(b["tris"]) if isBody(b, p)]


def vHole(radiusInCells, expect):
    def f(b, rng):
        """A hole of radius r (in body cell sizes) at a random body triangle: the triangles
        whose centroid is within r deleted, or, where that triangle is larger than the hole,
        a triangle of radius r cut out of its middle (a ring of six triangles is left)."""
        ids = bodyTriangles(b)
        i0 = ids[rng.randrange(len(ids))]
        r = radiusInCells * b["h"]
        t0 = b["tris"][i0][1]
        g = centroid(t0)
        far = max(math.dist(g, q) for q in t0)
        area = 0.5 * math.sqrt(sum(x * x for x in cross(sub(t0[1], t0[0]), sub(t0[2], t0[0]))))
        perimeter = sum(math.dist(t0[k], t0[(k + 1) % 3]) for k in range(3))
        if 2 * area / perimeter > r:  # inradius larger than the hole
            k = r / far
            a, bb, c = t0
            a2, b2, c2 = (add(g, mul(sub(q, g), k)) for q in t0)
            p = b["tris"][i0][0]
            ring = [(a, bb, b2), (a, b2, a2), (bb, c, c2), (bb, c2, b2), (c, a, a2), (c, a2, c2)]
            out = [x for i, x in enumerate(b["tris"]) if i != i0] + [(p, t) for t in ring]
            return out, {}, {}, expect
        drop = {i for i in ids
                if math.dist(centroid(b["tris"][i][1]), g) < r} | {i0}
        out = [x for i, x in enumerate(b["tris"]) if i not in drop]
        return out, {}, {}, expect
    return f


def vDegenerate(b, rng):
    """Zero-area and needle triangles: a tenth of the body's triangles split at a point on an
    edge (a zero-area sliver and two halves) or at a point 1e-7 of the edge inside it (a
    needle), and collapsed triangles (two equal corners) added."""
    out = []
    for p, t in b["tris"]:
        if isBody(b, p) and rng.random() < 0.1:
            a, c, e = t
            if rng.random() < 0.5:
                q = add(mul(a, 0.5), mul(c, 0.5))  # on edge a-c: (a, c, q) has no area
            else:
                q = add(add(mul(a, 0.5), mul(c, 0.5)), mul(sub(e, mul(add(a, c), 0.5)), 1e-7))
            out += [(p, (a, c, q)), (p, (c, e, q)), (p, (e, a, q))]
            out.append((p, (a, a, c)))
        else:
            out.append((p, t))
    return out, {}, {}, "ok"


def vFin(b, rng):
    """A zero-thickness plate (patch fin) stuck half into the body, half in the fluid."""
    lo, hi = bounds([x for x in b["tris"] if isBody(b, x[0])])
    c = [0.5 * (lo[i] + hi[i]) for i in range(3)]
    L = b["L"]
    if b["external"]:
        # From the body's centre out beyond it along +y, in the x-y plane at z = c.
        x0, x1, y0, y1, z = c[0] - 0.2 * L, c[0] + 0.2 * L, c[1], hi[1] + 0.5 * L, c[2] + 1e-3 * L
    else:
        # Internal: from inside the fluid through the wall into the solid outside.
        x0, x1 = c[0] - 0.1 * L, c[0] + 0.1 * L
        y0, y1, z = lo[1] + 0.05 * L, lo[1] - 0.1 * L, c[2] + 1e-3 * L
    n = 6
    out = list(b["tris"])
    for i in range(n):
        for j in range(n):
            def P(a, bb):
                return (x0 + (x1 - x0) * a / n, y0 + (y1 - y0) * bb / n, z)
            out += [("fin", (P(i, j), P(i + 1, j), P(i + 1, j + 1))),
                    ("fin", (P(i, j), P(i + 1, j + 1), P(i, j + 1)))]
    return out, everyBodyRefined(b), {}, "ok"


def vTouching(b, rng):
    """External: two blocks touching face to face (differently triangulated coincident
    faces, CAD normals out of each) in the wake. Internal: a second block on the body's
    +z face, the union the domain (normals into the fluid as the base's)."""
    out = list(b["tris"])
    lo, hi = bounds([x for x in b["tris"] if isBody(b, x[0])])
    L = b["L"]
    if b["external"]:
        a0 = (hi[0] + 1.0 * L, lo[1], lo[2])
        a1 = (hi[0] + 1.6 * L, hi[1], hi[2])
        b1 = (hi[0] + 2.4 * L, hi[1] - 0.2 * L, hi[2] - 0.2 * L)
        out += boxTris(a0, a1, "blockA", 4) + boxTris((a1[0], lo[1] + 0.2 * L, lo[2] + 0.2 * L),
                                                     b1, "blockB", 5)
        return out, dict(everyBodyRefined(b), _expect=["blockA", "blockB"]), {}, "ok"
    # Orientation of the base's normals: the sign of the enclosed volume.
    vol = sum(dot6(t) for p, t in b["tris"] if isBody(b, p))
    inward = vol < 0
    h = hi[2] - lo[2]
    out += boxTris((lo[0] + 0.1 * L, lo[1] + 0.1 * L, hi[2]),
                   (lo[0] + 0.3 * L, lo[1] + 0.2 * L, hi[2] + h), "blockB", 5, inward=inward)
    return out, {"_expect": ["blockB"]}, {}, "ok"


def everyBodyRefined(b):
    """External bases: the body's cell size on every patch but the far field's."""
    if not b["external"]:
        return {}
    return {"localRefinement": '{ "(?!farField).*" { cellSize %g; } }' % b["h"]}


def dot6(t):
    a, b, c = t
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))


def vCrossBox(b, rng):
    """The body moved so that the far-field box's +y side cuts it through its middle."""
    far = [x for x in b["tris"] if not isBody(b, x[0])]
    lo, hi = bounds(far)
    blo, bhi = bounds([x for x in b["tris"] if isBody(b, x[0])])
    dy = hi[1] - 0.5 * (blo[1] + bhi[1])
    out = [(p, tuple(add(q, (0.0, dy, 0.0)) for q in t)) if isBody(b, p) else (p, t)
           for p, t in b["tris"]]
    # Half the body is outside: its patch keeps about half its faces.
    return out, {"objectRefinements": None, "_names": False, "_expect": sorted(b["body"])}, {}, \
        "ok"


def vScale(s):
    def f(b, rng):
        out = [(p, tuple(mul(q, s) for q in t)) for p, t in b["tris"]]
        return out, {"_scale": s}, {}, "ok"
    return f


def vOffset(d):
    def f(b, rng):
        out = [(p, tuple(add(q, (d, d, d)) for q in t)) for p, t in b["tris"]]
        return out, {"_offset": d}, {}, "ok"
    return f


def vLoc(inner):
    """Another variant with the base's locationInMesh given."""
    def f(b, rng):
        tris, md, w, e = inner(b, rng)
        md = dict(md, _loc=True)
        return tris, md, w, e
    return f


def vClean(b, rng):
    return b["tris"], {}, {}, "ok"


def vBinary(b, rng):
    """Binary STL: one patch (binary STL has no names), so the body's size by
    boundaryCellSize (internal) or a box round the body at twice its size (external)."""
    if not b["external"]:
        return b["tris"], {"boundaryCellSize": b["h"], "_names": False}, {"binary": True}, "ok"
    lo, hi = bounds([x for x in b["tris"] if isBody(b, x[0])])
    c = [0.5 * (lo[i] + hi[i]) for i in range(3)]
    e = [1.2 * (hi[i] - lo[i]) for i in range(3)]
    box = ("{ body { type box; centre (%.9g %.9g %.9g); lengthX %.9g; lengthY %.9g; "
           "lengthZ %.9g; cellSize %g; } }" % (*c, *e, 2 * b["h"]))
    return b["tris"], {"localRefinement": None, "objectRefinements": box, "_names": False}, \
        {"binary": True}, "ok"


def vMultiSolid(b, rng):
    """Each patch split into three solid blocks, written interleaved with the other patches'
    blocks, so names repeat through the file."""
    byPatch = {}
    for p, t in b["tris"]:
        byPatch.setdefault(p, []).append(t)
    blocks = []
    for k in range(3):
        for p, ts in byPatch.items():
            part = ts[k::3]
            if part:
                blocks.append((p, part))
    return b["tris"], {}, {"blocks": blocks}, "ok"


def vEmpty(b, rng):
    return [], {}, {"raw": b""}, "fail"


def vTruncatedBinary(b, rng):
    tmp = bytearray(b"dirty.py binary STL".ljust(80, b" "))
    tmp += struct.pack("<I", 1000) + bytes(50 * 10)
    return [], {}, {"raw": bytes(tmp)}, "fail"


def vTruncatedAscii(b, rng):
    return b["tris"], {}, {"truncate": 0.5}, "fail"


def vNaN(b, rng):
    out = list(b["tris"])
    p, t = out[5]
    out[5] = (p, ((float("nan"), t[0][1], t[0][2]), t[1], t[2]))
    return out, {}, {}, "fail"


def vOpenPlate(b, rng):
    """Only a plate: no closed region to mesh."""
    return [("plate", ((0, 0, 0), (1, 0, 0), (1, 1, 0))),
            ("plate", ((0, 0, 0), (1, 1, 0), (0, 1, 0)))], {"localRefinement": None,
                                                            "objectRefinements": None}, {}, \
        "fail"


COMMON = [
    ("clean", vClean), ("flip10", vFlip(0.1)), ("flipAll", vFlipAll), ("dupTris", vDupTris),
    ("dupOffset", vDupOffset), ("jitter", vJitter), ("slit", vSlit), ("tJunction", vTJunction),
    ("holeSmall", vHole(0.6, "ok")), ("holeLarge", vHole(3.0, "warn")),
    ("degenerate", vDegenerate), ("fin", vFin), ("touching", vTouching),
    ("mm", vScale(1000.0)), ("offset1e5", vOffset(1e5)), ("binary", vBinary),
    ("multiSolid", vMultiSolid),
]
VARIANTS = dict(
    sphere=COMMON + [
        ("clean+loc", vLoc(vClean)), ("flipBody", vFlip(1.0)), ("flipBody+loc", vLoc(vFlip(1.0))),
        ("flip10+loc", vLoc(vFlip(0.1))), ("holeLarge+loc", vLoc(vHole(3.0, "warn"))),
        ("crossBox", vCrossBox), ("mm+loc", vLoc(vScale(1000.0))),
        ("offset1e5+loc", vLoc(vOffset(1e5))),
        ("empty", vEmpty), ("truncatedBinary", vTruncatedBinary),
        ("truncatedAscii", vTruncatedAscii), ("nan", vNaN), ("openPlate", vOpenPlate)],
    part=COMMON,
    flange=[("clean", vClean), ("flip10", vFlip(0.1)), ("jitter", vJitter),
            ("tJunction", vTJunction), ("holeSmall", vHole(0.6, "ok")),
            ("degenerate", vDegenerate), ("mm", vScale(1000.0)), ("binary", vBinary),
            ("multiSolid", vMultiSolid)],
    motorBike=[("clean", vClean), ("flipAll", vFlipAll), ("mm", vScale(1000.0)),
               ("binary", vBinary), ("jitter", vJitter)],
)


# ---------------------------------------------------------------------------------------

def scaleDictText(text, s, d):
    """Scales and offsets the numbers of a meshDict value: points (a b c) as positions,
    other numbers (sizes) by s only."""
    def point(m):
        v = [float(x) * s + d for x in m.group(1).split()]
        return "(%s)" % " ".join("%.12g" % x for x in v)
    text = re.sub(r"\(\s*([-0-9.eE+]+\s+[-0-9.eE+]+\s+[-0-9.eE+]+)\s*\)", point, text)

    def size(m):
        return "%s %.12g;" % (m.group(1), float(m.group(2)) * s)
    return re.sub(r"(cellSize|refinementThickness|lengthX|lengthY|lengthZ)\s+([-0-9.eE+]+);",
                  size, text)


def meshDictText(b, md, surface):
    md = dict(b["md"], **{k: v for k, v in md.items()})
    md = {k: v for k, v in md.items() if k not in ("_expect", "_names")}
    s = md.pop("_scale", 1.0)
    d = md.pop("_offset", 0.0)
    loc = md.pop("_loc", False) or b.get("locAlways")
    lines = [HEADER, 'surfaceFile "constant/triSurface/%s";' % surface]
    for k, v in md.items():
        if v is None:
            continue
        if k in ("maxCellSize", "boundaryCellSize"):
            v = "%.12g" % (float(v) * s)
        elif isinstance(v, str):
            v = scaleDictText(v, s, d)
        lines.append("%s %s%s" % (k, v, "" if str(v).endswith("}") else ";"))
    if loc and b["loc"]:
        lines.append("locationInMesh (%s);" % " ".join("%.12g" % (x * s + d) for x in b["loc"]))
    return "\n".join(lines) + "\n"


def run(cmd, log, timeout=None, env=None):
    t0 = time.time()
    with open(log, "w") as f:
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, env=env,
                             start_new_session=True)
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
            rc = "timeout"
    return rc, time.time() - t0, open(log, errors="replace").read()


def figure(text, pattern, cast=float, last=False):
    """The first match's group (the last's: a fitting run again reports again)."""
    found = list(re.finditer(pattern, text)) if last else [re.search(pattern, text)]
    m = found[-1] if found else None
    return cast(m.group(1)) if m else None


def boundaryFaces(caseDir):
    """Patch name -> nFaces from constant/polyMesh/boundary."""
    path = os.path.join(caseDir, "constant", "polyMesh", "boundary")
    if not os.path.exists(path):
        return None
    text = open(path, errors="replace").read()
    return {m.group(1): int(m.group(2))
            for m in re.finditer(r"(\w+)\s*\{[^}]*?nFaces\s+(\d+);", text)}


def meshOne(b, name, fn, binDir, work, timeout, cleanRef):
    caseDir = os.path.join(work, name.replace("/", "_").replace("+", "_"))
    shutil.rmtree(caseDir, ignore_errors=True)
    os.makedirs(os.path.join(caseDir, "system"))
    os.makedirs(os.path.join(caseDir, "constant", "triSurface"))
    rng = random.Random(14)
    tris, md, wopt, expect = fn(b, rng)
    surface = "surface.stl"
    path = os.path.join(caseDir, "constant", "triSurface", surface)
    if "raw" in wopt:
        open(path, "wb").write(wopt["raw"])
    else:
        writeStl(tris, path, binary=wopt.get("binary", False), blocks=wopt.get("blocks"))
        if "truncate" in wopt:
            data = open(path, "rb").read()
            open(path, "wb").write(data[:int(len(data) * wopt["truncate"])])
    with open(os.path.join(caseDir, "system", "meshDict"), "w") as f:
        f.write(meshDictText(b, md, surface))
    with open(os.path.join(caseDir, "system", "controlDict"), "w") as f:
        f.write(CONTROLDICT)
    row = dict(name=name, expect=expect, triangles=len(tris))
    rc, wall, log = run([os.path.join(binDir, "polyMesher"), "-case", caseDir],
                        os.path.join(caseDir, "log.polyMesher"), timeout=timeout)
    row["rc"], row["time"] = rc, wall
    row["warnings"] = [l.split("Warning :", 1)[1].strip() for l in log.splitlines()
                       if "Warning :" in l]
    row["offSurface"] = figure(log, r"fidelity: .*?; (\d+) points above", int, last=True)
    row["maxOff"] = figure(log, r"fidelity: .*?local size: max ([0-9.eE+-]+)", last=True)
    faces = boundaryFaces(caseDir)
    row["wrote"] = faces is not None
    if rc != 0:
        fatal = re.search(r"FATAL ERROR:?\s*\n?(.*)", log)
        sig = re.search(r"(Segmentation|Aborted|terminate called.*)", log)
        row["verdict"] = ("timeout %d s" % timeout if rc == "timeout" else
                          "crash (%s)" % sig.group(1) if sig or (isinstance(rc, int) and rc < 0)
                          else "error: " + fatal.group(1).strip()[:90] if fatal else "exit %s" % rc)
        row["message"] = fatal.group(1).strip() if fatal else log.strip().splitlines()[-1:]
        return row
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    _, _, check = run(["/usr/bin/checkMesh", "-case", caseDir],
                      os.path.join(caseDir, "log.checkMesh.OpenFOAM"), env=env)
    row["cells"] = figure(check, r"cells:\s+(\d+)", int)
    row["maxNonOrth"] = figure(check, r"Mesh non-orthogonality Max: ([0-9.eE+-]+)")
    row["avgNonOrth"] = figure(check, r"Mesh non-orthogonality Max: [0-9.eE+-]+ average: "
                                      r"([0-9.eE+-]+)")
    row["volume"] = figure(check, r"Total volume = ([0-9.eE+-]*[0-9])")
    if "Mesh OK." in check:
        row["verdict"] = "Mesh OK"
    else:
        fails = [re.sub(r"\s+", " ", l.strip()[3:].strip())[:50] for l in check.splitlines()
                 if l.strip().startswith("***")]
        row["verdict"] = "FAILED: " + "; ".join(fails) if fails else "checkMesh failed"
    # Patches of the clean mesh with under half their faces here (renamed or not).
    if faces is not None:
        lost = [p for p in md.get("_expect", []) if faces.get(p, 0) < 20]
        if cleanRef and md.get("_names", True):
            lost += [p for p, n in cleanRef["faces"].items()
                     if n > 20 and faces.get(p, 0) < n / 2]
        row["lost"] = lost
    if cleanRef and faces is not None:
        if cleanRef.get("volume") and row["volume"]:
            s = md.get("_scale", 1.0)
            row["volRatio"] = row["volume"] / (cleanRef["volume"] * s ** 3)
    row["faces"] = faces
    return row


def judge(r):
    """What went wrong, against the variant's expectation."""
    if r["expect"] == "fail":
        ok = r["rc"] not in (0, "timeout") and not r["wrote"] and r.get("message") and \
            not r["verdict"].startswith("crash")
        return "ok (refused)" if ok else "BAD: " + ("meshed" if r["rc"] == 0 else r["verdict"])
    if r["rc"] != 0:
        # A leak with no locationInMesh: nothing closed to mesh, a clear refusal is right.
        if r["expect"] == "warn" and r["rc"] != "timeout" and not r["wrote"] and \
                r.get("message") and not r["verdict"].startswith("crash"):
            return "ok (refused)"
        return "BAD: " + r["verdict"]
    bad = []
    if r["verdict"] != "Mesh OK":
        bad.append("not Mesh OK")
    if r.get("offSurface"):
        bad.append("%d off" % r["offSurface"])
    if r.get("lost"):
        bad.append("lost " + ",".join(r["lost"]))
    vr = r.get("volRatio")
    if vr is not None and abs(vr - 1) > 0.05 and "crossBox" not in r["name"] and \
            "touching" not in r["name"] and "fin" not in r["name"]:
        bad.append("volume x%.3g" % vr)
    if r["expect"] == "warn":
        return "ok (warned)" if r["warnings"] else "BAD: no warning" + (
            " (" + "; ".join(bad) + ")" if bad else "")
    if not bad:
        return "ok"
    return ("warned: " if r["warnings"] else "BAD: ") + "; ".join(bad)


def fmt(v, f="%s"):
    return "-" if v is None else f % v


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("-bin", default=os.path.join(REPO, "build", "bin"))
    ap.add_argument("-work", default="/tmp/pm_dirty_%d" % os.getpid())
    ap.add_argument("-only", default="", help="base or base/variant, comma separated")
    ap.add_argument("-timeout", type=int, default=300)
    ap.add_argument("-list", action="store_true")
    ap.add_argument("-warnings", action="store_true", help="print every row's warnings")
    a = ap.parse_args()
    if a.list:
        for base, vs in VARIANTS.items():
            print(base + ":", " ".join(v for v, _ in vs))
        return
    if not os.path.exists("/usr/bin/checkMesh"):
        sys.exit("OpenFOAM's /usr/bin/checkMesh is needed (Debian package openfoam)")
    binDir = os.path.abspath(a.bin)
    work = os.path.abspath(a.work)
    if work.startswith(REPO + os.sep):
        sys.exit("dirty.py: the work directory must be outside the repository")
    os.makedirs(work, exist_ok=True)
    only = [x for x in a.only.split(",") if x]

    def wanted(base, v=None):
        if not only:
            return True
        return any(o == base or (v is not None and o == base + "/" + v) or
                   (v is None and o.startswith(base + "/")) for o in only)

    print("| variant | exit | verdict | cells | max / avg non-orth | off surface (max) | "
          "warnings | time s | judgement |")
    print("|---|---|---|---:|---|---:|---:|---:|---|")
    notes = []
    for base, vs in VARIANTS.items():
        if not wanted(base):
            continue
        b = BASES[base](work, binDir)
        cleanRef = None
        for v, fn in vs:
            # The clean row is the reference of the others: always run it first.
            if v != "clean" and not wanted(base, v):
                continue
            r = meshOne(b, base + "/" + v, fn, binDir, work, a.timeout, cleanRef)
            if v == "clean" and r.get("faces"):
                cleanRef = dict(faces=r["faces"], volume=r.get("volume"))
            off = "-" if r.get("offSurface") is None else "%d (%.2g)" % (r["offSurface"],
                                                                        r["maxOff"])
            no = "-" if r.get("maxNonOrth") is None else "%.1f / %.2f" % (r["maxNonOrth"],
                                                                        r["avgNonOrth"])
            print("| %s | %s | %s | %s | %s | %s | %d | %.1f | %s |" % (
                r["name"], r["rc"], r["verdict"], fmt(r.get("cells")), no, off,
                len(r["warnings"]), r["time"], judge(r)), flush=True)
            msgs = r["warnings"] + ([r["message"]] if isinstance(r.get("message"), str) else [])
            if msgs and (a.warnings or not judge(r).startswith("ok (")):
                notes.append((r["name"], msgs))
            elif msgs and a.warnings:
                notes.append((r["name"], msgs))
    if notes:
        print("\nMessages:")
        for n, msgs in notes:
            for m in dict.fromkeys(msgs):
                print("- %s: %s" % (n, m[:300]))
    print("\ncases in", work)


if __name__ == "__main__":
    main()
