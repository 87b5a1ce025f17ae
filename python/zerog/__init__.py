"""zerog's outputs from Python: `zerog.load(DIR)` reads the folder of any zerog command.

    import zerog
    run = zerog.load("out/run")           # zerog simulate
    y, T, T_err = run["T"].profile("y")   # T along y (mean over x), with its error
    flow = zerog.load("out/flow")         # zerog flow
    flow.files["flow_bins.h5"]["T"]       # the flow on the run's bins
    flow.model                            # "Navier-Stokes, kinetic walls"

`zerog.plot` draws the figures of `zerog plot DIR` (python3 -m zerog.plot DIR).
"""
from .outputs import Configuration, Field, FieldFile, Output, Table, load, model_label, read_thermo

__all__ = ["Configuration", "Field", "FieldFile", "Output", "Table", "load", "model_label", "read_thermo"]
