#!/usr/bin/python3
"""Tabulates the 1D wall-layer family of scripts/layer_family.sh: per flow, L / lambda and
continuum model, the centre temperature of the particles and of the model on the same bins,
and the model's error.

    python3 scripts/layer_family_table.py OUT

Writes OUT/family.csv and OUT/bulk_temperature_error.png. The centre temperature is the
mean over the bins within L / 10 of the mid-plane (its error from the bins' error bars).
Python 3 with numpy, h5py and matplotlib.
"""

import csv
import glob
import os
import re
import sys

import numpy as np

MODELS = ("navier-stokes-fixed", "navier-stokes-kinetic", "grad13-kinetic", "r13-kinetic")
LABELS = {"navier-stokes-fixed": "Navier-Stokes, fixed walls", "navier-stokes-kinetic": "Navier-Stokes, kinetic walls",
          "grad13-kinetic": "Grad13, kinetic walls", "r13-kinetic": "R13, kinetic walls"}
NAME = re.compile(r"^(?P<flow>fourier-linear|fourier-strong|granular-alpha(?P<alpha>[0-9.]+))-L(?P<L>[0-9.]+)$")


def profile(path, name="T"):
    import h5py

    with h5py.File(path, "r") as f:
        value = np.asarray(f["fields/" + name], dtype=float).mean(axis=1)
        error_name = "fields/" + name + "_err"
        error = (np.sqrt((np.asarray(f[error_name], dtype=float) ** 2).sum(axis=1)) / f[error_name].shape[1]
                 if error_name in f else np.zeros_like(value))
        y = np.asarray(f["grid/y_lambda"], dtype=float)
    return y, value, error


def centre(y, value, error):
    L = y[-1] + y[0]  # bin centres are symmetric about L / 2
    middle = np.abs(y - L / 2) <= L / 10
    return float(value[middle].mean()), float(np.sqrt((error[middle] ** 2).sum()) / middle.sum())


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = argv[1]
    rows = []
    for folder in sorted(glob.glob(os.path.join(out, "particles", "*"))):
        match = NAME.match(os.path.basename(folder))
        fields = os.path.join(folder, "fields.h5")
        if not match or not os.path.isfile(fields):
            continue
        y, T, T_err = profile(fields)
        T_c, T_c_err = centre(y, T, T_err)
        flow = "granular" if match["alpha"] else match["flow"]
        for model in MODELS:
            bins = os.path.join(out, "continuum", f"{os.path.basename(folder)}-{model}", "flow_bins.h5")
            row = {"flow": flow, "alpha": match["alpha"] or "1", "L_over_lambda": match["L"], "model": model,
                   "T_centre_particles": f"{T_c:.5f}", "T_centre_particles_err": f"{T_c_err:.5f}",
                   "T_first_bin_particles": f"{T[0]:.5f}"}
            if os.path.isfile(bins):
                _, T_m, T_m_err = profile(bins)
                T_mc, _ = centre(y, T_m, T_m_err)
                row.update(T_centre_model=f"{T_mc:.5f}", error_percent=f"{100 * (T_mc / T_c - 1):.2f}",
                           T_first_bin_model=f"{T_m[0]:.5f}")
            else:
                row.update(T_centre_model="", error_percent="", T_first_bin_model="")
            rows.append(row)
    if not rows:
        print(f"layer_family_table: {out}: no finished particle runs of the family", file=sys.stderr)
        return 2
    path = os.path.join(out, "family.csv")
    with open(path + ".tmp", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(path + ".tmp", path)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    flows = sorted({(r["flow"], r["alpha"]) for r in rows}, key=lambda k: (k[0], -float(k[1])))
    fig, axes = plt.subplots(1, len(flows), figsize=(3.2 * len(flows), 3.2), sharey=True, squeeze=False)
    for ax, (flow, alpha) in zip(axes[0], flows):
        for model in MODELS:
            points = sorted((float(r["L_over_lambda"]), float(r["error_percent"])) for r in rows
                            if r["flow"] == flow and r["alpha"] == alpha and r["model"] == model and r["error_percent"])
            if points:
                ax.plot(*zip(*points), marker="o", label=LABELS[model])
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xscale("log")
        ax.set_xlabel("L / lambda")
        ax.set_title(f"{flow}, alpha = {alpha}" if flow == "granular" else flow, fontsize=9)
    axes[0][0].set_ylabel("centre T: model / particles - 1 (%)")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    figure = os.path.join(out, "bulk_temperature_error.png")
    fig.savefig(figure + ".tmp.png", dpi=120)
    os.replace(figure + ".tmp.png", figure)
    print(f"layer_family_table: {len(rows)} rows in {path}, figure {figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
