#!/usr/bin/env bash
# The flow strength of the continuum models beside the particles' over a finished sweep or
# amplitude curve: for each point of DIR (zerog sweep or zerog onset of the case CASE), zerog
# flow with Navier-Stokes (kinetic walls) and the 13-moment models at the point's alpha and
# alpha_w, then one Markdown row per point: for a sweep u_max, mean |vorticity| and the cells
# on the particle bins (the particles' u_max and vorticity have a positive noise floor: see
# the alpha = alpha_w = 1 baseline); for an amplitude curve the pattern amplitudes on the
# particle bins.
#   bash scripts/flow_scan.sh DIR CASE OUT [-- --set continuum.grid=[64,64] ...]
# MODELS="navier-stokes grad13" (a subset of navier-stokes, grad13, r13) leaves the others out.
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=$1 case=$2 out=$3
shift 3
extra=()
if [ $# -gt 0 ] && [ "$1" = "--" ]; then shift; extra=("$@"); fi
zerog=${ZEROG:-build/apps/zerog}
models=${MODELS:-navier-stokes grad13 r13}
mkdir -p "$out"
/usr/bin/python3 - "$sweep" > "$out/points.txt" <<'PY'
import json, os, sys
if os.path.exists(f"{sys.argv[1]}/onset.json"):
    o = json.load(open(f"{sys.argv[1]}/onset.json"))
    for p in o["points"]:
        print(f"alphaw{p['alpha_w']:g}", o["alpha"], p["alpha_w"])
else:
    for p in json.load(open(f"{sys.argv[1]}/sweep.json"))["points"]:
        print(p["name"], p["alpha"], p["alpha_w"])
PY
while read -r name alpha alpha_w; do
  for model in $models; do
    "$zerog" flow "$case" --set physics.alpha="$alpha" --set physics.alpha_w="$alpha_w" \
      --set continuum.model=$model --set continuum.walls=kinetic "${extra[@]}" --overwrite \
      --out "$out/$name/$model" > /dev/null 2> "$out/$name-$model.err" || true
  done
done < "$out/points.txt"
/usr/bin/python3 - "$sweep" "$out" "$models" <<'PY'
import json, os, sys
import h5py, numpy as np
sweep, out, models = sys.argv[1], sys.argv[2], sys.argv[3].split()
label = {"navier-stokes": "NS", "grad13": "Grad13", "r13": "R13"}
if os.path.exists(f"{sweep}/onset.json"):
    o = json.load(open(f"{sweep}/onset.json"))
    def amplitudes(entries):
        return {a["name"]: a for a in entries}
    names = [f["pattern"] for f in o["fits"]]
    print("| alpha | alpha_w | " + " | ".join(f"particles A {n} | " + " | ".join(f"{label[m]} A {n}" for m in models)
                                            for n in names) + " |")
    print("|---|---|" + "---|" * ((1 + len(models)) * len(names)))
    for p in o["points"]:
        row = f"| {o['alpha']:g} | {p['alpha_w']:g} |"
        folder = f"alphaw{p['alpha_w']:g}"
        continuum = {}
        for model in models:
            f = f"{out}/{folder}/{model}/summary.json"
            continuum[model] = amplitudes(json.load(open(f))["bins"]["amplitudes"]) if os.path.exists(f) else None
        for n in names:
            if "failure" in p:
                row += " failed |"
            else:
                a = amplitudes(p["amplitudes"])[n]
                row += f" {a['value']:.4f} ± {a['error']:.4f} |"
            for model in models:
                c = continuum[model]
                row += " failed |" if c is None else f" {c[n]['value']:.4f} |"
        print(row)
    sys.exit(0)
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
    return bins["u_max"], vorticity, bins["n_cells"], "".join("+" if sign > 0 else "-" for sign in ll)
print("| alpha | alpha_w | particles u_max | particles mean abs(vorticity) (1/tau) | cells | " +
      " | ".join(f"{label[m]} u_max | {label[m]} vorticity | {label[m]} cells (signs in the lower-left quadrant, + ccw)"
                 for m in models) + " |")
print("|---|---|---|---|---|" + "---|---|---|" * len(models))
for p in sorted(s["points"], key=lambda p: (p["alpha"], -p["alpha_w"])):
    if p.get("failure"):
        row = f"| {p['alpha']:g} | {p['alpha_w']:g} | failed: {p['failure'].split(':')[0]} | | |"
    else:
        run = json.load(open(f"{sweep}/points/{p['name']}/summary.json"))
        row = f"| {p['alpha']:g} | {p['alpha_w']:g} | {p['u_max']:.4f} ± {p['u_max_err']:.4f} | " \
              f"{run['mean_abs_vorticity']:.3g} ± {run['mean_abs_vorticity_err']:.2g} | {p['n_cells']} |"
    for model in models:
        c = continuum(p["name"], model)
        row += " failed | | |" if c is None else f" {c[0]:.4f} | {c[1]:.3g} | {c[2]} ({c[3]}) |"
    print(row)
PY
