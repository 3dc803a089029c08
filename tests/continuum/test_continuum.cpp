// Continuum solver against exact answers (physics.md 4.1): the logistic steady state and its
// convergence order, quadrature references for non-linear closures, shock meeting times, mass
// conservation to round-off, bounds, and integrator agreement.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "closures/intruder.hpp"
#include "continuum/exact.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"

using namespace segflow;
using namespace segflow::continuum;
using closures::Closure;

namespace {

// A closed column of height h with constant K and D.
Physics column(int nz, double h, double K, double D, std::vector<Term> terms = {Term::segregation, Term::diffusion}) {
  Physics p;
  p.grid.nx = 1;
  p.grid.nz = nz;
  p.grid.depth = h;
  p.K_z.assign(static_cast<std::size_t>(nz + 1), K);
  p.D_z.assign(static_cast<std::size_t>(nz + 1), D);
  for (Term t : terms) p.terms[static_cast<int>(t)] = true;
  return p;
}

double max_error(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) e = std::max(e, std::fabs(a[k] - b[k]));
  return e;
}

Trajectory to_steady(const Operator& m, double c_mean, Numerics num = {}) {
  RunPlan plan;
  plan.until_steady = true;
  plan.t_max = 1e4 * characteristic_time(m);
  num.steady_tol = 1e-9;
  num.atol = 1e-12;
  return integrate(m, num, std::vector<double>(static_cast<std::size_t>(m.size()), c_mean), plan);
}

struct Observed {
  std::vector<int> cells;
  std::vector<double> errors;
  double order() const {  // from the two finest grids
    const std::size_t n = errors.size();
    return std::log(errors[n - 2] / errors[n - 1]) / std::log(static_cast<double>(cells[n - 1]) / cells[n - 2]);
  }
};

// Linear closure, h/lambda = H: error of the steady profile against the exact logistic cell means.
Observed logistic_convergence(double H, Reconstruction rec, std::vector<int> grids) {
  const double h = 0.05, K = 1e-3, B = 0.3, D = K * B * h / H;
  const Closure lin = Closure::linear(B);
  const LogisticProfile exact(h, D / (K * B), 0.5);
  Observed o;
  for (int n : grids) {
    Operator m(column(n, h, K, D), lin, rec);
    const Trajectory tr = to_steady(m, 0.5);
    REQUIRE(tr.steady);
    std::vector<double> ref(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) ref[static_cast<std::size_t>(j)] = exact.mean(j * h / n, (j + 1) * h / n);
    o.cells.push_back(n);
    o.errors.push_back(max_error(tr.fields.back(), ref));
  }
  return o;
}

}  // namespace

TEST_CASE("Engquist-Osher flux: consistent, monotone, exact split for every closure", "[continuum]") {
  const auto lim = closures::builtin_intruder_limits(2.0);
  for (const Closure& cl : closures::all_closures(2.0, lim, lim.F_l0 - 1.0)) {
    const SegregationFlux f(cl);
    for (int i = 0; i <= 100; ++i) {
      const double a = i / 100.0;
      INFO(cl.name() << " c=" << a);
      CHECK(f.flux(a, a) == Approx(cl.G(a)).margin(1e-14));            // consistency
      CHECK(f.G_plus(a) + f.G_minus(a) == Approx(cl.G(a)).margin(1e-14));
    }
    // Monotone: the flux itself never falls as the lower state rises, nor rises with the upper state
    // (difference quotients of flux(a, b), independent of dflux_*; fails for a central flux such as
    // (G(a) + G(b)) / 2, whose quotient in b is G'(b)/2 > 0 where G rises). And dflux_* are those
    // quotients' limits.
    const double h = 1e-7;
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; j <= 40; ++j) {
        const double a = i / 40.0 * (1.0 - h), b = j / 40.0 * (1.0 - h);
        INFO(cl.name() << " a=" << a << " b=" << b);
        const double qa = (f.flux(a + h, b) - f.flux(a, b)) / h, qb = (f.flux(a, b + h) - f.flux(a, b)) / h;
        CHECK(qa >= -1e-7);
        CHECK(qb <= 1e-7);
        CHECK(f.dflux_dlower(a + 0.5 * h) == Approx(qa).margin(1e-5 * (1.0 + std::fabs(qa))));
        CHECK(f.dflux_dupper(b + 0.5 * h) == Approx(qb).margin(1e-5 * (1.0 + std::fabs(qb))));
      }
  }
  // A quadratic with a sign change in G has an interior minimum and maximum: both are found.
  const SegregationFlux q(Closure::quadratic(-0.2, 1.0));
  CHECK(q.critical_points().size() == 2);
}

