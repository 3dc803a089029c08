#!/usr/bin/python3
"""Bad input, fuzzed: mutants of every file a user hands segflow, run through the commands that read them.

Seeds: the scenes in cases/ (each through `scene check` and the command its kind runs: `closure table`
and `solve` for continuum scenes, `dem --dry-run` for shear cells, `calibrate --dry-run` for sweeps),
closure files (`closure table --closure`, `solve --closure`), a fit CSV (`closure fit`) and the
report's HDF5 inputs (`report`, figures off). Mutations: truncation, wrong types, huge and non-finite
numbers, unknown keys, duplicated tables and keys, deleted and repeated lines, random bytes, empty files.

Counted as failures: a crash (a signal, or a sanitizer report), a hang (over --timeout seconds), an exit
other than 0 (ran) or 2 (bad input, reported), files left behind by an exit 2, and bad output from an
exit 0: every HDF5 file the run wrote is opened (h5py, where Debian's python3 has it) and must hold no
NaN or Inf in any float dataset, and concentrations (/fields/c, c_l profiles) within [0, 1] to 1e-6.
The DEM scene mutants that pass their dry run are also run for real on a tiny bed for a few
hundred steps (the mutated material, flow and effects reach the integrator): a NaN position or a
particle outside the walls in its snapshots fails. A failing mutant is printed and kept under --keep so
it can become a regression test. Seeded: the same --seed gives the same mutants.
"""
import argparse
import glob
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

try:  # the output checks need h5py and numpy (Debian's python3-h5py); without them they are skipped, said once
    import h5py
    import numpy as np
except ImportError:
    h5py = None

# Continuum runs get a small budget so a valid mutant finishes in a fraction of a second; the
# mutated file's own values still reach the scene validation (`scene check`) unchanged.
# The real DEM runs: the mutant's own material, flow and effects on a 4 x 3 x 3 d_l bed for about 400
# steps; run only where the dry run plans at most DEM_MAX_STEPS steps of at most DEM_MAX_PARTICLES.
DEM_TINY = ["--set", "dem.box.length=4", "--set", "dem.box.width=3", "--set", "dem.box.depth=3",
            "--set", "dem.run.settle_time=0.0015", "--set", "dem.run.shear_time=0.0015",
            "--set", "dem.run.average_start=0.0005", "--set", "dem.run.sample_interval=0.00025",
            "--set", "dem.run.block_time=0.0005", "--set", "dem.run.snapshot_interval=0.0005",
            "--set", "dem.run.core_margin=0.5", "--set", "dem.checkpoint_interval=0", "--threads", "1"]
DEM_MAX_STEPS, DEM_MAX_PARTICLES = 2000, 1500
SOLVE_BUDGET = ["--set", "continuum.solver.cells_z=12", "--set", "continuum.solver.cells_x=6",
                "--set", "continuum.solver.mode=transient", "--set", "continuum.solver.end_time=0.01",
                "--set", "continuum.solver.outputs=1", "--set", "continuum.solver.integrator=bdf",
                "--models", "tanh", "linear"]
HUGE = ["1e308", "-1e308", "1e999", "inf", "-inf", "nan", "+nan", "99999999999999999999", "-9223372036854775809",
        "0", "-0.0", "1e-320", "-1", "4294967297", "2147483648"]
WRONG = ['"text"', "[1, 2, 3]", "true", "{ a = 1 }", "[]", '""', "1979-05-27T07:32:00Z", "[[1], [\"a\"]]", "'x'"]
FIT_CSV = ("# synthetic fit points\nspecies,c_l,F_hat,sigma\n" +
           "".join("large,%.2f,%.4f,0.02\nsmall,%.2f,%.4f,0.02\n" % (c, 1.8 - 0.8 * c, c, 0.3 + 0.7 * c)
                   for c in (0.1, 0.3, 0.5, 0.7, 0.9)))


