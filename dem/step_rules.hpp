// The scalar rules of one DEM step that every backend follows (the CPU's System and the CUDA
// engine call these, so the lid and the neighbour-list lifetime cannot drift apart between them).
#pragma once

#include <cmath>

#include "dem/hd.hpp"
#include "dem/integrator.hpp"

namespace segflow::dem {

// The lid (physics.md 1.3): a rigid flat wall of mass M, free in z under the particles' force
// F_z on it and the overburden P_wall A, carried along x at U = gammadot H. Velocity Verlet as
// for the particles (integrator.hpp):
//   a(t) = (F_z(t) - P_wall A) / M,  v_z += dt/2 a(t),  predicted v_z(t+dt) = v_z + dt/2 a(t),
//   H += dt v_z,  x += dt gammadot H (wrapped into [0, L): where its glued spheres are),
// and after the forces v_z += dt/2 a(t+dt).
struct Lid {
  double z = 0.0, vz = 0.0, pvz = 0.0;  // height H, velocity, predicted full-step velocity [m], [m/s]
  double fz = 0.0;                      // z force of the particles on the lid              [N]
  double x = 0.0;                       // x travel, wrapped into [0, L)                     [m]
};
struct LidLoad {
  double overburden;  // P_wall A [N]
  double mass;        // M [kg]
};
inline void lid_kick_drift(Lid& lid, const LidLoad& load, double half_dt, double dt, double shear_rate, double L) {
  const double a = (lid.fz - load.overburden) / load.mass;
  lid.vz += half_dt * a;
  lid.pvz = lid.vz + half_dt * a;
  lid.z += dt * lid.vz;
  lid.x += dt * shear_rate * lid.z;
  lid.x -= L * std::floor(lid.x / L);
}
inline void lid_final_kick(Lid& lid, const LidLoad& load, double half_dt) {
  lid.vz += half_dt * (lid.fz - load.overburden) / load.mass;
}

// How far a particle may move (non-affinely) before the Verlet list can miss a contact. A pair's
// separation changes by at most 2 a + s (cut + 2 a), with a the largest non-affine displacement
// since the build and s = |gammadot| (t - t_build): the imposed shear moves two particles apart
// by s |z_a - z_b|, and a pair that can come into contact has |z_a - z_b| < cut + 2 a. The list
// stays valid while that is below the skin, i.e. while a < a_max = (skin - s cut) / (2 + 2 s).
// Without shear: the usual a < skin / 2. A non-positive a_max means rebuild now.
SEGFLOW_HD double verlet_displacement_limit(double skin, double cut, double shear_rate_at_build, double t_since_build) {
  const double s = std::fabs(shear_rate_at_build) * t_since_build;
  return (skin - s * cut) / (2.0 + 2.0 * s);
}
// A particle's squared non-affine displacement since the build, from its position then (x0, y0,
// z0): the imposed shear's own displacement shift z0 along x, shift = gammadot_build (t - t_build),
// taken out; minimum image in x and y.
SEGFLOW_HD double nonaffine_displacement2(double x, double y, double z, double x0, double y0, double z0, double shift,
                                          double L, double W) {
  const double dx = min_image(x - x0 - shift * z0, L, 0.5 * L), dy = min_image(y - y0, W, 0.5 * W);
  const double dz = z - z0;
  return dx * dx + dy * dy + dz * dz;
}
// The list must be rebuilt: the shear rate changed since the build, or a_max <= 0, or some
// particle moved (non-affinely) beyond a_max in the drift pass.
inline bool verlet_list_expired(double a_max, bool moved_beyond_limit, double shear_rate, double shear_rate_at_build) {
  return shear_rate != shear_rate_at_build || a_max <= 0.0 || moved_beyond_limit;
}

}  // namespace segflow::dem
