// Contact law of physics.md 1.2: linear spring-dashpot normal force and a Coulomb-limited
// tangential spring with history (Cundall & Strack 1979), for particle-particle and
// particle-wall contacts, with the same binary collision time t_c and restitution e for
// every pair (Duan et al., JFM 935 R1, 2022: t_c = 0.15 ms, e = 0.2, mu = 0.5).
//
//   m_eff = m_a m_b / (m_a + m_b)          (a wall: m_eff = m_k)                 [kg]
//   k_n   = m_eff (pi^2 + ln^2 e) / t_c^2                                        [N/m]
//   eta_n = -2 m_eff ln(e) / t_c                                                 [N s/m]
//   F_n   = k_n delta - eta_n v_n          along n (from b to a), no clamp        [N]
//           delta = r_a + r_b - |x_a - x_b| > 0, v_n = (v_a - v_b) . n (> 0: separating)
//   k_t   = 2/7 k_n, eta_t = eta_n / 2     (LAMMPS gran/hooke/history defaults; both ratios are
//                                          scene keys, the other common choices being k_t = k_n/2
//                                          and no tangential dashpot)
//   F_t   = -k_t xi - eta_t v_t,  |F_t| <= mu |F_n|;  when sliding
//           xi = -(F_t,capped + eta_t v_t) / k_t
//   or, with no tangential spring (the "viscous" model, LAMMPS gran/hooke without history):
//   F_t   = -eta_t v_t,  |F_t| <= mu |F_n|   (k_t = 0: contacts slide, they never stick)
//
// One stiffness for every pair (the alternative to one collision time): k_n = m_ref (pi^2 +
// ln^2 e)/t_c^2 with m_ref the smallest sphere pair's m_eff, and the dashpot that keeps e,
// eta_n = -2 ln(e) sqrt(m_ref m_eff)/t_c (k_t = 2/7 k_n and eta_t = eta_n/2 as above). A pair's
// collision time is then t_c sqrt(m_eff/m_ref) >= t_c, so dt = t_c/n_c still resolves every
// contact. Per unit m_eff the constants below become a s^2 (springs) and b s (dashpots) with
// s = sqrt(m_ref/m_eff); m_ref = 0 selects one collision time (s = 1).
//
// Every term is proportional to m_eff, so the law is evaluated per unit effective mass with
// the constants a_n = k_n/m_eff, b_n = eta_n/m_eff, a_t, b_t of ContactLaw (computed once,
// contact_law() below) and scaled by the pair's m_eff, stored in the neighbour list when
// the list is built. The Coulomb cap compares two quantities that both carry m_eff.
//
// Solving m_eff delta'' = -k_n delta - eta_n delta' with delta(0) = 0 gives a half period of
// exactly t_c and a rebound speed ratio of exactly e: the two-sphere tests check both.
//
// Synchronized time levels (physics.md 1.2; Vyas et al., CPC 310, 109524, 2025).
// Velocity Verlet evaluates the force at step n+1 with positions x(n+1), when only the
// velocities v(n+1/2) are known. Each velocity-dependent term is evaluated with positions and
// velocities of one time level:
//  - the history increment v_t dt uses v(n+1/2) in the contact frame of the half step,
//    x(n+1/2) = x(n+1) - dt/2 v(n+1/2): xi is rotated into the half-step tangent plane,
//    incremented, then rotated into the full-step tangent plane where the force acts (each
//    rotation keeps |xi|). Without it, frictional beds at R >= 3 gain energy.
//  - the dashpots use the predicted full-step velocity v*(n+1) = v(n+1/2) + dt/2 F(n)/m with
//    the full-step frame. Using v(n+1/2) there instead lags the damping by dt/2, which
//    stiffens the contact by a factor 1 + eta_n dt/(2 m_eff) and shortens t_c by ~3 % at
//    n_c = 20 (measured); with v* the error is second order (t_c, e within 1 % at n_c = 20).
#pragma once

#include <cmath>

#include "dem/hd.hpp"
#include "dem/vec3.hpp"

