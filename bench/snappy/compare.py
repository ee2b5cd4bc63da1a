#!/usr/bin/env python3
"""polyMesher against OpenFOAM's snappyHexMesh on the same surface, in one run.

    bench/snappy/compare.py CASE [CASE ...] [--work DIR] [--threads N] [--scale S] [--bin DIR]
                            [--snappy-procs N]

CASE is a case directory holding system/meshDict and the surface it names (for example
../shared/cases/elbow_90degree). For each case: polyMesher meshes it with its meshDict
as given, less its boundaryLayers (snappy makes none either; --layers keeps them);
snappyHexMesh (castellate + snap, no layers) meshes the same surface from a
uniform background mesh whose cell size is tuned (at most three runs) to give about the
same number of cells; OpenFOAM's checkMesh judges both. Prints one table: cells, wall
time, peak memory, max/avg non-orthogonality, max skewness, verdict, and the ratios.

--scale S divides every cell size of the meshDict polyMesher meshes (maxCellSize,
minCellSize, boundaryCellSize and each cellSize of the localRefinement, objectRefinements,
surfaceMeshRefinement and edgeMeshRefinement sources; not thicknesses, not
additionalRefinementLevels) by S: up to S^3 times the cells of the case as given (less
where the cells are mostly boundary refinement; sizes snap to octree levels: the cut cube
has 2.5 times the cells at S=1.5, 21 times at S=4). snappy is then tuned to that count.
--bin is where polyMesher, surfaceConvert and surfaceInsidePoint are (default build/bin).
--snappy-procs N also runs the tuned snappy case on N MPI processes, as a user with N cores
would (polyMesher uses every core by --threads; snappy alone runs on one), and gives that
ratio as well.
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "build", "bin")  # --bin replaces it
ENV = dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"))

HEADER = """FoamFile
{{
    version 2.0;
    format ascii;
    class dictionary;
    object {name};
}}
"""


def write(path, name, body):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(HEADER.format(name=name) + body)


def run_timed(cmd, cwd, log):
    """Runs cmd under /usr/bin/time -v; returns (seconds, peak KiB, output)."""
    start = time.time()
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, cwd=cwd, env=ENV,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seconds = time.time() - start
    with open(log, "w") as f:
        f.write(p.stdout)
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stdout)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed in {cwd}, see {log}")
    return seconds, int(m.group(1)) if m else 0, p.stdout


def of_checkmesh(case):
    p = subprocess.run(["/usr/bin/checkMesh", "-case", case], env=ENV,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = p.stdout
    with open(os.path.join(case, "log.checkMesh.openfoam"), "w") as f:
        f.write(out)

    def grab(pattern, cast=float):
        m = re.search(pattern, out, re.M)
        return cast(m.group(1)) if m else None

    return {
        "cells": grab(r"^\s+cells:\s+(\d+)", int),
        "maxNonOrth": grab(r"Mesh non-orthogonality Max: ([0-9.eE+-]+)"),
        "avgNonOrth": grab(r"Mesh non-orthogonality Max: [0-9.eE+-]+ average: ([0-9.eE+-]+)"),
        "maxSkew": grab(r"Max skewness = ([0-9.eE+-]+)"),
        "ok": "Mesh OK." in out,
    }


def surface_of(case):
    text = open(os.path.join(case, "system", "meshDict")).read()
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//.*", "", text)
    m = re.search(r"surfaceFile\s+\"?([^\";\s]+)\"?\s*;", text)
    return os.path.join(case, m.group(1))


def without_block(text, keyword):
    """text less the dictionary `keyword { ... }` (braces matched), if it is there."""
    m = re.search(r"(^|\s)" + keyword + r"\s*\{", text)
    if not m:
        return text
    depth, i = 0, m.end() - 1
    while i < len(text):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
        if depth == 0:
            break
    return text[:m.start()] + "\n" + text[i:]


SIZE_KEYWORDS = ("maxCellSize", "minCellSize", "boundaryCellSize")
SOURCE_BLOCKS = ("localRefinement", "objectRefinements", "surfaceMeshRefinement",
                 "edgeMeshRefinement")
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def block_spans(text, keyword):
    """(start, end) of the braces of every dictionary `keyword { ... }` in text."""
    spans = []
    for m in re.finditer(r"(?<![\w\"])" + keyword + r"\s*\{", text):
        depth, i = 0, m.end() - 1
        while i < len(text):
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
            if depth == 0:
                break
        spans.append((m.end() - 1, i))
    return spans


def without_comments(text):
    """text less its // and /* */ comments (not those inside quoted strings)."""
    return re.sub(r'("(?:[^"\\]|\\.)*")|/\*.*?\*/|//[^\n]*',
                  lambda m: m.group(1) or "", text, flags=re.S)


