#!/usr/bin/env bash
# The 1D wall-layer family: a gas between two thermal walls with periodic sides, run with
# the particles and with every continuum model on the same bins, then tabulated
# (scripts/layer_family_table.py) and the wall coefficients of the elastic runs extracted
# (scripts/wall_layers.py). Resumable: a finished run is kept, an interrupted one resumed.
#
#   bash scripts/layer_family.sh OUT
#
# Environment (defaults in brackets):
#   FAMILY_L      box sides in lambda                        [3.75 7.5 15 30 60]
#   FAMILY_ALPHA  restitutions of the granular flows         [0.97 0.9 0.8 0.7]
#   FAMILY_FLOWS  which flows: fourier-linear (alpha = 1, walls 1.1 / 0.9), fourier-strong
#                 (1.6 / 0.6), granular (equal walls, FAMILY_ALPHA), couette (alpha = 1,
#                 walls at T0 moving at -0.2 / +0.2)       [all four]
#   SAMPLE_SCALE  multiplies every particle sample           [1]
#   ZEROG         the zerog binary                           [build/apps/zerog]
# The particle sample at L is the case's (20000 collisions a disk at 15 lambda) times 15 / L,
# at least 2000: the cost grows as L^3 then, the jump's signal falls as 1 / L.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: bash scripts/layer_family.sh OUT}
zerog=${ZEROG:-build/apps/zerog}
sides=${FAMILY_L:-3.75 7.5 15 30 60}
alphas=${FAMILY_ALPHA:-0.97 0.9 0.8 0.7}
flows=${FAMILY_FLOWS:-fourier-linear fourier-strong granular couette}
scale=${SAMPLE_SCALE:-1}
[ -x "$zerog" ] || { echo "layer_family: $zerog not built: bash scripts/build.sh" >&2; exit 2; }
mkdir -p "$out/particles" "$out/continuum"

# name case extra-sets...: one particle run and, but for Couette flow, each continuum model.
run_point() {
  local name=$1 case=$2 L=$3
  shift 3
  local bins sample
  bins=$(/usr/bin/python3 -c "print(round(4 * $L))")
  sample=$(/usr/bin/python3 -c "print(max(2000, round(20000 * 15 / $L * $scale)))")
  local sets=(--set "physics.L_over_lambda=$L" --set "particles.grid=[1,$bins]" "$@")
  local particles="$out/particles/$name"
  if [ ! -f "$particles/summary.json" ]; then
    echo "layer_family: particles $name (sample $sample)"
    if ! "$zerog" simulate "$case" "${sets[@]}" --set "particles.sample=$sample" --quiet --out "$particles" 2>&1 |
      tee "$particles.log"; then
      # E.g. an inelastic collapse at strong dissipation in a long box: recorded, the family goes on.
      echo "layer_family: particles $name failed (recorded as missing): $(tail -1 "$particles.log")" >&2
      return 0
    fi
  fi
  [[ $name == couette-* ]] && return 0
  local model walls
  for model in navier-stokes:fixed navier-stokes:kinetic grad13:kinetic r13:kinetic; do
    walls=${model#*:}
    local folder="$out/continuum/$name-${model%%:*}-$walls"
    [ -f "$folder/summary.json" ] && continue
    echo "layer_family: continuum $name ${model%%:*} ($walls walls)"
    "$zerog" flow "$case" "${sets[@]}" --set "continuum.grid=[4,$bins]" --set "continuum.model=${model%%:*}" \
      --set "continuum.walls=$walls" --overwrite --out "$folder" >"$folder.log" 2>&1 ||
      echo "layer_family: $folder: no steady state (recorded as missing)" >&2
  done
}

for L in $sides; do
  for flow in $flows; do
    case $flow in
      fourier-linear) run_point "fourier-linear-L$L" cases/layer-fourier-linear.toml "$L" ;;
      fourier-strong) run_point "fourier-strong-L$L" cases/layer-fourier-strong.toml "$L" ;;
      couette)
        run_point "couette-L$L" cases/layer-granular.toml "$L" --set physics.alpha=1 \
          --set physics.U_bottom=-0.2 --set physics.U_top=0.2 ;;
      granular)
        for alpha in $alphas; do
          run_point "granular-alpha$alpha-L$L" cases/layer-granular.toml "$L" --set "physics.alpha=$alpha"
        done ;;
      *) echo "layer_family: FAMILY_FLOWS: unknown flow '$flow' (accepted: fourier-linear fourier-strong granular couette)" >&2
         exit 2 ;;
    esac
  done
done

/usr/bin/python3 scripts/layer_family_table.py "$out"
elastic=$(ls -d "$out"/particles/fourier-linear-L* "$out"/particles/couette-L* 2>/dev/null || true)
if [ -n "$elastic" ]; then
  # shellcheck disable=SC2086
  /usr/bin/python3 scripts/wall_layers.py $elastic --json "$out/wall_coefficients.json" | tee "$out/wall_coefficients.txt"
fi
echo "layer_family: tables in $out/family.csv and $out/wall_coefficients.txt, figure $out/bulk_temperature_error.png"
