#!/usr/bin/env python3
"""Maximum run-up of `sphflume run` directories: for each DIR, every `runup*` column of DIR/series.csv at its
highest (m above the still level, and R/d), the time it is reached, and the run's particles and wall time from
DIR/summary.json. Usage: scripts/runup_max.py [--depth D] DIR... (D, the still depth, default 0.21 m)."""
import csv, json, sys
from pathlib import Path

args = sys.argv[1:]
d = 0.21
if args[:1] == ["--depth"]:
    d, args = float(args[1]), args[2:]
for run in map(Path, args):
    with open(run / "series.csv") as f:
        rows = list(csv.DictReader(f))
    s = json.loads((run / "summary.json").read_text())
    for col in [c for c in rows[0] if c.startswith("runup")]:
        best = max(rows, key=lambda r: float(r[col]))
        r = float(best[col])
        print(f"{run} {col}: max {r:.4f} m, R/d {r / d:.3f} at t = {float(best['t']):.2f} s; "
              f"end {float(rows[-1][col]) / d:.3f}; dx {s['dx_m']} m, {s['particles']} particles "
              f"({s['fluid_particles']} fluid, {s['lost_fluid_particles']} lost), {s['wall_time_s']:.0f} s wall, "
              f"{s['threads']} threads, t_end {s['sim_time_s']} s")
