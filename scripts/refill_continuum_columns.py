#!/usr/bin/env python3
"""Recompute the continuum columns of a committed comparison table (docs/data/*.csv).

A table of one row per (alpha, alpha_w) whose particle columns are measurements (kept as
they are) and whose continuum columns are headed by a model label and a quantity:
"NS A four_cell", "Grad13 A eight_cell", "R13 u_max", "Grad13 mean abs vorticity", ... For
every row and model, zerog flow CASE at the row's alpha and alpha_w with kinetic walls, and
each such column refilled from the flow's summary.json (amplitudes and u_max on the particle
bins) or flow_bins.h5 (mean |vorticity|). "failed" where the flow finds no steady state.

    python3 scripts/refill_continuum_columns.py docs/data/r13_amplitude_alpha1.csv \\
        cases/onset-large.toml out/refill -- --set continuum.grid=[64,64]
"""
import argparse
import csv
import json
import os
import subprocess
import sys

import h5py
import numpy as np

MODELS = {"NS (kinetic)": "navier-stokes", "NS": "navier-stokes", "Grad13": "grad13", "R13": "r13"}
QUANTITIES = ("A ", "u_max", "mean abs vorticity")


def continuum_column(header):
    """(model key, quantity) of a continuum column, None for another column."""
    for label in sorted(MODELS, key=len, reverse=True):
        if header.startswith(label + " "):
            quantity = header[len(label) + 1:]
            if quantity.startswith(QUANTITIES):
                return MODELS[label], quantity
    return None


def scientific(value):
    if abs(value) < 1e-12:  # round-off of a state without flow
        return "0"
    mantissa, exponent = f"{value:.2e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def value_of(folder, quantity):
    summary = json.load(open(os.path.join(folder, "summary.json")))
    bins = summary["bins"]
    if quantity.startswith("A "):
        amplitude = {a["name"]: a for a in bins["amplitudes"]}[quantity[2:]]["value"]
        return "n/a" if amplitude is None else f"{amplitude:.4f}"
    if quantity == "u_max":
        return f"{bins['u_max']:.4f}"
    with h5py.File(os.path.join(folder, "flow_bins.h5")) as f:
        return scientific(float(np.mean(np.abs(f["fields/vorticity"][()]))))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("table", help="a docs/data CSV with alpha and alpha_w columns")
    parser.add_argument("case", help="the case file of the table's particle runs")
    parser.add_argument("out", help="folder for the flows")
    parser.add_argument("flow_options", nargs="*", help="after --: more zerog flow options (--set KEY=VALUE ...)")
    parser.add_argument("--zerog", default=os.environ.get("ZEROG", "build/apps/zerog"))
    args = parser.parse_args()
    rows = list(csv.DictReader(open(args.table, newline="")))
    headers = list(rows[0].keys()) if rows else []
    columns = {h: continuum_column(h) for h in headers if continuum_column(h)}
    if not columns or "alpha" not in headers or "alpha_w" not in headers:
        sys.exit(f"refill_continuum_columns: {args.table}: no alpha, alpha_w and continuum columns "
                 f"(headed by one of {', '.join(MODELS)} and {', '.join(q.strip() for q in QUANTITIES)})")
    models = sorted({model for model, _ in columns.values()})
    for row in rows:
        for model in models:
            folder = os.path.join(args.out, f"alpha{row['alpha']}_alphaw{row['alpha_w']}", model)
            command = [args.zerog, "flow", args.case, "--set", f"physics.alpha={row['alpha']}",
                       "--set", f"physics.alpha_w={row['alpha_w']}", "--set", f"continuum.model={model}",
                       "--set", "continuum.walls=kinetic", *args.flow_options, "--overwrite", "--out", folder]
            done = subprocess.run(command, capture_output=True, text=True)
            message = (done.stdout + done.stderr).strip().splitlines()[-1:] or [""]
            print(f"refill: alpha {row['alpha']}, alpha_w {row['alpha_w']}, {model}: {message[0]}", file=sys.stderr)
            for header, (column_model, quantity) in columns.items():
                if column_model == model:
                    row[header] = value_of(folder, quantity) if done.returncode == 0 else "failed"
    writer = csv.DictWriter(sys.stdout, fieldnames=headers, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)


if __name__ == "__main__":
    main()
