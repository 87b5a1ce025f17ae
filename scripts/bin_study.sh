#!/usr/bin/env bash
# How much of u_max is resolution and noise: the small-box reference cases sampled on 8x8,
# 16x16 and 32x32 bins. The sampler never changes the dynamics, so the three grids see the
# same trajectory (same seed, same sample length); only the binning differs. Prints a
# Markdown table.
#   scripts/bin_study.sh OUT_DIR [ZEROG]
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1 zerog=${2:-build/apps/zerog}
echo "| case | bins | u_max | mean abs(vorticity) (1/tau) | A four_cell | A eight_cell | cells |"
echo "|---|---|---|---|---|---|---|"
for c in cases/small-alpha1-alphaw1.toml cases/small-alpha1-alphaw0.7.toml cases/small-alpha0.9-alphaw0.7.toml \
         cases/small-alpha0.9-alphaw0.5.toml cases/small-alpha0.9-alphaw0.4.toml; do
  for n in 8 16 32; do
    name="$(basename "$c" .toml)-$n"
    "$zerog" simulate --quiet --overwrite "$c" --out "$out/$name" --set "particles.grid=[$n,$n]" > /dev/null
    /usr/bin/python3 - "$out/$name/summary.json" "$(basename "$c" .toml)" "$n" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
a = {x["name"]: x for x in s["amplitudes"]}
f = lambda x: f"{x['value']:.3g} ± {x['error']:.2g}"
print(f"| {sys.argv[2]} | {sys.argv[3]}x{sys.argv[3]} | {s['u_max']:.3g} ± {s['u_max_err']:.2g} | "
      f"{s['mean_abs_vorticity']:.3g} ± {s['mean_abs_vorticity_err']:.2g} | {f(a['four_cell'])} | {f(a['eight_cell'])} | {s['n_cells']} |")
PY
  done
done
