// Bumpy walls (physics.md 1.3, optional): spheres glued to the floor and to the lid at random,
// non-overlapping positions in the periodic wall plane ("randomly attached particles", Duan et
// al. 2022), centres on the wall plane, so half of each sphere stands out into the bed. The
// flat wall stays behind them: a small particle that reaches the plane through a gap touches it.
//
// A glued sphere is infinitely massive and does not rotate; it moves with its wall (the lid's
// spheres at (U, 0, dH/dt), U = gammadot H). A particle-glued contact is the sphere-sphere
// contact law of contact.hpp with m_eff = m_k and the glued sphere's radius as its lever arm,
// so it has the binary collision time t_c and restitution e of every other contact.
//
// There is no Verlet list for them: a particle within reach of a wall looks the glued spheres
// up in a cell grid over the wall plane every step (a few percent of the bed is that close).
// The tangential springs live in kSlots slots per particle, indexed by particle id (so they
// survive re-sorting). A particle in a pocket touches three or four glued spheres; more than
// kSlots at once needs overlaps of the order of a radius, and is refused with an error rather
// than dropped.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/contact.hpp"
#include "dem/vec3.hpp"

namespace segflow::dem {

struct GluedWalls {
  static constexpr int kSlots = 6;
  double radius = 0.0;             // R_g of every glued sphere      [m]
  double L = 0.0, W = 0.0;         // periodic extents                [m]
  std::size_t n_floor = 0;         // spheres [0, n_floor) on the floor, the rest on the lid
  std::vector<double> x, y;        // in the wall's frame (the lid's move with it) [m]
  // Lookup grid: spheres sorted by (wall, cell); cell_start has 2 nx ny + 1 entries.
  int nx = 1, ny = 1;
  double cx = 0.0, cy = 0.0;
  std::vector<std::int32_t> cell_start;
  // Contact springs, kSlots per particle id: glued index (-1: free) and xi (3 per slot).
  std::vector<std::int32_t> slot_j;
  std::vector<double> slot_xi;

  bool empty() const { return x.empty(); }
  std::size_t count() const { return x.size(); }
  double coverage(std::size_t wall) const;  // area fraction of wall 0 (floor) or 1 (lid)
};

// Glued spheres at the given positions (floor_xy, lid_xy: x0, y0, x1, y1, ...), sorted into the
// grid, with empty springs for `particles` particles whose largest radius is r_max. Throws
// std::invalid_argument on overlapping spheres or a position outside [0, L) x [0, W).
GluedWalls glued_walls_at(double L, double W, double radius, const std::vector<double>& floor_xy,
                          const std::vector<double>& lid_xy, std::size_t particles, double r_max);

// Random sequential addition of non-overlapping spheres of diameter `diameter` on both walls
// until each covers `coverage` of its area (seeded, reproducible). Throws std::invalid_argument
// when coverage is outside (0, 0.5] (random sequential addition jams near 0.547) or not reached.
GluedWalls random_glued_walls(double L, double W, double diameter, double coverage, std::uint64_t seed,
                              std::size_t particles, double r_max);

// The lid's frame: its height, its x travel since the start (wrapped into [0, L)), and its
// velocity now and predicted at the full step.
struct LidFrame {
  double z = 0.0, x = 0.0;
  Vec3 v{0.0, 0.0, 0.0}, pv{0.0, 0.0, 0.0};
};

// A particle within reach of a wall? (the rest of the bed skips the glued lookup)
inline bool near_glued(const GluedWalls& G, double r, double z, double lid_z) {
  return z < r + G.radius || z + r > lid_z - G.radius;
}

// The glued-sphere contacts of particle `id` (position, radius, mass, motion): adds force and
// torque to f and t and returns the z force on the lid. With update_history the particle's
// springs are advanced and its slots rewritten (an open contact forgets its spring).
double glued_forces(GluedWalls& G, const ContactLaw& law, std::int32_t id, Vec3 x, double r, double mass,
                    const SphereMotion& m, const LidFrame& lid, bool update_history, Vec3& f, Vec3& t);

// Clears the springs of a particle that is out of reach of both walls.
inline void forget_glued(GluedWalls& G, std::int32_t id) {
  std::int32_t* s = G.slot_j.data() + static_cast<std::size_t>(id) * GluedWalls::kSlots;
  if (s[0] < 0) return;
  for (int k = 0; k < GluedWalls::kSlots; ++k) s[k] = -1;
}

}  // namespace segflow::dem
