// Contact law against the exact solution of the damped linear oscillator (physics.md 1.2):
// with delta(0) = 0 a binary collision lasts exactly t_c and rebounds with exactly e.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/contact.hpp"
#include "dem/system.hpp"
#include "tests/dem/helpers.hpp"

using namespace segflow::dem;
using namespace segflow::dem::testing;

namespace {

struct Collision {
  double contact_time;  // [s]
  double restitution;   // [-]
};

// Interpolated time at which the overlap series changes sign between two steps.
double crossing(double t0, double d0, double t1, double d1) { return t0 + (t1 - t0) * d0 / (d0 - d1); }

// Head-on collision of a large sphere (d_l) with a sphere of diameter d_l/R, touching at t = 0.
Collision head_on(double R, int n_c, bool one_stiffness = false) {
  const double d_l = 0.004, v0 = 0.5;
  Particles p;
  p.add(0.05, 0.05, 0.05, d_l, 1000.0, kLarge);
  p.add(0.05 + 0.5 * d_l + 0.5 * d_l / R, 0.05, 0.05, d_l / R, 1000.0, kSmall);
  p.vx[0] = v0;
  p.vx[1] = -v0;
  Effects fx;
  fx.contacts = true;
  Physics ph = default_physics();
  ph.one_stiffness = one_stiffness;
  System s(std::move(p), Box{0.1, 0.1}, fx, ph, default_numerics(4e-4, n_c));
  const std::size_t a = index_of(s, 0), b = index_of(s, 1);
  double t_prev = 0.0, d_prev = 0.0;
  for (int k = 0; k < 100 * n_c; ++k) {
    s.step();
    const double d = overlap(s, index_of(s, 0), index_of(s, 1));
    if (d < 0.0) {
      Collision c;
      c.contact_time = crossing(t_prev, d_prev, s.time(), d);
      s.step();  // full-step velocities after the last contact force
      const Particles& q = s.particles();
      c.restitution = (q.vx[index_of(s, 1)] - q.vx[index_of(s, 0)]) / (2.0 * v0);
      (void)a;
      (void)b;
      return c;
    }
    t_prev = s.time();
    d_prev = d;
  }
  return {0.0, 0.0};
}

Collision on_floor(int n_c) {
  const double d = 0.004, v0 = 0.5;
  Particles p;
  p.add(0.05, 0.05, 0.5 * d, d, 1000.0, kLarge);
  p.vz[0] = -v0;
  Effects fx;
  fx.walls = true;
  System s(std::move(p), Box{0.1, 0.1}, fx, default_physics(), default_numerics(4e-4, n_c));
  s.set_lid(1.0, 0.0);
  s.refresh();
  double t_prev = 0.0, d_prev = 0.0;
  for (int k = 0; k < 100 * n_c; ++k) {
    s.step();
    const double ov = 0.5 * d - s.particles().z[0];
    if (ov < 0.0) {
      Collision c;
      c.contact_time = crossing(t_prev, d_prev, s.time(), ov);
      s.step();
      c.restitution = s.particles().vz[0] / v0;
      return c;
    }
    t_prev = s.time();
    d_prev = ov;
  }
  return {0.0, 0.0};
}

}  // namespace

// The integrator is second order in dt for a collision: at the default n_c = 20 the measured
// errors are 0.65 % (t_c) and 1.2 % (e); at n_c = 50 both are below 0.2 %. The tests check
// the 1 % bound at n_c = 50 and the second-order convergence between n_c = 20 and 50 (error
// ratio (50/20)^2 = 6.25), which fails for any first-order slip in the scheme.
void check_collision(const Collision& c20, const Collision& c50) {
  const double t_c = 1.5e-4, e = 0.2;
  CHECK(c50.contact_time == Approx(t_c).epsilon(0.01));
  CHECK(c50.restitution == Approx(e).epsilon(0.01));
  CHECK(c20.contact_time == Approx(t_c).epsilon(0.01));
  CHECK(c20.restitution == Approx(e).epsilon(0.015));
  const double rt = std::fabs(c20.contact_time - t_c) / std::fabs(c50.contact_time - t_c);
  const double re = std::fabs(c20.restitution - e) / std::fabs(c50.restitution - e);
  CHECK(rt > 4.5);
  CHECK(re > 4.5);
}

