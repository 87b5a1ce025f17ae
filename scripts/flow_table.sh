#!/usr/bin/env bash
# The steady continuum flows against particle runs, case by case: for each case file,
#   zerog flow with Navier-Stokes and fixed walls, Navier-Stokes and kinetic walls, and the
#   13-moment models (kinetic walls), zerog compare against the particle run RUNS/<case name>
#   (from scripts/run_cases.sh or zerog simulate --out RUNS/<case name>),
# then one table row per case and model (Markdown, on stdout); a model without a steady state
# gets a row with zerog's message (kept in OUT/<case name>/flow-<model>.err).
#   bash scripts/flow_table.sh RUNS OUT case.toml ... [-- --set continuum.grid=[128,128] ...]
# MODELS="fixed kinetic" (a subset of fixed, kinetic, grad13, r13) leaves the others out.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=$1 out=$2
shift 2
cases=() extra=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then shift; extra=("$@"); break; fi
  cases+=("$1"); shift
done
zerog=${ZEROG:-build/apps/zerog}  # the program (a copy lets a long table run beside rebuilds)
models=${MODELS:-fixed kinetic grad13 r13}
for c in "${cases[@]}"; do
  name=$(basename "$c" .toml)
  for model in $models; do
    case $model in
      grad13 | r13) options=(--set continuum.model=$model --set continuum.walls=kinetic) ;;
      *) options=(--set continuum.walls=$model) ;;
    esac
    mkdir -p "$out/$name"
    rm -rf "$out/$name/compare-$model"
    "$zerog" flow "$c" "${options[@]}" "${extra[@]}" --overwrite --out "$out/$name/flow-$model" > /dev/null \
      2> "$out/$name/flow-$model.err" || continue
    "$zerog" compare "$runs/$name" "$out/$name/flow-$model" --overwrite --out "$out/$name/compare-$model" > /dev/null
  done
done
/usr/bin/python3 - "$out" "$models" "${cases[@]}" <<'PY'
import json, os, sys
out, models, cases = sys.argv[1], sys.argv[2].split(), sys.argv[3:]
print("| case | model | T bulk | T thermal-wall bins | T sidewall bins | (P_yy-P_xx)/p bulk, particles / continuum | "
      "u_max particles / continuum | cells | flow centres | lower-left cell, particles / continuum |")
print("|---|---|---|---|---|---|---|---|---|---|")
sense = {None: "none", 1: "ccw", -1: "cw"}
for c in cases:
    name = os.path.basename(c)[:-5]
    for model in models:
        label = {"fixed": "NS, fixed walls", "kinetic": "NS, kinetic walls", "grad13": "Grad13", "r13": "R13"}[model]
        if not os.path.exists(f"{out}/{name}/compare-{model}/summary.json"):
            message = open(f"{out}/{name}/flow-{model}.err").read().strip().splitlines()[-1:]
            print(f"| {name} | {label} | {' '.join(message)} |||||||")
            continue
        s = json.load(open(f"{out}/{name}/compare-{model}/summary.json"))
        T, f, st = s["comparison"]["T"], s["flow"]["normal_stress_difference"]["bulk"], s["structure"]
        pct = lambda r: f"{100 * r['relative_difference']:+.1f} %"
        mean2 = lambda a, b: {"relative_difference": 0.5 * (T[a]["relative_difference"] + T[b]["relative_difference"])}
        p, q = st["particles"], st["continuum"]
        print(f"| {name} | {label} | {pct(T['bulk'])} | {pct(mean2('bottom', 'top'))} | {pct(mean2('left', 'right'))} | "
              f"{f['particles']:+.3f} / {f['continuum']:+.4f} | {p['u_max']:.4f} ± {p.get('u_max_err', 0):.4f} / "
              f"{q['u_max']:.4f} | {p['n_cells']} / {q['n_cells']} | {p['n_flow_centers']} / {q['n_flow_centers']} | "
              f"{sense[p['lower_left_sign']]} / {sense[q['lower_left_sign']]} |")
PY
