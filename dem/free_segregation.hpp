// Free segregation measured from particle snapshots: the concentration profile c_l(z, t), its
// segregation index, and the species' vertical mean-square displacement (the diffusivity).
//
// Coarse graining by exact slab volumes (no centre binning, so a wall does not empty its bin of
// large centres): sphere k of radius r at height z_k puts into the slab [a, b]
//   V_k(a, b) = pi [ r^2 (u - v) - ((u - z_k)^3 - (v - z_k)^3) / 3 ],
//   u = min(b, z_k + r), v = max(a, z_k - r),
//   c_l(b, t) = sum_{k large} V_k / sum_k V_k,      phi(b, t) = sum_k V_k / (A dz)
// (the segregation index of a binned profile is the continuum's, continuum::segregation_index).
// Diffusion (Fan et al., JFM 749, 2014; Utter & Behringer, PRE 69, 2004): the mean-square
// displacement in z of a species about its own mean displacement (which removes the segregation
// drift), over every time origin t0 >= t_start,
//   MSD_i(tau) = < (dz_k - <dz>_i)^2 >_{k in i, t0},   dz_k = z_k(t0 + tau) - z_k(t0),
// grows as 2 D tau once tau >> 1 / gammadot (past the caged, ballistic start) and until the bed's
// depth bounds it; D is half the least-squares slope over [tau_min, tau_max].
#pragma once

#include <cstddef>
#include <vector>

namespace segflow::dem {

// Positions of each species at each snapshot (x, y, z per particle, in id order) and diameters.
struct SnapshotSeries {
  std::vector<double> time;                        // [s] since shear onset
  std::vector<std::vector<double>> large, small;   // [snapshot][3 * particle] [m]
  std::vector<double> d_large, d_small;            // [m]
};

// Volume of a sphere (centre height z, radius r) inside the slab a <= z' <= b [m^3].
double slab_volume(double z, double r, double a, double b);

struct ConcentrationHistory {
  std::vector<double> z;                     // bin centres [m]
  std::vector<double> time;                  // [s]
  std::vector<std::vector<double>> c_l, phi; // [snapshot][bin]
};
// Bin edges of width `bin` from the floor (z = 0) up to `height` (the last bin is the remainder if
// it is at least half a bin; else it joins the one below).
std::vector<double> profile_bin_edges(double bin, double height);
// Bins of width `bin` from the floor (z = 0) up to `height` (the last bin is the remainder if it is
// at least half a bin; else it joins the one below). `area`: the box's L W.
ConcentrationHistory concentration_history(const SnapshotSeries& s, double bin, double height, double area);

struct Displacement {
  std::vector<double> lag;                   // [s]
  std::vector<double> msd_large, msd_small;  // [m^2]
  std::size_t origins = 0;                   // time origins averaged
};
// Every lag from one snapshot interval up to max_lag_time, origins t0 >= t_start.
Displacement vertical_msd(const SnapshotSeries& s, double t_start, double max_lag_time);
// D = slope / 2 of msd against lag over [tau_min, tau_max] [m^2/s]; throws std::invalid_argument
// with fewer than two lags there.
double diffusivity(const std::vector<double>& lag, const std::vector<double>& msd, double tau_min, double tau_max);

}  // namespace segflow::dem