def scaled_cell_sizes(text, scale):
    """text (less comments, which could hide a keyword) with every cell size divided by
    scale (see --scale); the rest untouched."""
    def divide(m):
        return m.group(1) + "%.10g" % (float(m.group(2)) / scale) + m.group(3)

    text = without_comments(text)
    text = re.sub(r"(\b(?:" + "|".join(SIZE_KEYWORDS) + r")\s+)(" + NUMBER + r")(\s*;)",
                  divide, text)
    for keyword in SOURCE_BLOCKS:
        # Last block first, so that a substitution does not move the spans still to do.
        for start, end in reversed(block_spans(text, keyword)):
            inner = re.sub(r"(\bcellSize\s+)(" + NUMBER + r")(\s*;)", divide, text[start:end])
            text = text[:start] + inner + text[end:]
    return text


def run_polymesher(case, work, threads, layers, scale):
    d = os.path.join(work, "polyMesher")
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(case, d)
    os.chmod(d, 0o755)
    for root, dirs, files in os.walk(d):
        for x in dirs + files:
            os.chmod(os.path.join(root, x), 0o755)
    if not layers or scale != 1:
        md = os.path.join(d, "system", "meshDict")
        with open(md) as f:
            text = f.read()
        if not layers:
            text = without_block(text, "boundaryLayers")
        if scale != 1:
            text = scaled_cell_sizes(text, scale)
        with open(md, "w") as f:
            f.write(text)
    seconds, kib, _ = run_timed([os.path.join(BIN, "polyMesher"), "-case", d, "-threads", str(threads)],
                                d, os.path.join(d, "log.polyMesher"))
    q = of_checkmesh(d)
    q.update(seconds=seconds, peakKiB=kib)
    return q


def snappy_case(d, stl, inside, lo, hi, h):
    n = [max(1, int(math.ceil((hi[i] - lo[i]) / h))) for i in range(3)]
    write(os.path.join(d, "system", "controlDict"), "controlDict",
          "application snappyHexMesh;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\n"
          "endTime 1;\ndeltaT 1;\nwriteControl timeStep;\nwriteInterval 1;\nwriteFormat binary;\n"
          "writePrecision 12;\n")
    write(os.path.join(d, "system", "fvSchemes"), "fvSchemes",
          "ddtSchemes{default steadyState;}\ngradSchemes{default Gauss linear;}\n"
          "divSchemes{default none;}\nlaplacianSchemes{default Gauss linear corrected;}\n"
          "interpolationSchemes{default linear;}\nsnGradSchemes{default corrected;}\n")
    write(os.path.join(d, "system", "fvSolution"), "fvSolution", "solvers{}\n")
    verts = "\n".join("({} {} {})".format(*[(lo[i], hi[i])[b >> i & 1] for i in range(3)])
                      for b in (0, 1, 3, 2, 4, 5, 7, 6))
    write(os.path.join(d, "system", "blockMeshDict"), "blockMeshDict",
          f"convertToMeters 1;\nvertices\n(\n{verts}\n);\n"
          f"blocks\n(\n    hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1)\n);\n"
          "edges ();\nboundary\n(\n);\n")
    write(os.path.join(d, "system", "snappyHexMeshDict"), "snappyHexMeshDict", f"""
castellatedMesh true;
snap true;
addLayers false;
geometry {{ surface.stl {{ type triSurfaceMesh; name surface; }} }}
castellatedMeshControls
{{
    maxLocalCells 100000000;
    maxGlobalCells 200000000;
    minRefinementCells 0;
    nCellsBetweenLevels 2;
    features ();
    refinementSurfaces {{ surface {{ level (0 0); }} }}
    resolveFeatureAngle 30;
    refinementRegions {{}}
    locationInMesh ({inside[0]} {inside[1]} {inside[2]});
    allowFreeStandingZoneFaces true;
}}
snapControls
{{
    nSmoothPatch 3;
    tolerance 2.0;
    nSolveIter 30;
    nRelaxIter 5;
    nFeatureSnapIter 10;
    implicitFeatureSnap true;
    explicitFeatureSnap false;
    multiRegionFeatureSnap false;
}}
addLayersControls
{{
    relativeSizes true; layers {{}}; expansionRatio 1.0; finalLayerThickness 0.3;
    minThickness 0.1; nGrow 0; featureAngle 60; nRelaxIter 3; nSmoothSurfaceNormals 1;
    nSmoothNormals 3; nSmoothThickness 10; maxFaceThicknessRatio 0.5;
    maxThicknessToMedialRatio 0.3; minMedianAxisAngle 90; nBufferCellsNoExtrude 0;
    nLayerIter 50;
}}
meshQualityControls
{{
    maxNonOrtho 65; maxBoundarySkewness 20; maxInternalSkewness 4; maxConcave 80;
    minVol 1e-13; minTetQuality 1e-15; minArea -1; minTwist 0.02; minDeterminant 0.001;
    minFaceWeight 0.05; minVolRatio 0.01; minTriangleTwist -1; nSmoothScale 4;
    errorReduction 0.75;
}}
mergeTolerance 1e-6;
""")
    tri = os.path.join(d, "constant", "triSurface")
    os.makedirs(tri, exist_ok=True)
    shutil.copy(stl, os.path.join(tri, "surface.stl"))


