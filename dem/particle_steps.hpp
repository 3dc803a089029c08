// What a step does to one particle or one listed pair, written once over the particle view that
// both backends loop over (the CPU in blocks of particles per thread, system.cpp; the CUDA engine
// a thread per particle, cuda/engine.hpp). A backend owns only its loops, its reductions and its
// data movement; every line of physics or bookkeeping a particle or a pair goes through is here,
// in contact.hpp, effects.hpp, integrator.hpp or step_rules.hpp.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dem/contact.hpp"
#include "dem/effects.hpp"
#include "dem/hd.hpp"
#include "dem/integrator.hpp"
#include "dem/particle_view.hpp"
#include "dem/step_rules.hpp"
#include "dem/vec3.hpp"

namespace segflow::dem {

// Step 1's parameters for the particle pass (step_driver.hpp).
struct KickDriftStep {
  double half_dt, dt, L, W;
  double shift;   // gammadot_build (t + dt - t_build): the imposed shear's x displacement per unit z
  double limit2;  // squared non-affine displacement that expires the list (< 0: expired anyway)
};

// Step 1 for particle k (integrator.hpp): v, omega kicked by dt/2 with F(t); the predicted
// full-step velocities v + dt/2 F(t)/m that the dashpots see at t + dt; x drifted by dt and
// wrapped in x and y. Returns the squared non-affine displacement since the last build
// (step_rules.hpp). The force accumulators are left as they are.
SEGFLOW_HD double kick_drift_particle(const ParticleView& v, std::size_t k, const KickDriftStep& S) {
  const double im = v.inv_mass[k], ii = v.inv_inertia[k], h = S.half_dt;
  const double fx = v.fx[k], fy = v.fy[k], fz = v.fz[k], tx = v.tx[k], ty = v.ty[k], tz = v.tz[k];
  double vx = v.vx[k], vy = v.vy[k], vz = v.vz[k], wx = v.wx[k], wy = v.wy[k], wz = v.wz[k];
  kick_sphere(vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz, im, ii, h);
  v.vx[k] = vx; v.vy[k] = vy; v.vz[k] = vz; v.wx[k] = wx; v.wy[k] = wy; v.wz[k] = wz;
  double pvx = vx, pvy = vy, pvz = vz, pwx = wx, pwy = wy, pwz = wz;
  kick_sphere(pvx, pvy, pvz, pwx, pwy, pwz, fx, fy, fz, tx, ty, tz, im, ii, h);
  v.pvx[k] = pvx; v.pvy[k] = pvy; v.pvz[k] = pvz; v.pwx[k] = pwx; v.pwy[k] = pwy; v.pwz[k] = pwz;
  double xk = v.x[k], yk = v.y[k], zk = v.z[k];
  drift(xk, vx, S.dt);
  drift(yk, vy, S.dt);
  drift(zk, vz, S.dt);
  xk = wrap(xk, S.L);
  yk = wrap(yk, S.W);
  v.x[k] = xk; v.y[k] = yk; v.z[k] = zk;
  return nonaffine_displacement2(xk, yk, zk, v.x0[k], v.y0[k], v.z0[k], S.shift, S.L, S.W);
}

// Step 4 for particle k: v, omega kicked by dt/2 with F(t + dt).
SEGFLOW_HD void final_kick_particle(const ParticleView& v, std::size_t k, double half_dt) {
  kick_sphere(v.vx[k], v.vy[k], v.vz[k], v.wx[k], v.wy[k], v.wz[k], v.fx[k], v.fy[k], v.fz[k], v.tx[k], v.ty[k], v.tz[k],
              v.inv_mass[k], v.inv_inertia[k], half_dt);
}

// After outside changes to the state: the predicted velocities are the current ones.
SEGFLOW_HD void predict_current_particle(const ParticleView& v, std::size_t k) {
  v.pvx[k] = v.vx[k]; v.pvy[k] = v.vy[k]; v.pvz[k] = v.vz[k];
  v.pwx[k] = v.wx[k]; v.pwy[k] = v.wy[k]; v.pwz[k] = v.wz[k];
}

// z_k V_k, the particle's share of its species' volume-weighted height (effects.hpp).
SEGFLOW_HD double height_volume(const ParticleView& v, std::size_t k) { return v.z[k] * v.volume[k]; }
SEGFLOW_HD bool is_large(const ParticleView& v, std::size_t k) { return v.species[k] == 0; }  // Species::kLarge

// E_k = m v^2 / 2 + I omega^2 / 2 [J].
SEGFLOW_HD double kinetic_energy_of(const ParticleView& v, std::size_t k) {
  return 0.5 * v.mass[k] * (v.vx[k] * v.vx[k] + v.vy[k] * v.vy[k] + v.vz[k] * v.vz[k]) +
         0.5 / v.inv_inertia[k] * (v.wx[k] * v.wx[k] + v.wy[k] * v.wy[k] + v.wz[k] * v.wz[k]);
}

SEGFLOW_HD SphereMotion motion_of(const ParticleView& v, std::size_t k) {
  return SphereMotion{Vec3{v.vx[k], v.vy[k], v.vz[k]}, Vec3{v.wx[k], v.wy[k], v.wz[k]},
                      Vec3{v.pvx[k], v.pvy[k], v.pvz[k]}, Vec3{v.pwx[k], v.pwy[k], v.pwz[k]}};
}

// A listed pair's separation r = x_a - x_b (minimum image in x and y), |r|^2 and the contact
// distance r_a + r_b: the pair touches when |r| < r_a + r_b. Particle a's position and radius are
// passed in (the loops hold them in registers while they walk a's row).
struct PairGeometry {
  Vec3 r;
  double d2, contact;
  SEGFLOW_HD bool touching() const { return d2 < contact * contact; }
};
SEGFLOW_HD PairGeometry pair_geometry(Vec3 x_a, double r_a, const ParticleView& v, std::size_t b, double L, double W) {
  const Vec3 r{min_image(x_a.x - v.x[b], L, 0.5 * L), min_image(x_a.y - v.y[b], W, 0.5 * W), x_a.z - v.z[b]};
  return PairGeometry{r, r.x * r.x + r.y * r.y + r.z * r.z, r_a + v.radius[b]};
}
SEGFLOW_HD Vec3 position_of(const ParticleView& v, std::size_t k) { return Vec3{v.x[k], v.y[k], v.z[k]}; }

// The contact law on a touching pair (contact.hpp), its spring xi that of a relative to b.
SEGFLOW_HD ContactResult pair_contact(const ContactLaw& law, const ParticleView& v, std::size_t a, std::size_t b, Vec3 r,
                                      double d2, double m_eff, Vec3& xi, bool update_history) {
  return sphere_contact(law, r, std::sqrt(d2), v.radius[a], v.radius[b], motion_of(v, a), motion_of(v, b), m_eff, xi,
                        update_history);
}

// m_a m_b / (m_a + m_b), the pair's reduced mass, fixed when the pair is listed.
SEGFLOW_HD double reduced_mass(double m_a, double m_b) { return m_a * m_b / (m_a + m_b); }

// A rebuild carries each pair's tangential spring by particle ids: the old contacts are kept as
// rows (start, partner id, spring) and a new entry looks its partner up in its row. Writes
// sign x the old spring into xi and returns true when found; leaves xi as it is otherwise. (The
// CPU's rows are by the lower id with springs from lower to higher, sign -1 for the other
// direction; the CUDA engine's by the old row of the entry's own particle, sign 1.)
SEGFLOW_HD bool carried_spring(const std::int32_t* start, const std::int32_t* partner, const double* old_xi,
                               std::int32_t row, std::int32_t partner_id, double sign, double* xi) {
  for (std::int32_t q = start[row]; q < start[row + 1]; ++q)
    if (partner[q] == partner_id) {
      for (int c = 0; c < 3; ++c) xi[c] = sign * old_xi[3 * q + c];
      return true;
    }
  return false;
}

// A particle's contact with a flat wall (effects.hpp): the floor (z = 0, at rest) or the lid
// (z = H, moving with lid_v now and lid_pv predicted); gap = z - z_wall, |gap| < r (touching);
// xi its in-plane spring with that wall.
SEGFLOW_HD ContactResult flat_wall_contact(const ContactLaw& law, const ParticleView& v, std::size_t k, double gap,
                                           bool lid, Vec3 lid_v, Vec3 lid_pv, Vec3& xi, bool update_history) {
  const double top = lid ? 1.0 : 0.0;  // a select, not a branch: the CPU evaluates a batch of walls in SIMD lanes
  const Vec3 vr{v.vx[k] - top * lid_v.x, v.vy[k] - top * lid_v.y, v.vz[k] - top * lid_v.z};
  const Vec3 pvr{v.pvx[k] - top * lid_pv.x, v.pvy[k] - top * lid_pv.y, v.pvz[k] - top * lid_pv.z};
  return touching_wall_contact(law, gap, v.radius[k], vr, Vec3{v.wx[k], v.wy[k], v.wz[k]}, pvr,
                               Vec3{v.pwx[k], v.pwy[k], v.pwz[k]}, v.mass[k], xi, update_history);
}
// The z force of a particle on the lid: the reaction to the lid's contact force on the particle.
SEGFLOW_HD double lid_reaction_z(const ContactResult& lid_contact) { return -lid_contact.force.z; }

// Both flat walls on particle k, added to f and t, the floor's contact before the lid's; a wall
// not touched forgets its spring with the particle. Returns the particle's z force on the lid.
// (The CPU runs the same steps in batches: find the touching walls, flat_wall_contact across the
// batch, add in this order.)
SEGFLOW_HD double flat_walls_on_particle(const ContactLaw& law, const ParticleView& v, std::size_t k, double H,
                                         Vec3 lid_v, Vec3 lid_pv, bool update_history, Vec3& f, Vec3& t) {
  const double r = v.radius[k], z = v.z[k];
  double lid_fz = 0.0;
  if (touches_wall(z, 0.0, r)) {
    Vec3 xi{v.xib_x[k], v.xib_y[k], 0.0};
    const ContactResult c = flat_wall_contact(law, v, k, z, false, lid_v, lid_pv, xi, update_history);
    f = f + c.force;
    t = t + c.torque_a;
    v.xib_x[k] = xi.x; v.xib_y[k] = xi.y;
  } else {
    v.xib_x[k] = v.xib_y[k] = 0.0;
  }
  if (touches_wall(z, H, r)) {
    Vec3 xi{v.xit_x[k], v.xit_y[k], 0.0};
    const ContactResult c = flat_wall_contact(law, v, k, z - H, true, lid_v, lid_pv, xi, update_history);
    f = f + c.force;
    t = t + c.torque_a;
    lid_fz += lid_reaction_z(c);
    v.xit_x[k] = xi.x; v.xit_y[k] = xi.y;
  } else {
    v.xit_x[k] = v.xit_y[k] = 0.0;
  }
  return lid_fz;
}

}  // namespace segflow::dem
