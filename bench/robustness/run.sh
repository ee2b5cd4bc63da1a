#!/bin/bash
# Robustness sweep on the OpenFOAM tutorials' surfaces (Debian openfoam-examples):
# polyMesher then OpenFOAM's checkMesh on each, one after the other; prints a table.
#   bench/robustness/run.sh [build-dir] [sweep.py options: -only flange,blob -timeout 300]
cd "$(dirname "$0")" || exit 1
build=${1:-../../build}
[ $# -gt 0 ] && shift
exec python3 ./sweep.py -bin "$build/bin" "$@"
