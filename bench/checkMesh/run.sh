#!/bin/bash
# Times OpenFOAM's checkMesh and polyMesher's on the same binary hex mesh of N^3 cells
# (default N=100: one million cells) made by blockMesh, plain and with
# -allGeometry -allTopology, and prints seconds, peak memory and the speed ratio.
# The two logs are also compared figure by figure (parse_checkmesh.py / compare.py).
#
#   bench/checkMesh/run.sh [N]        PM_BIN=<dir with our checkMesh> (default build/bin)
set -euo pipefail

N=${1:-${N:-100}}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${PM_BIN:-$ROOT/build/bin}
SHARED=${PM_SHARED:-$ROOT/../shared/checkmesh}
TUTORIAL=/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/cavity/cavity
export WM_PROJECT_DIR=/usr/share/openfoam

for tool in /usr/bin/checkMesh /usr/bin/blockMesh /usr/bin/time "$BIN/checkMesh"; do
    [ -x "$tool" ] || { echo "run.sh: $tool not found" >&2; exit 2; }
done

WORK=$(mktemp -d /tmp/pm_bench_checkMesh.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

# The cavity tutorial's system/, made 3-D (unit cube, walls all round), N^3 cells,
# binary output with 12 digits.
cp -r "$TUTORIAL/system" "$WORK/"
chmod -R u+w "$WORK/system"
sed -i "s/(20 20 1)/($N $N $N)/; s/ 0\.1)/ 1)/g; s/type\s*empty;/type wall;/" \
    "$WORK/system/blockMeshDict"
sed -i 's/^writeFormat .*/writeFormat     binary;/; s/^writePrecision .*/writePrecision  12;/' \
    "$WORK/system/controlDict"

echo "Making a ${N}^3 hex mesh with blockMesh ..."
blockMesh -case "$WORK" > "$WORK/blockMesh.log" 2>&1
cells=$(grep -m1 "nCells:" "$WORK/blockMesh.log" | sed 's/.*nCells: *\([0-9]*\).*/\1/')

# run <label> <command...>: wall seconds and peak RSS (MiB) into $WORK/<label>.time
run() {
    local label=$1
    shift
    rm -rf "$WORK/constant/polyMesh/sets"
    /usr/bin/time -v -o "$WORK/$label.time" "$@" > "$WORK/$label.log" 2>&1 || true
    local wall cpu rss
    wall=$(grep "Elapsed (wall clock)" "$WORK/$label.time" | awk '{print $NF}' |
        awk -F: '{ if (NF == 3) print $1*3600 + $2*60 + $3; else print $1*60 + $2 }')
    cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {print s}' "$WORK/$label.time")
    rss=$(grep "Maximum resident set size" "$WORK/$label.time" | awk '{print $NF}')
    echo "$wall $cpu $((rss / 1024))"
}

compare_logs() {
    [ -f "$SHARED/parse_checkmesh.py" ] || { echo "(parse_checkmesh.py not found)"; return; }
    python3 - "$SHARED" "$1" "$2" <<'EOF'
import sys
sys.path.insert(0, sys.argv[1])
import parse_checkmesh, compare
ref = parse_checkmesh.parse_file(sys.argv[2]); cand = parse_checkmesh.parse_file(sys.argv[3])
class A: rtol = 1e-6; atol_deg = 1e-3; print_digits = 0
n, bad = compare.compare_records(ref, cand, A(), False)
print('%d fields compared, %d differ%s' % (n, len(bad), ''.join('\n    %s ref=%s ours=%s' % b for b in bad[:5])))
EOF
}

printf "\n%-48s %9s %9s %9s %10s\n" "run" "cells" "wall [s]" "CPU [s]" "peak MiB"
printf -- "-%.0s" {1..90}; echo
for opts in "" "-allGeometry -allTopology"; do
    tag=${opts:+all}
    tag=${tag:-plain}
    read -r fw fc fm < <(run "openfoam_$tag" /usr/bin/checkMesh $opts -case "$WORK")
    read -r pw pc pm < <(run "polymesher_$tag" "$BIN/checkMesh" $opts -case "$WORK")
    printf "%-48s %9s %9.2f %9.2f %10s\n" "OpenFOAM checkMesh ${opts}" "$cells" "$fw" "$fc" "$fm"
    printf "%-48s %9s %9.2f %9.2f %10s\n" "polyMesher checkMesh ${opts}" "$cells" "$pw" "$pc" "$pm"
    printf "%-48s %9s %8.1fx %8.1fx %9.1fx\n" "  ratio OpenFOAM / polyMesher" "" \
        "$(echo "$fw / $pw" | bc -l)" "$(echo "$fc / $pc" | bc -l)" "$(echo "$fm / $pm" | bc -l)"
    echo "  figures: $(compare_logs "$WORK/openfoam_$tag.log" "$WORK/polymesher_$tag.log")"
    echo "  ours: $(grep -h "Mesh read in" "$WORK/polymesher_$tag.log")"
done
echo
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
