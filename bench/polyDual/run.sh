#!/bin/bash
# Benchmark: polyDual (ours) against OpenFOAM's polyDualMesh on the same tetrahedral
# mesh, made by OpenFOAM's gmshToFoam from a jittered Kuhn block (6 N^3 tets; the
# default N=56 gives 1.05 M tets). Prints wall time and peak memory (/usr/bin/time -v)
# of each run and their ratio. polyDualMesh also makes cells for the boundary points,
# so its cell count is larger; both read and write the same (binary) polyMesh format.
#
# Usage: bench/polyDual/run.sh [N] [workDir]      (PM_BIN_DIR: where our polyDual is)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
N=${1:-56}
work=${2:-/tmp/pm_bench_polyDual}
bin=${PM_BIN_DIR:-$here/../../build/bin}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
for tool in /usr/bin/polyDualMesh /usr/bin/gmshToFoam /usr/bin/time "$bin/polyDual"; do
    [ -x "$tool" ] || { echo "missing $tool"; exit 1; }
done

rm -rf "$work" && mkdir -p "$work/base/system" "$work/base/constant"
h='FoamFile { version 2.0; format ascii; class dictionary; object'
cat > "$work/base/system/controlDict" <<EOD
$h controlDict; }
application simpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime 1;
deltaT 1; writeControl timeStep; writeInterval 1; writeFormat binary; writePrecision 12;
EOD
cat > "$work/base/system/fvSchemes" <<EOD
$h fvSchemes; }
ddtSchemes { default steadyState; } gradSchemes { default Gauss linear; }
divSchemes { default none; } laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; } snGradSchemes { default corrected; }
EOD
echo "$h fvSolution; }" > "$work/base/system/fvSolution"

echo "== making $((6 * N * N * N)) tets (N=$N) with gmshToFoam"
python3 "$here/make_tet_gmsh.py" "$N" "$work/tets.msh"
gmshToFoam -case "$work/base" "$work/tets.msh" > "$work/gmshToFoam.log" 2>&1
rm -rf "$work/base/constant/polyMesh/"{cellZones,faceZones,pointZones,sets}
rm -f "$work/tets.msh"
for c in ours oursNoMorph foam; do cp -r "$work/base" "$work/$c"; done

timed() # name, command...
{
    local name=$1; shift
    /usr/bin/time -v "$@" > "$work/$name.log" 2> "$work/$name.time" || {
        echo "$name failed:"; tail -20 "$work/$name.log" "$work/$name.time"; exit 1; }
}
timed oursNoMorph "$bin/polyDual" -case "$work/oursNoMorph" -noMorph
timed ours "$bin/polyDual" -case "$work/ours"
timed foam polyDualMesh -case "$work/foam" 80 -overwrite

wall() # seconds from /usr/bin/time's "Elapsed (wall clock) time (h:mm:ss or m:ss): 0:01.23"
{
    awk -F': ' '/Elapsed/ { n = split($2, t, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + t[i]; print s }' "$1"
}
rss() { awk -F': ' '/Maximum resident/ { printf "%.0f", $2 / 1024 }' "$1"; }
cells() { awk '/^ *cells:/ { print $2 }' "$1"; }
for c in ours oursNoMorph foam; do
    /usr/bin/checkMesh -case "$work/$c" > "$work/$c.checkMesh" 2>&1 || true
done

printf '\n%-26s %10s %10s %12s %10s\n' run cells "wall [s]" "peak [MiB]" checkMesh
for c in oursNoMorph ours foam; do
    ok=$(grep -q 'Mesh OK' "$work/$c.checkMesh" && echo OK || echo FAILED)
    label=$c; [ $c = foam ] && label="polyDualMesh 80"
    [ $c = ours ] && label="polyDual (morphed)"
    [ $c = oursNoMorph ] && label="polyDual -noMorph"
    printf '%-26s %10s %10s %12s %10s\n' "$label" "$(cells "$work/$c.checkMesh")" \
        "$(wall "$work/$c.time")" "$(rss "$work/$c.time")" "$ok"
done
awk -v a="$(wall "$work/foam.time")" -v b="$(wall "$work/oursNoMorph.time")" \
    -v c="$(wall "$work/ours.time")" 'BEGIN {
    printf "\nspeed-up over polyDualMesh: %.1fx (plain dual), %.1fx (with morph)\n", a / b, a / c }'
echo "our stage times:"; grep -E '^(Read tet|Dual:|Morph:|polyDual:)' "$work/ours.log" | sed 's/^/    /'
