#!/usr/bin/env bash
# The noise floor: u_max and mean |vorticity| of equilibrium runs (alpha = alpha_w = 1) for
# both reference boxes, against run length and grid. Prints a Markdown table.
#   scripts/noise_floor.sh OUT_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1
echo "| box | grid | sample (collisions/disk) | run time (s) | u_max | mean abs(vorticity) (1/tau) | cells |"
echo "|---|---|---|---|---|---|---|"
run() {  # box case grid sample
  local name="$1-$3-$4" start=$(date +%s%N)
  build/apps/zerog simulate --quiet --overwrite "$2" --out "$out/$name" --set physics.alpha=1 \
    --set physics.alpha_w=1 --set "particles.grid=$3" --set "particles.sample=$4" > /dev/null
  local ms=$(( ($(date +%s%N) - start) / 1000000 ))
  /usr/bin/python3 - "$out/$name/summary.json" "$1" "$3" "$4" "$ms" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {int(sys.argv[5]) / 1000:.0f} | "
      f"{s['u_max']:.3g} ± {s['u_max_err']:.2g} | {s['mean_abs_vorticity']:.3g} ± {s['mean_abs_vorticity_err']:.2g} | {s['n_cells']} |")
PY
}
small=cases/small-alpha1-alphaw1.toml
large=cases/large-alpha0.9-alphaw1.toml
for sample in 10000 40000 160000; do run small "$small" "[8,8]" "$sample"; done
run small "$small" "[16,16]" 40000
for sample in 500 2000; do run large "$large" "[30,30]" "$sample"; done
run large "$large" "[15,15]" 2000
