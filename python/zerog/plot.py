"""Figures for a zerog output folder: `zerog plot DIR` runs `python3 -m zerog.plot DIR`.

Looks at what the folder holds and draws what fits into DIR/plots/*.png:
  coefficients.json  ->  coefficients.png (reduced transport coefficients against alpha)
  fields.h5          ->  temperature.png (T with streamlines of the mass flux, cells and
                         flow centres), vorticity.png, density.png, profiles.png
  basestate.h5       ->  basestate_T.png, basestate_n.png, basestate_profiles.png
  flow.h5            ->  the figures of fields.h5 (zerog flow)
With a particle run folder as a second argument (zerog plot DIR --particles RUN), also
  basestate_vs_particles.png: T and n profiles of both, particles with error bars.
  comparison.json    ->  basestate_vs_particles.png for the folders it names (zerog compare)
  sweep.json         ->  map_L<L>.png per box: the vorticity indicator over (alpha, alpha_w),
                         convective points, and the particle threshold alpha_w_th(alpha);
                         amplitude_<pattern>_L<L>.png: the pattern amplitude over (alpha,
                         alpha_w), with alpha_w_th only where the fits find a threshold
  continuum_sweep.json -> continuum_map_L<L>.png: the amplitudes and the leading growth rate
                         over (alpha, alpha_w), crossings and branch ends (zerog sweep --continuum)
  onset.json         ->  amplitude_curve.png: A(alpha_w) of each pattern with error bars and
                         both fitted forms (zerog onset)
  summary.json of `zerog compare SWEEP_DIR` -> the same maps with the Navier-Stokes threshold
                         line (or its absence), and fields_vs_knudsen.png
  summary.json of `zerog compare SWEEP_DIR CONTINUUM_SWEEP_DIR` -> side_by_side_<pattern>_L<L>.png
                         (particle map, continuum map, their ratio) and curves_L<L>.png
  stability.h5       ->  spectrum.png (eigenvalues by symmetry sector), modes.png (leading
                         modes: T' with streamlines of u', and n')
  summary.json of `zerog threshold` -> growth.png (leading growth rate along each scan),
                         threshold.png (alpha_w_th(alpha) per box, or the critical sizes)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .outputs import FieldFile, model_label  # noqa: E402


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


def load_fields(path):
    """(grid, values by name, units as mathtext by name, parameters) of a field file."""
    f = FieldFile(path)
    fields = dict((name, field.values) for name, field in f.items())
    fields.update((name + "_err", field.error) for name, field in f.items() if field.error is not None)
    return f.grid, fields, {name: tex_unit(field.unit) for name, field in f.items()}, f.parameters


def tex_unit(unit):
    """A field file's unit (T0 sigma^-2, sqrt(T0/m), 1/tau, ...) as mathtext for a label."""
    import re

    if not unit:
        return unit
    tex = re.sub(r"sqrt\(([^)]*)\)", r"\\sqrt{\1}", unit)
    tex = re.sub(r"\^\(([^)]*)\)", r"^{\1}", tex)
    tex = re.sub(r"\^(-?[0-9.]+)", r"^{\1}", tex)
    tex = re.sub(r"\bT0\b", "T_0", tex)
    tex = re.sub(r"\b(sigma|tau|lambda)\b", r"\\\1", tex).replace("n_bar", r"\bar{n}").replace(" ", r"\,")
    return f"${tex}$"


def title_of(params, summary):
    p = params["physics"]
    text = (f"N = {p['N']}, L = {p['L_over_lambda']:.3g} $\\lambda$, "
            f"$\\alpha$ = {p['alpha']:g}, $\\alpha_w$ = {p['alpha_w']:g}")
    if summary and "u_max" in summary:
        error = f" $\\pm$ {summary['u_max_err']:.2g}" if "u_max_err" in summary else ""
        walls = (f" ({summary['model_label']})" if "model_label" in summary
                 else f" ({summary['walls']} walls)" if "walls" in summary else "")
        text += (f"\n$u_{{max}}$ = {summary['u_max']:.3g}{error}, "
                 f"{summary['n_cells']} cells, {summary['n_flow_centers']} flow centres{walls}")
    return text


