// The rotating tumbler: its velocity field is divergence free cell by cell and carries nothing
// through the drum's wall; mass stays to round-off over many revolutions; solid-body rotation alone
// brings a pattern back after one revolution, more closely on a finer grid; and the steady state
// puts the small grains in the core.
#include <catch2/catch.hpp>
#include <cmath>

#include "closures/intruder.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"

using namespace segflow;
using namespace segflow::continuum;

namespace {

FlowSpec drum(int nx, int nz, double fill = 0.5) {
  FlowSpec s;
  s.kinematics = Kinematics::tumbler_2d;
  s.terms = {Term::advection, Term::segregation, Term::diffusion};
  s.nx = nx;
  s.nz = nz;
  s.drum_radius = 0.1;
  s.drum_fill = fill;
  s.rotation_rate = 0.5;
  s.layer_thickness = 0.02;
  return s;
}

double max_cell_divergence(const Physics& p) {
  const Grid& g = p.grid;
  double worst = 0.0, scale = 0.0;
  for (double u : p.u_x) scale = std::max(scale, std::fabs(u) / g.dx());
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      const double du = p.u_x[static_cast<std::size_t>(g.index(i + 1, j))] - p.u_x[static_cast<std::size_t>(g.index(i, j))];
      const std::size_t f = static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1) + static_cast<std::size_t>(j);
      const double dw = p.w_z[f + 1] - p.w_z[f];
      worst = std::max(worst, std::fabs(du / g.dx() + dw / g.dz()));
    }
  return worst / scale;
}

}  // namespace

TEST_CASE("tumbler: the layer's kinematics follow from the flux balance", "[continuum][tumbler]") {
  // half full: h_s = 0, L = R, delta(x) = delta_0 sqrt(1 - x^2 / R^2), gammadot = omega (R^2/delta_0^2 - 1)
  const TumblerLayer t = tumbler_layer(drum(40, 20));
  CHECK(t.surface == Approx(0.0).margin(1e-12));
  CHECK(t.shear_rate == Approx(0.5 * (0.01 / 0.0004 - 1.0)));
  CHECK(t.thickness(0.0) == Approx(0.02));
  CHECK(t.thickness(0.06) == Approx(0.02 * std::sqrt(1.0 - 0.36)));
  CHECK(t.thickness(0.1) == 0.0);
  // the layer carries what the bed feeds it: gammadot delta^2 / 2 = omega (L^2 - x^2 - delta^2) / 2 at h_s = 0
  for (double x : {0.0, 0.03, 0.07}) {
    const double d = t.thickness(x);
    CHECK(t.shear_rate * d * d == Approx(0.5 * (0.01 - x * x - d * d)));
  }
  // a third full: the surface lies below the centre, its area below is a third of the drum's
  const double h = tumbler_surface_height(0.1, 1.0 / 3.0);
  CHECK(h < 0.0);
  CHECK(0.01 * (M_PI - std::acos(h / 0.1)) + h * std::sqrt(0.01 - h * h) == Approx(M_PI * 0.01 / 3.0));
}

TEST_CASE("tumbler: divergence free in every cell, nothing through the wall", "[continuum][tumbler]") {
  const closures::Closure lin = closures::Closure::linear(0.3);
  for (double fill : {0.5, 0.3, 1.0}) {
    INFO("fill " << fill);
    const Physics p = build_physics(drum(60, fill < 1.0 ? 30 : 60, fill), lin);
    CHECK(max_cell_divergence(p) < 1e-12);
    CHECK(Operator(p, lin, Reconstruction::vanleer).closed_domain());
    // inactive cells lie outside the drum and exchange nothing
    std::size_t inactive = 0;
    for (std::uint8_t a : p.active) inactive += a ? 0 : 1;
    CHECK(inactive > 0);
  }
}

