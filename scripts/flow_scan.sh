#!/usr/bin/env bash
# The flow strength of the continuum models beside the particles' over a finished sweep: for
# point of SWEEP_DIR (zerog sweep of the sweep file's base case CASE), zerog flow with
# Navier-Stokes (kinetic walls) and the 13-moment model at the point's alpha and alpha_w, then
# one Markdown row per point with u_max, mean |vorticity| and the cells on the particle bins
# (the particles' u_max and vorticity have a positive noise floor: see the alpha = alpha_w = 1
# baseline).
#   bash scripts/flow_scan.sh SWEEP_DIR CASE OUT [-- --set continuum.grid=[64,64] ...]
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=$1 case=$2 out=$3
shift 3
extra=()
if [ $# -gt 0 ] && [ "$1" = "--" ]; then shift; extra=("$@"); fi
zerog=${ZEROG:-build/apps/zerog}
mkdir -p "$out"
/usr/bin/python3 - "$sweep" > "$out/points.txt" <<'PY'
import json, sys
s = json.load(open(f"{sys.argv[1]}/sweep.json"))
for p in s["points"]:
    print(p["name"], p["alpha"], p["alpha_w"])
PY
while read -r name alpha alpha_w; do
  for model in navier-stokes grad13; do
    "$zerog" flow "$case" --set physics.alpha="$alpha" --set physics.alpha_w="$alpha_w" \
      --set continuum.model=$model --set continuum.walls=kinetic "${extra[@]}" --overwrite \
      --out "$out/$name/$model" > /dev/null 2> "$out/$name-$model.err" || true
  done
done < "$out/points.txt"
/usr/bin/python3 - "$sweep" "$out" <<'PY'
import json, os, sys
import h5py, numpy as np
sweep, out = sys.argv[1:]
s = json.load(open(f"{sweep}/sweep.json"))
def continuum(name, model):
    folder = f"{out}/{name}/{model}"
    if not os.path.exists(f"{folder}/summary.json"):
        return None
    summary = json.load(open(f"{folder}/summary.json"))
    with h5py.File(f"{folder}/flow_bins.h5") as f:
        vorticity = np.mean(np.abs(f["fields/vorticity"][()]))
    bins = summary["bins"]
    ll = [c["sign"] for c in bins["cells"] if c["x"] < summary["parameters"]["physics"]["L_over_lambda"] / 2
          and c["y"] < summary["parameters"]["physics"]["L_over_lambda"] / 2]
    return bins["u_max"], vorticity, bins["n_cells"], ll
print("| alpha | alpha_w | particles u_max | particles mean abs(vorticity) (1/tau) | cells | "
      "NS u_max | NS vorticity | NS cells | Grad13 u_max | Grad13 vorticity | Grad13 cells |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for p in sorted(s["points"], key=lambda p: (p["alpha"], -p["alpha_w"])):
    row = f"| {p['alpha']:g} | {p['alpha_w']:g} | {p['u_max']:.4f} ± {p['u_max_err']:.4f} | " \
          f"{p['mean_abs_vorticity']:.3g} ± {p['mean_abs_vorticity_err']:.2g} | {p['n_cells']} |"
    for model in ("navier-stokes", "grad13"):
        c = continuum(p["name"], model)
        row += " failed | | |" if c is None else f" {c[0]:.4f} | {c[1]:.3g} | {c[2]} |"
    print(row)
PY