TEST_CASE("logistic steady state: second order with van Leer, first order with upwind", "[continuum]") {
  const Observed vl = logistic_convergence(20.0, Reconstruction::vanleer, {25, 50, 100, 200});
  INFO("van Leer errors " << vl.errors[0] << " " << vl.errors[1] << " " << vl.errors[2] << " " << vl.errors[3]);
  CHECK(vl.order() > 1.8);
  CHECK(vl.errors.back() <= 1e-3);  // the accuracy target at 200 cells
  const Observed up = logistic_convergence(20.0, Reconstruction::upwind, {25, 50, 100, 200});
  INFO("upwind errors " << up.errors[0] << " " << up.errors[3]);
  CHECK(up.order() > 0.85);
  CHECK(up.order() < 1.2);
}

TEST_CASE("non-linear closures: steady profiles converge to the quadrature reference", "[continuum]") {
  const double h = 0.05, K = 1e-3, D = 2e-6;  // h/lambda ~ K (F_l0 - 1) h / D ~ 7
  const auto lim = closures::builtin_intruder_limits(2.0);
  for (const Closure& cl : {Closure::tanh(lim.F_l0, lim.F_s0), Closure::quadratic_matching(lim)}) {
    std::vector<double> errs;
    for (int n : {50, 100, 200}) {
      Operator m(column(n, h, K, D), cl, Reconstruction::vanleer);
      const Trajectory tr = to_steady(m, 0.4);
      REQUIRE(tr.steady);
      errs.push_back(max_error(tr.fields.back(), steady_reference(cl, h, K, D, 0.4, n)));
    }
    const double order = std::log(errs[1] / errs[2]) / std::log(2.0);
    INFO(cl.name() << " errors " << errs[0] << " " << errs[1] << " " << errs[2]);
    CHECK(order > 1.7);
    CHECK(errs[2] < 1e-3);
  }
}

TEST_CASE("quadrature reference reproduces the exact logistic profile", "[continuum]") {
  const double h = 0.05, K = 1e-3, B = 0.3, D = K * B * h / 20.0;
  const LogisticProfile exact(h, D / (K * B), 0.3);
  const auto ref = steady_reference(Closure::linear(B), h, K, D, 0.3, 50);
  for (int j = 0; j < 50; ++j) CHECK(ref[static_cast<std::size_t>(j)] == Approx(exact.mean(j * h / 50, (j + 1) * h / 50)).margin(1e-11));
}

namespace {

// Inviscid segregation of a uniform layer: the well-mixed plateau shrinks linearly in time and
// vanishes when the two shocks meet. Its width is measured at several times and extrapolated.
double measured_meeting_time(const Closure& cl, double c0, int n) {
  const double h = 0.05, K = 1e-3;
  Operator m(column(n, h, K, 0.0, {Term::segregation}), cl, Reconstruction::vanleer);
  const double t_star = shock_meeting_time(cl, h, K, c0);
  RunPlan plan;
  for (double f : {0.2, 0.3, 0.4, 0.5, 0.6, 0.7}) plan.output_times.push_back(f * t_star);
  Numerics num;  // hyperbolic and non-stiff: explicit Runge-Kutta is the natural integrator
  num.integrator = Integrator::erk;
  num.rtol = 1e-5;
  num.atol = 1e-9;
  const Trajectory tr = integrate(m, num, std::vector<double>(static_cast<std::size_t>(n), c0), plan);
  // least-squares line through (t, plateau width)
  double st = 0, sw = 0, stt = 0, stw = 0;
  const double k = static_cast<double>(plan.output_times.size());
  for (std::size_t o = 1; o < tr.times.size(); ++o) {
    int plateau = 0;
    for (double c : tr.fields[o]) plateau += std::fabs(c - c0) < 0.5 * std::min(c0, 1 - c0);
    const double w = plateau * h / n, t = tr.times[o];
    st += t; sw += w; stt += t * t; stw += t * w;
  }
  const double slope = (k * stw - st * sw) / (k * stt - st * st), icpt = (sw - slope * st) / k;
  return -icpt / slope;
}

}  // namespace

