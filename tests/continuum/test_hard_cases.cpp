// Hard cases stay bounded, conservative, NaN-free and inside a step budget: extreme
// Peclet numbers, pure initial layers, near-pure mixtures, size ratios at both ends, vanishing
// shear rate (the heap tail), and tolerances from loose to tight.
#include <catch2/catch.hpp>
#include <cmath>

#include "closures/intruder.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"

using namespace segflow;
using namespace segflow::continuum;
using closures::Closure;

namespace {

struct HardCase {
  std::string name;
  FlowSpec spec;
  Closure closure;
  InitialState initial = InitialState::uniform;
  double rtol = 1e-6;
  Integrator integrator = Integrator::bdf;
  long step_budget = 20000;
  SteadyMethod steady = SteadyMethod::march;
};

FlowSpec column(double h_over_lambda) {
  // Linear closure B = 0.3 with constant K and D: lambda = D / (K B).
  FlowSpec s;
  s.kinematics = Kinematics::shear_layer;
  s.nz = 200;
  s.depth = 0.05;
  s.drag = Drag::constant;
  s.K = 1e-3;
  s.diffusion_from_shear = false;
  s.D = s.K * 0.3 * s.depth / h_over_lambda;
  return s;
}

void check_case(const HardCase& hc) {
  INFO(hc.name);
  Operator m(build_physics(hc.spec, hc.closure), hc.closure, Reconstruction::vanleer);
  Numerics num;
  num.integrator = hc.integrator;
  num.rtol = hc.rtol;
  num.atol = std::min(1e-10, 1e-4 * hc.rtol) * std::max(1e-6, std::min(hc.spec.c_mean, 1.0));
  num.max_steps = hc.step_budget;
  num.steady_method = hc.steady;
  RunPlan plan;
  plan.until_steady = true;
  plan.t_max = 200.0 * characteristic_time(m) + 1e3;
  const auto c0 = initial_field(m.physics().grid, hc.initial, hc.spec.c_mean);
  Trajectory tr;
  REQUIRE_NOTHROW(tr = integrate(m, num, c0, plan));
  CHECK(tr.stats.steps <= hc.step_budget);
  if (!is_two_dimensional(hc.spec.kinematics)) CHECK(tr.mass_drift <= 1e-12);
  double low = 0.0, high = 1.0;
  for (const auto& f : tr.fields)
    for (double c : f) {
      REQUIRE(std::isfinite(c));
      low = std::min(low, c);
      high = std::max(high, c);
    }
  // the steady solver finds these steady states itself, without falling back to the march
  if (hc.steady == SteadyMethod::newton) {
    INFO("method: " << tr.method);
    CHECK(tr.method == "newton");
    CHECK(tr.steady);
  }
  INFO("steps " << tr.stats.steps << ", c in [" << low << ", 1 + " << high - 1.0 << "], mass drift " << tr.mass_drift);
  // The semi-discrete scheme is bounded; the time integration stays inside [0, 1] to its absolute
  // error level (symmetric error weights). Worst measured: -7e-9 (R = 4, volume-weighted).
  CHECK(low >= -1e-7);
  CHECK(high <= 1.0 + 1e-7);
}

}  // namespace

TEST_CASE("hard cases: bounded, conservative, NaN-free, inside a step budget", "[continuum][hard]") {
  const auto lim2 = closures::builtin_intruder_limits(2.0);
  const Closure lin = Closure::linear(0.3);
  const Closure tanh2 = Closure::tanh(lim2.F_l0, lim2.F_s0);
  std::vector<HardCase> cases;
  cases.push_back({"h/lambda = 1e4 (boundary layers of 1/50 cell)", column(1e4), lin});
  cases.push_back({"h/lambda = 20", column(20), lin});
  cases.push_back({"pure layers, large on the bottom", column(20), tanh2, InitialState::large_bottom});
  cases.push_back({"pure layers, large on top (already segregated)", column(20), tanh2, InitialState::large_top});
  {
    FlowSpec s = column(20);
    s.c_mean = 1e-6;
    cases.push_back({"mean concentration 1e-6", s, tanh2});
    s.c_mean = 1.0 - 1e-6;
    cases.push_back({"mean concentration 1 - 1e-6", s, tanh2});
  }
  {
    const auto lim = closures::builtin_intruder_limits(1.01);
    FlowSpec s = column(20);
    s.size_ratio = 1.01;
    cases.push_back({"R = 1.01, tanh", s, Closure::tanh(lim.F_l0, lim.F_s0)});
    s.size_ratio = 4.0;
    cases.push_back({"R = 4, volume-weighted (F_l0 = 64)", s, Closure::volume_weighted(4.0)});
    cases.push_back({"R = 4, size-weighted", s, Closure::size_weighted(4.0)});
  }
  {
    FlowSpec s;
    s.kinematics = Kinematics::chute_periodic;  // gammadot -> 0 at the free surface
    s.nz = 100;
    s.drag = Drag::lueptow;
    cases.push_back({"periodic chute, gammadot -> 0 at the surface", s, tanh2});
  }
  {
    FlowSpec s;
    s.kinematics = Kinematics::chute_periodic;  // mu(I) drag: p -> 0 and gammadot -> 0 at the surface
    s.nz = 100;
    s.drag = Drag::mu_I;
    cases.push_back({"periodic chute, mu(I) drag", s, tanh2});
  }
  {
    FlowSpec s;
    s.kinematics = Kinematics::heap_2d;  // gammadot -> 0 at the end wall and with depth
    s.nx = 40;
    s.nz = 16;
    s.depth = 0.02;
    s.length = 0.5;
    s.terms = {Term::advection, Term::segregation, Term::diffusion};
    cases.push_back({"heap tail, gammadot -> 0", s, tanh2});
  }
  cases.push_back({"rtol 1e-2", column(20), tanh2, InitialState::uniform, 1e-2});
  cases.push_back({"rtol 1e-10", column(20), tanh2, InitialState::uniform, 1e-10, Integrator::bdf, 100000});
  cases.push_back({"rtol 1e-2, IMEX", column(20), tanh2, InitialState::uniform, 1e-2, Integrator::imex});
  for (const HardCase& hc : cases) check_case(hc);
  // the same cases solved for the steady state directly (the integrator and rtol do not apply)
  for (HardCase hc : cases) {
    if (hc.integrator != Integrator::bdf || hc.rtol != 1e-6) continue;
    hc.name += " [newton]";
    hc.steady = SteadyMethod::newton;
    check_case(hc);
  }
}
