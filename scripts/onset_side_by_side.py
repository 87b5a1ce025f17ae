#!/usr/bin/python3
"""The onset side by side, for docs/onset.md and the README: the four particle amplitude
curves (small and large box, alpha = 1 and 0.9; docs/data/onset_*_box_amplitudes.csv, from
zerog onset) with each continuum model's curve along its followed branch over them.

  python3 scripts/onset_side_by_side.py --sweeps KIND=DIR ...
      reads continuum sweeps with columns at alpha = 0.9 and 1 (a map's, or those of
      cases/continuum-onset-{small,large}.toml; KIND: small-ns, small-r13, large-ns, large-r13)
      into docs/data/figures/onset_curves_continuum.csv, then draws;
  python3 scripts/onset_side_by_side.py --table BOX MODEL=COMPARE_DIR ...
      writes docs/data/onset_side_by_side_BOX.csv from `zerog compare SWEEP_DIR
      CONTINUUM_SWEEP_DIR` folders of one particle map (MODEL: ns, r13; per alpha both sides' verdicts, the
      continuum's stability crossings and branch ends, the amplitude ratio at alpha_w = 0.7,
      where the patterns differ); docs/onset.md renders it (scripts/doc_tables.py);
  python3 scripts/onset_side_by_side.py --maps-table BOX:MODEL:GRID:SECONDS=DIR ...
      writes docs/data/onset_continuum_maps.csv, one row per continuum map (a
      `zerog sweep --continuum` folder and the wall time it took on two ranks, as measured):
      points converged and failed, followed from the neighbour, branch ends, crossings,
      unstable states, the points' own seconds and Newton iterations;
  python3 scripts/onset_side_by_side.py --adaptive-table ONSET_JSON PATTERN
      writes docs/data/onset_large_alpha1_adaptive.csv (replicas and A per alpha_w) from the
      onset.json of an adaptive onset (docs/data/figures/onset_large_alpha1_adaptive/);
  python3 scripts/onset_side_by_side.py
      draws docs/figures/onset_side_by_side.png from the committed data alone.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "docs", "data")
CONTINUUM = os.path.join(DATA, "figures", "onset_curves_continuum.csv")  # a figure's data, not a table
PATTERN = {"small": "eight_cell", "large": "four_cell"}  # the pattern each box's particle verdict is about
MODELS = {"ns": "Navier-Stokes, kinetic walls", "r13": "R13, kinetic walls"}


def particle_curve(box, alpha):
    """(alpha_w, A, error) of the committed particle curve of a box, alpha and its pattern."""
    with open(os.path.join(DATA, f"onset_{box}_box_amplitudes.csv")) as f:
        rows = list(csv.reader(f))
    header = rows[0]
    # Columns "alpha = A: A pattern" then "A pattern" until the next alpha's block.
    column, current = None, None
    for k, name in enumerate(header):
        if name.startswith("alpha = "):
            current = float(name.split(":")[0].split("=")[1])
        if current == alpha and name.endswith(f"A {PATTERN[box]}"):
            column = k
    points = []
    for row in rows[1:]:
        if "±" not in row[column]:  # a failed point (inelastic collapse)
            continue
        value, error = (float(x.split("(")[0]) for x in row[column].split("±"))  # "(r)": a marked point
        points.append((float(row[0]), value, error))
    return points


def read_sweeps(pairs):
    rows = []
    for pair in pairs:
        kind, folder = pair.split("=", 1)
        box, model = kind.split("-")
        sweep = json.load(open(os.path.join(folder, "continuum_sweep.json")))
        for p in sweep["points"]:
            if p.get("failure") or p["alpha"] not in (0.9, 1.0):
                continue
            value = next(a["value"] for a in p["amplitudes"] if a["name"] == PATTERN[box])
            rows.append([box, model, p["alpha"], p["alpha_w"], PATTERN[box], f"{value:.6g}",
                         p["start"]["from"], f"{p['growth_rate']:.4g}" if p["growth_rate"] is not None else ""])
    with open(CONTINUUM, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["box", "model", "alpha", "alpha_w", "pattern", "A", "start", "growth_rate"])
        w.writerows(sorted(rows, key=lambda r: (r[0], r[1], -float(r[2]), -float(r[3]))))
    print(CONTINUUM)


def side_by_side_table(box, pairs):
    results = {}
    for pair in pairs:
        model, folder = pair.split("=", 1)
        results[model] = json.load(open(os.path.join(folder, "summary.json")))
    models = [m for m in ("ns", "r13") if m in results]
    pattern = PATTERN[box]
    rows = []
    for column in results[models[0]]["columns"]:
        alpha = column["alpha"]
        row = [f"{alpha:g}", column["particles"].get(pattern, "-")]
        for m in models:
            c = next(c for c in results[m]["columns"] if c["alpha"] == alpha)
            crossings = "; ".join(f"{e['as_alpha_w_falls']} near {e['alpha_w_th']:.2f}" for e in c["continuum_crossings"])
            ends = "; ".join(f"after {e['last_alpha_w']:.3f}" for e in c["continuum_branch_ends"])
            # A column beyond the particle map (the continuum's grid may be wider) has no curve.
            curve = next((k for k in results[m]["curves"] if k["alpha"] == alpha and k["pattern"] == pattern),
                         {"points": []})
            ratio = next((p["ratio"] for p in curve["points"] if abs(p["alpha_w"] - 0.7) < 1e-9), None)
            differ = sum(1 for d in c["patterns_differ"])
            row += [c["continuum"].get(pattern, "-"), crossings or "none", ends or "none",
                    "-" if ratio is None else f"{ratio:.2f}", str(differ)]
        rows.append(row)
    target = os.path.join(DATA, f"onset_side_by_side_{box}.csv")
    with open(target, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["alpha", f"particles: verdict ({pattern})"] +
                   [f"{MODELS[m]}: {k}" for m in models for k in
                    (f"verdict ({pattern})", "stability crossings", "branch ends",
                     f"ratio at alpha_w = 0.7 ({pattern})",
                     "points where the strongest pattern differs")])
        w.writerows(rows)
    print(target)


def maps_table(pairs):
    rows = []
    for pair in pairs:
        key, folder = pair.split("=", 1)
        box, model, grid, seconds = key.split(":")
        sweep = json.load(open(os.path.join(folder, "continuum_sweep.json")))
        done = [p for p in sweep["points"] if "failure" not in p]
        events = [e["kind"] for c in sweep["columns"] for e in c["events"]]
        rows.append([box, sweep["model_label"], f"{grid}^2", str(len(sweep["points"])), str(len(done)),
                     str(len(sweep["points"]) - len(done)),
                     str(sum(1 for p in done if p["start"]["from"] == "neighbour")),
                     str(events.count("branch_end")), str(events.count("crossing")),
                     str(sum(1 for p in done if p["stable"] is False)), seconds,
                     f"{sum(p['point_seconds'] for p in done):.0f}", str(sum(p["newton_iterations"] for p in done))])
    target = os.path.join(DATA, "onset_continuum_maps.csv")
    with open(target, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["box", "model", "grid", "points", "converged", "no steady state", "followed from the neighbour",
                    "branch ends", "crossings", "unstable states", "wall time on two ranks [s]",
                    "converged points' own seconds", "Newton iterations"])
        w.writerows(rows)
    print(target)


def adaptive_table(onset_json, pattern):
    onset = json.load(open(onset_json))
    points = sorted(onset["points"], key=lambda p: -p["alpha_w"])
    target = os.path.join(DATA, "onset_large_alpha1_adaptive.csv")
    with open(target, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["alpha_w"] + [f"{p['alpha_w']:g}" for p in points])
        w.writerow(["replicas"] + [str(p["replicas"]) for p in points])
        amplitude = [next(a for a in p["amplitudes"] if a["name"] == pattern) for p in points]
        w.writerow([f"A {pattern}"] + [f"{a['value']:+.4f} ± {a['error']:.4f}" for a in amplitude])
        w.writerow(["errors from zero"] + [f"{abs(a['value']) / a['error']:.1f}" for a in amplitude])
    print(target)


def draw():
    with open(CONTINUUM) as f:
        continuum = list(csv.DictReader(f))
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.4), layout="constrained")
    for row, box in enumerate(("small", "large")):
        for col, alpha in enumerate((1.0, 0.9)):
            ax = axes[row][col]
            curve = particle_curve(box, alpha)
            # alpha_w = 0 (disks gliding along the sidewalls) is another flow: off the scale, named.
            shown = [p for p in curve if p[0] > 0]
            x, v, e = zip(*shown)
            ax.errorbar(x, v, yerr=e, fmt="o", ms=4, capsize=2, color="k", label="particles (zerog onset)")
            for aw, value, _ in (p for p in curve if p[0] == 0):
                ax.annotate(f"$\\alpha_w$ = 0: A = {value:.3f} (sidewall gliding, off scale)", (0.98, 0.97),
                            xycoords="axes fraction", ha="right", va="top", fontsize=7)
            for k, (model, style) in enumerate((("ns", "-"), ("r13", "--"))):
                rows = sorted(((float(r["alpha_w"]), float(r["A"]), r["start"]) for r in continuum
                               if r["box"] == box and r["model"] == model and float(r["alpha"]) == alpha),
                              reverse=True)
                # One line per followed branch: a point solved from the solver's own start after
                # the branch above ended begins another (marked by an open circle).
                branches = []
                for w, value, start in rows:
                    if not branches or start == "solver":
                        branches.append([])
                    branches[-1].append((w, value))
                for b, branch in enumerate(branches):
                    ax.plot(*zip(*branch), style, color=f"C{k}", lw=1.5,
                            label=MODELS[model] if b == 0 else None)
                    if b > 0:
                        ax.plot(*branch[0], "o", color=f"C{k}", mfc="none", ms=7,
                                label=f"{MODELS[model]}: another branch, after the followed one ended")
            ax.axhline(0, color="0.6", lw=0.8)
            L = "15/8" if box == "small" else "15"
            ax.set_title(f"{box} box (L = {L} $\\lambda$), $\\alpha$ = {alpha:g}: A {PATTERN[box]}", fontsize=10)
            ax.set_xlabel(r"$\alpha_w$")
            ax.set_ylabel(r"A [$\sqrt{T_0/m}$]")
    legend = {}
    for ax in axes.ravel():
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    # One legend for all four, where the small box's alpha = 1 panel is empty (its lower right).
    axes[0][0].legend(legend.values(), legend.keys(), loc="lower right", fontsize=7)
    fig.suptitle("Onset side by side: particle amplitude curves and the continuum along its followed branches",
                 fontsize=11)
    target = os.path.join(ROOT, "docs", "figures", "onset_side_by_side.png")
    fig.savefig(target, dpi=110)
    print(target)


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "--maps-table":
        maps_table(sys.argv[2:])
        sys.exit(0)
    if len(sys.argv) == 4 and sys.argv[1] == "--adaptive-table":
        adaptive_table(sys.argv[2], sys.argv[3])
        sys.exit(0)
    if len(sys.argv) >= 4 and sys.argv[1] == "--table":
        side_by_side_table(sys.argv[2], sys.argv[3:])
        sys.exit(0)
    if len(sys.argv) > 1:
        if sys.argv[1] != "--sweeps" or len(sys.argv) < 3:
            sys.exit(__doc__)
        read_sweeps(sys.argv[2:])
    draw()