TEST_CASE("inviscid uniform start: the shocks meet at t* within 1 %", "[continuum]") {
  const auto lim = closures::builtin_intruder_limits(2.0);
  for (const Closure& cl : {Closure::linear(0.3), Closure::tanh(lim.F_l0, lim.F_s0)})
    for (double c0 : {0.3, 0.5, 0.7}) {
      const double t_star = shock_meeting_time(cl, 0.05, 1e-3, c0);
      const double measured = measured_meeting_time(cl, c0, 500);
      INFO(cl.name() << " c0=" << c0 << " t*=" << t_star << " measured " << measured);
      CHECK(measured == Approx(t_star).epsilon(0.01));
    }
  // Linear closure: t* = h/(K B) for every c0.
  CHECK(shock_meeting_time(Closure::linear(0.3), 0.05, 1e-3, 0.2) == Approx(0.05 / 3e-4));
}

TEST_CASE("mass is conserved to 1e-12 and 0 <= c <= 1 (to atol) at every output, for every integrator", "[continuum]") {
  const auto lim = closures::builtin_intruder_limits(2.0);
  for (Integrator in : {Integrator::bdf, Integrator::imex, Integrator::erk})
    for (InitialState s : {InitialState::uniform, InitialState::large_bottom}) {
      Operator m(column(100, 0.05, 1e-3, 5e-6), Closure::tanh(lim.F_l0, lim.F_s0), Reconstruction::vanleer);
      Numerics num;
      num.integrator = in;
      RunPlan plan;
      for (int k = 1; k <= 10; ++k) plan.output_times.push_back(20.0 * k);
      const Trajectory tr = integrate(m, num, initial_field(m.physics().grid, s, 0.4), plan);
      INFO(integrator_name(in));
      CHECK(tr.mass_drift <= 1e-12);
      for (const auto& f : tr.fields)
        for (double c : f) {
          REQUIRE(std::isfinite(c));
          REQUIRE(c >= -1e-9);  // bounded to the integrator's absolute error (atol 1e-10)
          REQUIRE(c <= 1.0 + 1e-9);
        }
    }
}

TEST_CASE("BDF, IMEX and ERK agree to the requested tolerance on a smooth case", "[continuum]") {
  const auto lim = closures::builtin_intruder_limits(1.5);
  std::vector<std::vector<double>> finals;
  for (Integrator in : {Integrator::bdf, Integrator::imex, Integrator::erk}) {
    Operator m(column(60, 0.05, 1e-3, 2e-5), Closure::tanh(lim.F_l0, lim.F_s0), Reconstruction::vanleer);
    Numerics num;
    num.integrator = in;
    num.rtol = 1e-8;
    num.atol = 1e-12;
    RunPlan plan;
    plan.output_times = {30.0};
    finals.push_back(integrate(m, num, std::vector<double>(60, 0.5), plan).fields.back());
  }
  CHECK(max_error(finals[0], finals[1]) < 1e-6);
  CHECK(max_error(finals[0], finals[2]) < 1e-6);
}

TEST_CASE("terms a scene does not list are never evaluated", "[continuum]") {
  Operator m(column(40, 0.05, 1e-3, 5e-6, {Term::segregation}), Closure::linear(0.3), Reconstruction::vanleer);
  RunPlan plan;
  plan.output_times = {10.0};
  integrate(m, Numerics{}, std::vector<double>(40, 0.5), plan);
  CHECK(m.counters().rhs[static_cast<int>(Term::segregation)] > 0);
  CHECK(m.counters().rhs[static_cast<int>(Term::diffusion)] == 0);
  CHECK(m.counters().rhs[static_cast<int>(Term::advection)] == 0);
  CHECK(m.counters().jac[static_cast<int>(Term::diffusion)] == 0);
  Operator d(column(40, 0.05, 1e-3, 5e-6, {Term::diffusion}), Closure::linear(0.3), Reconstruction::vanleer);
  Numerics imex;
  imex.integrator = Integrator::imex;
  integrate(d, imex, std::vector<double>(40, 0.5), plan);
  CHECK(d.counters().rhs[static_cast<int>(Term::segregation)] == 0);
  CHECK(d.counters().rhs[static_cast<int>(Term::diffusion)] > 0);
}