def plot_fields(folder, source="fields.h5", prefix=""):
    import numpy as np

    grid, f, units, params = load_fields(os.path.join(folder, source))
    summary_path = os.path.join(folder, "summary.json")
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else {}
    x, y = grid["x_lambda"], grid["y_lambda"]
    xe, ye = grid["x_edges_lambda"], grid["y_edges_lambda"]
    title = title_of(params, summary)

    def field_map(name, label, filename, cmap, symmetric=False, extra=None):
        fig, ax = plt.subplots(figsize=(6.4, 5.6))
        data = f[name]
        kwargs = {}
        if symmetric:
            vmax = np.nanmax(np.abs(data)) or 1.0
            kwargs = {"vmin": -vmax, "vmax": vmax}
        mesh = ax.pcolormesh(xe, ye, data, cmap=cmap, shading="flat", **kwargs)
        fig.colorbar(mesh, ax=ax, label=f"{label} [{units[name]}]")
        if extra:
            extra(ax)
        ax.set_xlabel(r"$x/\lambda$")
        ax.set_ylabel(r"$y/\lambda$")
        ax.set_aspect("equal")
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(ye[0], ye[-1])
        ax.set_title(title, fontsize=9)
        save(fig, folder, filename)

    def flow(ax):
        jx, jy = f["j_x"], f["j_y"]
        speed = np.hypot(jx, jy)
        if len(x) > 1 and len(y) > 1 and np.nanmax(speed) > 0:
            width = 0.4 + 2.6 * speed / np.nanmax(speed)
            ax.streamplot(x, y, jx, jy, color="k", linewidth=width, density=1.2, arrowsize=0.7)
        for cell in summary.get("cells", []):
            ax.plot(cell["x"], cell["y"], marker="o" if cell["sign"] > 0 else "s", color="w",
                    markeredgecolor="k", markersize=7)
        for centre in summary.get("flow_centers", []):
            ax.plot(centre["x"], centre["y"], marker="X", color="red", markeredgecolor="k", markersize=10)
        from matplotlib.lines import Line2D

        keys = [(any(c["sign"] > 0 for c in summary.get("cells", [])), "o", "w", "cell, counter-clockwise"),
                (any(c["sign"] < 0 for c in summary.get("cells", [])), "s", "w", "cell, clockwise"),
                (bool(summary.get("flow_centers")), "X", "red", "flow centre")]
        handles = [Line2D([], [], linestyle="none", marker=m, color=c, markeredgecolor="k", label=label)
                   for shown, m, c, label in keys if shown]
        if handles:
            ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3,
                      framealpha=0.9)

    if prefix:  # a continuum base state: no flow
        field_map("T", "temperature T", prefix + "T.png", "inferno")
        field_map("n", "number density n", prefix + "n.png", "viridis")
    else:
        field_map("T", "temperature T", "temperature.png", "inferno", extra=flow)
        field_map("vorticity", r"vorticity $\omega$", "vorticity.png", "RdBu_r", symmetric=True)
        field_map("n", "number density n", "density.png", "viridis")

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, name in zip(axes, ["T", "n"]):
        value = f[name]
        error = f.get(name + "_err", np.zeros_like(value))
        # Arrays are [ny][nx]: a profile along y averages over x (axis 1), and the reverse.
        for mean_axis, coord, label in [(1, y, "along y (mean over x)"), (0, x, "along x (mean over y)")]:
            count = value.shape[mean_axis]
            mean = np.nanmean(value, axis=mean_axis)
            err = np.sqrt(np.nansum(error ** 2, axis=mean_axis)) / count
            ax.errorbar(coord, mean, yerr=err, marker=".", capsize=2, label=label)
        ax.set_xlabel(r"position / $\lambda$")
        ax.set_ylabel(f"{name} [{units[name]}]")
        ax.legend()
    fig.suptitle(title, fontsize=9)
    save(fig, folder, prefix + "profiles.png")


def profile_panels(axes, continuum, particles, continuum_label):
    """T (first row) and n (second row) along y and along x, each the mean over the other
    axis: the continuum as a line, the particles with their errors."""
    import numpy as np

    (cg, cf, cu), (pg, pf) = continuum, particles
    for row, name in enumerate(["T", "n"]):
        for col, (mean_axis, coord, label) in enumerate([(1, "y_lambda", "y"), (0, "x_lambda", "x")]):
            ax = axes[row][col]
            ax.plot(cg[coord], np.nanmean(cf[name], axis=mean_axis), "-", color="k", label=continuum_label)
            value, error = pf[name], pf[name + "_err"]
            count = value.shape[mean_axis]
            ax.errorbar(pg[coord], np.nanmean(value, axis=mean_axis),
                        yerr=np.sqrt(np.nansum(error ** 2, axis=mean_axis)) / count, fmt="o", ms=3,
                        capsize=2, color="C3", label="particles")
            ax.set_xlabel(f"${label}/\\lambda$")
            ax.set_ylabel(f"{name} [{cu[name]}] (mean over the other axis)")
            ax.legend(fontsize=8)


def plot_overlay(folder, run, target=None):
    import numpy as np

    cg, cf, cu, cparams = load_fields(os.path.join(folder, "basestate.h5"))
    pg, pf, pu, pparams = load_fields(os.path.join(run, "fields.h5"))
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    profile_panels(axes, (cg, cf, cu), (pg, pf), "Navier-Stokes base state")
    fig.suptitle("continuum: " + title_of(cparams, None) + "\nparticles: " + title_of(pparams, None), fontsize=9)
    save(fig, target or folder, "basestate_vs_particles.png")


