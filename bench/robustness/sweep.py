#!/usr/bin/env python3
"""Robustness sweep: polyMesher on real surfaces it does not ship (the OpenFOAM tutorials'
geometry from Debian's openfoam-examples), each judged by OpenFOAM's own checkMesh.

For every surface: a case in the work directory (surfaceAddBox merges the parts and, for
external flow, adds a far-field box and gives locationInMesh), a meshDict, polyMesher under
/usr/bin/time -v with a timeout, then /usr/bin/checkMesh. One row per surface: triangles,
cells, wall time, peak RSS, the verdict (Mesh OK or the failed checks), max/avg
non-orthogonality, max skewness. Runs sequentially (the machine is shared).

    bench/robustness/sweep.py [-bin build/bin] [-work /tmp/pm_robustness] [-only a,b]
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import time

EX = "/usr/share/doc/openfoam-examples/examples"
GEO = EX + "/resources/geometry"

# name: parts (first is the main surface), external margins (None: internal flow),
# maxCellSize, boundaryCellSize (None: = maxCellSize), extra meshDict text, why it is here.
CASES = [
    dict(name="flange", parts=[GEO + "/flange.stl.gz"], external=None,
         maxCellSize=0.0008, note="machined part, sharp edges, internal"),
    dict(name="blob", parts=[GEO + "/blob.stl.gz"], external=None,
         maxCellSize=0.05, note="smooth organic body, internal"),
    # Open at its inlet and outlet, closed by a box on the open ends (snappy's blockMesh).
    dict(name="cyclone", parts=[GEO + "/cyclone.stl.gz"], external="bounds",
         bounds="(-0.55 -0.55 -1) (0.55 0.55 1.1)", location="(0.001 0.001 0.001)",
         maxCellSize=0.03, note="open ends closed by a coincident box, internal"),
    dict(name="sloshingCylinder", parts=[EX + "/multiphase/interFoam/laminar/sloshingCylinder/"
                                         "constant/triSurface/sloshingCylinder.obj.gz"],
         external=None, maxCellSize=0.004, note="tank, internal"),
    dict(name="injectorPipe",
         parts=[EX + "/compressible/rhoSimpleFoam/gasMixing/injectorPipe/constant/triSurface/"
                + f for f in ("walls.stl.gz", "inlet_air.stl.gz", "inlet_fuel.stl.gz",
                              "entrainment.stl.gz", "outlet.stl.gz")],
         external=None, maxCellSize=0.008,
         note="pipe, injector; five files; the air pipe ends inside (zero thickness)"),
    dict(name="mixerVessel",
         parts=[EX + "/multiphase/interFoam/RAS/mixerVesselAMI/constant/triSurface/" + f
                for f in ("vessel.stl.gz", "gasInlet.stl.gz", "outlet.stl.gz", "shaft.stl.gz",
                          "shaftRotating.stl.gz", "stirrer.stl.gz", "sparger.stl.gz",
                          "baffles.stl")],
         external=None, maxCellSize=0.02,
         note="vessel + stirrer, shaft, sparger, zero-thickness baffles, internal"),
    dict(name="fanInRoom",
         parts=[EX + "/incompressible/pimpleFoam/RAS/rotatingFanInRoom/constant/triSurface/" + f
                for f in ("room.stl.gz", "desk.stl.gz", "door.stl", "outlet.stl", "fan.stl.gz")],
         external=None, maxCellSize=0.1,
         note="room, desk, fan: 12 parts, 462 self-intersecting pairs, internal"),
    dict(name="annularMixer",
         parts=[EX + "/compressible/rhoPimpleFoam/RAS/annularThermalMixer/constant/triSurface/"
                + f for f in ("wall.obj.gz", "innerInlet.obj.gz", "innerOutlet.obj.gz",
                              "outerInlet.obj.gz", "outerOutlet.obj.gz", "shaft.obj.gz",
                              "rotorBlades.obj.gz", "statorBlades.obj.gz")],
         external=None, maxCellSize=0.004,
         note="annulus, zero-thickness blades: 1160 open, 224 non-manifold edges, internal"),
    dict(name="gapDetection", parts=[EX + "/mesh/snappyHexMesh/gap_detection/constant/"
                                     "triSurface/mech_test.obj"],
         external=None, maxCellSize=7.0, note="76 triangles, thin gaps, internal"),
    dict(name="NACA0012", parts=[EX + "/mesh/snappyHexMesh/aerofoilNACA0012_directionalRefinement/"
                                 "constant/triSurface/NACA0012.obj.gz"],
         external="(1 3 1 1 1 1)", maxCellSize=0.2, boundaryCellSize=0.0125,
         note="wing, thin trailing edge, external"),
    dict(name="bullet", parts=[GEO + "/bullet.stl.gz"], external="(1 2 1 1 1 1)",
         maxCellSize=0.004, boundaryCellSize=0.00025, note="projectile, external"),
    dict(name="simpleCar", parts=[EX + "/heatTransfer/buoyantSimpleFoam/simpleCarSolarPanel/"
                                  "constant/triSurface/simpleCar.stl.gz"],
         external="(1 2 1 1 0.2 1)", maxCellSize=0.5, boundaryCellSize=0.03125,
         note="car and a wall, two parts, external"),
    dict(name="propellerTip", parts=[GEO + "/propellerTip.obj.gz"], external="(1 1 1 1 1 1)",
         maxCellSize=0.04, boundaryCellSize=0.002,
         note="open (136 edges), 1036 self-intersecting pairs, external"),
    dict(name="DTChull", parts=[GEO + "/DTC-scaled.stl.gz"], external="(0.5 1 0.5 0.5 0.5 0.5)",
         maxCellSize=0.8, boundaryCellSize=0.035, note="ship hull, 116k triangles, external"),
    dict(name="motorBike", parts=[GEO + "/motorBike.obj.gz"], external="(1 2 1 1 0.2 1)",
         maxCellSize=0.4, boundaryCellSize=0.025,
         note="332k triangles, many parts, overlapping, external"),
    dict(name="motorBikeHoles", parts=[EX + "/mesh/snappyHexMesh/motorBike_leakDetection/"
                                       "constant/triSurface/"
                                       "motorBike-wo-visor-w-deletedElementsOnBack.obj.gz"],
         external="(1 2 1 1 0.2 1)", maxCellSize=0.4, boundaryCellSize=0.025,
         note="motorBike without visor, triangles deleted on the back, external"),
    # Open terrain cut by a box (snappy's turbineSiting box), coordinates near 5e6.
    dict(name="terrain", parts=[EX + "/incompressible/simpleFoam/turbineSiting/constant/"
                                "triSurface/terrain.stl.gz"], external="bounds",
         bounds="(581321 4785370 930) (582290 4786240 1500)", location="(581770 4785800 1300)",
         maxCellSize=40.0, boundaryCellSize=10.0,
         note="open terrain, edges outside the box, UTM coordinates, external"),
    # Open hull (deck missing, 4 non-manifold edges) cut below its deck by the box top.
    dict(name="wigleyHull", parts=[GEO + "/wigley-scaled-oriented.stl.gz"], external="bounds",
         bounds="(-0.75 -0.3 -0.3) (1.0 0.3 0.02)", location="(0.6 0 -0.1)",
         maxCellSize=0.04, boundaryCellSize=0.0025,
         note="open hull pierced by the box top, non-manifold edges, external"),
    # The same at half the body cell size (about 300 k cells): where the time goes.
    dict(name="motorBikeFine", parts=[GEO + "/motorBike.obj.gz"], external="(1 2 1 1 0.2 1)",
         maxCellSize=0.4, boundaryCellSize=0.0125, note="motorBike at body cell size 0.0125"),
    dict(name="buildings", parts=[EX + "/incompressible/simpleFoam/windAroundBuildings/"
                                  "constant/triSurface/buildings.obj.gz"],
         external="(0.2 0.5 0.2 0.2 0.001 0.5)", maxCellSize=16.0, boundaryCellSize=1.4,
         note="400k triangles, city blocks standing on z=0, external"),
    # Session 9 additions: more kinds of unseen input.
    # Letters extruded between z = -0.51 and 0.49, open at both ends (a 2D case's
    # surface): the box top and bottom cut them, so the fluid is around the letters between
    # two planes.
    dict(name="openCFDText", parts=[EX + "/mesh/foamyQuadMesh/OpenCFD/constant/triSurface/"
                                    "opencfd_text.stl.gz"], external="bounds",
         bounds="(-0.4 -0.7 -0.3) (4.6 1.2 0.3)", location="(2.1 -0.55 0.01)",
         maxCellSize=0.1, boundaryCellSize=0.02,
         note="open extruded letters cut by the box: thin strokes, sharp edges, external"),
    # The interfaces between the regions of a multi-region case (open, 40 non-manifold
    # edges), closed by a box on the outer bounds: the bottom air region is meshed.
    dict(name="heaterRegions", parts=[EX + "/heatTransfer/chtMultiRegionFoam/"
                                      "snappyMultiRegionHeater/constant/triSurface/geom.stl.gz"],
         external="bounds", bounds="(-0.1 -0.04 -0.05) (0.1 0.008 0.05)",
         location="(-0.09 -0.035 -0.045)", maxCellSize=0.004, boundaryCellSize=0.001,
         note="region interfaces (open, non-manifold) closed by the outer box, bottom air"),
    # A 2D wing extruded between z = -0.5 and 0.5, open at its ends, in a box whose sides
    # lie exactly on the wing's ends.
    dict(name="wing2D", parts=[EX + "/incompressible/overSimpleFoam/aeroFoil/"
                               "aeroFoil_snappyHexMesh/constant/triSurface/wing_5degrees.obj.gz"],
         external="bounds", bounds="(-0.6 -0.6 -0.5) (2.0 0.6 0.5)", location="(1.5 0.3 0.01)",
         maxCellSize=0.1, boundaryCellSize=0.01,
         note="open extruded wing, box faces coincident with its ends, external"),
    dict(name="straightDuct", parts=[EX + "/incompressible/porousSimpleFoam/"
                                     "straightDuctImplicit/constant/triSurface/"
                                     "straightDuct.stl.gz"],
         external=None, maxCellSize=0.0025, note="duct with inlet, outlet, porous walls, internal"),
    # A jagged outline (with a round hole) extruded between z = -1.5 and 1.5, open at both
    # ends: cut by a box, the fluid around it.
    dict(name="jaggedBoundary", parts=[EX + "/mesh/foamyQuadMesh/jaggedBoundary/constant/"
                                       "triSurface/jaggedBoundary.stl.gz"],
         external="bounds", bounds="(-1.6 -1.4 -1) (1.6 1.4 1)", location="(1.55 1.35 0.01)",
         maxCellSize=0.06, note="open jagged outline cut by a box, concave corners, external"),
    dict(name="annularCombustor",
         parts=[EX + "/combustion/XiDyMFoam/annularCombustorTurbine/constant/triSurface/" + f
                for f in ("walls.stl.gz", "inlet.stl.gz", "outlet.stl.gz")],
         external=None, maxCellSize=2.5, note="annular combustor, three files, internal"),
]

MESHDICT = """FoamFile
{{
    version 2.0; format ascii; class dictionary; location "system"; object meshDict;
}}
surfaceFile "constant/triSurface/{surface}";
maxCellSize {maxCellSize};
{extra}
"""

CONTROLDICT = """FoamFile
{
    version 2.0; format ascii; class dictionary; location "system"; object controlDict;
}
application simpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime 1;
deltaT 1; writeControl timeStep; writeInterval 1; writeFormat binary; writePrecision 12;
writeCompression off; timeFormat general; runTimeModifiable false;
"""


def run(cmd, log, timeout=None, env=None):
    """Runs cmd with its output in log; on timeout the whole process group is killed
    (/usr/bin/time would leave polyMesher running)."""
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
    """The first match's group (the last one's with last=True)."""
    found = re.findall(pattern, text)
    return cast(found[-1] if last else found[0]) if found else None


def failedChecks(text):
    """The checks checkMesh marks with ***, shortened."""
    fails = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("***"):
            fails.append(re.sub(r"\s+", " ", line[3:].strip())[:60])
    return fails


def sweepOne(c, binDir, work, timeout):
    caseDir = os.path.join(work, c["name"])
    shutil.rmtree(caseDir, ignore_errors=True)
    os.makedirs(os.path.join(caseDir, "system"))
    os.makedirs(os.path.join(caseDir, "constant", "triSurface"))
    row = dict(name=c["name"], note=c["note"])
    missing = [p for p in c["parts"] if not os.path.exists(p)]
    if missing:
        row["verdict"] = "absent: " + missing[0]
        return row
    surface = c["name"] + ".stl"
    cmd = [os.path.join(binDir, "surfaceAddBox"), c["parts"][0],
           os.path.join(caseDir, "constant", "triSurface", surface)]
    if len(c["parts"]) > 1:
        cmd += ["-add", ",".join(c["parts"][1:])]
    if c["external"] == "bounds":
        cmd += ["-bounds", c["bounds"], "-patch", "farField"]
    elif c["external"]:
        cmd += ["-margins", c["external"], "-patch", "farField"]
    else:
        cmd += ["-noBox"]
    rc, _, log = run(cmd, os.path.join(caseDir, "log.surfaceAddBox"))
    if rc != 0:
        row["verdict"] = "surfaceAddBox failed"
        return row
    row["triangles"] = figure(log, r"Wrote .*?: \d+ points, (\d+) triangles", int)
    extra = []
    if c.get("boundaryCellSize") and c["external"]:
        # The body's size, not the far field's: every patch but farField.
        extra.append('localRefinement { "(?!farField).*" { cellSize %g; } }'
                     % c["boundaryCellSize"])
    elif c.get("boundaryCellSize"):
        extra.append("boundaryCellSize %g;" % c["boundaryCellSize"])
    if c.get("location"):
        extra.append("locationInMesh %s;" % c["location"])
    elif c["external"]:
        loc = re.search(r"locationInMesh \(([^)]*)\)", log).group(1)
        extra.append("locationInMesh (%s);" % loc)
    extra.append(c.get("extra", ""))
    with open(os.path.join(caseDir, "system", "meshDict"), "w") as f:
        f.write(MESHDICT.format(surface=surface, maxCellSize=c["maxCellSize"],
                                extra="\n".join(extra)))
    with open(os.path.join(caseDir, "system", "controlDict"), "w") as f:
        f.write(CONTROLDICT)

    mesher = ["/usr/bin/time", "-v", os.path.join(binDir, "polyMesher"), "-case", caseDir]
    rc, wall, log = run(mesher, os.path.join(caseDir, "log.polyMesher"), timeout=timeout)
    row["time"] = wall
    # Fidelity: boundary points farther from the surface than 5 % of their local size, of the
    # mesh written (a fitting that fails checkMesh is run again: its fidelity line comes last).
    row["offSurface"] = figure(log, r"fidelity: .*?; (\d+) points above", int, last=True)
    row["maxOff"] = figure(log, r"fidelity: .*?local size: max ([0-9.eE+-]+)", last=True)
    row["rssMiB"] = (figure(log, r"Maximum resident set size \(kbytes\): (\d+)", int) or 0) / 1024
    if rc != 0:
        fatal = re.search(r"FOAM FATAL ERROR:?\s*\n?(.*)", log)
        sig = re.search(r"Command terminated by signal (\d+)", log)
        row["verdict"] = ("timeout %d s" % timeout if rc == "timeout" else
                          "signal %s" % sig.group(1) if sig else
                          "FatalError: " + fatal.group(1).strip()[:80] if fatal else
                          "exit %s" % rc)
        return row
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    rc, _, check = run(["/usr/bin/checkMesh", "-case", caseDir],
                       os.path.join(caseDir, "log.checkMesh.OpenFOAM"), env=env)
    row["cells"] = figure(check, r"cells:\s+(\d+)", int)
    row["maxNonOrth"] = figure(check, r"Mesh non-orthogonality Max: ([0-9.eE+-]+)")
    row["avgNonOrth"] = figure(check, r"Mesh non-orthogonality Max: [0-9.eE+-]+ average: ([0-9.eE+-]+)")
    row["maxSkew"] = figure(check, r"Max skewness = ([0-9.eE+-]+)")
    if "Mesh OK." in check:
        row["verdict"] = "Mesh OK"
    else:
        fails = failedChecks(check)
        row["verdict"] = "FAILED: " + "; ".join(fails) if fails else "checkMesh exit %s" % rc
    return row


def fmt(v, f="%s"):
    return "-" if v is None else f % v


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser()
    ap.add_argument("-bin", default=os.path.join(here, "..", "..", "build", "bin"))
    ap.add_argument("-work", default="/tmp/pm_robustness_%d" % os.getpid())
    ap.add_argument("-only", default="")
    ap.add_argument("-timeout", type=int, default=300)
    a = ap.parse_args()
    if not os.path.exists("/usr/bin/checkMesh"):
        sys.exit("OpenFOAM's /usr/bin/checkMesh is needed (Debian package openfoam)")
    only = set(a.only.split(",")) if a.only else None
    header = ("| surface | triangles | cells | time s | peak RSS MiB | verdict | max non-orth "
              "| avg non-orth | max skewness | points off the surface (max) | flags |")
    print(header)
    print("|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---|")
    for c in CASES:
        if only and c["name"] not in only:
            continue
        r = sweepOne(c, os.path.abspath(a.bin), a.work, a.timeout)
        flags = []
        if r.get("maxNonOrth") is not None and r["maxNonOrth"] > 70:
            flags.append("non-orth > 70")
        if r.get("maxSkew") is not None and r["maxSkew"] > 4:
            flags.append("skewness > 4")
        off = "-" if r.get("offSurface") is None else "%d (%.2g)" % (r["offSurface"], r["maxOff"])
        print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["name"], fmt(r.get("triangles")), fmt(r.get("cells")), fmt(r.get("time"), "%.1f"),
            fmt(r.get("rssMiB"), "%.0f"), r.get("verdict"), fmt(r.get("maxNonOrth"), "%.1f"),
            fmt(r.get("avgNonOrth"), "%.1f"), fmt(r.get("maxSkew"), "%.2f"), off,
            ", ".join(flags) or "-"), flush=True)
    print("\ncases in", a.work)


if __name__ == "__main__":
    main()
