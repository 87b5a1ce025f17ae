#!/usr/bin/env bash
# scripts/wall_layers.py on continuum flows whose jump coefficient is known: kinetic
# Navier-Stokes in a linear Fourier flow has, at both walls and every L, Maxwell's
# c = 4 sqrt(2 pi) / 3 = 3.3422 with the conditions as derived (accommodation 1: the analytic
# reference), and any other coefficient a case asks for with continuum.jump_coefficient (the
# accommodation form of the conditions), the measured default among them.
# Usage: wall_layers_flow.sh ZEROG SOURCE_DIR WORK_DIR
set -euo pipefail
zerog=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
for jump in maxwell 4.2 default; do
  sets=(--set continuum.grid=[4,60] --set continuum.walls=kinetic)
  case $jump in
    maxwell) sets+=(--set continuum.jump_coefficient=3.3421710328413337) ;;
    default) ;;
    *) sets+=(--set "continuum.jump_coefficient=$jump") ;;
  esac
  "$zerog" flow "$source/cases/layer-fourier-linear.toml" "${sets[@]}" --out "$work/$jump" > "$work/$jump.log"
  /usr/bin/python3 "$source/scripts/wall_layers.py" "$work/$jump" --json "$work/$jump.json" > "$work/$jump.txt"
done
/usr/bin/python3 - "$work" <<'PY'
import json, math, os, sys
work = sys.argv[1]
for jump in ("maxwell", "4.2", "default"):
    run = json.load(open(os.path.join(work, jump + ".json")))["runs"][0]
    stated = json.load(open(os.path.join(work, jump, "summary.json")))["wall_coefficients"]["jump"]
    expected = {"maxwell": 4 * math.sqrt(2 * math.pi) / 3, "default": 3.72}.get(jump) or float(jump)
    if abs(stated - expected) > 1e-12:
        sys.exit(f"wall_layers_flow: {jump}: summary.json states the jump {stated}, not {expected}")
    for wall in ("bottom", "top"):
        c = run[f"jump_{wall}"]["value"]
        if abs(c - expected) > 1e-3 * expected:
            sys.exit(f"wall_layers_flow: {jump}: the {wall} jump coefficient is {c:.5f}, expected {expected:.5f}")
    print(f"wall_layers_flow: {jump}: jump coefficients {run['jump_bottom']['value']:.5f}, "
          f"{run['jump_top']['value']:.5f} (expected {expected:.5f})")
PY