def plot_flow_overlay(folder, run, target):
    """Particles against a continuum steady flow on the same bins: T and n profiles, and the
    streamlines of the mass flux of both over their temperature maps."""
    import numpy as np

    cg, cf, cu, cparams = load_fields(os.path.join(folder, "flow_bins.h5"))
    pg, pf, pu, pparams = load_fields(os.path.join(run, "fields.h5"))
    summaries = [json.load(open(os.path.join(d, "summary.json"))) for d in (run, folder)]
    fig, axes = plt.subplots(3, 2, figsize=(11, 13), layout="constrained")  # no label over a title
    model = model_label(summaries[1])
    profile_panels(axes, (cg, cf, cu), (pg, pf), f"steady flow: {model}")
    vmin = min(np.nanmin(pf["T"]), np.nanmin(cf["T"]))
    vmax = max(np.nanmax(pf["T"]), np.nanmax(cf["T"]))
    for ax, (g, f, summary, label) in zip(axes[2], [(pg, pf, summaries[0], "particles"),
                                                     (cg, cf, summaries[1].get("bins", {}), model)]):
        mesh = ax.pcolormesh(g["x_edges_lambda"], g["y_edges_lambda"], f["T"], cmap="inferno", vmin=vmin, vmax=vmax)
        speed = np.hypot(f["j_x"], f["j_y"])
        if len(g["x_lambda"]) > 1 and len(g["y_lambda"]) > 1 and np.nanmax(speed) > 0:  # streamlines need 2D bins
            ax.streamplot(g["x_lambda"], g["y_lambda"], f["j_x"], f["j_y"], color="w",
                          linewidth=0.4 + 2.2 * speed / np.nanmax(speed), density=1.0, arrowsize=0.7)
        for cell in summary.get("cells", []):
            ax.plot(cell["x"], cell["y"], marker="o" if cell["sign"] > 0 else "s", color="w", markeredgecolor="k")
        ax.set_aspect("equal")
        ax.set_title(f"{label}: $u_{{max}}$ = {summary.get('u_max', 0):.3g}, {summary.get('n_cells', 0)} cells\n"
                     "(circles counter-clockwise, squares clockwise)", fontsize=9)
        ax.set_xlabel(r"$x/\lambda$")
        fig.colorbar(mesh, ax=ax, label=f"T [{tex_unit('T0')}]")
    fig.suptitle(f"continuum ({model}): " + title_of(cparams, None) + "\nparticles: " + title_of(pparams, None),
                 fontsize=9)
    save(fig, target, "flow_vs_particles.png")


def missing_grey(name):
    """A colour map that draws missing values (NaN, masked) grey, not as its middle colour."""
    import matplotlib

    cmap = matplotlib.colormaps[name].copy()
    cmap.set_bad("lightgrey")
    return cmap


def axis_edges(values):
    """Cell edges around sorted centre values (for pcolormesh)."""
    import numpy as np

    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        edges = np.array([v[0] - 0.05, v[0] + 0.05])
    else:
        mid = 0.5 * (v[1:] + v[:-1])
        edges = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return np.clip(edges, 0.0, 1.0)  # restitutions: the axes end at 0 and 1


def plot_sweep(folder, sweep, continuum=None):
    """Indicator maps per box; `continuum`: {(L, alpha): threshold entry} of `zerog threshold`."""
    import numpy as np

    for L in sorted({p["L_over_lambda"] for p in sweep["points"]}):
        points = [p for p in sweep["points"] if p["L_over_lambda"] == L]
        alphas = sorted({p["alpha"] for p in points})
        alpha_ws = sorted({p["alpha_w"] for p in points})
        grid = np.full((len(alpha_ws), len(alphas)), np.nan)
        for p in points:
            if p["indicator"] is None:  # a failed run
                continue
            i, j = alphas.index(p["alpha"]), alpha_ws.index(p["alpha_w"])
            value = p["indicator"] if np.isnan(grid[j, i]) else 0.5 * (grid[j, i] + p["indicator"])
            grid[j, i] = value
        fig, ax = plt.subplots(figsize=(6.4, 5.2))
        vmax = np.nanmax(np.abs(grid)) or 1.0
        mesh = ax.pcolormesh(axis_edges(alphas), axis_edges(alpha_ws), np.ma.masked_invalid(grid), cmap=missing_grey("RdBu_r"),
                             vmin=-vmax, vmax=vmax)
        fig.colorbar(mesh, ax=ax, label=r"$\langle|\omega|\rangle - \langle|\omega_0|\rangle$ [1/$\tau$] (grey: no result)")
        conv = [p for p in points if p["convective"]]
        ax.plot([p["alpha"] for p in conv], [p["alpha_w"] for p in conv], "o", color="k", ms=5,
                label="convective (cells found)")
        th = [t for t in sweep["thresholds"] if t["L_over_lambda"] == L and t["alpha_w_th"] is not None]
        if th:
            th.sort(key=lambda t: t["alpha"])
            ax.errorbar([t["alpha"] for t in th], [t["alpha_w_th"] for t in th],
                        yerr=[[t["alpha_w_th"] - t["alpha_w_th_low"] for t in th],
                              [t["alpha_w_th_high"] - t["alpha_w_th"] for t in th]],
                        color="green", marker="s", capsize=3, label=r"particle $\alpha_w^{th}$")
        if continuum is not None:
            lines = sorted((a, t) for (box, a), t in continuum.items() if abs(box - L) < 1e-9 * (1 + L))
            found = [(a, t["value"]) for a, t in lines if t["value"] is not None]
            if found:
                ax.plot([a for a, _ in found], [v for _, v in found], "D--", color="purple",
                        label=r"Navier-Stokes $\alpha_w^{th}$")
            none = [a for a, t in lines if t["value"] is None]
            if none:
                ax.plot(none, [1.0] * len(none), "v", color="purple", mfc="none", ms=8,
                        label="Navier-Stokes: no threshold on [0, 1]")
        ax.set_xlabel(r"$\alpha$")
        ax.set_ylabel(r"$\alpha_w$")
        ax.set_title(f"L = {L:.4g} $\lambda$: vorticity indicator and onset", fontsize=10)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=2)
        save(fig, folder, f"map_L{L:.4g}.png")


