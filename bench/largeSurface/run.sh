#!/bin/bash
# A surface as large as a fine CAD export: the sphere-in-a-box tutorial's sphere at
# 5.2 million triangles (surfaceGenerate levels 9; ascii STL of 1.7 GB, binary of 262 MB),
# meshed coarsely (about 85 k cells) so that the surface's own costs show: reading, the
# search tree, the octree's surface refinement, the feature and crossing detection.
#   bench/largeSurface/run.sh [build-dir] [-work dir] [-levels n]
# Prints, per format, the read time, each stage's time and the peak memory (from
# polyMesher's log and /usr/bin/time), and checkMesh's verdict when OpenFOAM is installed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}
[ $# -gt 0 ] && shift
work=/tmp/pm_largeSurface_$$
levels=9
while [ $# -gt 0 ]; do
    case "$1" in
    -work) work=$2; shift 2 ;;
    -levels) levels=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 1 ;;
    esac
done
bin=$(cd "$build/bin" && pwd)
mkdir -p "$work/case/system" "$work/case/constant/triSurface"
cp "$here/../../tutorials/largeSphereInBox/system/"{controlDict,fvSchemes,fvSolution} "$work/case/system/"
cat > "$work/case/system/surfaceGenerateDict" <<DICT
FoamFile { version 2.0; format ascii; class dictionary; object surfaceGenerateDict; }
output "constant/triSurface/big.stl";
parts
{
    farField { type box; min (-3 -3 -3); max (3 3 3); divisions 2; patch farField; }
    sphere   { type sphere; centre (0 0 0); radius 1; levels $levels; flip true; }
}
DICT
(cd "$work/case" && "$bin/surfaceGenerate" -case . > log.surfaceGenerate)
"$bin/surfaceConvert" "$work/case/constant/triSurface/big.stl" "$work/case/constant/triSurface/big.stlb" > /dev/null
for format in stl stlb; do
    cat > "$work/case/system/meshDict" <<DICT
FoamFile { version 2.0; format ascii; class dictionary; object meshDict; }
surfaceFile "constant/triSurface/big.$format";
maxCellSize 0.2;
localRefinement { sphere { cellSize 0.05; } }
DICT
    log=$work/log.polyMesher.$format
    (cd "$work/case" && /usr/bin/time -v "$bin/polyMesher" -case . > "$log" 2>&1)
    echo "== big.$format ($(du -h "$work/case/constant/triSurface/big.$format" | cut -f1))"
    grep -E "^Read surface" "$log" | sed 's/^/    /'
    awk '/^~~~/ { stage = prev }
         /^    time [0-9.]+ s, peak memory/ { printf "    %-36s %8.2f s, peak %s %s\n", stage, $2, $6, $7 }
         /^        time [0-9.]+ s, peak memory/ {
             step = prev; sub(/ +non-orthogonality.*/, "", step); sub(/^ +/, "", step)
             printf "      %-34s %8.2f s, peak %s %s\n", step, $2, $6, $7 }
         { prev = $0 }' "$log"
    grep -E "cells per minute|Maximum resident|Elapsed" "$log" | sed 's/^\s*/    /'
    if [ -x /usr/bin/checkMesh ]; then
        WM_PROJECT_DIR=/usr/share/openfoam /usr/bin/checkMesh -case "$work/case" > "$work/log.checkMesh.$format" 2>&1 || true
        grep -q "Mesh OK" "$work/log.checkMesh.$format" && echo "    checkMesh: Mesh OK" || echo "    checkMesh: FAILED (see $work/log.checkMesh.$format)"
    fi
done
echo "cases and logs in $work"
