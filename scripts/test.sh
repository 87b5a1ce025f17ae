#!/usr/bin/env bash
# The default test suite: set up, build, run every test but the opt-in `validation` and `long` labels.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build
ctest --output-on-failure --label-exclude "validation|long" -j "$(nproc)" --timeout 900