def run_snappy(case, work, target_cells, threads):
    surface = surface_of(case)
    d = os.path.join(work, "snappy")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    stl = os.path.join(work, "surface.stl")
    subprocess.run([os.path.join(BIN, "surfaceConvert"), surface, stl], check=True, env=ENV,
                   stdout=subprocess.DEVNULL)
    out = subprocess.run([os.path.join(BIN, "surfaceInsidePoint"), stl], check=True, env=ENV,
                         stdout=subprocess.PIPE, text=True).stdout
    inside = [float(x) for x in re.search(r"insidePoint \(([^)]*)\)", out).group(1).split()]
    pts = []
    for line in open(stl):
        if line.strip().startswith("vertex"):
            pts.append([float(x) for x in line.split()[1:4]])
    lo = [min(p[i] for p in pts) for i in range(3)]
    hi = [max(p[i] for p in pts) for i in range(3)]
    margin = 0.02 * max(hi[i] - lo[i] for i in range(3))
    lo = [x - margin for x in lo]
    hi = [x + margin for x in hi]
    # First guess: fill the box's volume fraction later measured; start with the box.
    volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    h = (volume / max(target_cells, 1)) ** (1.0 / 3.0)
    result = None
    for attempt in range(3):
        shutil.rmtree(os.path.join(d, "constant", "polyMesh"), ignore_errors=True)
        snappy_case(d, stl, inside, lo, hi, h)
        t0, k0, _ = run_timed(["blockMesh", "-case", d], d, os.path.join(d, "log.blockMesh"))
        t1, k1, _ = run_timed(["snappyHexMesh", "-overwrite", "-case", d], d,
                              os.path.join(d, "log.snappyHexMesh"))
        q = of_checkmesh(d)
        q.update(seconds=t0 + t1, peakKiB=max(k0, k1), backgroundCell=h)
        result = q
        ratio = (q["cells"] or 1) / target_cells
        if 0.85 < ratio < 1.15:
            break
        h *= ratio ** (1.0 / 3.0)
    return result


