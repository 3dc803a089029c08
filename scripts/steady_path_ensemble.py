#!/usr/bin/env python3
"""How much a steady solve's cost depends on last-bit changes: the solve repeated with one scene
value scaled by (1 + k * 1e-9), k = 0 .. N-1. The answers agree to the steady tolerance; the
pseudo-transient path (pseudo steps, failed Newton solves, GMRES iterations) and so the wall time
need not. Writes OUT (CSV, one '#' comment line of provenance, then a header) and prints the medians.

  scripts/steady_path_ensemble.py BINARY SCENE KEY VALUE N OUT.csv
  e.g. scripts/steady_path_ensemble.py build/bin/segflow cases/tumbler_2d.toml \\
           continuum.rotation_rate 0.5 9 /tmp/tumbler_paths.csv

Standard library only; the tanh closure, as `segflow bench continuum --targets`.
"""
import csv
import os
import re
import statistics
import subprocess
import sys
import tempfile


def solve(binary, scene, key, value, workdir):
    out = subprocess.run([binary, "solve", scene, "--models", "tanh", "--set", f"{key}={value!r}",
                          "-o", workdir], capture_output=True, text=True, check=True).stdout
    stats = {}
    for name in ("Pseudo steps", "Kept short of tolerance", "Failed pseudo steps", "Retried with a line search",
                 "Linear iterations", "Newton iterations"):
        m = re.search(rf"^{name}\s*=\s*(\S+)", out, re.M)
        stats[name] = int(m.group(1)) if m else None
    with open(os.path.join(workdir, "solve_summary.csv")) as f:
        row = next(csv.DictReader(f))
    stats["segregation_index"] = float(row["segregation_index"])
    stats["wall_seconds"] = float(row["wall_seconds"])
    return stats


def main(binary, scene, key, value, n, out_csv):
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for k in range(n):
            v = float(value) * (1.0 + k * 1e-9)
            s = solve(binary, scene, key, v, work)
            s.update(k=k, value=v)
            rows.append(s)
            print(f"k = {k}: {s['Pseudo steps']} pseudo steps, {s['Failed pseudo steps']} failed, "
                  f"{s['Linear iterations']} GMRES iterations, S = {s['segregation_index']:.10f}, "
                  f"{s['wall_seconds']:.3f} s", flush=True)
    fields = ["k", "value", "Pseudo steps", "Kept short of tolerance", "Failed pseudo steps", "Retried with a line search", "Newton iterations",
              "Linear iterations", "segregation_index", "wall_seconds"]
    tmp = out_csv + ".tmp"
    with open(tmp, "w", newline="") as f:
        f.write(f"# {binary} solve {scene} --models tanh, {key} = {value} (1 + k 1e-9)\n")
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in fields})
    os.replace(tmp, out_csv)
    # a draw whose steady solve stalled was finished by the march: it has no pseudo-step counts
    steady = [r for r in rows if r["Pseudo steps"] is not None]
    med = lambda name: statistics.median(r[name] for r in steady) if steady else float("nan")
    spread = max(r["segregation_index"] for r in rows) - min(r["segregation_index"] for r in rows)
    print(f"over {n} draws ({n - len(steady)} finished by the march): wall time median "
          f"{statistics.median(r['wall_seconds'] for r in rows):.3f} s (range {min(r['wall_seconds'] for r in rows):.3f} - "
          f"{max(r['wall_seconds'] for r in rows):.3f} s); of the steady solves, medians {med('Pseudo steps')} pseudo "
          f"steps, {med('Linear iterations')} GMRES iterations; S spread {spread:.2e}")


if __name__ == "__main__":
    if len(sys.argv) != 7:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]), sys.argv[6])
