// Small systems for the DEM tests, built particle by particle.
#pragma once

#include <cmath>
#include <vector>

#include "dem/shear_cell.hpp"
#include "dem/system.hpp"

namespace segflow::dem::testing {

constexpr double kPi = 3.14159265358979323846;

inline Physics default_physics() {
  Physics ph;
  ph.K_s = 0.0;
  ph.K_r = 0.0;
  ph.P_wall = 0.0;
  ph.lid_mass = 1.0;
  return ph;
}

inline Numerics default_numerics(double skin = 4e-4, int n_c = 20) {
  Numerics nu;
  nu.skin = skin;
  nu.steps_per_collision = n_c;
  return nu;
}

// Overlap of two particles (centre distance vs radii), minimum image in x and y.
inline double overlap(const System& s, std::size_t a, std::size_t b) {
  const Particles& p = s.particles();
  double dx = p.x[a] - p.x[b], dy = p.y[a] - p.y[b];
  dx -= s.box().length * std::round(dx / s.box().length);
  dy -= s.box().width * std::round(dy / s.box().width);
  const double dz = p.z[a] - p.z[b];
  return p.radius[a] + p.radius[b] - std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Index of the particle with the given id (sorting moves particles).
inline std::size_t index_of(const System& s, std::int32_t id) {
  const Particles& p = s.particles();
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.id[k] == id) return k;
  return p.size();
}

// A small sheared bed (5 x 5 x 6 d_l, R = 2) held mixed while it settles, with the spring released
// at shear onset or kept on: 0.3 s of preparation, 1.5 s of shear.
inline ShearCellSpec small_released_bed(bool release) {
  ShearCellSpec spec;
  spec.bed.size_ratio = 2.0;
  spec.bed.length = spec.bed.width = 5.0 * spec.bed.d_l;
  spec.bed.depth = 6.0 * spec.bed.d_l;
  spec.numerics.skin = 0.1 * spec.bed.d_l;
  spec.effects = Effects::from_names({"gravity", "contacts", "walls", "shear_stabilizer", "restoring_spring"});
  spec.spring_kappa = 10.0;
  spec.release_spring_at_shear = release;
  spec.settle_time = 0.3;
  spec.shear_time = 1.5;
  spec.average_start = 1.0;
  spec.snapshot_interval = 0.0;
  return spec;
}

}  // namespace segflow::dem::testing
