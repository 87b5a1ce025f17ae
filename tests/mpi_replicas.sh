#!/usr/bin/env bash
# Replicas spread over two MPI ranks give the combined fields of the same replicas run one
# after another on one rank, bit for bit.
set -euo pipefail
zerog=$1 case=$2 work=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
set_args=(--set particles.warmup=500 --set particles.sample=4000)
"$zerog" simulate "$case" "${set_args[@]}" --replicas 3 --quiet --out "$work/serial" > /dev/null
mpirun -n 2 "$zerog" simulate "$case" "${set_args[@]}" --replicas 3 --quiet --out "$work/mpi" > /dev/null
/usr/bin/python3 - "$work" <<'PY'
import sys
import h5py, numpy as np
w = sys.argv[1]
a, b = (h5py.File(f"{w}/{k}/fields.h5", "r") for k in ("serial", "mpi"))
names = [n for n in a["fields"]]
same = names == [n for n in b["fields"]] and all(
    np.array_equal(a["fields"][n][...], b["fields"][n][...], equal_nan=True) for n in names)
print(f"combined fields of 3 replicas on 2 ranks == 1 rank ({len(names)} datasets):", same)
sys.exit(0 if same else 1)
PY
