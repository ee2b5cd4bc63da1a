#!/bin/sh
# Builds bench/octree/octreeBench against a build tree's module archives and runs it on
# the largest shared case, sawOctree (or the cases given). Usage: run.sh [buildDir] [case...]
set -e
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$src/build}
[ $# -gt 0 ] && shift
cases=${*:-/work/shared/cases/sawOctree}
lib=$build/lib
tmpl=""
[ -f "$lib/libpm_template.a" ] && tmpl="-DPM_BENCH_TEMPLATE $lib/libpm_template.a $lib/libpm_mesh.a"
archives=""
for m in octree surface mesh geometry core; do
    [ -f "$lib/libpm_$m.a" ] && archives="$archives $lib/libpm_$m.a"
done
g++ -std=c++20 -O2 -I"$src/libpolyMesher" -I/usr/include/eigen3 \
    "$src/bench/octree/octreeBench.cpp" -o "$build/octreeBench" \
    $tmpl $archives -lOpenMeshCore -ltbb -lz -lpthread
for c in $cases; do "$build/octreeBench" "$c"; done
