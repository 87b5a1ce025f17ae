#!/usr/bin/python3
"""zerog.load on an output folder, checked against the files themselves (read here with
json and h5py directly): the kind, the summary, every field with its grid, unit (str) and
error, the vectors of the field files, and the rows of the tables.
Usage: python_load.py SOURCE_DIR OUTPUT_DIR KIND; exit 1 naming what disagrees."""
import json
import os
import sys

import h5py
import numpy as np

source, folder, kind = sys.argv[1:4]
sys.path.insert(0, os.path.join(source, "python"))
import zerog  # noqa: E402

failures = []


def expect(condition, what):
    if not condition:
        failures.append(what)


out = zerog.load(folder)
expect(out.kind == kind, f"kind {out.kind!r}, not {kind!r}")
summary_path = os.path.join(folder, "summary.json")
if os.path.exists(summary_path):
    expect(out.summary == json.load(open(summary_path)), "the summary differs from summary.json")
for name, loaded in out.files.items():
    with h5py.File(os.path.join(folder, name), "r") as f:
        expect(isinstance(loaded.attributes["schema"], str), f"{name}: the schema attribute is not a str")
        expect(isinstance(f.attrs["schema"], str), f"{name}: h5py reads the schema attribute as "
                                                   f"{type(f.attrs['schema']).__name__}, not str")
        expect(loaded.parameters == json.loads(f.attrs["parameters"]), f"{name}: parameters differ")
        datasets = [k for k in f["fields"] if not (k.endswith("_err") and k[:-4] in f["fields"])]
        expect(sorted(loaded) == sorted(datasets), f"{name}: fields {sorted(loaded)}, not {sorted(datasets)}")
        ny, nx = len(f["grid"]["y_lambda"]), len(f["grid"]["x_lambda"])
        for field_name, field in loaded.items():
            expect(np.array_equal(field.values, f["fields"][field_name][()], equal_nan=True),
                   f"{name}: {field_name} differs")
            expect(field.values.shape == (ny, nx) and len(field.x_edges) == nx + 1 and len(field.y_edges) == ny + 1,
                   f"{name}: {field_name} is {field.values.shape} on {nx} x {ny} bins")
            expect(isinstance(field.unit, str), f"{name}: the unit of {field_name} is not a str")
            has_error = field_name + "_err" in f["fields"]
            expect((field.error is not None) == has_error, f"{name}: {field_name}'s error is "
                   f"{'missing' if has_error else 'made up'}")
            coordinate, mean, error = field.profile("y")
            expect(len(coordinate) == ny and np.allclose(mean, np.nanmean(field.values, axis=1), equal_nan=True),
                   f"{name}: the profile of {field_name} is not the mean over x")
        for vector, data in (f["vectors"].items() if "vectors" in f else []):
            # u from u_x and u_y, u_sym from u_x_sym and u_y_sym, mode0_u_re from mode0_ux_re and mode0_uy_re
            pairs = [(c, c.replace("_x", "_y", 1) if "_x" in c else c.replace("ux", "uy", 1)) for c in loaded
                     if c.replace("_x", "", 1) == vector or ("ux" in c and c.replace("ux", "u", 1) == vector)]
            expect(len(pairs) == 1 and all(np.array_equal(data[..., k], loaded[pairs[0][k]].values) for k in (0, 1))
                   and not data[..., 2].any(), f"{name}: vector {vector} is not (its x field, its y field, 0)")
for table_file, rows in (("sweep.json", "points"), ("continuum_sweep.json", "points"), ("onset.json", "points")):
    if os.path.exists(os.path.join(folder, table_file)):
        points = json.load(open(os.path.join(folder, table_file)))[rows]
        expect(out.table is not None and len(out.table) == len(points), f"{table_file}: not one row a point")
        expect(np.allclose(out.table.column("alpha_w"), [p["alpha_w"] for p in points]),
               f"{table_file}: the alpha_w column differs")
        value, error = out.table.amplitude("four_cell")
        expect(len(value) == len(points), f"{table_file}: not one four_cell amplitude a point")
if os.path.exists(os.path.join(folder, "configuration.h5")):
    with h5py.File(os.path.join(folder, "configuration.h5"), "r") as f:
        expect(np.array_equal(out.configuration.positions, f["positions"][()]) and
               out.configuration.positions.shape == (out.summary["N"], 2), "the configuration's positions differ")
        expect(out.configuration.pair_collisions == out.summary["collisions"], "the configuration is not the final state")
if os.path.exists(os.path.join(folder, "thermo.csv")):
    lines = open(os.path.join(folder, "thermo.csv")).read().split()
    expect(list(out.thermo) == lines[0].split(",") and all(len(c) == len(lines) - 1 for c in out.thermo.values()),
           "thermo.csv's columns or rows differ")
replicas = [d for d in os.listdir(folder) if d.startswith("replica-")]
expect(len(out.replicas) == len(replicas) and all(r.kind == "simulate" for r in out.replicas),
       f"{len(out.replicas)} replicas loaded of {len(replicas)}")
if kind in ("threshold", "coefficients"):
    expect(out.table is not None and len(out.table) > 0, f"{kind}: no table rows")
for f in failures:
    print("python_load:", f, file=sys.stderr)
sys.exit(1 if failures else 0)
