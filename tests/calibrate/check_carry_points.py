#!/usr/bin/env python3
"""Carried points are reused: a tiny sweep (with particle snapshots) is run, its points carried
by scripts/carry_points.py, and a sweep into a fresh folder holding only the carried points runs
no DEM and fits the same points to every printed digit; the carried files hold no snapshots.

    check_carry_points.py SEGFLOW SOURCE_DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile

try:
    import h5py
except ImportError:
    print("SKIPPED: h5py not installed (Debian: python3-h5py)")
    sys.exit(77)


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.exit(f"FAILED: {' '.join(cmd)} exited {r.returncode}\n{r.stdout}")
    return r.stdout


def main(segflow, src):
    scene = os.path.join(src, "tests/data/calibrate_tiny.toml")
    sets = ["--set", "calibrate.replicas=2", "--set", "dem.run.snapshot_interval=0.05"]
    with tempfile.TemporaryDirectory() as tmp:
        first, carried, second = (os.path.join(tmp, n) for n in ("first", "carried", "second"))
        run([segflow, "calibrate", scene, "-o", first] + sets)
        out = run([sys.executable, os.path.join(src, "scripts/carry_points.py"), first, carried])
        if "4 point(s) carried" not in out:
            sys.exit(f"FAILED: expected 4 carried points: {out}")
        for name in os.listdir(os.path.join(first, "points")):
            with h5py.File(os.path.join(first, "points", name, "dem_run.h5"), "r") as f:
                if "particles" not in f:
                    sys.exit("FAILED: the tiny sweep wrote no snapshots, so nothing was stripped")
            with h5py.File(os.path.join(carried, "points", name, "dem_run.h5"), "r") as f:
                if "particles" in f or "scene" not in f.attrs:
                    sys.exit(f"FAILED: {name}: snapshots kept or provenance lost")
        # a second carry adds nothing
        again = run([sys.executable, os.path.join(src, "scripts/carry_points.py"), first, carried])
        if not again.startswith("carry_points: 0 point(s) carried") or "4 there already" not in again:
            sys.exit("FAILED: a repeated carry copied again")
        shutil.copytree(os.path.join(carried, "points"), os.path.join(second, "points"))
        dry = run([segflow, "calibrate", scene, "-o", second, "--dry-run"] + sets)
        if dry.count("done before (same scene)") != 4:
            sys.exit(f"FAILED: the carried points are not reused:\n{dry}")
        run([segflow, "calibrate", scene, "-o", second] + sets)
        a = open(os.path.join(first, "calibration_points.csv")).read()
        b = open(os.path.join(second, "calibration_points.csv")).read()
        strip = lambda t: [l for l in t.splitlines() if not l.startswith("#")]
        if strip(a) != strip(b) or not strip(a):
            sys.exit("FAILED: the fit of the carried points differs from the original's")
    print("carried points: stripped of snapshots, reused by hash, the same points to every digit")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
