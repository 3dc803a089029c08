#!/usr/bin/env python3
"""What the own-replica floor of a point's sigma costs and buys (calibrate/replicas.hpp), by Monte Carlo.

Eight mixtures of `beds` beds each; every bed of mixture p scatters k_p times the run error (one
run error for all beds: the beds of a mixture scatter alike). Each sweep gives every mixture
  pooled: sigma = t_nu k_hat se_autocorr                      (calibrate.point_errors = "pooled")
  floor:  sigma = max(t_nu k_hat se_autocorr, t_{n-1} s/sqrt(n))  ("pooled_or_own")
and counts how often mean +- sigma covers the truth (68.3 % nominal), how often the floor binds, and
sigma over the true error of the mean. The loud mixture scatters 1.6 times the others, as c_l = 0.25
did in the nine-bed pools of the main job's scene (its k 2.0 against about 1.25 for the other seven
mixtures pooled).

    /usr/bin/python3 scripts/point_error_coverage.py [--sweeps N]
"""
import argparse

import numpy as np
from scipy.stats import t as student_t

P = 0.5 * (1.0 + 0.6826894921370859)  # the one-sigma quantile


def run(beds, k, sweeps, rng):
    k = np.asarray(k, float)
    m = len(k)
    x = rng.standard_normal((sweeps, m, beds)) * k[None, :, None]  # run error 1, truth 0
    mean = x.mean(axis=2)
    s2 = x.var(axis=2, ddof=1)
    nu = m * (beds - 1)
    se_a = 1.0 / np.sqrt(beds)
    k_hat = np.sqrt(s2.mean(axis=1))  # equal dof per mixture: the pooled k^2 is the mean s^2
    pooled = np.maximum(se_a, student_t.ppf(P, nu) * k_hat[:, None] * se_a)
    own = student_t.ppf(P, beds - 1) * np.sqrt(s2) / np.sqrt(beds)
    floor = np.maximum(pooled, own)
    true = k / np.sqrt(beds)
    out = {}
    for name, sig in (("pooled", pooled), ("floor", floor)):
        out[name] = ((np.abs(mean) <= sig).mean(axis=0), (sig / true[None, :]).mean(axis=0))
    out["binds"] = (own > pooled).mean()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sweeps", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    print("eight mixtures, %d sweeps; coverage of mean +- sigma (nominal 0.683) and sigma / true" % a.sweeps)
    for beds in (3, 9):
        loud = run(beds, [1.25, 1.25, 2.0, 1.25, 1.25, 1.25, 1.25, 1.25], a.sweeps, rng)
        common = run(beds, [1.25] * 8, a.sweeps, rng)
        others = [0, 1, 3, 4, 5, 6, 7]
        for name in ("pooled", "floor"):
            cov, _ = loud[name]
            ccov, ratio = common[name]
            print("  %d beds, %-6s: loud mixture %.3f, the others %.3f-%.3f; one common scale: coverage %.3f, "
                  "sigma/true %.2f" % (beds, name, cov[2], cov[others].min(), cov[others].max(), ccov.mean(),
                                       ratio.mean()))
        print("  %d beds: with one common scale the floor binds in %.0f %% of mixtures" % (beds, 100 * common["binds"]))


if __name__ == "__main__":
    main()