def fitted_curves(ax, fit, color):
    """Both fitted forms of a `fit_amplitude_curve` entry over its fit range."""
    import numpy as np

    if "thresholdless" not in fit:
        return
    x = np.linspace(fit["fit_min"], 1.0, 300)
    t, b = fit["thresholdless"], fit["bifurcation"]
    ax.plot(x, t["c"] * (1 - x ** 2) ** t["beta"], "-", color=color, lw=1,
            label=rf"$c(1-\alpha_w^2)^\beta$, $\beta$ = {t['beta']:.2f}, p = {t['p_value']:.2g}")
    ax.plot(x, b["c"] * np.sqrt(np.maximum(0.0, b["alpha_w_th"] - x)), "--", color=color, lw=1,
            label=rf"$c(\alpha_w^{{th}}-\alpha_w)^{{1/2}}$, $\alpha_w^{{th}}$ = {b['alpha_w_th']:.3f}, p = {b['p_value']:.2g}")
    if "power_threshold" in fit:
        g = fit["power_threshold"]
        ax.plot(x, g["c"] * np.maximum(0.0, g["alpha_w_th"] - x) ** g["gamma"], ":", color=color, lw=1.2,
                label=rf"$c(\alpha_w^{{th}}-\alpha_w)^\gamma$, $\alpha_w^{{th}}$ = {g['alpha_w_th']:.3f} "
                      rf"[{g['alpha_w_th_low']:.3f}, {g['alpha_w_th_high']:.3f}], $\gamma$ = {g['gamma']:.2f}, p = {g['p_value']:.2g}")


def plot_onset(folder, onset):
    """Left: A(alpha_w) over the whole range; right: the fit range with both fitted forms."""
    import numpy as np

    fig, (whole, near) = plt.subplots(1, 2, figsize=(11.5, 4.8), layout="constrained")  # labels apart
    colors = ["tab:blue", "tab:red", "tab:green", "tab:purple"]
    for k, fit in enumerate(onset["fits"]):
        name, color = fit["pattern"], colors[k % len(colors)]
        pts = [(p["alpha_w"], a["value"], a["error"]) for p in onset["points"] if "amplitudes" in p
               for a in p["amplitudes"] if a["name"] == name and a["error"] is not None]
        if not pts:
            continue
        x, v, e = (np.array(c, dtype=float) for c in zip(*pts))
        whole.errorbar(x, v, yerr=e, fmt="o", color=color, ms=4, capsize=2, label=name)
        fitted = x >= onset["fit_min"]
        near.errorbar(x[fitted], v[fitted], yerr=e[fitted], fmt="o", color=color, ms=4, capsize=2,
                      label=f"{name}: {fit['verdict']}")
        fitted_curves(near, fit, color)
    failed = [p["alpha_w"] for p in onset["points"] if "failure" in p]
    if failed:
        whole.plot(failed, [0.0] * len(failed), "x", color="k", ms=8, label="failed run")
    for ax in (whole, near):
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_xlabel(r"$\alpha_w$")
        ax.set_ylabel(r"pattern amplitude A [$\sqrt{T_0/m}$]")
    whole.legend(fontsize=8)
    near.set_title(f"fit range $\\alpha_w \\geq$ {onset['fit_min']:g}", fontsize=9)
    near.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.13), ncol=1)
    replicas = (f"{onset['replicas']} replicas a point" if not onset.get("replicas_at") else
                "replicas per point " + ", ".join(f"{p['alpha_w']:g}: {p.get('replicas', '?')}" for p in onset["points"]) +
                " (adaptive onset)")
    fig.suptitle(f"L = {onset['L_over_lambda']:.4g} $\\lambda$, $\\alpha$ = {onset['alpha']:g}: {replicas}", fontsize=10)
    save(fig, folder, "amplitude_curve.png")


