// Transport coefficients measured in the sheared bed from its particle snapshots (docs/physics.md
// section 5): the drag that turns a net force on a species into its velocity relative to the
// mixture, and the vertical diffusivity resolved in depth.
//
// Drag (the species drive, dem/effects.hpp): each large particle carries alpha mbar_l g along y,
// the small ones the opposite total. Along y the box is periodic and nothing but the walls'
// friction resists, so the species part at a steady rate. Over each interval between snapshots a
// particle moves dy (the minimum image: snapshots are far closer than a box width apart in time);
// in a slab of the bed (the particles whose height at the interval's start lies in it) the
// species' volume-weighted mean velocities V_l, V_s, the large share c_l of the slab's particle
// volume and the large species' velocity relative to the mixture's volume-averaged velocity
//   w_l = V_l - (c_l V_l + c_s V_s) = c_s (V_l - V_s)
// give, with alpha in the place of F_hat_l - 1 in the continuum's w_l = K (F_hat_l - 1),
//   K = w_l / alpha                                                             [m/s]
// (Bancroft & Johnson, JFM 924, A3, 2021, measured the drag this way in uniform shear). The walls'
// friction holds back the species that crowd them (small grains layer at flat walls), so the
// mixture itself drifts and the layers next to the walls part more slowly: the bulk's K is the
// core's (the slab more than core_margin from floor and lid), and the profile shows the rest.
//
// Diffusivity per depth bin: the vertical mean-square displacement of the particles whose height
// at the time origin falls in the bin, about their species' mean displacement (the drift removed,
// as dem/free_segregation.hpp does for the whole bed), D_b = slope / 2 over [tau_min, tau_max].
// The profile is D(z) smoothed over sqrt(2 D tau) (~0.5 d_l at tau = 1 s in the quick box).
#pragma once

#include <cstddef>
#include <vector>

#include "dem/free_segregation.hpp"

namespace segflow::dem {

// The species' drift in the slab z_lo <= z < z_hi over the snapshot intervals inside [t0, t1];
// w_l_block_se from the scatter of w_l over `blocks` equal sub-windows (a run's own error; the
// replicas decide). The minimum image unwraps a move shorter than half the box; a move longer
// than 0.45 W is ambiguous and is left out of the sums and counted (`excluded`): in the sheared
// beds a grain moves ~1 mm in y per 0.1 s and one such move in 10^4 biases V_i by ~0.1 %; the
// caller decides how many it accepts. Throws std::invalid_argument for a window with no interval.
struct SlabDrift {
  double V_large = 0.0, V_small = 0.0;  // [m/s]
  double c_l = 0.0;                     // large share of the slab's particle volume
  double w_l = 0.0, w_l_block_se = 0.0; // [m/s]
  int blocks = 0;
  double particle_intervals = 0.0;      // particle-intervals averaged (both species)
  double excluded = 0.0;                // moves too close to half the box to unwrap, left out
};
SlabDrift slab_drift(const SnapshotSeries& s, double width, double z_lo, double z_hi, double t0, double t1,
                     int blocks);

struct DiffusivityProfile {
  std::vector<double> edges;                   // bin edges in z [m]
  std::vector<double> D_large, D_small, D_all; // per bin [m^2/s]; D_all weights particles by volume
  std::vector<double> samples_large, samples_small;  // particle-origins in each bin at the shortest lag
};
// Bins by the height at the time origin; origins t0 >= t_start; a bin whose species has no
// particle-origins reports D = 0 with samples 0 for that species.
DiffusivityProfile vertical_diffusivity_profile(const SnapshotSeries& s, const std::vector<double>& edges,
                                                double t_start, double tau_min, double tau_max);

}  // namespace segflow::dem
