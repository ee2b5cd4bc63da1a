#!/bin/bash
# Robustness sweep on the OpenFOAM tutorials' surfaces (Debian openfoam-examples):
# polyMesher then OpenFOAM's checkMesh on each, one after the other; prints a table.
#   bench/robustness/run.sh [build-dir] [sweep.py options: -only flange,blob -timeout 300]
# A relative build-dir is taken from where the script is called.
build=$(readlink -f "${1:-$(dirname "$0")/../../build}")
[ $# -gt 0 ] && shift
cd "$(dirname "$0")" || exit 1
exec python3 ./sweep.py -bin "$build/bin" "$@"