def plot_amplitude_maps(folder, sweep):
    import numpy as np

    for L in sorted({p["L_over_lambda"] for p in sweep["points"]}):
        fits = [f for f in sweep.get("amplitude_fits", []) if f["L_over_lambda"] == L]
        for name in sorted({f["pattern"] for f in fits}):
            entries = sorted((f for f in fits if f["pattern"] == name), key=lambda f: f["alpha"])
            alphas = [f["alpha"] for f in entries]
            alpha_ws = sorted({aw for f in entries for aw in f["alpha_w"]})
            if not alphas or not alpha_ws:
                continue
            grid = np.full((len(alpha_ws), len(alphas)), np.nan)
            for i, f in enumerate(entries):
                for aw, v in zip(f["alpha_w"], f["value"]):
                    grid[alpha_ws.index(aw), i] = v
            fig, ax = plt.subplots(figsize=(6.4, 5.2))
            vmax = np.nanmax(np.abs(grid)) if np.isfinite(grid).any() else 1.0
            mesh = ax.pcolormesh(axis_edges(alphas), axis_edges(alpha_ws), np.ma.masked_invalid(grid),
                                 cmap=missing_grey("RdBu_r"), vmin=-vmax, vmax=vmax)
            fig.colorbar(mesh, ax=ax, label=f"A {name} [{tex_unit('sqrt(T0/m)')}] (grey: no result)")
            th = [(f["alpha"], f["power_threshold"]) for f in entries
                  if f["verdict"] == "threshold" and "power_threshold" in f]
            if th:
                ax.errorbar([a for a, _ in th], [b["alpha_w_th"] for _, b in th],
                            yerr=[[b["alpha_w_th"] - b["alpha_w_th_low"] for _, b in th],
                                  [b["alpha_w_th_high"] - b["alpha_w_th"] for _, b in th]],
                            color="green", marker="s", capsize=3, label=r"threshold $\alpha_w^{th}$ (amplitude fits)")
            # No threshold needed: a bar from the lowest threshold the fits still allow up to 1.
            none = [(f["alpha"], f["power_threshold"]["alpha_w_th_low"]) for f in entries
                    if f["verdict"] == "no threshold" and "power_threshold" in f]
            for k, (a, low) in enumerate(none):
                ax.plot([a, a], [low, 1.0], "-", color="k", lw=1.5)
                ax.plot([a], [low], "^", color="k", mfc="none", ms=8,
                        label="no threshold needed; any lies above the triangle" if k == 0 else None)
            ax.set_xlabel(r"$\alpha$")
            ax.set_ylabel(r"$\alpha_w$")
            ax.set_title(f"L = {L:.4g} $\\lambda$: {name} amplitude", fontsize=10)
            if th or none:
                ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=2)
            save(fig, folder, f"amplitude_{name}_L{L:.4g}.png")


def plot_sweep_comparison(folder, result):
    continuum = {(t["L_over_lambda"], t["alpha"]): t["continuum"] for t in result["thresholds"]}
    sweep = {"points": result["points"], "thresholds": [t["particles"] for t in result["thresholds"]]}
    plot_sweep(folder, sweep, continuum)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    markers = {"bulk": "o", "bottom": "s", "left": "^"}
    for ax, field in zip(axes, ("T", "n")):
        for region, marker in markers.items():
            pts = [p for p in result["points"] if p["fields"] is not None]
            ax.errorbar([p["knudsen"] * (1 + 0.25 * (p["alpha_w"] - 0.5)) for p in pts],
                        [100 * p["fields"][field][region]["relative_difference"] for p in pts],
                        yerr=[100 * p["fields"][field][region]["error"] for p in pts], fmt=marker, ms=4,
                        capsize=2, label=region, alpha=0.8)
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xscale("log")
        ax.set_xlim(0.03, 1.0)  # both reference boxes: Kn = 0.067 and 0.53
        ax.set_xlabel(r"Knudsen number $\lambda / L$ (spread by $\alpha_w$: left 0, right 1)")
        ax.set_ylabel(f"({field} particles - {field} continuum) / {field} continuum [%]")
        ax.legend(fontsize=8)
    fig.suptitle("particle fields against the Navier-Stokes base state, every sweep point", fontsize=10)
    save(fig, folder, "fields_vs_knudsen.png")


def plot_continuum_sweep(folder, sweep):
    """zerog sweep --continuum: per box the amplitude of each pattern and the leading growth
    rate over (alpha, alpha_w), with the crossings through zero and the branch ends."""
    import numpy as np

    model = sweep["model_label"]
    for L in sorted({p["L_over_lambda"] for p in sweep["points"]}):
        points = [p for p in sweep["points"] if p["L_over_lambda"] == L]
        alphas = sorted({p["alpha"] for p in points})
        alpha_ws = sorted({p["alpha_w"] for p in points})
        names = sorted({a["name"] for p in points for a in p.get("amplitudes", [])})
        panels = [(name, f"A {name} [{tex_unit('sqrt(T0/m)')}]") for name in names] + \
                 [("growth_rate", r"leading growth rate Re $s$ [1/$\tau$]")]
        fig, axes = plt.subplots(1, len(panels), figsize=(5.4 * len(panels), 4.8), squeeze=False, layout="constrained")
        for ax, (key, label) in zip(axes[0], panels):
            grid = np.full((len(alpha_ws), len(alphas)), np.nan)
            for p in points:
                value = p.get("growth_rate") if key == "growth_rate" else next(
                    (a["value"] for a in p.get("amplitudes", []) if a["name"] == key), None)
                if value is not None:
                    grid[alpha_ws.index(p["alpha_w"]), alphas.index(p["alpha"])] = value
            vmax = np.nanmax(np.abs(grid)) if np.isfinite(grid).any() else 1.0
            mesh = ax.pcolormesh(axis_edges(alphas), axis_edges(alpha_ws), np.ma.masked_invalid(grid),
                                 cmap=missing_grey("RdBu_r"), vmin=-(vmax or 1.0), vmax=vmax or 1.0)
            fig.colorbar(mesh, ax=ax, label=label + " (grey: no steady state)")
            for column in (c for c in sweep["columns"] if c["L_over_lambda"] == L):
                for e in column["events"]:
                    if e["kind"] == "crossing":
                        ax.plot([column["alpha"]], [e["alpha_w_th"]], "D", color="purple", mfc="none", ms=8,
                                label="leading mode through zero")
                    if e["kind"] == "branch_end":
                        ax.plot([column["alpha"]], [e["last_alpha_w"]], "x", color="k", ms=9, label="branch ends")
            handles, labels = ax.get_legend_handles_labels()
            if handles:
                unique = dict(zip(labels, handles))
                ax.legend(unique.values(), unique.keys(), fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.13))
            ax.set_xlabel(r"$\alpha$")
            ax.set_ylabel(r"$\alpha_w$")
        fig.suptitle(f"{model}, L = {L:.4g} $\\lambda$: branches followed from $\\alpha_w$ = 1 down", fontsize=10)
        save(fig, folder, f"continuum_map_L{L:.4g}.png")