def mutate_text(text, rng):
    lines = text.split("\n")
    value_lines = [i for i, l in enumerate(lines) if "=" in l and not l.lstrip().startswith("#")]
    op = rng.randrange(13)
    if op == 0:  # truncation anywhere, also inside a token
        return text[: rng.randrange(len(text) + 1)], "truncated"
    if op in (1, 2) and value_lines:  # a value of the wrong type, or a huge / non-finite number
        i = rng.choice(value_lines)
        key = lines[i].split("=", 1)[0]
        new = rng.choice(WRONG if op == 1 else HUGE)
        lines[i] = key + "= " + new
        return "\n".join(lines), "%s = %s" % (key.strip(), new)
    if op == 3 and value_lines:  # a number scaled far out of its range
        i = rng.choice(value_lines)
        key, val = lines[i].split("=", 1)
        val = val.split("#", 1)[0].strip()
        try:
            x = float(val) * rng.choice([1e6, -1.0, 1e-6, 1e12, -1e12, 0.0])
            lines[i] = key + "= " + repr(x)
            return "\n".join(lines), "%s scaled to %r" % (key.strip(), x)
        except ValueError:
            pass
    if op == 4:  # an unknown key, in a known table or at the top
        i = rng.randrange(len(lines) + 1)
        lines.insert(i, rng.choice(["unknown_key = 1", "sizeratio = 2", "x.y.z = 3", "dem.boxx = 1"]))
        return "\n".join(lines), "unknown key at line %d" % (i + 1)
    if op == 5:  # a table repeated
        tables = [l for l in lines if l.startswith("[")]
        if tables:
            t = rng.choice(tables)
            return text + "\n" + t + "\n", "table %s twice" % t
    if op == 6 and value_lines:  # a key repeated
        i = rng.choice(value_lines)
        lines.insert(i + 1, lines[i])
        return "\n".join(lines), "key on line %d twice" % (i + 1)
    if op == 7 and lines:  # a line deleted
        i = rng.randrange(len(lines))
        del lines[i]
        return "\n".join(lines), "line %d deleted" % (i + 1)
    if op == 8:  # random bytes spliced in
        at = rng.randrange(len(text) + 1)
        junk = "".join(chr(rng.randrange(1, 256)) for _ in range(rng.randrange(1, 40)))
        return text[:at] + junk + text[at:], "random bytes at %d" % at
    if op == 9:
        return "", "empty"
    if op == 10 and value_lines:  # an array or a string cut open
        i = rng.choice(value_lines)
        lines[i] = lines[i].split("=", 1)[0] + "= [" + rng.choice(["1, 2", '"a', "0.5,"])
        return "\n".join(lines), "open value on line %d" % (i + 1)
    if op == 11:  # a base scene that does not exist, or that is the file itself
        return 'base = "%s"\n' % rng.choice(["missing.toml", "mutant.toml", "/dev/null", ""]) + text, "bad base"
    # two mutations at once
    t, a = mutate_text(text, rng)
    t, b = mutate_text(t, rng)
    return t, a + "; " + b


def mutate_csv(text, rng):
    if rng.random() < 0.4:
        return mutate_text(text, rng)
    lines = text.split("\n")
    rows = [i for i, l in enumerate(lines) if l and not l.startswith("#")]
    i = rng.choice(rows)
    cells = lines[i].split(",")
    j = rng.randrange(len(cells))
    op = rng.randrange(4)
    if op == 0:
        cells[j] = rng.choice(HUGE + ["", "large", "medium", "0x1p3", " 1", "1,5"])
    elif op == 1:
        del cells[j]
    elif op == 2:
        cells.append(rng.choice(["1", "extra"]))
    else:
        lines = [l for k, l in enumerate(lines) if k == rows[0] or k not in rows or rng.random() < 0.3]
        return "\n".join(lines), "rows dropped"
    lines[i] = ",".join(cells)
    return "\n".join(lines), "line %d: %s" % (i + 1, lines[i])


