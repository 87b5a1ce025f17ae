#!/usr/bin/env bash
# A continuum sweep over two MPI ranks (each rank its own columns, PETSc alone on it) gives
# one rank's points and events, number for number.
set -euo pipefail
zerog=$1 sweep=$2 work=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
options="--continuum --quiet --set continuum.walls=kinetic --set continuum.grid=[16,16]"
"$zerog" sweep "$sweep" $options --out "$work/serial" > /dev/null
mpirun -n 2 "$zerog" sweep "$sweep" $options --out "$work/mpi" > /dev/null
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
a, b = (json.load(open(f"{w}/{k}/continuum_sweep.json")) for k in ("serial", "mpi"))
for s in (a, b):
    for p in s["points"]:
        p.pop("wall_seconds"), p.pop("point_seconds")
same = a["points"] == b["points"] and a["columns"] == b["columns"]
print("continuum sweep on 2 ranks == 1 rank:", same)
sys.exit(0 if same else 1)
PY