def plot_side_by_side(folder, result):
    """zerog compare SWEEP_DIR CONTINUUM_SWEEP_DIR: per box and pattern the particle and
    continuum amplitude maps and their ratio, with each side's onset marks and the continuum's
    branch ends; per box the
    amplitude curves of both along alpha_w."""
    import numpy as np

    model = result["model_label"]
    crossings, ends = {}, {}
    for column in result["columns"]:
        for e in column["continuum_crossings"]:
            if e["as_alpha_w_falls"] == "loses stability":
                crossings.setdefault(column["L_over_lambda"], []).append((column["alpha"], e["alpha_w_th"]))
        for e in column["continuum_branch_ends"]:
            ends.setdefault(column["L_over_lambda"], []).append((column["alpha"], e["last_alpha_w"]))
    for L in sorted({c["L_over_lambda"] for c in result["curves"]}):
        box = [c for c in result["curves"] if c["L_over_lambda"] == L]
        for pattern in sorted({c["pattern"] for c in box}):
            entries = sorted((c for c in box if c["pattern"] == pattern), key=lambda c: c["alpha"])
            alphas = [c["alpha"] for c in entries]
            alpha_ws = sorted({p["alpha_w"] for c in entries for p in c["points"]})
            grids = {k: np.full((len(alpha_ws), len(alphas)), np.nan) for k in ("particles", "continuum", "ratio")}
            for i, c in enumerate(entries):
                for p in c["points"]:
                    for k in grids:
                        if p[k] is not None:
                            grids[k][alpha_ws.index(p["alpha_w"]), i] = p[k]
            def shared(marks):  # the continuum's marks on the particle map's ground only
                return [(a, w) for a, w in marks.get(L, []) if a in alphas and alpha_ws[0] - 0.05 <= w <= alpha_ws[-1]]

            fig, axes = plt.subplots(1, 3, figsize=(16, 4.8), layout="constrained")
            vmax = np.nanmax(np.abs(np.concatenate([grids["particles"].ravel(), grids["continuum"].ravel()])))
            vmax = vmax if np.isfinite(vmax) and vmax > 0 else 1.0
            for ax, key, title in ((axes[0], "particles", "particles"), (axes[1], "continuum", model),
                                   (axes[2], "ratio", f"ratio {model} / particles")):
                ratio = key == "ratio"
                mesh = ax.pcolormesh(axis_edges(alphas), axis_edges(alpha_ws), np.ma.masked_invalid(grids[key]),
                                     cmap=missing_grey("PuOr_r" if ratio else "RdBu_r"),
                                     vmin=-2 if ratio else -vmax, vmax=2 if ratio else vmax)
                fig.colorbar(mesh, ax=ax, label=("1: agree, < 0: opposite sense (grey: particles not a flow)" if ratio
                                                 else f"A {pattern} [{tex_unit('sqrt(T0/m)')}] (grey: no result)"))
                th = [(c["alpha"], c["power_threshold"]) for c in entries
                      if c["verdict"] == "threshold" and c["power_threshold"]]
                if th and key != "continuum":
                    ax.plot([a for a, _ in th], [b["alpha_w_th"] for _, b in th], "s", color="green",
                            label=r"particles: threshold $\alpha_w^{th}$")
                if shared(crossings) and key != "particles":
                    ax.plot(*zip(*shared(crossings)), "D", color="purple", mfc="none", ms=8,
                            label=f"{model}: leading mode turns unstable")
                if shared(ends) and key != "particles":
                    ax.plot(*zip(*shared(ends)), "x", color="k", ms=9, label=f"{model}: followed branch ends")
                ax.set_xlabel(r"$\alpha$")
                ax.set_ylabel(r"$\alpha_w$")
                ax.set_title(f"{title}", fontsize=9)
                if ax.get_legend_handles_labels()[0]:
                    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.13))
            fig.suptitle(f"L = {L:.4g} $\\lambda$: {pattern} amplitude, particles against {model}", fontsize=10)
            save(fig, folder, f"side_by_side_{pattern}_L{L:.4g}.png")
        patterns = sorted({c["pattern"] for c in box})
        alphas = sorted({c["alpha"] for c in box}, reverse=True)
        fig, axes = plt.subplots(1, len(patterns), figsize=(5.6 * len(patterns), 4.6), squeeze=False,
                                 layout="constrained")
        for ax, pattern in zip(axes[0], patterns):
            for k, alpha in enumerate(alphas):
                c = next(c for c in box if c["pattern"] == pattern and c["alpha"] == alpha)
                x = np.array([p["alpha_w"] for p in c["points"]])
                colour = f"C{k % 10}"
                ax.errorbar(x, [p["particles"] for p in c["points"]], yerr=[p["particles_error"] for p in c["points"]],
                            fmt="o", ms=3, capsize=2, color=colour, label=f"$\\alpha$ = {alpha:g}: particles ({c['verdict']})")
                model_values = [np.nan if p["continuum"] is None else p["continuum"] for p in c["points"]]
                ax.plot(x, model_values, "-", color=colour, label=f"$\\alpha$ = {alpha:g}: {model}")
            ax.axhline(0, color="0.6", lw=0.8)
            ax.set_xlabel(r"$\alpha_w$")
            ax.set_ylabel(f"A {pattern} [{tex_unit('sqrt(T0/m)')}]")
            ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(0.0, -0.13), ncol=2)
        fig.suptitle(f"L = {L:.4g} $\\lambda$: amplitude curves, particles (points) and {model} (lines)", fontsize=10)
        save(fig, folder, f"curves_L{L:.4g}.png")


