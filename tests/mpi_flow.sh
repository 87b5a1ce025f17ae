#!/usr/bin/env bash
# The steady flow with kinetic walls, Navier-Stokes and the 13-moment models, on two MPI ranks
# equals the serial one, field by field.
set -euo pipefail
zerog=$1 case=$2 work=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
for model in navier-stokes grad13 r13; do
  options=(--set continuum.grid=[32,32] --set continuum.walls=kinetic --set continuum.model=$model)
  "$zerog" flow "$case" "${options[@]}" --out "$work/serial-$model" > /dev/null
  mpirun -n 2 "$zerog" flow "$case" "${options[@]}" --out "$work/mpi-$model" > /dev/null
done
/usr/bin/python3 - "$work" <<'PY'
import sys
import h5py, numpy as np
w = sys.argv[1]
failed = False
for model in ("navier-stokes", "grad13", "r13"):
    worst = 0.0
    with h5py.File(f"{w}/serial-{model}/flow.h5") as a, h5py.File(f"{w}/mpi-{model}/flow.h5") as b:
        for name in a["fields"]:
            x, y = a["fields"][name][()], b["fields"][name][()]
            worst = max(worst, float(np.max(np.abs(x - y)) / max(np.max(np.abs(x)), 1e-300)))
    print(f"{model} flow on 2 ranks against 1: largest relative difference over the fields {worst:.3g}")
    failed = failed or not worst < 1e-9
sys.exit(1 if failed else 0)
PY
