#!/usr/bin/python3
"""Runs the ```python blocks of docs/python.md as they stand, in a fresh folder WORK where
out/run and out/flow are the given particle run and flow; they must draw run_vs_flow.png.
Usage: doc_example.py SOURCE_DIR RUN_DIR FLOW_DIR WORK_DIR; exit 1 naming what fails."""
import os
import re
import shutil
import sys

source, run, flow, work = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(os.path.join(work, "out"))
os.symlink(os.path.abspath(run), os.path.join(work, "out", "run"))
os.symlink(os.path.abspath(flow), os.path.join(work, "out", "flow"))
sys.path.insert(0, os.path.join(source, "python"))
blocks = re.findall(r"^```python\n(.*?)^```", open(os.path.join(source, "docs", "python.md")).read(), re.M | re.S)
if not blocks:
    sys.exit("doc_example: docs/python.md has no python block")
os.chdir(work)
for block in blocks:
    exec(compile(block, "docs/python.md", "exec"), {"__name__": "__main__"})
if not os.path.exists("run_vs_flow.png"):
    sys.exit("doc_example: the example drew no run_vs_flow.png")
