#!/usr/bin/env bash
# Base states of the reference boxes at alpha = 0.9, alpha_w from 1 down to 0, on three
# grids (grid convergence). Prints a Markdown table.   scripts/basestate_table.sh OUT_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1
echo "| box | alpha_w | grid | P~ | T_min | T_center | seconds |"
echo "|---|---|---|---|---|---|---|"
for box in large small; do
  case_file=cases/$box-alpha0.9-alphaw0.9.toml
  [ "$box" = small ] && case_file=cases/small-alpha0.9-alphaw0.7.toml
  for aw in 1 0.9 0.6 0.4 0; do
    for n in 64 128 256; do
      dir="$out/$box-$aw-$n"
      build/apps/zerog basestate "$case_file" --set physics.alpha_w=$aw --set "continuum.grid=[$n,$n]" \
        --out "$dir" --overwrite > /dev/null
      /usr/bin/python3 - "$dir/summary.json" "$box" "$aw" "$n" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]}^2 | {s['P_tilde']:.8f} | {s['T_min']:.6f} | {s['T_center']:.6f} | {s['wall_seconds']:.2f} |")
PY
    done
  done
done