TEST_CASE("tumbler: mass to round-off over ten revolutions, c stays in [0, 1]", "[continuum][tumbler]") {
  const auto lim = closures::builtin_intruder_limits(2.0);
  const closures::Closure tanh2 = closures::Closure::tanh(lim.F_l0, lim.F_s0);
  const Operator m(build_physics(drum(40, 20), tanh2), tanh2, Reconstruction::vanleer);
  RunPlan plan;
  const double T = 2.0 * M_PI / 0.5;
  for (int k = 1; k <= 10; ++k) plan.output_times.push_back(k * T);
  const Trajectory tr = integrate(m, Numerics{}, initial_field(m.physics(), InitialState::uniform, 0.5), plan);
  CHECK(tr.mass_drift <= 1e-12);
  for (const auto& f : tr.fields)
    for (double c : f) {
      REQUIRE(std::isfinite(c));
      CHECK(c >= -1e-7);
      CHECK(c <= 1.0 + 1e-7);
    }
}

TEST_CASE("tumbler: solid-body rotation returns a pattern after one revolution, closer on a finer grid",
          "[continuum][tumbler]") {
  const closures::Closure lin = closures::Closure::linear(0.3);
  auto error_after_one_turn = [&](int n) {
    FlowSpec s = drum(n, n, 1.0);  // a full drum: the whole bed turns, nothing segregates
    s.terms = {Term::advection};
    const Operator m(build_physics(s, lin), lin, Reconstruction::vanleer);
    const Grid& g = m.physics().grid;
    std::vector<double> c0(static_cast<std::size_t>(g.cells()), 0.0);
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.nz; ++j) {
        const double x = g.xc(i) - 0.1, z = g.zc(j), r2 = (x - 0.04) * (x - 0.04) + z * z;
        if (m.physics().is_active(g.index(i, j))) c0[static_cast<std::size_t>(g.index(i, j))] = std::exp(-r2 / (2 * 0.015 * 0.015));
      }
    Numerics num;
    num.rtol = 1e-7;
    num.atol = 1e-11;
    RunPlan plan;
    plan.output_times = {2.0 * M_PI / 0.5};
    const Trajectory tr = integrate(m, num, c0, plan);
    double e = 0.0, norm = 0.0;
    for (std::size_t k = 0; k < c0.size(); ++k) {
      e += std::fabs(tr.fields.back()[k] - c0[k]);
      norm += c0[k];
    }
    return e / norm;
  };
  const double coarse = error_after_one_turn(32), fine = error_after_one_turn(64);
  INFO("L1 error after one revolution: " << coarse << " (32 x 32), " << fine << " (64 x 64)");
  CHECK(fine < coarse / 1.8);  // limited second order: between 2 (smooth) and 1 (at the limiter)
  CHECK(fine < 0.15);
}

TEST_CASE("tumbler: at steady state the small grains form the core", "[continuum][tumbler]") {
  const auto lim = closures::builtin_intruder_limits(2.0);
  const closures::Closure tanh2 = closures::Closure::tanh(lim.F_l0, lim.F_s0);
  const Operator m(build_physics(drum(40, 20), tanh2), tanh2, Reconstruction::vanleer);
  Numerics num;
  num.steady_method = SteadyMethod::newton;
  RunPlan plan;
  plan.until_steady = true;
  plan.t_max = 1e5;
  const Trajectory tr = integrate(m, num, initial_field(m.physics(), InitialState::uniform, 0.5), plan);
  REQUIRE(tr.steady);
  const Grid& g = m.physics().grid;
  double core = 0.0, outer = 0.0, nc = 0.0, no = 0.0;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      if (!m.physics().is_active(g.index(i, j))) continue;
      const double r = std::hypot(g.xc(i) - 0.1, g.zc(j)), c = tr.fields.back()[static_cast<std::size_t>(g.index(i, j))];
      if (r < 0.03) core += c, nc += 1.0;
      if (r > 0.07) outer += c, no += 1.0;
    }
  INFO("c_l in the core " << core / nc << ", near the wall " << outer / no);
  CHECK(core / nc < 0.35);   // small-rich core
  CHECK(outer / no > 0.65);  // large-rich periphery
  CHECK(domain_segregation_index(m.physics(), tr.fields.back()) > 0.5);
  CHECK(tr.mass_drift <= 1e-12);
}