TEST_CASE("two spheres head-on: contact time t_c and restitution e within 1%", "[dem][contact]") {
  for (double R : {1.0, 2.0, 3.0}) {
    const Collision c20 = head_on(R, 20), c50 = head_on(R, 50);
    INFO("R = " << R << ": n_c = 20: t = " << c20.contact_time << " s, e = " << c20.restitution
                << "; n_c = 50: t = " << c50.contact_time << " s, e = " << c50.restitution);
    check_collision(c20, c50);
  }
}

TEST_CASE("sphere on the floor: contact time t_c and restitution e within 1%", "[dem][contact]") {
  const Collision c20 = on_floor(20), c50 = on_floor(50);
  INFO("n_c = 20: t = " << c20.contact_time << " s, e = " << c20.restitution << "; n_c = 50: t = "
                        << c50.contact_time << " s, e = " << c50.restitution);
  check_collision(c20, c50);
}

namespace {

// Impulse-weighted normal solution of the linear spring-dashpot, from the closed form
//   delta(t) = v0/w_d e^{-g t} sin(w_d t),  F_n/m = w0^2 delta + 2 g delta',
// integrated by Simpson's rule: P/m = int_0^{t_c} |F_n| dt / m (independent of the DEM code).
double normal_abs_impulse_per_mass(double v0, double t_c, double e) {
  const double pi = kPi, g = -std::log(e) / t_c, wd = pi / t_c, w02 = wd * wd + g * g;
  const int n = 20000;
  double sum = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double t = t_c * k / n;
    const double d = v0 / wd * std::exp(-g * t) * std::sin(wd * t);
    const double dd = v0 * std::exp(-g * t) * (std::cos(wd * t) - g / wd * std::sin(wd * t));
    const double f = std::fabs(w02 * d + 2.0 * g * dd);
    sum += f * (k == 0 || k == n ? 1.0 : (k % 2 ? 4.0 : 2.0));
  }
  return sum * t_c / n / 3.0;
}

struct Oblique {
  double vx, wy;  // after the impact
};

Oblique oblique_on_floor(double vn, double vx, double mu, int n_c) {
  const double d = 0.004;
  Particles p;
  p.add(0.05, 0.05, 0.5 * d, d, 1000.0, kLarge);
  p.vz[0] = -vn;
  p.vx[0] = vx;
  Effects fx;
  fx.walls = true;
  Physics ph = default_physics();
  ph.friction = mu;
  System s(std::move(p), Box{0.1, 0.1}, fx, ph, default_numerics(4e-4, n_c));
  s.set_lid(1.0, 0.0);
  s.refresh();
  for (int k = 0; k < 10 * n_c; ++k) s.step();
  return {s.particles().vx[0], s.particles().wy[0]};
}

}  // namespace

TEST_CASE("oblique impact on the floor: gross-sliding limit", "[dem][contact]") {
  // Sliding throughout: the tangential impulse is mu int |F_n| dt, against the slip, and the
  // spin follows from the torque of that force about the centre. The unclamped normal force
  // ends the contact with a jump (-eta_n e v0 to 0), so the discrete int |F_n| dt converges at
  // first order in dt (measured: +1.3 % at n_c = 50, +0.36 % at n_c = 200).
  const double d = 0.004, r = 0.5 * d, vn = 0.5, vx = 3.0, mu = 0.5;
  const double P = normal_abs_impulse_per_mass(vn, 1.5e-4, 0.2);
  REQUIRE(vx - 3.5 * mu * P > 0.0);  // the slip never stops: the limit applies
  const Oblique o50 = oblique_on_floor(vn, vx, mu, 50), o200 = oblique_on_floor(vn, vx, mu, 200);
  INFO("dv_x = " << o50.vx - vx << " (n_c 50), " << o200.vx - vx << " (n_c 200); expected " << -mu * P);
  CHECK(o200.vx - vx == Approx(-mu * P).epsilon(5e-3));
  CHECK(o50.vx - vx == Approx(-mu * P).epsilon(2e-2));
  const double ratio = std::fabs(o50.vx - vx + mu * P) / std::fabs(o200.vx - vx + mu * P);
  CHECK(ratio > 3.0);  // first order, not worse
  // I = m d^2/10: omega_y = r mu P m / I = 5 mu P / (2 r) (friction along -x at the bottom point).
  CHECK(o200.wy == Approx(2.5 * mu * P / r).epsilon(5e-3));
  CHECK(o50.wy == Approx(-2.5 / r * (o50.vx - vx)).epsilon(1e-9));
}

