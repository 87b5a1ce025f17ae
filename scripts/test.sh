#!/usr/bin/env bash
# The default test suite: set up, build, run every test but the opt-in `validation` and `long` labels.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build
# The tests' measured durations (tests/ctest_costs.txt, from a run on two cores), so that a
# fresh build starts the long ones first, as ctest does once it has timed them itself.
mkdir -p Testing/Temporary
[ -f Testing/Temporary/CTestCostData.txt ] || cp ../tests/ctest_costs.txt Testing/Temporary/CTestCostData.txt
ctest --output-on-failure --label-exclude "validation|long" -j "$(nproc)" --timeout 900