TEST_CASE("with positivity constraints c >= 0 holds exactly, at a small cost in mass", "[continuum]") {
  const auto lim = closures::builtin_intruder_limits(2.0);
  Operator m(column(100, 0.05, 1e-3, 5e-7), Closure::tanh(lim.F_l0, lim.F_s0), Reconstruction::vanleer);
  Numerics num;
  num.positivity_constraints = true;
  RunPlan plan;
  for (int k = 1; k <= 10; ++k) plan.output_times.push_back(40.0 * k);
  const Trajectory tr = integrate(m, num, initial_field(m.physics().grid, InitialState::large_bottom, 0.4), plan);
  for (const auto& f : tr.fields)
    for (double c : f) REQUIRE(c >= -1e-15);  // CVODE leaves round-off (seen: -1e-180) below the bound
  CHECK(tr.mass_drift <= 1e-8);              // its constraint corrections move mass by ~atol
}

TEST_CASE("mu(I) drag: its scaling at fixed I, its quasi-static limit, and the measured form through the same path",
          "[continuum]") {
  // Checked against what the Stokes-like drag must do rather than retyped: fails if K does not
  // scale as gammadot / p at fixed I (a wrong power of p in I or in the viscosity), if the
  // quasi-static limit is not rho g d^2 / (6 c_d(0) mu_s p) per unit shear rate, or if the
  // measured drag does not reduce to the borrowed one for the borrowed c_d.
  FlowSpec s;
  s.d_l = 4e-3;
  s.size_ratio = 2.0;
  s.c_mean = 0.5;
  s.density = 2500.0;
  // fixed I: gammadot x 2 and p x 4 leave I unchanged, so K = rho g d^2 gammadot / (6 c_d mu p) halves
  CHECK(mu_I_drag(s, 40.0, 2000.0) == Approx(0.5 * mu_I_drag(s, 20.0, 500.0)).epsilon(1e-12));
  // I -> 0: mu -> mu_s = 0.364 and c_d -> 2 - 7 exp(-2.6 R) (Duan et al. 2025)
  const double gd = 1e-7, p = 500.0;
  const double quasi_static = 2500.0 * 9.81 * 16e-6 / (6.0 * (2.0 - 7.0 * std::exp(-5.2)) * 0.364 * p);
  CHECK(mu_I_drag(s, gd, p) / gd == Approx(quasi_static).epsilon(1e-6));
  CHECK(mu_I_drag(s, 0.0, 500.0) == 0.0);
  // the measured drag with the borrowed c_d(I) = 2 - 7 e^{-2.6 R} + 0.57 R I gives the borrowed K
  FlowSpec m = s;
  m.drag = Drag::measured;
  m.measured_drag = {{closures::DragTerm::one, closures::DragTerm::I}, {2.0 - 7.0 * std::exp(-5.2), 0.57 * 2.0}, {}};
  for (double pp : {100.0, 500.0, 5000.0}) CHECK(mu_I_drag(m, 20.0, pp) == Approx(mu_I_drag(s, 20.0, pp)).epsilon(1e-12));
  // Pressure floored at one large-grain layer: finite at a free surface.
  CHECK(std::isfinite(mu_I_drag(s, 20.0, 0.0)));
  CHECK(mu_I_drag(s, 20.0, 0.0) == mu_I_drag(s, 20.0, 2500.0 * 0.6 * 9.81 * 4e-3));
}