TEST_CASE("oblique impact on the floor: sticking limit (tangential oscillator)", "[dem][contact]") {
  // mu large: the contact-point slip u = v_x - r omega_y is a damped oscillator with the
  // tangential mass m_t = m / (1 + m r^2 / I) = 2/7 m, so k_t / m_t = k_n / m = w0^2 and the
  // damping rate is g_t = eta_t / (2 m_t) = (eta_n / 2) 7 / (4 m) = 7/4 g_n; at separation (t = t_c)
  //   u(t_c)/u0 = e^{-g_t t_c} [cos(w_t t_c) - g_t/w_t sin(w_t t_c)],  w_t^2 = w0^2 - g_t^2.
  const double d = 0.004, r = 0.5 * d, vn = 0.5, vx = 0.1, t_c = 1.5e-4, e = 0.2;
  const double gn = -std::log(e) / t_c, w02 = kPi * kPi / (t_c * t_c) + gn * gn;
  const double gt = 7.0 / 4.0 * gn, wt = std::sqrt(w02 - gt * gt);
  const double ratio = std::exp(-gt * t_c) * (std::cos(wt * t_c) - gt / wt * std::sin(wt * t_c));
  const Oblique o = oblique_on_floor(vn, vx, 1e6, 50);
  const double u = o.vx - r * o.wy;
  CHECK(u == Approx(ratio * vx).margin(0.01 * vx));
  // Angular momentum about the contact point: I dw_y = -r m dv_x  =>  dw_y = -5/(2r) dv_x.
  CHECK(o.wy == Approx(-2.5 / r * (o.vx - vx)).epsilon(1e-9));
}

TEST_CASE("Newton's third law and the tangential spring of a pair, both ways round", "[dem][contact]") {
  const ContactLaw L = contact_law(1.5e-4, 0.2, 0.5, 1.5e-4 / 20);
  const Vec3 r{0.0011, -0.0013, 0.0021};
  const double d = norm(r), ra = 0.002, rb = 0.00105;  // overlap ~0.05 mm
  REQUIRE(d < ra + rb);
  const ContactVelocity half_ab{Vec3{0.03, -0.01, 0.02}, Vec3{0.0, 0.0, 0.0}};
  const Vec3 wa{3.0, -1.0, 2.0}, wb{-5.0, 4.0, 1.0};
  const ContactVelocity h{half_ab.v_ab, ra * wa + rb * wb};
  Vec3 xi_ab{1e-6, 2e-6, -0.5e-6}, xi_ba = -xi_ab;
  const double m_eff = 3e-5;
  const ContactResult ab = contact_force(L, r, d, ra, rb, h, h, h.v_ab, m_eff, xi_ab, true);
  const ContactVelocity hb{-h.v_ab, rb * wb + ra * wa};
  const ContactResult ba = contact_force(L, -r, d, rb, ra, hb, hb, hb.v_ab, m_eff, xi_ba, true);
  CHECK(ab.force.x == Approx(-ba.force.x).epsilon(1e-12));
  CHECK(ab.force.y == Approx(-ba.force.y).epsilon(1e-12));
  CHECK(ab.force.z == Approx(-ba.force.z).epsilon(1e-12));
  CHECK(ab.torque_a.x == Approx(ba.torque_b.x).epsilon(1e-12));
  CHECK(ab.torque_b.z == Approx(ba.torque_a.z).epsilon(1e-12));
  CHECK(xi_ab.x == Approx(-xi_ba.x).epsilon(1e-12));
  // The spring lies in the tangent plane after the update.
  CHECK(std::fabs(dot(xi_ab, (1.0 / d) * r)) < 1e-12 * norm(xi_ab));
  // Angular momentum about b's centre: with full-radius lever arms (as LAMMPS) the contact
  // changes it by exactly -delta n x F_t (the two contact points are delta apart).
  const Vec3 n = (1.0 / d) * r;
  const Vec3 f_t = ab.force - dot(ab.force, n) * n;
  const Vec3 total = ab.torque_a + ab.torque_b + cross(r, ab.force);
  const Vec3 expect = -(ra + rb - d) * cross(n, f_t);
  CHECK(norm(total - expect) < 1e-9 * norm(expect));
}

