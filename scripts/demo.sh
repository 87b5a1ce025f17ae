#!/usr/bin/env bash
# The main job: set up, build, run the demo and draw its figure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/demo-coefficients
build/apps/zerog coefficients --range 0.02:1:99 --out "$out" --overwrite > /dev/null
build/apps/zerog plot "$out"
echo "demo: figure in $out/plots/coefficients.png"