namespace segflow::dem {

// Constants per unit effective mass: derived once from (t_c, e, mu, dt), never in a kernel.
struct ContactLaw {
  double a_n = 0.0;   // k_n / m_eff = (pi^2 + ln^2 e)/t_c^2        [1/s^2]
  double b_n = 0.0;   // eta_n / m_eff = -2 ln(e)/t_c                [1/s]
  double a_t = 0.0;   // k_t / m_eff = (k_t/k_n) a_n, 2/7 by default  [1/s^2]
  double b_t = 0.0;   // eta_t / m_eff = (eta_t/eta_n) b_n, 1/2 by default [1/s]
  double inv_a_t = 0.0;
  double mu = 0.0;    // Coulomb friction coefficient                [-]
  double m_ref = 0.0; // one stiffness for every pair: k_n = m_ref a_n; 0: one t_c  [kg]
  double dt = 0.0;    // time step                                   [s]
  double half_dt = 0.0;
};

// tangential_spring = false: the viscous model (k_t = 0). The history xi then carries no force
// (a_t = 0, and 1/a_t is taken as 0 so a sliding contact resets it to 0 instead of dividing by 0).
// stiffness_mass > 0: one stiffness for every pair, k_n = stiffness_mass a_n (see above).
// stiffness_ratio = k_t/k_n, damping_ratio = eta_t/eta_n.
inline ContactLaw contact_law(double t_c, double e, double mu, double dt, bool tangential_spring = true,
                              double stiffness_mass = 0.0, double stiffness_ratio = 2.0 / 7.0,
                              double damping_ratio = 0.5) {
  const double pi = 3.14159265358979323846;
  const double le = std::log(e);
  ContactLaw law;
  law.a_n = (pi * pi + le * le) / (t_c * t_c);
  law.b_n = -2.0 * le / t_c;
  law.a_t = tangential_spring ? stiffness_ratio * law.a_n : 0.0;
  law.b_t = damping_ratio * law.b_n;
  law.inv_a_t = tangential_spring ? 1.0 / law.a_t : 0.0;
  law.mu = mu;
  law.m_ref = stiffness_mass;
  law.dt = dt;
  law.half_dt = 0.5 * dt;
  return law;
}

// Projects v onto the plane normal to the unit vector n and rescales it to its old length
// (the rotation of the tangential spring into a new tangent plane).
// The rescale factor is 1/sqrt(1 - q) with q = (v.n)^2/|v|^2 the squared sine of the tilt; the
// tangent plane turns by ~1e-4 rad per step, so q ~ 1e-8 and the series 1 + q/2 + 3q^2/8 is
// exact to round-off (next term 5q^3/16 < 1e-18 for q < 1e-6).
// Written with selects, not early returns, so the batched pair loop (system.cpp) vectorizes
// across contacts; the guards keep every lane finite: v = 0 gives q = 0 and returns 0, and v
// along n (p = 0) returns 0 (no tangential direction left).
SEGFLOW_HD Vec3 rotate_into_plane(Vec3 v, Vec3 n) {
  const double tiny = 1e-300;
  const double len2 = norm2(v);
  const double vn = dot(v, n);
  const Vec3 p = v - vn * n;
  const double q = vn * vn / (len2 > tiny ? len2 : tiny);
  const double p2 = norm2(p);
  const double root = std::sqrt(len2 / (p2 > tiny ? p2 : tiny));
  const double exact = p2 > tiny ? root : 0.0;
  const double series = 1.0 + q * (0.5 + 0.375 * q);
  return (q < 1e-6 ? series : exact) * p;
}

struct ContactResult {
  Vec3 force;     // on a (b receives -force)                          [N]
  Vec3 torque_a;  // on a                                              [N m]
  Vec3 torque_b;  // on b                                              [N m]
  double f_n;     // signed normal force magnitude (> 0: repulsive)   [N]
};

// Kinematics of one contact at one time level: v_ab = v_a - v_b, W = r_a omega_a + r_b omega_b
// (the relative velocity of the contact points is v_ab + n x W).
struct ContactVelocity {
  Vec3 v_ab;
  Vec3 W;
};

// One contact between a and b. r = x_a - x_b (minimum image), d = |r| < r_a + r_b assumed by
// the caller; half: velocities at the half step n+1/2 (history increment), full: predicted
// velocities at step n+1 (dashpots); lever arms r_a, r_b (a flat wall: r_b = 0). xi: the
// contact's tangential spring (a relative to b), updated in place when update_history is true.
// frame_v moves r back to the half step: v_ab for two spheres; for a flat wall only the normal
// part of v_ab (a sphere sliding along a wall does not tilt the wall's normal).
SEGFLOW_HD ContactResult contact_force(const ContactLaw& law, Vec3 r, double d, double r_a, double r_b,
                                       ContactVelocity half, ContactVelocity full, Vec3 frame_v, double m_eff,
                                       Vec3& xi, bool update_history) {
  const double inv_d = 1.0 / d;
  const Vec3 n = inv_d * r;
  const double delta = r_a + r_b - d;
  const double v_n = dot(full.v_ab, n);
  // Springs and dashpots of this pair per unit m_eff (s = 1 for one collision time).
  const double s2 = law.m_ref > 0.0 ? law.m_ref / m_eff : 1.0;
  const double s1 = law.m_ref > 0.0 ? std::sqrt(s2) : 1.0;
  const double a_n = s2 * law.a_n, b_n = s1 * law.b_n, a_t = s2 * law.a_t, b_t = s1 * law.b_t;
  const double f_n_unit = a_n * delta - b_n * v_n;

  // Tangential relative velocity of the contact points in the full-step frame (damping).
  const Vec3 v_c = full.v_ab + cross(n, full.W);
  const Vec3 v_t = v_c - dot(v_c, n) * n;

  Vec3 s = xi;
  if (update_history) {
    // Half-step frame: x(n+1/2) = x(n+1) - dt/2 v(n+1/2).
    const Vec3 r_h = r - law.half_dt * frame_v;
    const Vec3 n_h = (1.0 / norm(r_h)) * r_h;
    const Vec3 v_ch = half.v_ab + cross(n_h, half.W);
    const Vec3 v_th = v_ch - dot(v_ch, n_h) * n_h;
    s = rotate_into_plane(s, n_h);
    s = s + law.dt * v_th;
    s = rotate_into_plane(s, n);
  }
  Vec3 f_t = -a_t * s - b_t * v_t;
  const double ft2 = norm2(f_t);
  const double cap = law.mu * std::fabs(f_n_unit);
  // Gross sliding: cap the force, and set the spring to what the capped force implies (selects,
  // as in rotate_into_plane; a sticking contact keeps f_t and s exactly).
  const bool sliding = ft2 > cap * cap;
  const double capped = cap / std::sqrt(ft2 > 0.0 ? ft2 : 1.0);
  const double scale = sliding ? capped : 1.0;
  f_t = scale * f_t;
  const Vec3 s_slide = -(law.inv_a_t / s2) * (f_t + b_t * v_t);
  s.x = sliding ? s_slide.x : s.x;  // per component: a struct select would block vectorization
  s.y = sliding ? s_slide.y : s.y;
  s.z = sliding ? s_slide.z : s.z;
  if (update_history) xi = s;

  ContactResult out;
  const Vec3 f_t_si = m_eff * f_t;
  out.f_n = m_eff * f_n_unit;
  out.force = out.f_n * n + f_t_si;
  // Contact point of a is at -r_a n from its centre, of b at +r_b n: tau = arm x force.
  const Vec3 nxf = cross(n, f_t_si);
  out.torque_a = -r_a * nxf;
  out.torque_b = -r_b * nxf;
  return out;
}

// A listed sphere pair from the two particles' motion: velocities v(n+1/2), omega(n+1/2) and the
// predicted full-step ones (see above). The per-pair part shared by the CPU loop (system.cpp)
// and the CUDA engine (cuda/engine.hpp).
struct SphereMotion {
  Vec3 v, w, pv, pw;
};
SEGFLOW_HD ContactResult sphere_contact(const ContactLaw& law, Vec3 r, double d, double r_a, double r_b,
                                        const SphereMotion& a, const SphereMotion& b, double m_eff, Vec3& xi,
                                        bool update_history) {
  const ContactVelocity half{a.v - b.v, r_a * a.w + r_b * b.w};
  const ContactVelocity full{a.pv - b.pv, r_a * a.pw + r_b * b.pw};
  return contact_force(law, r, d, r_a, r_b, half, full, half.v_ab, m_eff, xi, update_history);
}

}  // namespace segflow::dem
