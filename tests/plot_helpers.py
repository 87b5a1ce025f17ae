#!/usr/bin/python3
"""The figures' helpers in zerog.plot (python/zerog/plot.py): units as mathtext (no raw "sigma^-2"),
map axes that end at 0 and 1 (no alpha_w axis to 1.3), and missing map points drawn grey,
not in the colour of zero. Usage: plot_helpers.py SOURCE_DIR; exit 1 naming what fails."""
import os
import sys

import matplotlib
import numpy as np

sys.path.insert(0, os.path.join(sys.argv[1], "python"))
from zerog import plot  # noqa: E402

failures = []
for raw, tex in [("sigma^-2", r"$\sigma^{-2}$"), ("sqrt(T0/m)", r"$\sqrt{T_0/m}$"), ("1/tau", r"$1/\tau$"),
                 ("T0^(3/2) m^(-1/2) sigma^-2", r"$T_0^{3/2}\,m^{-1/2}\,\sigma^{-2}$"), ("n_bar", r"$\bar{n}$")]:
    if plot.tex_unit(raw) != tex:
        failures.append(f"tex_unit({raw!r}) = {plot.tex_unit(raw)!r}, not {tex!r}")
for values in ([0.4, 1.0], [0.0, 0.5, 1.0], [1.0]):
    edges = plot.axis_edges(values)
    if edges.min() < 0 or edges.max() > 1 or len(edges) != len(values) + 1:
        failures.append(f"axis_edges({values}) = {edges.tolist()}: outside [0, 1] or not one more than the values")
cmap = plot.missing_grey("RdBu_r")
missing = cmap(np.ma.masked_invalid([np.nan]))[0]
if np.allclose(missing, cmap(0.5)) or not np.allclose(missing, matplotlib.colors.to_rgba("lightgrey")):
    failures.append(f"a missing value is drawn {missing.tolist()}, not light grey")
for f in failures:
    print("plot_helpers:", f, file=sys.stderr)
if failures:
    sys.exit(1)
print("plot_helpers: units, map edges and missing points as meant")