def run_snappy_parallel(work, procs):
    """snappyHexMesh again on the tuned case, as a user with procs cores would run it:
    decomposePar, mpirun -np procs snappyHexMesh -parallel, reconstructParMesh. The time
    includes all four steps; the peak is the sum of the processes' peaks, bounded above by
    procs times the largest one, which is what /usr/bin/time sees of mpirun."""
    d = os.path.join(work, "snappy")
    shutil.rmtree(os.path.join(d, "constant", "polyMesh"), ignore_errors=True)
    for entry in os.listdir(d):
        if entry.startswith("processor"):
            shutil.rmtree(os.path.join(d, entry))
    write(os.path.join(d, "system", "decomposeParDict"), "decomposeParDict",
          f"numberOfSubdomains {procs};\nmethod simple;\n"
          f"simpleCoeffs {{ n ({procs} 1 1); delta 0.001; }}\n")
    env_root = dict(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    ENV.update(env_root)  # every command runs with ENV
    t0, k0, _ = run_timed(["blockMesh", "-case", d], d, os.path.join(d, "log.blockMesh.parallel"))
    t1, k1, _ = run_timed(["decomposePar", "-force", "-case", d], d,
                          os.path.join(d, "log.decomposePar"))
    t2, k2, _ = run_timed(["mpirun", "-np", str(procs), "snappyHexMesh", "-parallel",
                           "-overwrite", "-case", d], d,
                          os.path.join(d, "log.snappyHexMesh.parallel"))
    t3, k3, _ = run_timed(["reconstructParMesh", "-constant", "-case", d], d,
                          os.path.join(d, "log.reconstructParMesh"))
    q = of_checkmesh(d)
    q.update(seconds=t0 + t1 + t2 + t3, peakKiB=max(k0, k1, procs * k2, k3))
    return q


def main():
    global BIN
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cases", nargs="+")
    ap.add_argument("--work", default=os.path.join(ROOT, "bench", "results", "snappy"))
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--layers", action="store_true",
                    help="keep the meshDict's boundaryLayers for polyMesher")
    ap.add_argument("--scale", type=float, default=1.0,
                    help="divide polyMesher's cell sizes by S (up to S^3 more cells)")
    ap.add_argument("--snappy-procs", type=int, default=1,
                    help="also run snappyHexMesh on N MPI processes (decomposePar, "
                         "mpirun, reconstructParMesh) and give that ratio too")
    ap.add_argument("--bin", default=BIN,
                    help="directory of polyMesher, surfaceConvert, surfaceInsidePoint")
    args = ap.parse_args()
    if args.scale <= 0:
        ap.error("--scale must be positive")
    BIN = os.path.abspath(args.bin)
    rows = []
    for case in args.cases:
        name = os.path.basename(os.path.normpath(case))
        work = os.path.join(args.work, name)
        os.makedirs(work, exist_ok=True)
        pm = run_polymesher(case, work, args.threads, args.layers, args.scale)
        sn = run_snappy(case, work, pm["cells"] or 1, args.threads)
        snp = run_snappy_parallel(work, args.snappy_procs) if args.snappy_procs > 1 else None
        rows.append((name, pm, sn, snp))
        print(f"{name}: polyMesher {pm}\n{name}: snappyHexMesh {sn}\n"
              f"{name}: snappyHexMesh parallel {snp}", file=sys.stderr)

    def fmt(x, f="{:.3g}"):
        return "-" if x is None else f.format(x)

    print(f"| case (scale S={args.scale:g}) | mesher | cells | time [s] | cells/s | peak [MiB] | KiB/cell | max non-orth | avg non-orth | max skew | checkMesh |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, pm, sn, snp in rows:
        meshers = [("polyMesher", pm), ("snappyHexMesh", sn)]
        if snp:
            meshers.append((f"snappyHexMesh, {args.snappy_procs} processes", snp))
        for label, r in meshers:
            cells = r["cells"] or 0
            print(f"| {name} | {label} | {cells} | {r['seconds']:.1f} | {cells / r['seconds']:.0f} | "
                  f"{r['peakKiB'] / 1024:.0f} | {r['peakKiB'] / max(cells, 1):.2f} | {fmt(r['maxNonOrth'])} | "
                  f"{fmt(r['avgNonOrth'])} | {fmt(r['maxSkew'])} | {'Mesh OK' if r['ok'] else 'FAILED'} |")
        speed = (pm["cells"] / pm["seconds"]) / max(sn["cells"] / sn["seconds"], 1e-9)
        print(f"| {name} | ratio polyMesher/snappy | | | speed x{speed:.2f} | "
              f"memory/cell x{(pm['peakKiB'] / pm['cells']) / (sn['peakKiB'] / sn['cells']):.2f} | | | | | |")
        if snp:
            speed = (pm["cells"] / pm["seconds"]) / max(snp["cells"] / snp["seconds"], 1e-9)
            print(f"| {name} | ratio polyMesher/snappy on {args.snappy_procs} processes | | | "
                  f"speed x{speed:.2f} | memory/cell x"
                  f"{(pm['peakKiB'] / pm['cells']) / (snp['peakKiB'] / snp['cells']):.2f} "
                  f"(bound) | | | | | |")


if __name__ == "__main__":
    main()
