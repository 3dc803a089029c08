// Body-force effects of the shear cell (physics.md 1.3), one small kernel each. The scene lists
// which ones run (`[dem] effects = [...]`); an absent effect is never called.
//
//   gravity            F_z,k = -m_k g                                               [N]
//   shear_stabilizer   F_x,k = -K_s (u_k - gammadot z_k)                            [N]
//                      (Duan et al. 2022, K_s [N s/m]; acts in x only), or mass-scaled,
//                      K_s,k = m_k / tau_s: every particle relaxes to the imposed profile in
//                      the same time tau_s, whatever its size (a per-particle K_s damps a small
//                      sphere R^3 times faster than a large one)
//   restoring_spring   Delta = Z_l - Z_s, Z_i = sum_{k in i} z_k V_k / sum_{k in i} V_k   [m]
//                      F_res,l = -K_r Delta / N_l,  F_res,s = +K_r Delta / N_s       [N]
//                      so N_l F_res,l + N_s F_res,s = 0 (an internal force). The heights are
//                      volume-weighted species means (physics.md 1.3, not the paper's
//                      sum over all V, which only rescales K_r by 2 c_l c_s about the
//                      bed's centre of mass).
//   species_drive      F_y,l = +alpha mbar_l g,  F_y,s = -alpha mbar_l g N_l / N_s          [N]
//                      opposing body forces on the two species along y (the vorticity
//                      direction: periodic, unconfined and free of the stabilizer), their sum
//                      zero so the bed's momentum is unchanged. alpha plays the part of the
//                      net segregation force F_hat_l - 1 (the same per-particle distribution:
//                      c_l (F_hat_l - 1) + c_s (F_hat_s - 1) = 0), and the steady relative
//                      velocity it drives measures the drag (Bancroft & Johnson, JFM 924, A3, 2021).
//   walls              flat frictional bottom at z = 0 (fixed) and a massive flat top wall
//                      at z = H, free in z under the overburden P_wall = rho phi g H_w and
//                      moving in x at U = gammadot H. Particle-wall contacts use the contact
//                      law with m_eff = m_k (contact.hpp); touching_wall_contact() below.
#pragma once

#include <cmath>

#include "dem/contact.hpp"
#include "dem/hd.hpp"
#include "dem/vec3.hpp"