SECTOR_COLOURS = {"even-x even-y": "C0", "odd-x even-y": "C1", "even-x odd-y": "C2", "odd-x odd-y": "C3",
                  "mixed": "0.5"}


def plot_stability(folder):
    import numpy as np

    grid, fields, units, params = load_fields(os.path.join(folder, "stability.h5"))
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    ph = params["physics"]
    label = f"L = {ph['L_over_lambda']:.4g} $\\lambda$, $\\alpha$ = {ph['alpha']:.4g}, $\\alpha_w$ = {ph['alpha_w']:.4g}"
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for sector, colour in SECTOR_COLOURS.items():
        modes = [m for m in summary["eigenvalues"] if m["sector"] == sector and not m["conserved"]]
        if modes:
            ax.plot([m["re"] for m in modes], [m["im"] for m in modes], "o", color=colour, label=sector)
    for marker, quantity in (("kx", "particle number"), ("k+", "momentum")):
        modes = [m for m in summary["eigenvalues"] if m["conserved"] == quantity]
        if modes:
            ax.plot([m["re"] for m in modes], [m["im"] for m in modes], marker, ms=9, label=f"changes the {quantity}")
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel(r"Re $s$ [1/$\tau$]")
    ax.set_ylabel(r"Im $s$ [1/$\tau$]")
    ax.set_title(f"{model_label(summary)}: spectrum nearest zero\n{label}", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, folder, "spectrum.png")

    count = len([k for k in range(100) if f"mode{k}_T_re" in fields])
    if count == 0:
        return
    x, y = grid["x_lambda"], grid["y_lambda"]
    fig, axes = plt.subplots(count, 2, figsize=(9.6, 4.0 * count), squeeze=False, layout="constrained")
    for k in range(count):
        mode = params[f"mode{k}"]
        name = f"mode {k}: s = {mode['re']:.4g} {mode['im']:+.4g} i / $\\tau$ ({mode['sector']})"
        left, right = axes[k]
        def centred(values):  # a diverging map's zero in its middle
            v = np.nanmax(np.abs(values)) or 1.0
            return {"vmin": -v, "vmax": v}

        mesh = left.pcolormesh(x, y, fields[f"mode{k}_T_re"], cmap="RdBu_r", shading="auto",
                               **centred(fields[f"mode{k}_T_re"]))
        fig.colorbar(mesh, ax=left, label="T' (real part)")
        ux, uy = fields[f"mode{k}_ux_re"], fields[f"mode{k}_uy_re"]
        if np.nanmax(np.hypot(ux, uy)) > 0:
            left.streamplot(x, y, ux, uy, color="k", density=0.9, linewidth=0.6)
        left.set_title(name, fontsize=8)
        mesh = right.pcolormesh(x, y, fields[f"mode{k}_n_re"], cmap="PuOr_r", shading="auto",
                                **centred(fields[f"mode{k}_n_re"]))
        fig.colorbar(mesh, ax=right, label="n' / n_bar (real part)")
        for a in (left, right):
            a.set_aspect("equal")
            a.set_xlabel(r"x [$\lambda$]")
            a.set_ylabel(r"y [$\lambda$]")
    fig.suptitle(f"{model_label(summary)}: leading modes, {label}", fontsize=10)
    save(fig, folder, "modes.png")


