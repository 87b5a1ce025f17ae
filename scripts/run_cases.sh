#!/usr/bin/env bash
# Runs case files and prints a Markdown table of what each found, then writes each case's
# measured run time into its header (the RUNTIME placeholder or the previous figure).
#   scripts/run_cases.sh OUT_DIR CASE.toml ...
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1
shift
echo "| case | N | collisions | run time (s) | u_max | mean abs(vorticity) (1/tau) | cells | flow centres | steady |"
echo "|---|---|---|---|---|---|---|---|---|"
for case in "$@"; do
  name=$(basename "$case" .toml)
  start=$(date +%s%N)
  build/apps/zerog simulate --quiet --overwrite "$case" --out "$out/$name" > /dev/null
  seconds=$(( ($(date +%s%N) - start) / 1000000000 ))
  build/apps/zerog plot "$out/$name" > /dev/null
  /usr/bin/python3 - "$out/$name/summary.json" "$name" "$seconds" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {s['N']} | {s['collisions']:.3g} | {float(sys.argv[3]):.0f} | "
      f"{s['u_max']:.3g} ± {s['u_max_err']:.2g} | {s['mean_abs_vorticity']:.3g} ± {s['mean_abs_vorticity_err']:.2g} | "
      f"{s['n_cells']} | {s['n_flow_centers']} | {s['steady_state']} |")
PY
  sed -i -E "s/(on one core of this machine class|measured): (RUNTIME|[0-9]+ s)/\1: $seconds s/" "$case"
done
