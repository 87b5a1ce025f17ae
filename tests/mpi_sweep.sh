#!/usr/bin/env bash
# A sweep spread over two MPI ranks gives the aggregate of one rank.
set -euo pipefail
zerog=$1 sweep=$2 work=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
"$zerog" sweep "$sweep" --quiet --out "$work/serial" > /dev/null
mpirun -n 2 "$zerog" sweep "$sweep" --quiet --out "$work/mpi" > /dev/null
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
a, b = (json.load(open(f"{w}/{k}/sweep.json")) for k in ("serial", "mpi"))
for s in (a, b):
    for p in s["points"]:
        p.pop("wall_seconds")
same = a["points"] == b["points"] and a["thresholds"] == b["thresholds"]
print("sweep on 2 ranks == 1 rank:", same)
sys.exit(0 if same else 1)
PY
