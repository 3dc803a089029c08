#!/usr/bin/env python3
"""Every shipped dataset's regeneration command (calibrate/data/datasets.toml) against the scene the
dataset stores: the command's scene, resolved by `segflow scene check` with its --set overrides,
must give every key of the stored scene's [mixture], [dem...] and [calibrate] tables the value
stored. A key the stored scene lacks (added to the schema since) is listed, not failed; a command
that is not `segflow calibrate SCENE ...` has no scene to check and is counted as such.

    /usr/bin/python3 tests/calibrate/check_dataset_commands.py SEGFLOW ROOT
"""
import os
import shlex
import subprocess
import sys

try:
    import tomllib  # Python 3.11 (Debian 12's /usr/bin/python3)
    import h5py
except ImportError as e:
    print("SKIPPED: %s (needs Python 3.11 with h5py: Debian's python3-h5py)" % e)
    sys.exit(77)

TABLES = ("[mixture]", "[calibrate]")


def keyed(text):
    """{(table, key): value} of a resolved scene's physics tables, help comments stripped."""
    out, table = {}, ""
    for line in text.splitlines():
        line = line.split("  # ")[0].rstrip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            table = line
            continue
        if table in TABLES or table.startswith("[dem"):
            key, _, value = line.partition(" = ")
            out[(table, key.strip())] = value.strip()
    return out


def stored_scene(path):
    if path.endswith(".h5"):
        with h5py.File(path, "r") as f:
            s = f.attrs["scene"]
            return s.decode() if isinstance(s, bytes) else s
    lines = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("# scene: "):
                lines.append(line[len("# scene: "):].rstrip("\n"))
    return "\n".join(lines)


def main(segflow, root):
    with open(os.path.join(root, "calibrate", "data", "datasets.toml"), "rb") as f:
        datasets = tomllib.load(f)["dataset"]
    failures, checked, without_scene = [], 0, 0
    for d in datasets:
        args = shlex.split(d["command"])
        path = os.path.join(root, "calibrate", "data", d["file"])
        if not os.path.exists(path):
            failures.append("%s: listed but not in calibrate/data" % d["file"])
            continue
        if args[:2] != ["segflow", "calibrate"]:
            without_scene += 1
            continue
        scene, sets = os.path.join(root, args[2]), []
        for i, a in enumerate(args):
            if a == "--set":
                sets += ["--set", args[i + 1]]
            elif a.startswith("--set="):
                sets += ["--set", a[len("--set="):]]
        run = subprocess.run([segflow, "scene", "check", scene] + sets, capture_output=True, text=True)
        if run.returncode != 0:
            failures.append("%s: `%s` does not resolve: %s" % (d["file"], d["command"], run.stderr.strip()))
            continue
        now, then = keyed(run.stdout), keyed(stored_scene(path))
        checked += 1
        added = sorted("%s %s" % k for k in now if k not in then)
        for k, v in sorted(then.items()):
            if k not in now:
                failures.append("%s: stored key %s %s is not in today's schema" % (d["file"], k[0], k[1]))
            elif now[k] != v:
                failures.append("%s: %s %s = %s stored, the command gives %s" % (d["file"], k[0], k[1], v, now[k]))
        if added:
            print("%s: keys added since (defaults assumed): %s" % (d["file"], ", ".join(added)))
    # every HDF5 file shipped is listed, or sits in the folder of one that is (its companions)
    listed = {os.path.normpath(d["file"]) for d in datasets}
    folders = {os.path.dirname(f) for f in listed}
    data = os.path.join(root, "calibrate", "data")
    for base, _, files in os.walk(data):
        for name in files:
            rel = os.path.normpath(os.path.relpath(os.path.join(base, name), data))
            if name.endswith(".h5") and rel not in listed and (os.path.dirname(rel) == "" or os.path.dirname(rel) not in folders):
                failures.append("%s: shipped without a command in datasets.toml" % rel)
    for f in failures:
        print("FAIL " + f)
    print("datasets: %d scene commands checked against their stored scenes, %d reductions without a scene to "
          "check, %d failures" % (checked, without_scene, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
