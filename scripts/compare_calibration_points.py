#!/usr/bin/env python3
"""Point-by-point difference of two calibrations' DEM points (calibration_points.csv files of
`segflow calibrate`), matched by size ratio and nominal concentration: B - A for F_hat_l and
F_hat_s with the combined error sqrt(sigma_A^2 + sigma_B^2), and per size ratio the chi2 of the
differences against zero (are the two settings distinguishable at these errors?) and the
error-weighted mean difference.

    python3 scripts/compare_calibration_points.py A.csv B.csv [--label-a uniform --label-b mass-scaled]

Points are matched when their size ratios agree and their realised c_l differ by less than
0.02 (beds are drawn at the nominal c_l; the realised one differs by the particle rounding)."""
import argparse
import csv
import math
import sys


def read_points(path):
    rows = []
    with open(path, newline="") as f:
        lines = [l for l in f if not l.startswith("#")]
    for r in csv.DictReader(lines):
        def num(key):
            v = r.get(key, "")
            return float(v) if v not in ("", None) else float("nan")
        rows.append({"R": num("size_ratio"), "c": num("c_l"), "Fl": num("F_hat_l"), "sl": num("sigma_l"),
                     "Fs": num("F_hat_s"), "ss": num("sigma_s"), "used": r.get("replicas_used", "")})
    return rows


def chi2_sf(x, k):
    """Survival function of chi2 with k degrees of freedom (series for the regularised gamma)."""
    if k <= 0 or not math.isfinite(x):
        return float("nan")
    a, z = k / 2.0, x / 2.0
    if z <= 0:
        return 1.0
    term = total = 1.0 / a
    n = 1
    while n < 1000:
        term *= z / (a + n)
        total += term
        if term < 1e-15 * total:
            break
        n += 1
    lower = math.exp(-z + a * math.log(z) - math.lgamma(a)) * total
    return max(0.0, 1.0 - lower)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--label-a", default="A")
    ap.add_argument("--label-b", default="B")
    o = ap.parse_args()
    A, B = read_points(o.a), read_points(o.b)
    print("| R | c_l | F_hat_l %s | F_hat_l %s | B - A | F_hat_s %s | F_hat_s %s | B - A |" % (
        o.label_a, o.label_b, o.label_a, o.label_b))
    print("|---|---|---|---|---|---|---|---|")
    per_R = {}
    for a in A:
        match = [b for b in B if b["R"] == a["R"] and abs(b["c"] - a["c"]) < 0.02]
        if not match:
            continue
        b = match[0]
        cells = []
        for F, s in (("Fl", "sl"), ("Fs", "ss")):
            d = b[F] - a[F]
            e = math.hypot(a[s], b[s])
            cells.append((a[F], a[s], b[F], b[s], d, e))
            if math.isfinite(d) and math.isfinite(e) and e > 0:
                per_R.setdefault((a["R"], F), []).append((d, e))
        fmt = lambda v, e: ("%.3f ± %.3f" % (v, e)) if math.isfinite(v) and math.isfinite(e) else "–"
        print("| %g | %.3f | %s | %s | %s | %s | %s | %s |" % (
            a["R"], a["c"], fmt(cells[0][0], cells[0][1]), fmt(cells[0][2], cells[0][3]), fmt(cells[0][4], cells[0][5]),
            fmt(cells[1][0], cells[1][1]), fmt(cells[1][2], cells[1][3]), fmt(cells[1][4], cells[1][5])))
    print()
    for (R, F), ds in sorted(per_R.items()):
        chi2 = sum((d / e) ** 2 for d, e in ds)
        w = sum(1 / e ** 2 for _, e in ds)
        mean = sum(d / e ** 2 for d, e in ds) / w
        print("R = %g, %s: %d points, chi2 of B - A against 0 = %.1f (p = %.2g), weighted mean B - A = %+.3f ± %.3f" % (
            R, "F_hat_l" if F == "Fl" else "F_hat_s", len(ds), chi2, chi2_sf(chi2, len(ds)), mean, 1 / math.sqrt(w)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
