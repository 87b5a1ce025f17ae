"""Reading zerog's output folders: `load(DIR)` for any folder a zerog command wrote.

Every field file (fields.h5, flow.h5, flow_bins.h5, basestate.h5, stability.h5) shares one
HDF5 schema (docs/commands.md, "Output formats"); the summaries and tables are JSON.
Strings come back as str, numbers as numpy arrays, each field with its coordinates, unit
and standard error.
"""
import json
import os

import numpy as np

FIELD_SCHEMA = "zerog-fields-1"
# The field files a folder may hold, by the command that writes them (first: the main one).
FIELD_FILES = {
    "simulate": ["fields.h5"],
    "flow": ["flow.h5", "flow_bins.h5"],
    "basestate": ["basestate.h5"],
    "stability": ["stability.h5"],
}


def text(value):
    """An HDF5 string attribute as str (fixed-length strings come back from h5py as bytes)."""
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("utf-8")
    return str(value) if isinstance(value, np.str_) else value


class Field:
    """One field on the grid of its file: `values` and `error` are [ny][nx] arrays (error
    None where the file has none), `x`, `y` the cell centres and `x_edges`, `y_edges` the
    edges in mean free paths (`x_sigma`, `y_sigma` in disk diameters), `unit` a str."""

    def __init__(self, name, values, error, unit, grid):
        self.name, self.values, self.error, self.unit = name, values, error, unit
        self.x, self.y = grid["x_lambda"], grid["y_lambda"]
        self.x_edges, self.y_edges = grid["x_edges_lambda"], grid["y_edges_lambda"]
        self.x_sigma, self.y_sigma = grid["x_sigma"], grid["y_sigma"]

    def __array__(self, dtype=None, copy=None):
        return self.values if dtype is None else self.values.astype(dtype)

    @property
    def shape(self):
        return self.values.shape

    def profile(self, along="y"):
        """(coordinate, mean, error): the field along y (the mean over x), or along x; the
        error of the mean from the bins' errors (zeros where the file has none)."""
        axis = 1 if along == "y" else 0
        count = self.values.shape[axis]
        error = self.error if self.error is not None else np.zeros_like(self.values)
        mean = np.nanmean(self.values, axis=axis)
        return (self.y if along == "y" else self.x), mean, np.sqrt(np.nansum(error ** 2, axis=axis)) / count

    def __repr__(self):
        ny, nx = self.values.shape
        return f"Field({self.name!r}, {nx} x {ny} bins, unit {self.unit!r})"


class FieldFile(dict):
    """The fields of one field file by name (errors inside each Field, not as entries),
    with `grid` (the coordinate arrays), `parameters` (the case, a dict), `attributes`
    (every root attribute, strings as str), `series` (1D data off the grid) and `path`."""

    def __init__(self, path):
        import h5py

        super().__init__()
        self.path = path
        with h5py.File(path, "r") as f:
            self.attributes = {k: text(v) for k, v in f.attrs.items()}
            if self.attributes.get("schema") != FIELD_SCHEMA:
                raise ValueError(f"{path}: not a {FIELD_SCHEMA} field file (schema {self.attributes.get('schema')!r})")
            self.parameters = json.loads(self.attributes["parameters"])
            self.grid = {k: np.array(f["grid"][k]) for k in f["grid"]}
            names = list(f["fields"])
            for name in names:
                if name.endswith("_err") and name[:-4] in names:
                    continue
                error = np.array(f["fields"][name + "_err"]) if name + "_err" in names else None
                self[name] = Field(name, np.array(f["fields"][name]), error,
                                   text(f["fields"][name].attrs.get("unit", "")), self.grid)
            self.series = {k: np.array(f["series"][k]) for k in f["series"]} if "series" in f else {}

    def __repr__(self):
        return f"FieldFile({self.path!r}: {', '.join(self)})"


class Table(list):
    """Rows (dicts) of a sweep, an onset curve or a threshold search, with `column(key)`:
    the values of one key as a numpy array (None as NaN); a dotted key reaches into a row
    ("fields.T.bulk.relative_difference")."""

    def column(self, key):
        def value(row):
            for part in key.split("."):
                row = row.get(part) if isinstance(row, dict) else None
            return np.nan if row is None else row

        return np.array([value(row) for row in self], dtype=float)

    def amplitude(self, pattern):
        """(value, error) arrays of a pattern's amplitude ("four_cell", "eight_cell") per row;
        NaN where a row has none (a failed point, a 1D flow)."""
        values, errors = [], []
        for row in self:
            found = [a for a in (row.get("amplitudes") or []) if a.get("name") == pattern]
            a = found[0] if found else {}
            values.append(np.nan if a.get("value") is None else a["value"])
            errors.append(np.nan if a.get("error") is None else a["error"])
        return np.array(values, dtype=float), np.array(errors, dtype=float)