TEST_CASE("a concentration-dependent drag: the weighted flux splits exactly, and the steady profile converges to its ODE",
          "[continuum]") {
  // Fails if the weight m(c) = 1/(q0 + q1 c + q2 c^2) is left out of G, of G' (the Jacobian and the
  // monotone split), or applied with the wrong sign of its derivative.
  const auto lim = closures::builtin_intruder_limits(2.0);
  const Closure cl = Closure::tanh(lim.F_l0, lim.F_s0);
  const std::vector<double> q = {1.8, -1.2, 0.3};  // the drag falls threefold from c = 0 to 1, as measured
  const SegregationFlux f(cl, q);
  for (int i = 0; i <= 100; ++i) {
    const double c = i / 100.0, m = 1.0 / (q[0] + c * (q[1] + c * q[2]));
    INFO("c = " << c);
    CHECK(f.G(c) == Approx(m * cl.G(c)).margin(1e-15));
    CHECK(f.G_plus(c) + f.G_minus(c) == Approx(f.G(c)).margin(1e-14));
    if (i > 0 && i < 100) {
      const double h = 1e-6;
      CHECK(f.dG(c) == Approx((f.G(c + h) - f.G(c - h)) / (2.0 * h)).margin(1e-8));
    }
    CHECK(f.dflux_dlower(c) >= 0.0);
    CHECK(f.dflux_dupper(c) <= 0.0);
  }
  CHECK_THROWS_AS(SegregationFlux(cl, {0.5, -1.0, 0.0}), std::invalid_argument);  // m < 0 beyond c = 0.5
  // Steady zero-flux column: D c' = K m(c) G(c), shot by RK4 from c(0) to the mean concentration
  const double h = 0.05, K = 1e-3, D = 2e-6, c_mean = 0.4;
  const auto profile = [&](double c0, int n, std::vector<double>* means) {
    const int sub = 400;  // RK4 steps per cell
    const double dz = h / (n * sub);
    double c = c0, total = 0.0;
    const auto rhs = [&](double x) { return K / D * f.G(std::clamp(x, 0.0, 1.0)); };
    for (int j = 0; j < n; ++j) {
      double cell = 0.0;
      for (int k = 0; k < sub; ++k) {
        const double k1 = rhs(c), k2 = rhs(c + 0.5 * dz * k1), k3 = rhs(c + 0.5 * dz * k2), k4 = rhs(c + dz * k3);
        const double next = c + dz / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        cell += 0.5 * (c + next) / sub;
        c = next;
      }
      if (means) means->push_back(cell);
      total += cell / n;
    }
    return total;
  };
  double lo = 0.0, hi = c_mean;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (profile(mid, 50, nullptr) < c_mean ? lo : hi) = mid;
  }
  std::vector<double> errs;
  for (int n : {50, 100, 200}) {
    Physics p = column(n, h, K, D);
    p.drag_weight = q;
    Operator m(p, cl, Reconstruction::vanleer);
    const Trajectory tr = to_steady(m, c_mean);
    REQUIRE(tr.steady);
    std::vector<double> ref;
    profile(0.5 * (lo + hi), n, &ref);
    errs.push_back(max_error(tr.fields.back(), ref));
  }
  INFO("errors " << errs[0] << " " << errs[1] << " " << errs[2]);
  CHECK(std::log(errs[1] / errs[2]) / std::log(2.0) > 1.7);
  CHECK(errs[2] < 1e-3);
}

namespace {
struct DenseSink : JacobianSink {
  int n;
  std::vector<double> a;
  explicit DenseSink(int size) : n(size), a(static_cast<std::size_t>(size) * static_cast<std::size_t>(size), 0.0) {}
  void add(int row, int col, double value) override { a[static_cast<std::size_t>(row) * n + col] += value; }
};
}  // namespace

