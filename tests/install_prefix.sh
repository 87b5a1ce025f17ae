#!/usr/bin/env bash
# cmake --install into a fresh prefix: PREFIX/bin/zerog runs from there, without the build
# tree on PATH, and draws a figure with the script installed beside it.
# Usage: install_prefix.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -x "$work/prefix/bin/zerog" || { echo "install_prefix: no bin/zerog" >&2; exit 1; }
test -f "$work/prefix/share/zerog/zerog_plot.py" || { echo "install_prefix: no share/zerog/zerog_plot.py" >&2; exit 1; }
export PATH="$work/prefix/bin:/usr/bin:/bin"
unset ZEROG_SCRIPTS_DIR
cd "$work"
zerog check "$source/cases/demo.toml" > check.txt
grep -q "^  N " check.txt || { echo "install_prefix: zerog check printed no N" >&2; cat check.txt >&2; exit 1; }
zerog simulate "$source/cases/demo.toml" --set particles.warmup=20 --set particles.sample=20 --quiet --out run > /dev/null
# The installed script, not the source tree's, draws the figures: a copy that leaves a mark.
sed -i 's|^if __name__ == "__main__":|open(os.path.join(sys.argv[1], "drawn_by_installed_script"), "w").close()\n&|' \
  "$work/prefix/share/zerog/zerog_plot.py"
zerog plot run > plot.log 2>&1 || { echo "install_prefix: zerog plot failed:" >&2; cat plot.log >&2; exit 1; }
test -f run/plots/temperature.png || { echo "install_prefix: no run/plots/temperature.png" >&2; exit 1; }
test -f run/drawn_by_installed_script || { echo "install_prefix: the figures were not drawn by share/zerog's script" >&2; exit 1; }
echo "install_prefix: $work/prefix/bin/zerog ran and its share/zerog script drew run/plots/temperature.png"
