#!/usr/bin/python3
"""The same shear cell on both DEM engines, over replica beds: segflow's own and LAMMPS's.

    /usr/bin/python3 scripts/compare_engines.py BIN SCENE BEDS OUT_DIR [--set KEY=VALUE ...]

Runs `BIN dem SCENE --set dem.seed=K --engine E` for K = 1..BEDS and E = segflow, lammps (one
thread, one rank; a bed already finished in OUT_DIR is read, not rerun, so the study resumes),
then writes OUT_DIR/engines.csv (one row per bed and engine) and prints, per engine, the mean of
F_hat_l, F_hat_s, the lid's mean height and the core slope with the standard error of the mean over
the beds (their scatter: the runs are chaotic), and the engines' difference in combined standard
errors. Each engine's beds start from the same generated beds (the scene's seeds).
"""
import csv
import math
import os
import subprocess
import sys

import h5py


def run(bin_, scene, seed, engine, out, sets):
    d = os.path.join(out, f"{engine}_seed{seed}")
    h5 = os.path.join(d, "dem_run.h5")
    if not os.path.exists(h5):
        cmd = [bin_, "dem", scene, "--set", f"dem.seed={seed}", "-o", d, "--engine", engine]
        for s in sets:
            cmd += ["--set", s]
        if engine == "segflow":
            cmd += ["--threads", "1"]
        with open(d + ".log", "w") as log:
            subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT)
    with h5py.File(h5) as f:
        r, q = f["/results"].attrs, f["/quality"].attrs
        return {
            "engine": engine, "seed": seed,
            "F_hat_l": float(r["F_hat_l"]), "F_hat_s": float(r["F_hat_s"]),
            "F_hat_l_se": float(r["F_hat_l_se"]),
            "lid_height_mean": float(r["lid_height_mean"]),
            "core_slope": float(q["core_slope_over_shear_rate"]),
            "solid_fraction": float(r["solid_fraction"]),
            "inertial_number": float(r["inertial_number"]),
            "wall_seconds": float(r["wall_seconds"]),
            "quality_ok": int(q["all_ok"]),
            "git_revision": text(f.attrs["git_revision"]),
        }


def text(a):
    return a.decode() if isinstance(a, bytes) else str(a)


def mean_sem(v):
    n = len(v)
    m = sum(v) / n
    if n < 2:
        return m, float("nan")
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1))
    return m, s / math.sqrt(n)


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    bin_, scene, beds, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    sets = [sys.argv[k + 1] for k in range(5, len(sys.argv) - 1) if sys.argv[k] == "--set"]
    os.makedirs(out, exist_ok=True)
    rows = []
    for seed in range(1, beds + 1):
        for engine in ("segflow", "lammps"):
            rows.append(run(bin_, scene, seed, engine, out, sets))
            r = rows[-1]
            print(f"  seed {seed} {engine:8s} F_hat_l = {r['F_hat_l']:.4f}  lid {r['lid_height_mean']:.5f} m  "
                  f"slope {r['core_slope']:.4f}  {r['wall_seconds']:.0f} s", flush=True)
    tmp = os.path.join(out, "engines.csv.tmp")
    with open(tmp, "w", newline="") as f:
        f.write(f"# {bin_} dem {scene} {' '.join('--set ' + s for s in sets)}, seeds 1..{beds}, both engines\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(out, "engines.csv"))
    print(f"\n{beds} beds per engine; mean +- standard error of the mean over the beds")
    for key in ("F_hat_l", "F_hat_s", "lid_height_mean", "core_slope", "solid_fraction", "inertial_number"):
        a = mean_sem([r[key] for r in rows if r["engine"] == "segflow"])
        b = mean_sem([r[key] for r in rows if r["engine"] == "lammps"])
        z = (b[0] - a[0]) / math.hypot(a[1], b[1]) if a[1] > 0 or b[1] > 0 else float("nan")
        print(f"  {key:16s} segflow {a[0]:.5g} +- {a[1]:.2g}   lammps {b[0]:.5g} +- {b[1]:.2g}   "
              f"difference {b[0] - a[0]:+.3g} ({z:+.2f} sigma)")


if __name__ == "__main__":
    main()
