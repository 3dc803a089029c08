#!/usr/bin/env python3
"""Medians of interleaved continuum timings (scripts/bench_interleaved.sh continuum).

  scripts/summarize_bench_continuum.py DIR

DIR holds NAME_rK.json files (`segflow bench continuum --targets --json`: each scene's steady
solve, best of three within the run). Prints, per scene and binary, the median (range) over the
rounds of the wall time, the pseudo-step count, and the target. Standard library only.
"""
import glob
import json
import os
import statistics
import sys


def main(folder):
    files = sorted(glob.glob(os.path.join(folder, "*_r*.json")),
                   key=lambda f: (f.rsplit("_r", 1)[0], int(f.rsplit("_r", 1)[1][:-5])))
    if not files:
        sys.exit(f"{folder}: no NAME_rK.json files")
    times, steps, targets, names, scenes = {}, {}, {}, [], []
    for f in files:
        name = os.path.basename(f).rsplit("_r", 1)[0]
        if name not in names:
            names.append(name)
        for row in json.load(open(f))["scenes"]:
            s = row["scene"]
            if s not in scenes:
                scenes.append(s)
            times.setdefault((s, name), []).append(row["seconds"])
            steps.setdefault((s, name), set()).add(row["steps"])
            targets[s] = row["target_seconds"]
    print(f"{'scene':16s} {'binary':14s} {'rounds':>6s} {'median':>10s}  {'range':23s} pseudo steps  target")
    for s in scenes:
        for n in names:
            t = times.get((s, n))
            if not t:
                continue
            st = ",".join(str(k) for k in sorted(steps[(s, n)]))
            print(f"{s:16s} {n:14s} {len(t):6d} {statistics.median(t):9.4g}s  ({min(t):.4g} - {max(t):.4g} s)"
                  f"{'':4s}{st:>8s}  {targets[s]:.3g} s")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
