#!/usr/bin/env bash
# The base state on two MPI ranks equals the serial one (to solver tolerance).
set -euo pipefail
zerog=$1 case=$2 work=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
"$zerog" basestate "$case" --set continuum.grid=[32,32] --out "$work/serial" > /dev/null
mpirun -n 2 "$zerog" basestate "$case" --set continuum.grid=[32,32] --out "$work/mpi" > /dev/null
/usr/bin/python3 - "$work" <<'PY'
import sys, h5py, numpy as np
w = sys.argv[1]
a = np.array(h5py.File(f"{w}/serial/basestate.h5", "r")["fields/T"])
b = np.array(h5py.File(f"{w}/mpi/basestate.h5", "r")["fields/T"])
d = float(abs(a - b).max())
print(f"max |T(2 ranks) - T(1 rank)| = {d:.3g}")
sys.exit(0 if d < 1e-9 else 1)
PY
