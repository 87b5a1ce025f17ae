#!/usr/bin/env bash
# The spectrum on two MPI ranks (MUMPS across ranks) equals the serial one, and the
# threshold search runs there too.
set -euo pipefail
zerog=$1 case=$2 work=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
"$zerog" stability "$case" --set continuum.grid=[32,32] --out "$work/serial" > /dev/null
mpirun -n 2 "$zerog" stability "$case" --set continuum.grid=[32,32] --out "$work/mpi" > /dev/null
mpirun -n 2 "$zerog" threshold "$case" --set continuum.grid=[16,16] --steps 2 --out "$work/threshold" 2> /dev/null
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
a = json.load(open(f"{w}/serial/summary.json"))["leading"]
b = json.load(open(f"{w}/mpi/summary.json"))["leading"]
t = json.load(open(f"{w}/threshold/summary.json"))["thresholds"]
d = abs(complex(a["re"], abs(a["im"])) - complex(b["re"], abs(b["im"])))
print(f"leading eigenvalue: 1 rank {a['re']:.12g}{a['im']:+.12g}i, 2 ranks {b['re']:.12g}{b['im']:+.12g}i; "
      f"threshold on 2 ranks: {t[0]['status']}")
sys.exit(0 if d < 1e-9 * abs(complex(a["re"], a["im"])) and a["sector"] == b["sector"] and len(t) == 1 else 1)
PY
