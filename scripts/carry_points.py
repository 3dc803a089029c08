#!/usr/bin/env python3
"""Carry a sweep's finished DEM points to another machine or session, without their particles.

    /usr/bin/python3 scripts/carry_points.py SWEEP_DIR DEST

SWEEP_DIR is a `segflow calibrate -o` folder (or its points/ folder). Every finished point
(points/NAME/dem_run.h5: a run's file exists only once it is complete, as segflow writes it
atomically) is copied to DEST/points/NAME/ with its scene.toml and its dem_run.h5 without the
particle snapshots (/particles): what `segflow calibrate` reads back from a point (results,
quality verdicts, the force meter's series, the profiles) and the run's provenance (the root's
scene, version, revision and command) are kept, so a few tens of kB a point. A sweep resumed with
the carried points in its own points/ folder reuses them by their content hash:

    mkdir -p OUT && cp -rn DEST/points OUT/ && segflow calibrate SCENE ... -o OUT

Points already in DEST are left as they are; each new one is written to a temporary name and
renamed, so an interrupted copy leaves no half-written point.
"""
import os
import shutil
import sys

import h5py

DROPPED = "particles"  # the snapshots: 90 % of a point's file, never read by a calibration


def carry(src_h5, dst_h5):
    tmp = dst_h5 + ".tmp"
    with h5py.File(src_h5, "r") as src, h5py.File(tmp, "w") as dst:
        for k, v in src.attrs.items():
            dst.attrs[k] = v
        dst.attrs["carried_without"] = "/" + DROPPED
        for name in src:
            if name != DROPPED:
                src.copy(src[name], dst, name=name)
    os.replace(tmp, dst_h5)


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    src, dest = argv[1], argv[2]
    points = src if os.path.basename(os.path.normpath(src)) == "points" else os.path.join(src, "points")
    if not os.path.isdir(points):
        sys.stderr.write(f"carry_points: {points}: no points/ folder (give a segflow calibrate -o folder)\n")
        return 2
    carried = kept = unfinished = 0
    for name in sorted(os.listdir(points)):
        h5 = os.path.join(points, name, "dem_run.h5")
        scene = os.path.join(points, name, "scene.toml")
        if not os.path.isfile(h5) or not os.path.isfile(scene):
            unfinished += 1
            continue
        out = os.path.join(dest, "points", name)
        if os.path.isfile(os.path.join(out, "dem_run.h5")):
            kept += 1
            continue
        os.makedirs(out, exist_ok=True)
        shutil.copyfile(scene, os.path.join(out, "scene.toml"))
        carry(h5, os.path.join(out, "dem_run.h5"))
        carried += 1
    print(f"carry_points: {carried} point(s) carried to {dest}/points, {kept} there already, "
          f"{unfinished} unfinished left behind")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
