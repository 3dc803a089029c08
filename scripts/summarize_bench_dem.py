#!/usr/bin/env python3
"""Medians of interleaved DEM throughput runs (scripts/bench_interleaved.sh dem).

  scripts/summarize_bench_dem.py DIR

DIR holds NAME_rK.json files (`segflow bench dem --json`). Prints, per binary, engine and thread
(or MPI rank) count, the median (range) of particle-steps per second, the median of the per-round
2/1 ratios, and the median time per step of each section the benchmark times (segflow's own runs;
a LAMMPS run, from `--engine lammps`, has its loop time only). Standard library only.
"""
import glob
import json
import os
import statistics
import sys


def main(folder):
    runs = {}  # (name, engine, threads or ranks) -> [run, ...] in round order
    files = sorted(glob.glob(os.path.join(folder, "*_r*.json")),
                   key=lambda f: (f.rsplit("_r", 1)[0], int(f.rsplit("_r", 1)[1][:-5])))
    if not files:
        sys.exit(f"{folder}: no NAME_rK.json files")
    order = []
    for f in files:
        name = os.path.basename(f).rsplit("_r", 1)[0]
        if name not in order:
            order.append(name)
        for run in json.load(open(f))["runs"]:
            engine = "lammps" if run["device"] == "lammps" else "segflow"
            count = run["mpi_ranks"] if engine == "lammps" else run["threads"]
            runs.setdefault((name, engine, count), []).append(run)
    for name in order:
        for engine in ("segflow", "lammps"):
            counts = sorted(t for (n, e, t) in runs if n == name and e == engine)
            unit = "MPI rank" if engine == "lammps" else "thread"
            for t in counts:
                rs = runs[(name, engine, t)]
                v = [r["particle_steps_per_s"] / 1e6 for r in rs]
                split = {}
                for r in rs:
                    for k, s in r.get("time_split_s", {}).items():
                        split.setdefault(k, []).append(s / r["steps"] * 1e6)
                label = f"{name} {engine}" if engine == "lammps" else name
                print(f"{label:>14} {t} {unit}{'s' if t > 1 else ' '}: median {statistics.median(v):6.2f} M "
                      f"({min(v):.2f}-{max(v):.2f}, {len(v)} runs, {rs[0]['particles']} particles)  "
                      + ("  ".join(f"{k} {statistics.median(s):.1f}" for k, s in split.items()) + "  us/step"
                         if split else ""))
            if 1 in counts and 2 in counts:
                ratios = [b["particle_steps_per_s"] / a["particle_steps_per_s"]
                          for a, b in zip(runs[(name, engine, 1)], runs[(name, engine, 2)])]
                print(f"{name:>14} {engine} 2/1 per round: median {statistics.median(ratios):.2f} "
                      f"({', '.join(f'{x:.2f}' for x in ratios)})")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