class Configuration:
    """The disks' state at one time (configuration.h5 of a run, or a frame of its
    configurations/): `positions` and `velocities` as [N][2] arrays (sigma, sqrt(T0/m)),
    `time` (tau), `pair_collisions`, `L_sigma`, `parameters` (the case) and `path`."""

    def __init__(self, path):
        import h5py

        self.path = path
        with h5py.File(path, "r") as f:
            attributes = {k: text(v) for k, v in f.attrs.items()}
            if attributes.get("schema") != "zerog-configuration-1":
                raise ValueError(f"{path}: not a zerog-configuration-1 file")
            self.parameters = json.loads(attributes["parameters"])
            self.time, self.pair_collisions = float(attributes["time"]), int(attributes["pair_collisions"])
            self.L_sigma = float(attributes["L_sigma"])
            self.positions, self.velocities = np.array(f["positions"]), np.array(f["velocities"])

    def __repr__(self):
        return f"Configuration({self.path!r}: {len(self.positions)} disks at t = {self.time:.6g} tau)"


def read_thermo(path):
    """A run's thermo.csv as a dict of numpy arrays by column (phase as str)."""
    with open(path) as f:
        names = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    return {name: (np.array([r[k] for r in rows]) if name == "phase" else np.array([float(r[k]) for r in rows]))
            for k, name in enumerate(names)}


def read_json(path):
    with open(path) as f:
        return json.load(f)


class Output:
    """What one output folder holds: `kind` (the command that wrote it: simulate, flow,
    basestate, stability, threshold, compare, sweep, continuum_sweep (zerog sweep
    --continuum), onset, coefficients), `summary` (its
    summary.json, a dict, or None), `parameters` (the case), `fields` (the main field file,
    a FieldFile, or None), `files` (every field file by name), `table` (the rows of a sweep,
    onset, threshold search or sweep comparison, a Table, or None), `data` (the whole
    sweep.json, onset.json or coefficients.json), `replicas` (the replica folders of a
    replicated run, each an Output), and for a particle run `configuration` (its final
    Configuration), `frames` (the files of configurations/, in order; read each with
    Configuration(path)) and `thermo` (its time series, a dict of arrays), each None or
    empty where the folder has none; and `path`."""

    def __init__(self, path):
        if not os.path.isdir(path):
            raise FileNotFoundError(f"{path}: no such output folder")
        self.path = path
        summary_path = os.path.join(path, "summary.json")
        self.summary = read_json(summary_path) if os.path.exists(summary_path) else None
        self.data, self.table, self.replicas = None, None, []
        self.kind = self.summary.get("command") if self.summary else None
        for name, kind, rows in (("sweep.json", "sweep", "points"), ("continuum_sweep.json", "continuum_sweep", "points"),
                                 ("onset.json", "onset", "points"),
                                 ("coefficients.json", "coefficients", None)):
            if os.path.exists(os.path.join(path, name)):
                self.kind = self.kind or kind
                self.data = read_json(os.path.join(path, name))
                if rows:
                    self.table = Table(self.data[rows])
                elif isinstance(self.data, dict):
                    self.data = [self.data]
                if kind == "coefficients":
                    self.table = Table(self.data)
        if self.kind is None:
            raise ValueError(f"{path}: not a zerog output folder (no summary.json, sweep.json, onset.json "
                             "or coefficients.json)")
        if self.kind == "threshold":
            self.table = Table(self.summary.get("thresholds") or self.summary.get("critical_sizes") or [])
        if self.kind == "compare" and self.summary.get("kind") == "sweep":
            self.table = Table(self.summary["points"])
        self.files = {name: FieldFile(os.path.join(path, name))
                      for names in FIELD_FILES.values() for name in names if os.path.exists(os.path.join(path, name))}
        main = [name for name in FIELD_FILES.get(self.kind, []) if name in self.files]
        self.fields = self.files[main[0]] if main else None
        self.parameters = (self.summary or {}).get("parameters") or (self.fields.parameters if self.fields else None)
        replicas = sorted((d for d in os.listdir(path) if d.startswith("replica-")), key=lambda d: int(d.split("-")[1]))
        self.replicas = [Output(os.path.join(path, d)) for d in replicas
                         if os.path.exists(os.path.join(path, d, "summary.json"))]
        final = os.path.join(path, "configuration.h5")
        self.configuration = Configuration(final) if os.path.exists(final) else None
        frames = os.path.join(path, "configurations")
        self.frames = sorted(os.path.join(frames, f) for f in os.listdir(frames)) if os.path.isdir(frames) else []
        thermo = os.path.join(path, "thermo.csv")
        self.thermo = read_thermo(thermo) if os.path.exists(thermo) else None

    @property
    def model(self):
        """The continuum model and walls ("R13, kinetic walls") of a continuum output."""
        return model_label(self.summary or {})

    def __getitem__(self, name):
        """A field of the main field file: out["T"]."""
        if self.fields is None:
            raise KeyError(f"{self.path} ({self.kind}) holds no fields")
        return self.fields[name]

    def __repr__(self):
        return f"Output({self.path!r}, kind {self.kind!r}, files {list(self.files)})"


def model_label(summary):
    """The continuum model and walls of a summary.json ("R13, kinetic walls"); for outputs
    older than the label, the model's key from the case."""
    if summary.get("model_label"):
        return summary["model_label"]
    settings = summary.get("parameters", {}).get("continuum", {})
    return (f"{summary.get('model', settings.get('model', 'navier-stokes'))}, "
            f"{summary.get('walls', settings.get('walls', 'fixed'))} walls")


def load(path):
    """An output folder of any zerog command (an Output), or one field file (a FieldFile)."""
    if os.path.isfile(path) and path.endswith(".h5"):
        return FieldFile(path)
    return Output(path)