namespace segflow::dem {

SEGFLOW_HD double gravity_force_z(double mass, double g) { return -mass * g; }

SEGFLOW_HD double shear_stabilizer_force_x(double K_s, double shear_rate, double u, double z) {
  return -K_s * (u - shear_rate * z);
}

struct SpringForces {
  double large, small;  // F_res,l and F_res,s, z components              [N]
  double delta;         // Z_l - Z_s                                        [m]
};

// zv_l = sum_{k in l} z_k V_k / sum_{k in l} V_k (already normalised), likewise zv_s.
SEGFLOW_HD SpringForces restoring_spring(double K_r, double Z_l, double Z_s, double N_l, double N_s) {
  SpringForces f;
  f.delta = Z_l - Z_s;
  f.large = N_l > 0.0 ? -K_r * f.delta / N_l : 0.0;
  f.small = N_s > 0.0 ? K_r * f.delta / N_s : 0.0;
  if (N_l == 0.0 || N_s == 0.0) f.large = f.small = 0.0;  // one species: no spring to hold
  return f;
}

struct DriveForces {
  double large, small;  // F_y on a large / small particle [N]
};
// alpha: the force on a large particle in units of its mean weight mbar_l g.
SEGFLOW_HD DriveForces species_drive(double alpha, double g, double mbar_l, double N_l, double N_s) {
  if (N_l == 0.0 || N_s == 0.0) return DriveForces{0.0, 0.0};  // one species: nothing to drive apart
  const double f_l = alpha * mbar_l * g;
  return DriveForces{f_l, -f_l * N_l / N_s};
}

// Contact of a sphere (centre height z, radius r) with a flat wall at height z_wall whose
// outward normal points into the bed (+z for the floor, -z for the lid). v_half, v_full:
// v_k - v_wall at the half step and predicted at the full step, with omega_k likewise.
// xi: the particle's tangential spring with that wall.
//
// touching_wall_contact: gap = z - z_wall, the signed distance of the centre from the wall plane,
// |gap| < r assumed (touches_wall() found it touching).
SEGFLOW_HD ContactResult touching_wall_contact(const ContactLaw& law, double gap, double r, Vec3 v_half, Vec3 w_half,
                                               Vec3 v_full, Vec3 w_full, double mass, Vec3& xi, bool update_history) {
  return contact_force(law, Vec3{0.0, 0.0, gap}, std::fabs(gap), r, 0.0, ContactVelocity{v_half, r * w_half},
                       ContactVelocity{v_full, r * w_full}, Vec3{0.0, 0.0, v_half.z}, mass, xi, update_history);
}
SEGFLOW_HD bool touches_wall(double z, double z_wall, double r) { return std::fabs(z - z_wall) < r; }

// The step's body effects and the lid's motion, the same on every backend (step_driver.hpp makes
// it once per force evaluation). Only the listed effects contribute.
struct BodyForces {
  bool gravity = false, shear_stabilizer = false, restoring_spring = false, species_drive = false, walls = false;
  double g = 0.0, K_s = 0.0, shear_rate = 0.0;  // [m/s^2], [N s/m], [1/s]
  double K_s_per_mass = 0.0;                    // 1/tau_s: gain m_k / tau_s on top of K_s [1/s]
  double F_l = 0.0, F_s = 0.0;                  // the spring's z force on a large / small particle [N]
  double Dy_l = 0.0, Dy_s = 0.0;                // the drive's y force on a large / small particle [N]
  double lid_z = 0.0;                           // H [m]
  Vec3 lid_v{0.0, 0.0, 0.0}, lid_pv{0.0, 0.0, 0.0};  // lid velocity now and predicted [m/s]
};
// The step's BodyForces, the same on every backend: the lid moves at U = gammadot H along x.
SEGFLOW_HD BodyForces make_body_forces(bool gravity, bool stabilizer, bool spring, bool drive, bool walls, double g,
                                       double K_s, double K_s_per_mass, double shear_rate, const SpringForces& sp,
                                       const DriveForces& dr, double lid_z, double lid_vz, double lid_pvz) {
  BodyForces B;
  B.gravity = gravity;
  B.shear_stabilizer = stabilizer;
  B.restoring_spring = spring;
  B.species_drive = drive;
  B.Dy_l = dr.large;
  B.Dy_s = dr.small;
  B.walls = walls;
  B.g = g;
  B.K_s = K_s;
  B.K_s_per_mass = K_s_per_mass;
  B.shear_rate = shear_rate;
  B.F_l = sp.large;
  B.F_s = sp.small;
  B.lid_z = lid_z;
  B.lid_v = Vec3{shear_rate * lid_z, 0.0, lid_vz};
  B.lid_pv = Vec3{shear_rate * lid_z, 0.0, lid_pvz};
  return B;
}

// K_s,k = K_s + m_k / tau_s: one gain for every particle, or mass-scaled, or both [N s/m].
SEGFLOW_HD double stabilizer_gain(double K_s, double K_s_per_mass, double mass) { return K_s + K_s_per_mass * mass; }
// A force that is one value for every large particle and another for every small one.
SEGFLOW_HD double species_force(bool large, double on_large, double on_small) { return large ? on_large : on_small; }

// The listed body effects on one particle (no torque). The CUDA engine adds them per particle;
// the CPU runs each effect as a loop of its own (so each vectorizes) over the same functions.
SEGFLOW_HD Vec3 body_forces(const BodyForces& B, bool large, double mass, double z, double pv_x) {
  double fx = 0.0, fy = 0.0, fz = 0.0;
  if (B.gravity) fz += gravity_force_z(mass, B.g);
  if (B.shear_stabilizer) fx += shear_stabilizer_force_x(stabilizer_gain(B.K_s, B.K_s_per_mass, mass), B.shear_rate, pv_x, z);
  if (B.restoring_spring) fz += species_force(large, B.F_l, B.F_s);
  if (B.species_drive) fy += species_force(large, B.Dy_l, B.Dy_s);
  return Vec3{fx, fy, fz};
}

}  // namespace segflow::dem