TEST_CASE("analytic Jacobians equal difference quotients of the right-hand side, term by term, in 1D and 2D",
          "[continuum][jacobian]") {
  // With the unreconstructed (upwind) scheme the analytic Jacobian is exact: fails if a term's
  // Jacobian misses a face, a boundary, the drag weight or a sign (continuum.solver.jacobian =
  // "analytic" would then slow Newton down or mislead the steady solver's linear solve).
  const auto lim = closures::builtin_intruder_limits(2.0);
  const Closure cl = Closure::tanh(lim.F_l0, lim.F_s0);
  std::vector<std::pair<std::string, Physics>> cases;
  {
    FlowSpec s;  // the shear layer with the measured drag's concentration weight
    s.kinematics = Kinematics::shear_layer;
    s.nz = 30;
    s.drag = Drag::measured;
    s.top_pressure = 471.0;
    s.measured_drag = {{closures::DragTerm::one, closures::DragTerm::c_l, closures::DragTerm::I}, {3.0, -2.0, 8.0}, {}};
    cases.emplace_back("shear layer, measured drag", build_physics(s, cl));
  }
  for (Kinematics k : {Kinematics::chute_2d, Kinematics::heap_2d}) {
    FlowSpec s;
    s.kinematics = k;
    s.terms = {Term::advection, Term::segregation, Term::diffusion};
    s.nx = 10;
    s.nz = 8;
    s.depth = k == Kinematics::heap_2d ? 0.02 : 0.03;
    s.length = 0.3;
    cases.emplace_back(kinematics_name(k), build_physics(s, cl));
  }
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (const auto& [name, phys] : cases) {
    const Operator m(phys, cl, Reconstruction::upwind);
    const int n = m.size();
    std::vector<double> c(static_cast<std::size_t>(n));
    for (double& v : c) v = u(rng);
    for (Term t : m.listed_terms()) {
      INFO(name << ", term " << static_cast<int>(t));
      DenseSink J(n);
      m.jacobian(c.data(), J, {t});
      double scale = 0.0, worst = 0.0;
      for (double v : J.a) scale = std::max(scale, std::fabs(v));
      REQUIRE(scale > 0.0);
      const double h = 1e-6;
      std::vector<double> up(static_cast<std::size_t>(n)), down(static_cast<std::size_t>(n));
      for (int j = 0; j < n; ++j) {
        std::vector<double> cp = c, cm = c;
        cp[static_cast<std::size_t>(j)] += h;
        cm[static_cast<std::size_t>(j)] -= h;
        m.rhs(cp.data(), up.data(), {t});
        m.rhs(cm.data(), down.data(), {t});
        for (int i = 0; i < n; ++i) {
          const double dq = (up[static_cast<std::size_t>(i)] - down[static_cast<std::size_t>(i)]) / (2.0 * h);
          worst = std::max(worst, std::fabs(dq - J.a[static_cast<std::size_t>(i) * n + j]));
        }
      }
      INFO("max |J - difference quotient| = " << worst << " of max |J| = " << scale);
      CHECK(worst <= 1e-6 * scale);
    }
  }
}

TEST_CASE("segregation index: 0 for a uniform field, 1 fully segregated, a weight counts as copies of a cell",
          "[continuum][index]") {
  using segflow::continuum::segregation_index;
  using segflow::continuum::weighted_segregation_index;
  // uniform: 0 to the rounding of the mean (the variance is taken about it in a second pass)
  for (double c : {0.1, 0.3, 0.5, 0.77})
    for (int n : {3, 7, 100}) {
      const std::vector<double> uniform(static_cast<std::size_t>(n), c);
      CHECK(segregation_index(uniform.data(), n) == Approx(0.0).margin(1e-14));
    }
  // all large above, all small below, any split: S = 1
  const std::vector<double> split{0.0, 0.0, 0.0, 1.0};
  CHECK(segregation_index(split.data(), 4) == Approx(1.0).epsilon(1e-14));
  // a cell of weight 2 is two copies of it
  const std::vector<double> c{0.1, 0.4, 0.9}, copies{0.1, 0.4, 0.4, 0.9};
  CHECK(weighted_segregation_index({1.0, 2.0, 1.0}, c) == Approx(segregation_index(copies.data(), 4)).epsilon(1e-14));
  // hand value: c = 0.2, 0.6 equally weighted: mean 0.4, variance 0.04, S = sqrt(0.04 / 0.24)
  CHECK(weighted_segregation_index({1.0, 1.0}, {0.2, 0.6}) == Approx(std::sqrt(0.04 / 0.24)).epsilon(1e-14));
  // no weight, or a pure species: 0
  CHECK(weighted_segregation_index({0.0, 0.0}, {0.2, 0.6}) == 0.0);
  CHECK(weighted_segregation_index({1.0, 1.0}, {1.0, 1.0}) == 0.0);
}
