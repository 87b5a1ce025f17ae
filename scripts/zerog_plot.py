#!/usr/bin/python3
"""Figures for a zerog output folder: `zerog plot DIR` runs this with Debian's python3.

Looks at what the folder holds and draws what fits into DIR/plots/*.png:
  coefficients.json  ->  coefficients.png (reduced transport coefficients against alpha)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def save(fig, folder, name):
    plots = os.path.join(folder, "plots")
    os.makedirs(plots, exist_ok=True)
    final = os.path.join(plots, name)
    partial = os.path.join(plots, "." + name + ".partial.png")
    fig.savefig(partial, dpi=130, bbox_inches="tight")
    plt.close(fig)
    os.replace(partial, final)
    print(final)


def plot_coefficients(folder):
    with open(os.path.join(folder, "coefficients.json")) as f:
        rows = json.load(f)
    if isinstance(rows, dict):
        rows = [rows]
    rows.sort(key=lambda r: r["alpha"])
    alpha = [r["alpha"] for r in rows]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for key, label in [("eta", r"$\eta^*$"), ("kappa", r"$\kappa^*$"), ("mu", r"$\mu^*$"),
                       ("kappa_minus_mu", r"$\kappa^*-\mu^*$")]:
        left.plot(alpha, [r[key] for r in rows], label=label)
    left.axhline(0, color="0.6", lw=0.8)
    left.set_ylim(-2, 4)
    left.set_xlabel(r"restitution coefficient $\alpha$")
    left.set_ylabel("reduced coefficient")
    left.set_title("transport coefficients (units $\\eta_0$, $\\kappa_0$, $T\\kappa_0/n$)")
    singular = [r["alpha"] for r in rows if r["kappa_minus_mu"] <= 0]
    if singular:
        left.axvspan(min(singular), max(singular), color="red", alpha=0.08,
                     label=r"$\kappa^*-\mu^*\leq 0$")
    left.legend(loc="upper right")
    right.plot(alpha, [r["zeta"] for r in rows], label=r"$\zeta^*$ (units $\nu_0$)")
    right.plot(alpha, [r["a2"] for r in rows], label=r"$a_2$")
    right.axhline(0, color="0.6", lw=0.8)
    right.set_xlabel(r"restitution coefficient $\alpha$")
    right.set_title("cooling rate and Sonine coefficient")
    right.legend()
    fig.suptitle("Inelastic hard disks, d = 2, dilute, standard first Sonine approximation")
    save(fig, folder, "coefficients.png")


def main():
    if len(sys.argv) != 2:
        print("usage: zerog_plot.py DIR", file=sys.stderr)
        return 2
    folder = sys.argv[1]
    drawn = 0
    if os.path.exists(os.path.join(folder, "coefficients.json")):
        plot_coefficients(folder)
        drawn += 1
    if drawn == 0:
        print(f"zerog plot: error: {folder}: nothing to plot (no coefficients.json)",
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