TEST_CASE("viscous tangential model: F_t = -eta_t v_t below the Coulomb cap, the history carries no force", "[dem][contact]") {
  const double t_c = 1.5e-4, e = 0.2, dt = t_c / 20;
  const ContactLaw V = contact_law(t_c, e, 0.5, dt, false), S = contact_law(t_c, e, 0.5, dt, true);
  CHECK(V.a_t == 0.0);
  CHECK(V.a_n == S.a_n);
  CHECK(V.b_t == S.b_t);
  // a sphere pressed on a flat wall, sliding slowly along x: the dashpot alone resists
  const double r = 0.002, m = 3.35e-5, delta = 2e-6;
  const Vec3 rv{0.0, 0.0, r - delta};
  const Vec3 v{1e-4, 0.0, 0.0};
  const ContactVelocity cv{v, Vec3{0.0, 0.0, 0.0}};
  for (const Vec3 xi0 : {Vec3{0.0, 0.0, 0.0}, Vec3{3e-6, -1e-6, 0.0}}) {
    Vec3 xi = xi0;
    const ContactResult c = contact_force(V, rv, r - delta, r, 0.0, cv, cv, Vec3{0.0, 0.0, 0.0}, m, xi, true);
    const double eta_t = m * V.b_t;
    CHECK(c.force.x == Approx(-eta_t * v.x).epsilon(1e-12));  // the spring, whatever its state, adds nothing
    CHECK(c.force.y == Approx(0.0).margin(1e-18));
    CHECK(std::fabs(c.force.x) < 0.5 * c.f_n);                  // below the cap: not sliding
  }
  // fast enough to slide: capped at mu F_n, and the history is reset (finite, zero)
  Vec3 xi{1e-6, 0.0, 0.0};
  const ContactVelocity fast{Vec3{5.0, 0.0, 0.0}, Vec3{0.0, 0.0, 0.0}};
  const ContactResult c = contact_force(V, rv, r - delta, r, 0.0, fast, fast, Vec3{0.0, 0.0, 0.0}, m, xi, true);
  CHECK(std::fabs(c.force.x) == Approx(0.5 * c.f_n).epsilon(1e-12));
  CHECK(norm(xi) == 0.0);
}

// One stiffness for every pair: k_n is that of the lightest pair (m_ref = m_s/2 here) colliding in
// t_c, so a pair of effective mass m_eff oscillates at w0^2 = k_n/m_eff and collides in
// t_c sqrt(m_eff/m_ref), and its dashpot keeps the restitution e. Equal spheres (R = 1) are the
// reference pair itself; at R = 2 and 3 the exact times are 4/3 t_c and sqrt(54/28) t_c.
// Those collisions end between two steps, and the last step applies the (attractive, dashpot)
// end-of-contact force for a whole dt: e converges at first order (measured at R = 2: 0.2156,
// 0.2064, 0.2016, 0.2004 at n_c = 20, 50, 100, 400; R = 1 ends on a step and is second order).
TEST_CASE("one stiffness for every pair: a pair collides in t_c sqrt(m_eff/m_ref) and rebounds with e", "[dem][contact]") {
  const double t_c = 1.5e-4, e = 0.2;
  for (double R : {1.0, 2.0, 3.0}) {
    const double m_l = R * R * R, m_s = 1.0;  // masses in units of m_s (equal density)
    const double m_eff = m_l * m_s / (m_l + m_s), m_ref = 0.5 * m_s;
    const double expect = t_c * std::sqrt(m_eff / m_ref);
    const Collision c50 = head_on(R, 50, true), c400 = head_on(R, 400, true);
    INFO("R = " << R << ": t = " << c50.contact_time << " s (exact " << expect << "), e = " << c50.restitution
                << " (n_c = 50), " << c400.restitution << " (n_c = 400)");
    CHECK(c50.contact_time == Approx(expect).epsilon(0.002));
    CHECK(c50.restitution == Approx(e).epsilon(0.05));
    CHECK(c400.restitution == Approx(e).epsilon(0.005));
  }
  // The default law keeps one t_c at every R (the contrast that makes the test above mean something).
  CHECK(head_on(3.0, 50).contact_time == Approx(t_c).epsilon(0.01));
}

