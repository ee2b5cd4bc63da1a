#!/usr/bin/env python3
"""polyMesher on the shared cases (../shared/cases), each with its meshDict as given (layers
included), judged by OpenFOAM's checkMesh. One row per case: cells, max/avg
non-orthogonality, max skewness, verdict, boundary points off the surface (fidelity: above
5 % of the local size), layer coverage, wall time, peak memory.

    bench/sharedCases/run.py [--bin build/bin] [--work /tmp/pm_shared] [--scale S]
                             [--threads N] [--no-layers] [CASE ...]

CASE defaults to the seven quick cases (every shared case but the saw). Runs one case at
a time; the machine is shared, so time it idle.
"""
import argparse
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "snappy"))
import compare  # noqa: E402  (run_polymesher, of_checkmesh: one copy of the parsing)

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SEVEN = ["cutCubeOctree", "elbow_90degree", "singleOrifice", "socketOctree", "sBendOctree",
         "asmoOctree", "multipleOrifices"]


def log_figures(log):
    text = open(log).read()
    off = re.search(r"fidelity: .*?; (\d+) points above", text)
    layers = re.search(r"layers on (\d+) boundary faces: \d+ prism cells; (\d+) faces left", text)
    coverage = None
    if layers:
        done, left = int(layers.group(1)), int(layers.group(2))
        coverage = done / max(1, done + left)
    return (int(off.group(1)) if off else None), coverage


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--work", default="/tmp/pm_shared")
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--no-layers", action="store_true")
    args = ap.parse_args()
    compare.BIN = os.path.abspath(args.bin)
    shared = os.path.normpath(os.path.join(ROOT, "..", "shared", "cases"))
    names = args.cases or SEVEN
    print("| case | cells | max / avg non-orth | max skew | checkMesh | off-surface pts "
          "| layer coverage | wall [s] | peak [MiB] |")
    print("|---|---:|---|---:|---|---:|---:|---:|---:|")
    failed = 0
    for name in names:
        case = name if os.path.isdir(name) else os.path.join(shared, name)
        work = os.path.join(args.work, os.path.basename(os.path.normpath(case)))
        try:
            q = compare.run_polymesher(case, work, args.threads, not args.no_layers, args.scale)
        except RuntimeError as e:
            print(f"| {name} | failed: {e} |")
            failed += 1
            continue
        off, coverage = log_figures(os.path.join(work, "polyMesher", "log.polyMesher"))
        failed += not q["ok"]
        cov = "-" if coverage is None else f"{100 * coverage:.1f} %"
        print(f"| {name} | {q['cells']} | {q['maxNonOrth']:.1f} / {q['avgNonOrth']:.2f} "
              f"| {q['maxSkew']:.2f} | {'Mesh OK' if q['ok'] else 'FAILED'} | {off} | {cov} "
              f"| {q['seconds']:.1f} | {q['peakKiB'] / 1024:.0f} |", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
