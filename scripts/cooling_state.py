#!/usr/bin/env python3
"""The homogeneous cooling state of the particles: a2 and the cooling rate per collision.

Runs `zerog simulate` on a periodic box without thermal walls (the gas cools by Haff's law)
for independent seeds, with a configuration frame at every field snapshot, and measures per
frame the fourth cumulant a2 = <c^4> / (8 T^2) - 1 (c = v - u, T = <c^2> / 2) and per seed
the slope -d ln T / ds (s = collisions a disk) over a window of s after the relaxation from
the initial Maxwellian. Each seed's a2 is the mean over 1-collision bins of s (frames at a
fixed time interval crowd at late s); the error bars are the standard errors over seeds.
The reference of the kinetic solver's cooling state (tests/test_boltzmann_operator.cpp).

  python3 scripts/cooling_state.py [--zerog build/apps/zerog] [--work DIR] [--table CSV]

writes docs/data/cooling_state_particles.csv (one row an alpha).
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import zerog  # noqa: E402

# alpha, box side in mean free paths (below the shear instability's), collisions a disk
# (T falls to about T0/100), window of s, seeds.
RUNS = [(0.7, 8, 18, (6, 18), 100), (0.5, 8, 12, (6, 12), 150), (0.3, 6, 10, (6, 10), 150)]

CASE = """[physics]
L_over_lambda = {L}
alpha = {alpha}
[walls]
x = "periodic"
y = "periodic"
[particles]
warmup = 0
sample = {collisions}
grid = [4, 4]
configuration_every = 1
seed = {seed}
"""


def frame_moments(configuration):
    c = configuration.velocities - configuration.velocities.mean(axis=0)
    c2 = (c ** 2).sum(axis=1)
    T = c2.mean() / 2
    s = 2 * configuration.pair_collisions / len(c)
    return s, T, (c2 ** 2).mean() / (8 * T * T) - 1


def seed_values(folder, window):
    run = zerog.load(folder)
    rows = np.array([frame_moments(zerog.Configuration(p)) for p in run.frames] +
                     [frame_moments(run.configuration)])
    lo, hi = window
    inside = (rows[:, 0] >= lo) & (rows[:, 0] <= hi)
    bins = [rows[(rows[:, 0] >= e) & (rows[:, 0] < min(e + 1, hi + 1e-12)), 2] for e in np.arange(lo, hi, 1.0)]
    a2 = np.mean([b.mean() for b in bins if len(b)])
    slope = -np.polyfit(rows[inside, 0], np.log(rows[inside, 1]), 1)[0]
    return a2, slope, int(inside.sum())


def measure(zerog_exe, work, alpha, L, collisions, window, seeds):
    a2s, slopes, frames = [], [], 0
    for seed in range(1, seeds + 1):
        case = os.path.join(work, "case.toml")
        with open(case, "w") as f:
            f.write(CASE.format(L=L, alpha=alpha, collisions=collisions, seed=seed))
        out = os.path.join(work, f"alpha{alpha}-seed{seed}")
        subprocess.run([zerog_exe, "simulate", case, "--quiet", "--overwrite", "--out", out], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        a2, slope, n = seed_values(out, window)
        a2s.append(a2), slopes.append(slope)
        frames += n
        subprocess.run(["rm", "-rf", out], check=True)
    a2s, slopes = np.array(a2s), np.array(slopes)
    return {"alpha": alpha, "L_over_lambda": L, "collisions_per_disk": collisions, "window": f"{window[0]}:{window[1]}",
            "seeds": seeds, "frames": frames,
            "a2": f"{a2s.mean():.5f}", "a2_error": f"{a2s.std(ddof=1) / np.sqrt(seeds):.5f}",
            "cooling_per_collision": f"{slopes.mean():.5f}",
            "cooling_per_collision_error": f"{slopes.std(ddof=1) / np.sqrt(seeds):.5f}"}


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--zerog", default=os.path.join(root, "build", "apps", "zerog"))
    parser.add_argument("--work", default=None, help="folder for the runs (default: a temporary one)")
    parser.add_argument("--table", default=os.path.join(root, "docs", "data", "cooling_state_particles.csv"))
    args = parser.parse_args()
    if not os.access(args.zerog, os.X_OK):
        print(f"error: --zerog {args.zerog}: not an executable; accepted: the zerog program", file=sys.stderr)
        sys.exit(2)
    work = args.work or tempfile.mkdtemp(prefix="zerog_cooling_")
    os.makedirs(work, exist_ok=True)
    rows = []
    for alpha, L, collisions, window, seeds in RUNS:
        rows.append(measure(args.zerog, work, alpha, L, collisions, window, seeds))
        print(", ".join(f"{k} {v}" for k, v in rows[-1].items()), flush=True)
    temporary = args.table + ".tmp"
    with open(temporary, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(temporary, args.table)


if __name__ == "__main__":
    main()