def mutate_bytes(data, rng):
    op = rng.randrange(4)
    if op == 0:
        return data[: rng.randrange(len(data) + 1)], "truncated"
    if op == 1:
        b = bytearray(data)
        for _ in range(rng.randrange(1, 64)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return bytes(b), "bytes flipped"
    if op == 2:
        return b"", "empty"
    at = rng.randrange(len(data) + 1)
    return data[:at] + bytes(rng.randrange(256) for _ in range(rng.randrange(1, 4096))) + data[at:], "bytes inserted"


class Fuzzer:
    def __init__(self, args):
        self.args = args
        self.segflow = os.path.abspath(args.segflow)
        self.root = os.path.abspath(args.source)
        self.work = tempfile.mkdtemp(prefix="segflow_fuzz_")
        self.cases = os.path.join(self.work, "cases")
        shutil.copytree(os.path.join(self.root, "cases"), self.cases)
        self.counts = {"runs": 0, "crash": 0, "hang": 0, "bad exit": 0, "left files": 0, "bad output": 0}
        self.dem_real = 0
        self.kinds = {}
        self.failures = []

    def run(self, cmd, out_dir, label, mutant_file, what):
        env = dict(os.environ, SEGFLOW_PYTHON="/nonexistent/python3", OMP_NUM_THREADS="1")
        self.counts["runs"] += 1
        try:
            p = subprocess.run([self.segflow] + cmd, cwd=self.cases, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, timeout=self.args.timeout)
        except subprocess.TimeoutExpired:
            return self.fail("hang", label, mutant_file, what, cmd, "over %g s" % self.args.timeout)
        err = p.stderr.decode("utf-8", "replace")
        if p.returncode < 0 or "AddressSanitizer" in err or "runtime error:" in err or "LeakSanitizer" in err:
            return self.fail("crash", label, mutant_file, what, cmd, "status %d\n%s" % (p.returncode, err[-2000:]))
        if p.returncode not in (0, 2):
            return self.fail("bad exit", label, mutant_file, what, cmd, "status %d\n%s" % (p.returncode, err[-2000:]))
        if p.returncode == 2 and out_dir and os.path.exists(out_dir) and os.listdir(out_dir):
            return self.fail("left files", label, mutant_file, what, cmd, "exit 2 left %s" % os.listdir(out_dir))
        if p.returncode == 2 and err.strip() == "":
            return self.fail("bad exit", label, mutant_file, what, cmd, "exit 2 without a message")
        if p.returncode == 0 and out_dir and os.path.isdir(out_dir):
            why = self.bad_output(out_dir)
            if why:
                return self.fail("bad output", label, mutant_file, what, cmd, why)
        return p

    def bad_output(self, out_dir):
        """Why the HDF5 files a successful run wrote are not fit to read, or None."""
        if h5py is None:
            self.counts["outputs unchecked"] = self.counts.get("outputs unchecked", 0) + 1
            return None
        for path in glob.glob(os.path.join(out_dir, "**", "*.h5"), recursive=True):
            if os.path.basename(path) == "report_data.h5":
                continue  # the report's hand-over to its plotting script: NaN there means "no value", shown as "-"
            problems = []

            def visit(name, obj):
                if not isinstance(obj, h5py.Dataset) or obj.dtype.kind != "f" or obj.size == 0:
                    return
                v = obj[()]
                if not np.all(np.isfinite(v)):
                    problems.append("%s: NaN or Inf in /%s" % (os.path.basename(path), name))
                leaf = name.split("/")[-1]
                if (name == "fields/c" or leaf in ("c_l", "c_l_profile")) and (v.min() < -1e-6 or v.max() > 1 + 1e-6):
                    problems.append("%s: /%s outside [0, 1] (%g to %g)" % (os.path.basename(path), name, v.min(), v.max()))

            try:
                with h5py.File(path, "r") as f:
                    f.visititems(visit)
                    if "particles/large/position/value" in f and "series/lid_height" in f:
                        lid = float(np.max(f["series/lid_height"][()])) if f["series/lid_height"].size else np.inf
                        for sp in ("large", "small"):
                            z = f["particles/%s/position/value" % sp][()][..., 2]
                            if z.size and (z.min() < -1e-3 or z.max() > lid + 1e-3):
                                problems.append("%s: a %s particle outside the walls (z %g to %g, lid %g)" %
                                                (os.path.basename(path), sp, z.min(), z.max(), lid))
            except OSError as e:
                problems.append("%s: unreadable (%s)" % (os.path.basename(path), e))
            if problems:
                return "; ".join(problems[:5])
        return None

    def fail(self, kind, label, mutant_file, what, cmd, detail):
        self.counts[kind] += 1
        keep = os.path.join(self.args.keep, "%s_%d%s" % (label, len(self.failures), os.path.splitext(mutant_file)[1]))
        os.makedirs(self.args.keep, exist_ok=True)
        shutil.copyfile(mutant_file, keep)
        self.failures.append("%s: %s (%s)\n  segflow %s\n  kept as %s\n  %s" %
                             (kind.upper(), label, what, " ".join(cmd), keep, detail.replace("\n", "\n  ")))

    def out(self, n):
        d = os.path.join(self.work, "out_%d" % n)
        shutil.rmtree(d, ignore_errors=True)
        return d

    def scene_mutant(self, n, rng, seed_file):
        text = open(seed_file, encoding="utf-8").read()
        mutant, what = mutate_text(text, rng)
        f = os.path.join(self.cases, "mutant.toml")
        with open(f, "w", encoding="utf-8", errors="surrogateescape") as fh:
            fh.write(mutant)
        name = os.path.basename(seed_file)
        self.run(["scene", "check", f], None, name, f, what)
        out = self.out(n)
        if "[calibrate]" in text:
            self.run(["calibrate", f, "--dry-run", "-o", out], out, name, f, what)
        elif "[dem]" in text or "shear_cell" in name:
            self.run(["dem", f, "--dry-run", "-o", out], out, name, f, what)
            self.dem_for_real(f, out, name, what)
        elif n % 2:
            self.run(["closure", "table", f, "-q", "-o", out], out, name, f, what)
        else:
            self.run(["solve", f, "-o", out] + SOLVE_BUDGET, out, name, f, what)

    def dem_for_real(self, f, out, name, what):
        """The mutant on the tiny bed: planned first (dry run), run when small enough."""
        env = dict(os.environ, OMP_NUM_THREADS="1")
        plan = subprocess.run([self.segflow, "dem", f, "--dry-run"] + DEM_TINY, cwd=self.cases, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=self.args.timeout)
        if plan.returncode != 0:
            return  # refused (exit 2 for this mutant is checked by the dry run above)
        text = plan.stdout.decode("utf-8", "replace")
        steps = re.search(r"([0-9.e+]+) steps", text)
        particles = re.search(r"N_l ~ (\d+)\s+N_s ~ (\d+)", text)
        if not steps or not particles:
            return
        if float(steps.group(1)) > DEM_MAX_STEPS or int(particles.group(1)) + int(particles.group(2)) > DEM_MAX_PARTICLES:
            return
        self.dem_real += 1
        shutil.rmtree(out, ignore_errors=True)
        self.run(["dem", f, "-o", out] + DEM_TINY, out, name + " (run)", f, what)

    def closure_mutant(self, n, rng, seed_file):
        mutant, what = mutate_text(open(seed_file, encoding="utf-8").read(), rng)
        f = os.path.join(self.work, "closure_mutant.toml")
        with open(f, "w", encoding="utf-8", errors="surrogateescape") as fh:
            fh.write(mutant)
        out = self.out(n)
        if n % 2:
            self.run(["closure", "table", "--closure", f, "-q", "-o", out], out, "closure.toml", f, what)
        else:
            self.run(["solve", os.path.join(self.cases, "chute_1d.toml"), "--closure", f, "-o", out] + SOLVE_BUDGET,
                     out, "closure.toml", f, what)

    def csv_mutant(self, n, rng):
        mutant, what = mutate_csv(FIT_CSV, rng)
        f = os.path.join(self.work, "points.csv")
        with open(f, "w", encoding="utf-8", errors="surrogateescape") as fh:
            fh.write(mutant)
        out = self.out(n)
        self.run(["closure", "fit", f, "-o", os.path.join(out, "closure.toml")], out, "fit.csv", f, what)

    def h5_mutant(self, n, rng, seed_file):
        mutant, what = mutate_bytes(open(seed_file, "rb").read(), rng)
        d = os.path.join(self.work, "h5_in")
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        f = os.path.join(d, os.path.basename(seed_file))
        open(f, "wb").write(mutant)
        out = self.out(n)
        self.run(["report", d, "-o", out], out, os.path.basename(seed_file), f, what)

    def go(self):
        scenes = sorted(glob.glob(os.path.join(self.root, "cases", "*.toml")))
        closures = sorted(glob.glob(os.path.join(self.root, "calibrate", "data", "closure_*.toml")))
        h5s = sorted(glob.glob(os.path.join(self.root, "tests", "data", "report", "**", "*.h5"), recursive=True))
        h5s += sorted(glob.glob(os.path.join(self.root, "calibrate", "data", "*.h5")))
        start = time.time()
        tty = sys.stderr.isatty() and not os.environ.get("CI")
        for n in range(self.args.mutants):
            rng = random.Random(self.args.seed * 1000003 + n)
            pick = rng.random()
            if pick < 0.70:
                kind = "scene"
                self.scene_mutant(n, rng, rng.choice(scenes))
            elif pick < 0.82 and closures:
                kind = "closure.toml"
                self.closure_mutant(n, rng, rng.choice(closures))
            elif pick < 0.90:
                kind = "fit CSV"
                self.csv_mutant(n, rng)
            else:
                kind = "report HDF5"
                self.h5_mutant(n, rng, rng.choice(h5s))
            self.kinds[kind] = self.kinds.get(kind, 0) + 1
            if tty and (n + 1) % 10 == 0:
                rate = (n + 1) / (time.time() - start)
                sys.stderr.write("\r  fuzz %d/%d mutants  %.1f/s  ETA %.0f s   " %
                                 (n + 1, self.args.mutants, rate, (self.args.mutants - n - 1) / rate))
        if tty:
            sys.stderr.write("\n")
        for f in self.failures:
            print(f)
        bad = sum(v for k, v in self.counts.items() if k not in ("runs", "outputs unchecked"))
        print("segflow fuzz: seed %d, %d mutants (%s), %d runs (%d DEM runs for real) in %.0f s: %d crashes, %d hangs, "
              "%d bad exits, %d left files, %d bad outputs" % (
                  self.args.seed, self.args.mutants, ", ".join("%d %s" % (v, k) for k, v in sorted(self.kinds.items())),
                  self.counts["runs"], self.dem_real, time.time() - start, self.counts["crash"], self.counts["hang"],
                  self.counts["bad exit"], self.counts["left files"], self.counts["bad output"]))
        if self.counts.get("outputs unchecked"):
            print("segflow fuzz: SKIPPED the output checks of %d runs (no h5py/numpy in this python)" %
                  self.counts["outputs unchecked"])
        shutil.rmtree(self.work, ignore_errors=True)
        return 1 if bad else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--segflow", required=True, help="the segflow executable")
    ap.add_argument("--source", default=os.path.join(os.path.dirname(__file__), "..", ".."), help="source tree")
    ap.add_argument("--mutants", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds before a run counts as a hang")
    ap.add_argument("--keep", default="fuzz_failures", help="folder for the failing mutants")
    args = ap.parse_args()
    if args.mutants < 1:
        ap.error("--mutants must be at least 1")
    return Fuzzer(args).go()


if __name__ == "__main__":
    sys.exit(main())
