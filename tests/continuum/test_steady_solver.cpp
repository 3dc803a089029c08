// The steady solver against the time march: on every shipped steady case the two reach the same
// field to the march's own accuracy, and as both tolerances tighten they converge together; it
// keeps a closed domain's mass to round-off, reports KINSOL's counts, and falls back to the march
// (saying so) when it stalls. "Closed" is one definition: a column with flow through its top face
// is open.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

#include "continuum/scene_setup.hpp"
#include "io/closure_setup.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"
#include "io/scene_options.hpp"

using namespace segflow;
using namespace segflow::continuum;

namespace {

// One shipped case with its tanh closure (and extra --set overrides), solved with its numerics as
// `tweak` leaves them.
Trajectory solve_case(const std::string& case_file, std::vector<std::string> overrides,
                      const std::function<void(Numerics&)>& tweak = {}) {
  io::SceneOptions opt;
  opt.scene_path = std::string(SEGFLOW_SOURCE_DIR) + "/cases/" + case_file;
  overrides.push_back("closure.models=[\"tanh\"]");
  opt.overrides = overrides;
  const io::Scene scene = io::load_scene(opt);
  const io::ClosureSetup cs = io::closures_from_scene(scene, "");
  const ContinuumSetup setup = continuum_from_scene(scene);
  const closures::Closure& cl = cs.closures.front();
  const Operator m(build_physics(setup.flow, cl), cl, setup.numerics.reconstruction);
  Numerics num = setup.numerics;
  if (tweak) tweak(num);
  return integrate(m, num, initial_field(m.physics(), setup.initial, setup.flow.c_mean), setup.plan);
}

struct Solved {
  Trajectory newton, march;
};

Solved solve_both(const std::string& case_file, const std::vector<std::string>& overrides = {}) {
  return {solve_case(case_file, overrides, [](Numerics& n) { n.steady_method = SteadyMethod::newton; }),
          solve_case(case_file, overrides, [](Numerics& n) { n.steady_method = SteadyMethod::march; })};
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) e = std::max(e, std::fabs(a[k] - b[k]));
  return e;
}

}  // namespace

TEST_CASE("steady solver: the march's answer on every shipped steady case", "[continuum][steady]") {
  for (const char* file : {"shear_layer_1d.toml", "chute_1d.toml", "chute_2d.toml", "heap_2d.toml", "tumbler_2d.toml"}) {
    INFO(file);
    // the tumbler on a coarser grid: its march follows ~20 000 steps of the transient
    const bool tumbler = std::string(file) == "tumbler_2d.toml";
    const Solved s = solve_both(file, tumbler ? std::vector<std::string>{"continuum.solver.cells_x=40", "continuum.solver.cells_z=20"}
                                              : std::vector<std::string>{});
    REQUIRE(s.newton.method == "newton");
    CHECK(s.newton.steady);
    // the march stops at rtol 1e-6 accuracy (measured differences 1e-8 to 2e-6; the tumbler 7e-6)
    CHECK(max_diff(s.newton.fields.back(), s.march.fields.back()) <= 1e-5);
    // KINSOL's counts are kept: pseudo steps, Newton and linear iterations
    CHECK(s.newton.pseudo_steps >= 1);
    CHECK(s.newton.stats.nonlin_iters >= s.newton.pseudo_steps);
    CHECK(s.newton.stats.lin_iters >= 1);
    CHECK_THAT(s.newton.stats.table, Catch::Contains("Newton iterations"));
    CHECK(s.newton.mass_drift <= 1e-13);  // closed domains to round-off (open ones report 0 here)
    // The heap's deposit front raises d for ~15 pseudo steps that Newton solves in 3 iterations
    // each: the easy-step growth takes it through in 18 pseudo steps (measured), the distance rule
    // alone held dtau there and took 34. The margin is for other libms' last bits.
    if (std::string(file) == "heap_2d.toml") CHECK(s.newton.pseudo_steps <= 24);
  }
}

