#!/usr/bin/env python3
"""The drift of the species apart in z at release, from a free-segregation dem_profiles.h5.

Delta(t) = Z_l - Z_s from the beds' slab profiles (Z_i = sum z c_i phi / sum c_i phi), its rate
fitted over the first T seconds of each bed, mean and standard error over the beds. With the
drag K measured by the species drive (along y) and F_hat_l from the force meter, the same drag
in z predicts dDelta/dt = K (F_hat_l - 1) / c_s at release (docs/physics.md 5): the check that
the drag along y is the one that acts along z.

    /usr/bin/python3 scripts/release_drift.py calibrate/data/free_segregation_R2/dem_profiles.h5
"""
import sys

import h5py
import numpy as np


def main(path, windows=(0.5, 1.0, 2.0)):
    with h5py.File(path, "r") as f:
        g = f["free_segregation"]
        z = g["z"][()]
        beds = [g["bed_%d" % k] for k in range(int(g.attrs["beds"]))]
        print("%s: %d beds" % (path, len(beds)))
        for T in windows:
            rates = []
            for b in beds:
                t, c, phi = b["time"][()], b["c_l"][()], b["solid_fraction"][()]
                sel = t <= T + 1e-6
                zl = (z * c * phi).sum(1) / (c * phi).sum(1)
                zs = (z * (1 - c) * phi).sum(1) / ((1 - c) * phi).sum(1)
                rates.append(np.polyfit(t[sel], (zl - zs)[sel], 1)[0])
            rates = np.array(rates)
            print("  dDelta/dt over the first %.1f s: %.3f +- %.3f mm/s (mean, standard error over the beds)"
                  % (T, rates.mean() * 1e3, rates.std(ddof=1) / np.sqrt(len(rates)) * 1e3))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
