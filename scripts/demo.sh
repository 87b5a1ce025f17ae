#!/usr/bin/env bash
# The main job: set up, build, simulate the demo case (convection in the small box of the
# reference work, about two minutes on one core) and draw its figures.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/demo
build/apps/zerog simulate cases/demo.toml --out "$out" --overwrite
build/apps/zerog plot "$out"
echo "demo: figure in $out/plots/temperature.png (and vorticity.png, density.png, profiles.png)"
