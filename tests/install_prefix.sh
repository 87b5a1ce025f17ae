#!/usr/bin/env bash
# cmake --install into a fresh prefix: PREFIX/bin/zerog runs from there, without the build
# tree on PATH, draws a figure with the Python package installed beside it, and that package
# imports from the prefix.
# Usage: install_prefix.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -x "$work/prefix/bin/zerog" || { echo "install_prefix: no bin/zerog" >&2; exit 1; }
package=$(ls -d "$work"/prefix/lib/python3.*/dist-packages/zerog 2>/dev/null | head -1)
test -f "$package/plot.py" || { echo "install_prefix: no lib/python3.X/dist-packages/zerog/plot.py" >&2; exit 1; }
export PATH="$work/prefix/bin:/usr/bin:/bin"
unset ZEROG_PYTHON_DIR PYTHONPATH
cd "$work"
zerog check "$source/cases/demo.toml" > check.txt
grep -q "^  N " check.txt || { echo "install_prefix: zerog check printed no N" >&2; cat check.txt >&2; exit 1; }
zerog simulate "$source/cases/demo.toml" --set particles.warmup=20 --set particles.sample=20 --quiet --out run > /dev/null
# The installed package, not the source tree's, draws the figures: a copy that leaves a mark.
sed -i 's|^if __name__ == "__main__":|open(os.path.join(sys.argv[1], "drawn_by_installed_package"), "w").close()\n&|' \
  "$package/plot.py"
zerog plot run > plot.log 2>&1 || { echo "install_prefix: zerog plot failed:" >&2; cat plot.log >&2; exit 1; }
test -f run/plots/temperature.png || { echo "install_prefix: no run/plots/temperature.png" >&2; exit 1; }
test -f run/drawn_by_installed_package || { echo "install_prefix: the figures were not drawn by the installed package" >&2; exit 1; }
PYTHONPATH="$(dirname "$package")" /usr/bin/python3 -c "import zerog; r = zerog.load('run'); assert r.kind == 'simulate', r.kind" ||
  { echo "install_prefix: the installed package does not load the run" >&2; exit 1; }
echo "install_prefix: $work/prefix/bin/zerog ran, its package drew run/plots/temperature.png and loads the run"