TEST_CASE("steady solver: the tumbler converges whatever the last bits of its input", "[continuum][steady]") {
  // The rotation rate scaled by 1 + k 1e-9: draws (k = 5, 7, 8) that took 272 and 284 pseudo steps
  // and one that stalled into the march (368 s) while failed full-step solves were thrown away
  // (docs/performance.md, the tumbler's cost is a distribution).
  const auto newton = [](Numerics& n) { n.steady_method = SteadyMethod::newton; };
  const Trajectory base = solve_case("tumbler_2d.toml", {}, newton);
  REQUIRE(base.method == "newton");
  for (const char* w : {"0.5000000025", "0.5000000035", "0.500000004"}) {
    INFO("rotation rate " << w);
    const Trajectory tr = solve_case("tumbler_2d.toml", {std::string("continuum.rotation_rate=") + w}, newton);
    REQUIRE(tr.method == "newton");
    // measured 23, 25 and 25 (the shipped draw: 22; all nine draws of the ensemble 22 to 42); the
    // solver that threw short solves away took 272, 284 and stalled. Other libms give other
    // draws, hence the margin.
    CHECK(tr.pseudo_steps <= 100);
    // the same steady state to what the tolerance on |L_k| / |J_kk| leaves in the drum's slowly
    // relaxing bed: measured 5e-5 to 8e-5 between draws
    CHECK(max_diff(tr.fields.back(), base.fields.back()) <= 2e-4);
  }
}

TEST_CASE("steady solver and march converge together as their tolerances tighten", "[continuum][steady]") {
  const Solved s = solve_both("shear_layer_1d.toml", {"continuum.solver.rtol=1e-10", "continuum.solver.atol=1e-14",
                                                       "continuum.solver.steady_tol=1e-12"});
  const double d = max_diff(s.newton.fields.back(), s.march.fields.back());
  INFO("max |c_newton - c_march| = " << d);
  CHECK(d <= 1e-9);  // measured 6e-12; 8e-7 at the default rtol 1e-6
}

TEST_CASE("steady solver: a stall falls back to the march, and says so", "[continuum][steady]") {
  const Solved s = solve_both("shear_layer_1d.toml", {"continuum.solver.steady_tol=1e-10"});
  REQUIRE(s.newton.method == "newton");
  // the same case with a budget of one pseudo step cannot converge: the march takes over from c0
  const Trajectory tr = solve_case("shear_layer_1d.toml", {"continuum.solver.steady_tol=1e-10"}, [](Numerics& n) {
    n.steady_method = SteadyMethod::newton;
    n.max_pseudo_steps = 1;
  });
  CHECK_THAT(tr.method, Catch::StartsWith("march after newton stalled"));
  CHECK(tr.steady);
  CHECK(tr.fields.size() > 2);  // a real trajectory in physical time
  CHECK(max_diff(tr.fields.back(), s.newton.fields.back()) <= 1e-5);
}