TEST_CASE("one stiffness: the reference pair feels the one-t_c force, and a sliding contact's reset spring gives the cap", "[dem][contact]") {
  const double t_c = 1.5e-4, e = 0.2, dt = t_c / 20, m_eff = 3e-5;
  const ContactLaw T = contact_law(t_c, e, 0.5, dt, true), K = contact_law(t_c, e, 0.5, dt, true, m_eff);
  const double r = 0.002, delta = 2e-6, d = 2.0 * r - delta;  // two equal spheres, b below a
  const Vec3 rv{0.0, 0.0, d};
  const ContactVelocity slow{Vec3{1e-4, 2e-5, -3e-3}, Vec3{0.0, 1e-3, 0.0}};
  Vec3 xi_t{1e-7, -2e-7, 0.0}, xi_k = xi_t;
  const ContactResult ct = contact_force(T, rv, d, r, r, slow, slow, slow.v_ab, m_eff, xi_t, true);
  const ContactResult ck = contact_force(K, rv, d, r, r, slow, slow, slow.v_ab, m_eff, xi_k, true);
  CHECK(norm(ck.force - ct.force) <= 1e-14 * norm(ct.force));
  CHECK(norm(xi_k - xi_t) <= 1e-14 * norm(xi_t));
  // A pair 4x heavier than the reference: springs x1/4, dashpots x1/2 per unit mass. Sliding fast,
  // the force is capped at mu F_n, and the reset spring reproduces the capped force when the same
  // contact is evaluated again without a history update.
  const ContactLaw K4 = contact_law(t_c, e, 0.5, dt, true, 0.25 * m_eff);
  const ContactVelocity fast{Vec3{5.0, 1.0, 0.0}, Vec3{0.0, 0.0, 0.0}};
  Vec3 xi{1e-6, 0.0, 0.0};
  const ContactResult c1 = contact_force(K4, rv, d, r, r, fast, fast, fast.v_ab, m_eff, xi, true);
  const Vec3 n{0.0, 0.0, 1.0};
  const Vec3 ft1 = c1.force - dot(c1.force, n) * n;
  CHECK(norm(ft1) == Approx(0.5 * c1.f_n).epsilon(1e-12));
  // the normal force per unit mass is a_n/4 delta - b_n/2 v_n
  CHECK(c1.f_n == Approx(m_eff * (0.25 * K4.a_n * delta - 0.5 * K4.b_n * dot(fast.v_ab, n))).epsilon(1e-12));
  Vec3 xi_again = xi;
  const ContactResult c2 = contact_force(K4, rv, d, r, r, fast, fast, fast.v_ab, m_eff, xi_again, false);
  const Vec3 ft2 = c2.force - dot(c2.force, n) * n;
  CHECK(norm(ft2 - ft1) <= 1e-10 * norm(ft1));
}

TEST_CASE("tangential law's unstated parts: k_t/k_n and eta_t/eta_n set the stuck contact's spring and dashpot",
          "[dem][contact]") {
  const double t_c = 1.5e-4, e = 0.2, dt = t_c / 20;
  const ContactLaw D = contact_law(t_c, e, 0.5, dt), H = contact_law(t_c, e, 0.5, dt, true, 0.0, 0.5, 0.0);
  CHECK(D.a_t == Approx(2.0 / 7.0 * D.a_n));
  CHECK(D.b_t == Approx(0.5 * D.b_n));
  // a sphere pressed on a flat wall with a stretched history and a slow slip: with k_t = k_n/2 and
  // no tangential dashpot the force is the spring's alone, -k_t xi (after the slip's increment)
  const double r = 0.002, m = 3.35e-5, delta = 2e-6;
  const Vec3 rv{0.0, 0.0, r - delta};
  const ContactVelocity still{Vec3{0.0, 0.0, 0.0}, Vec3{0.0, 0.0, 0.0}};
  const ContactVelocity slip{Vec3{1e-5, 0.0, 0.0}, Vec3{0.0, 0.0, 0.0}};
  Vec3 xi_h{1e-7, 0.0, 0.0}, xi_d{1e-7, 0.0, 0.0};
  const ContactResult h = contact_force(H, rv, r - delta, r, 0.0, slip, slip, Vec3{0.0, 0.0, 0.0}, m, xi_h, true);
  CHECK(h.force.x == Approx(-m * 0.5 * H.a_n * xi_h.x).epsilon(1e-9));
  // the default law at rest: the spring alone too, but stiffer by 2/7 against 1/2
  const ContactResult d = contact_force(D, rv, r - delta, r, 0.0, still, still, Vec3{0.0, 0.0, 0.0}, m, xi_d, true);
  CHECK(d.force.x == Approx(-m * 2.0 / 7.0 * D.a_n * xi_d.x).epsilon(1e-9));
  CHECK(std::fabs(h.force.x) < 0.5 * h.f_n);
}