def plot_threshold(folder, summary):
    entries = summary.get("thresholds") or summary.get("critical_sizes") or []
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for e in entries:
        scan = sorted((s for s in e["scan"] if s["solved"]), key=lambda s: s["value"])
        ax.plot([s["value"] for s in scan], [s["re"] for s in scan], ".-",
                label=f"L = {e['L_over_lambda'] or 0:.4g}, $\\alpha$ = {e['alpha']:.3g}")
    ax.axhline(0, color="k", lw=0.6)
    parameter = entries[0]["parameter"] if entries else "alpha_w"
    ax.set_xlabel(r"$\alpha_w$" if parameter == "alpha_w" else r"L / $\lambda$")
    ax.set_ylabel(r"leading growth rate Re $s$ [1/$\tau$]")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"{model_label(summary)}: leading growth rate", fontsize=10)
    save(fig, folder, "growth.png")
    if "thresholds" not in summary:
        return
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    kinds = (("stable on the whole range", "v", "none", "stable for every $\\alpha_w$"),
             ("stable where", "v", None, "stable until the base state ends (fold)"),
             ("unstable already", "^", None, "unstable already at $\\alpha_w$ = 1"),
             ("no growth rate", "x", None, "no base state"))
    for i, L in enumerate(sorted({e["L_over_lambda"] for e in entries})):
        box = sorted((e for e in entries if e["L_over_lambda"] == L), key=lambda e: e["alpha"])
        found = [e for e in box if e["alpha_w_th"] is not None]
        if found:
            ax.plot([e["alpha"] for e in found], [e["alpha_w_th"] for e in found], "s-", color=f"C{i}",
                    label=f"L = {L:.4g} $\\lambda$: $\\alpha_w^{{th}}$")
        for prefix, marker, face, text in kinds:
            none = [e for e in box if e["alpha_w_th"] is None and e["status"].startswith(prefix)]
            if none:
                ax.plot([e["alpha"] for e in none], [1.02 + 0.015 * i] * len(none), marker, color=f"C{i}", mfc=face,
                        label=f"L = {L:.4g} $\\lambda$: no threshold, {text}")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.08)
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel(r"$\alpha_w^{th}$")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(f"{model_label(summary)}: onset threshold", fontsize=10)
    save(fig, folder, "threshold.png")


def main():
    if len(sys.argv) not in (2, 3):
        print("usage: python3 -m zerog.plot DIR [PARTICLE_RUN_DIR]", file=sys.stderr)
        return 2
    folder = sys.argv[1]
    drawn = 0
    if os.path.exists(os.path.join(folder, "coefficients.json")):
        plot_coefficients(folder)
        drawn += 1
    if os.path.exists(os.path.join(folder, "fields.h5")):
        plot_fields(folder)
        drawn += 1
    if os.path.exists(os.path.join(folder, "basestate.h5")):
        plot_fields(folder, "basestate.h5", "basestate_")
        drawn += 1
    if os.path.exists(os.path.join(folder, "flow.h5")):
        plot_fields(folder, "flow.h5")
        drawn += 1
    if os.path.exists(os.path.join(folder, "sweep.json")):
        with open(os.path.join(folder, "sweep.json")) as f:
            sweep = json.load(f)
        plot_sweep(folder, sweep)
        plot_amplitude_maps(folder, sweep)
        drawn += 1
    if os.path.exists(os.path.join(folder, "continuum_sweep.json")):
        with open(os.path.join(folder, "continuum_sweep.json")) as f:
            plot_continuum_sweep(folder, json.load(f))
        drawn += 1
    if os.path.exists(os.path.join(folder, "onset.json")):
        with open(os.path.join(folder, "onset.json")) as f:
            plot_onset(folder, json.load(f))
        drawn += 1
    if os.path.exists(os.path.join(folder, "stability.h5")):
        plot_stability(folder)
        drawn += 1
    summary_path = os.path.join(folder, "summary.json")
    if os.path.exists(summary_path):
        with open(summary_path) as f:
            summary = json.load(f)
        if summary.get("command") == "threshold":
            plot_threshold(folder, summary)
            drawn += 1
        if summary.get("command") == "compare" and summary.get("kind") == "sweep":
            plot_sweep_comparison(folder, summary)
            drawn += 1
        if summary.get("command") == "compare" and summary.get("kind") == "sweep_side_by_side":
            plot_side_by_side(folder, summary)
            drawn += 1
    if os.path.exists(os.path.join(folder, "comparison.json")):
        with open(os.path.join(folder, "comparison.json")) as f:
            sources = json.load(f)
        if os.path.exists(os.path.join(sources["continuum"], "flow_bins.h5")):
            plot_flow_overlay(sources["continuum"], sources["particles"], target=folder)
        else:
            plot_overlay(sources["continuum"], sources["particles"], target=folder)
        drawn += 1
    if len(sys.argv) == 3:
        run = sys.argv[2]
        if not (os.path.exists(os.path.join(folder, "basestate.h5")) and os.path.exists(os.path.join(run, "fields.h5"))):
            print(f"zerog plot: error: --particles {run}: needs DIR/basestate.h5 and {run}/fields.h5", file=sys.stderr)
            return 2
        plot_overlay(folder, run)
    if drawn == 0:
        print(f"zerog plot: error: {folder}: nothing to plot (no coefficients.json, fields.h5, basestate.h5, flow.h5, stability.h5, threshold summary, comparison.json, sweep.json, onset.json)",
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