TEST_CASE("a closed domain is one definition: flow through a boundary face opens it", "[continuum][steady]") {
  const closures::Closure lin = closures::Closure::linear(0.3);
  FlowSpec s;
  s.kinematics = Kinematics::shear_layer;
  s.nz = 20;
  Physics p = build_physics(s, lin);
  CHECK(Operator(p, lin, Reconstruction::vanleer).closed_domain());
  // the same column with advection and an outflow through its top face
  p.terms[static_cast<int>(Term::advection)] = true;
  p.w_z.assign(static_cast<std::size_t>(s.nz + 1), 0.0);
  CHECK(Operator(p, lin, Reconstruction::vanleer).closed_domain());  // a velocity of zero carries nothing
  p.w_z.back() = 1e-4;
  const Operator open(p, lin, Reconstruction::vanleer);
  CHECK_FALSE(open.closed_domain());
  // ... and it is integrated as open: no mass drift claimed, the boundary flux measured instead
  // ... and it is integrated as open: its mass changes by what crosses the boundary, the integral
  // of boundary_inflow_rate over time (trapezoid over fine outputs); fails if the outflow face
  // carried a different flux in the residual than the balance says, or none
  Numerics num;
  num.rtol = 1e-9;
  num.atol = 1e-12;
  RunPlan plan;
  for (int k = 1; k <= 200; ++k) plan.output_times.push_back(0.005 * k);
  const Trajectory tr = integrate(open, num, std::vector<double>(static_cast<std::size_t>(s.nz), 0.5), plan);
  double inflow = 0.0;
  for (std::size_t k = 1; k < tr.times.size(); ++k)
    inflow += 0.5 * (tr.times[k] - tr.times[k - 1]) *
              (open.boundary_inflow_rate(tr.fields[k - 1].data()) + open.boundary_inflow_rate(tr.fields[k].data()));
  const double change = tr.mass.back() - tr.mass.front();
  INFO("mass change " << change << ", integrated boundary inflow " << inflow);
  CHECK(std::fabs(inflow) > 1e-4 * std::fabs(tr.mass.front()));  // something did leave
  CHECK(change == Approx(inflow).epsilon(1e-4));
}

TEST_CASE("a looser tolerance is never the slower one: explicit steps held to their stability limit",
          "[continuum][tolerance]") {
  // the march to steady state with the explicit integrators; step counts, not times
  auto steps = [](const char* file, const char* integrator, const char* rtol) {
    const Trajectory tr = solve_case(file, {std::string("continuum.solver.integrator=") + integrator,
                                            std::string("continuum.solver.rtol=") + rtol,
                                            "continuum.solver.steady_method=march"});
    INFO(file << ", " << integrator << ", rtol " << rtol << ": " << tr.stats.steps << " steps, "
              << tr.stats.err_test_fails << " failed error tests, t = " << tr.times.back());
    CHECK(tr.steady);
    return tr.stats.steps;
  };
  for (const char* file : {"chute_1d.toml", "shear_layer_1d.toml"})
    for (const char* integrator : {"imex", "erk"}) {
      INFO(file << ", " << integrator);
      // without the limit IMEX on the chute took 30 091 steps at 1e-4 against 1 609 at 1e-6, ERK on
      // the shear layer 24 301 against 3 092; with it 1 189 / 2 229 and 4 857 / 4 414 (an explicit
      // march is stability-bound: both tolerances take about the same steps)
      const long loose = steps(file, integrator, "1e-4"), tight = steps(file, integrator, "1e-6");
      CHECK(static_cast<double>(loose) <= 1.2 * static_cast<double>(tight));
    }
}

TEST_CASE("IMEX: the scene chooses the implicit terms, every split reaches the same steady state",
          "[continuum][imex]") {
  auto final_field = [](const std::vector<std::string>& overrides) {
    const Trajectory tr = solve_case("chute_1d.toml", overrides);
    REQUIRE(tr.steady);
    return tr.fields.back();
  };
  const auto bdf = final_field({});
  for (const char* split : {"[\"diffusion\"]", "[\"segregation\"]", "[\"diffusion\", \"segregation\"]"}) {
    INFO("implicit " << split);
    const auto imex = final_field({"continuum.solver.integrator=imex", std::string("continuum.solver.implicit_terms=") + split});
    CHECK(max_diff(imex, bdf) <= 1e-5);
  }
  // a term the scene does not list cannot be implicit
  io::SceneOptions bad;
  bad.scene_path = std::string(SEGFLOW_SOURCE_DIR) + "/cases/chute_1d.toml";
  bad.overrides = {"continuum.solver.implicit_terms=[\"advection\"]"};
  CHECK_THROWS_WITH(continuum_from_scene(io::load_scene(bad)),
                    Catch::Contains("continuum.solver.implicit_terms") && Catch::Contains("does not list"));
}
