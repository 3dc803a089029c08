// Uncertainty bands (continuum/sensitivity.hpp) against independent methods: CVODES' forward
// sensitivities against difference quotients of two solves; the steady state's linear solve
// against both; first-order propagation exact for a response linear in the parameters; a Monte
// Carlo ensemble drawn from the covariance agreeing with the band where the response is
// near-linear; no band without a covariance.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "continuum/scene_setup.hpp"
#include "io/closure_setup.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"
#include "continuum/sensitivity.hpp"
#include "io/h5.hpp"
#include "io/scene_options.hpp"
#include "tests/support.hpp"

using namespace segflow;
using segflow::testing::max_abs_of;
using namespace segflow::continuum;

namespace {

const std::string kClosure = std::string(SEGFLOW_SOURCE_DIR) + "/calibrate/data/closure_R2.toml";

struct Case {
  ContinuumSetup setup;
  UncertainModel model;
  closures::Closure closure = closures::Closure::monodisperse();
};

// The 1D chute with the fitted tanh closure and an uncertain segregation length, on a coarse grid.
Case chute(std::vector<std::string> overrides) {
  io::SceneOptions opt;
  opt.scene_path = std::string(SEGFLOW_SOURCE_DIR) + "/cases/chute_1d.toml";
  overrides.insert(overrides.end(), {"closure.models=[\"tanh\"]", "continuum.solver.cells_z=40",
                                     "continuum.lueptow_coefficient_error=0.03"});
  opt.overrides = overrides;
  const io::Scene scene = io::load_scene(opt);
  const io::ClosureSetup cs = io::closures_from_scene(scene, kClosure);
  Case c{continuum_from_scene(scene), {}, cs.closures.front()};
  c.model = uncertain_model(c.setup, c.closure, cs.covariance.front());
  return c;
}

std::vector<double> c0_of(const Operator& m, const Case& c) { return initial_field(m.physics(), c.setup.initial, c.setup.flow.c_mean); }

}  // namespace

TEST_CASE("sensitivities: CVODES against difference quotients of two solves", "[continuum][uncertainty]") {
  Case c = chute({"continuum.solver.mode=\"transient\"", "continuum.solver.end_time=4.0", "continuum.solver.outputs=4"});
  c.setup.numerics.rtol = 1e-9;
  c.setup.numerics.atol = 1e-12;
  const ParameterSet& P = c.model.parameters;
  REQUIRE(P.names == std::vector<std::string>{"F_l0", "F_s0", "lueptow_coefficient"});
  const Operator m = c.model.factory(P.values);
  const ParameterPerturbations pert(c.model.factory, P);
  RunPlan plan = c.setup.plan;
  plan.sensitivities = &pert;
  const Trajectory tr = integrate(m, c.setup.numerics, c0_of(m, c), plan);
  REQUIRE(tr.sensitivities.size() == tr.fields.size());
  for (std::size_t i = 0; i < P.size(); ++i) {
    INFO(P.names[i]);
    const double d = 0.01 * P.sigma(i);  // O(d^2) truncation, O(rtol / d) from the two solves
    std::vector<double> p = P.values;
    p[i] += d;
    const Trajectory up = integrate(c.model.factory(p), c.setup.numerics, c0_of(m, c), c.setup.plan);
    p[i] = P.values[i] - d;
    const Trajectory down = integrate(c.model.factory(p), c.setup.numerics, c0_of(m, c), c.setup.plan);
    for (std::size_t t = 1; t < tr.fields.size(); ++t) {
      std::vector<double> dq(up.fields[t].size()), err(dq.size());
      for (std::size_t k = 0; k < dq.size(); ++k) {
        dq[k] = (up.fields[t][k] - down.fields[t][k]) / (2.0 * d);
        err[k] = tr.sensitivities[t][i][k] - dq[k];
      }
      INFO("t = " << tr.times[t] << ", max |dc/dp| = " << max_abs_of(dq));
      CHECK(max_abs_of(dq) > 1e-3);
      CHECK(max_abs_of(err) <= 2e-3 * max_abs_of(dq));
    }
  }
}

TEST_CASE("sensitivities: the steady state's linear solve agrees with CVODES and keeps the mass",
          "[continuum][uncertainty][steady]") {
  Case c = chute({});
  c.setup.numerics.rtol = 1e-9;
  c.setup.numerics.atol = 1e-12;
  c.setup.numerics.steady_tol = 1e-11;
  const ParameterSet& P = c.model.parameters;
  const Operator m = c.model.factory(P.values);
  const ParameterPerturbations pert(c.model.factory, P);
  RunPlan plan = c.setup.plan;
  plan.sensitivities = &pert;
  Numerics march = c.setup.numerics, newton = c.setup.numerics;
  march.steady_method = SteadyMethod::march;
  newton.steady_method = SteadyMethod::newton;
  const Trajectory a = integrate(m, march, c0_of(m, c), plan);
  const Trajectory b = integrate(m, newton, c0_of(m, c), plan);
  REQUIRE(a.steady);
  REQUIRE(b.method == "newton");
  for (std::size_t i = 0; i < P.size(); ++i) {
    INFO(P.names[i]);
    const auto& sa = a.sensitivities.back()[i];
    const auto& sb = b.sensitivities.back()[i];
    std::vector<double> d(sa.size());
    double mass = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      d[k] = sa[k] - sb[k];
      mass += sb[k];
    }
    CHECK(max_abs_of(sb) > 1e-3);
    CHECK(max_abs_of(d) <= 1e-4 * max_abs_of(sb));
    CHECK(std::fabs(mass) <= 1e-10 * max_abs_of(sb) * static_cast<double>(d.size()));  // the closed column's mass is fixed
  }
}

TEST_CASE("sensitivities: the tangent is exact for a right-hand side linear in the state and the parameter",
          "[continuum][uncertainty]") {
  // pure diffusion with a constant D = p: f = p L c, so J s + df/dp = p L s + L c exactly
  Physics ph;
  ph.grid.nz = 12;
  ph.grid.depth = 0.01;
  ph.terms[static_cast<int>(Term::diffusion)] = true;
  auto factory = [ph](const std::vector<double>& p) {
    Physics q = ph;
    q.D_z.assign(static_cast<std::size_t>(q.grid.nz + 1), p[0]);
    return Operator(q, closures::Closure::monodisperse(), Reconstruction::upwind);
  };
  ParameterSet P;
  P.add_independent("D", 2e-6, 5e-7);
  const ParameterPerturbations pert(factory, P);
  std::vector<double> c(12), s(12), out(12), Lc(12), Ls(12);
  for (int k = 0; k < 12; ++k) {
    c[static_cast<std::size_t>(k)] = 0.5 + 0.4 * std::sin(0.7 * k);
    s[static_cast<std::size_t>(k)] = std::cos(1.3 * k) * 1e4;
  }
  const Operator unit = factory({1.0});
  unit.rhs(c.data(), Lc.data());
  unit.rhs(s.data(), Ls.data());
  pert.tangent(0, c.data(), s.data(), out.data());
  for (std::size_t k = 0; k < 12; ++k) CHECK(out[k] == Approx(2e-6 * Ls[k] + Lc[k]).epsilon(1e-9).margin(1e-12));
}

TEST_CASE("uncertainty: first-order propagation is exact for a linear response", "[continuum][uncertainty]") {
  // y = w^T S p: var y = (S^T w)^T Sigma (S^T w) whatever Sigma is, and the sampler's draws
  // reproduce Sigma (Monte Carlo, 40 000 draws: relative error ~ 1 %).
  ParameterSet P;
  P.names = {"a", "b"};
  P.values = {1.5, 0.2};
  P.covariance = {0.04, -0.018, -0.018, 0.01};  // correlation -0.9
  const std::vector<std::vector<double>> sens = {{1.0, 2.0, -1.0}, {0.5, -3.0, 4.0}};
  const auto sd = standard_deviation(sens, P);
  for (std::size_t k = 0; k < 3; ++k) {
    const double a = sens[0][k], b = sens[1][k];
    CHECK(sd[k] == Approx(std::sqrt(a * a * 0.04 + 2 * a * b * -0.018 + b * b * 0.01)).epsilon(1e-12));
  }
  // a linear output of the field: its gradient by central differences is exact
  const std::vector<double> w = {0.3, -0.2, 0.7};
  auto y = [&](const std::vector<double>& c) { return w[0] * c[0] + w[1] * c[1] + w[2] * c[2]; };
  const auto g = output_gradient(y, {0.1, 0.5, 0.9}, sens);
  CHECK(g[0] == Approx(0.3 * 1.0 - 0.2 * 2.0 - 0.7).epsilon(1e-8));
  CHECK(g[1] == Approx(0.3 * 0.5 + 0.6 + 2.8).epsilon(1e-8));
  const ParameterSampler sampler(P);
  std::mt19937_64 rng(7);
  double sy = 0.0, sy2 = 0.0;
  const int n = 40000;
  for (int r = 0; r < n; ++r) {
    const auto p = sampler.draw(rng);
    const double v = g[0] * (p[0] - P.values[0]) + g[1] * (p[1] - P.values[1]);
    sy += v;
    sy2 += v * v;
  }
  const double mc = std::sqrt(sy2 / n - (sy / n) * (sy / n));
  CHECK(mc == Approx(standard_deviation(g, P)).epsilon(0.03));
  // a singular covariance (b fixed by a) is drawn without complaint; an indefinite one is refused
  P.covariance = {0.04, 0.02, 0.02, 0.01};
  CHECK_NOTHROW(ParameterSampler(P));
  P.covariance = {0.04, 0.03, 0.03, 0.01};
  CHECK_THROWS_AS(ParameterSampler(P), std::invalid_argument);
}

TEST_CASE("uncertainty: Monte Carlo draws agree with the first-order band where the response is near-linear",
          "[continuum][uncertainty]") {
  // The same draws give the solves' spread and the band's linear prediction of it, so the
  // comparison carries no sampling noise: what differs is the response's nonlinearity alone.
  Case c = chute({});
  const ParameterSet& P = c.model.parameters;
  const Operator m = c.model.factory(P.values);
  const ParameterPerturbations pert(c.model.factory, P);
  RunPlan plan = c.setup.plan;
  plan.sensitivities = &pert;
  const Trajectory base = integrate(m, c.setup.numerics, c0_of(m, c), plan);
  const auto& S = base.sensitivities.back();
  const ParameterSampler sampler(P);
  std::mt19937_64 rng(3);
  const std::size_t n = base.fields.back().size();
  std::vector<double> nl2(n, 0.0), lin2(n, 0.0);
  // antithetic pairs p_hat +- dp: the odd moments of the draws cancel, so a small quadratic part of
  // the response cannot masquerade as a disagreement through sum(d^3) != 0
  const int draws = 40;
  std::vector<double> p;
  for (int r = 0; r < draws; ++r) {
    if (r % 2 == 0) {
      p = sampler.draw(rng);
    } else {
      for (std::size_t i = 0; i < P.size(); ++i) p[i] = 2.0 * P.values[i] - p[i];
    }
    const Trajectory t = integrate(c.model.factory(p), c.setup.numerics, c0_of(m, c), c.setup.plan);
    for (std::size_t k = 0; k < n; ++k) {
      double lin = 0.0;
      for (std::size_t i = 0; i < P.size(); ++i) lin += S[i][k] * (p[i] - P.values[i]);
      const double dn = t.fields.back()[k] - base.fields.back()[k];
      nl2[k] += dn * dn;
      lin2[k] += lin * lin;
    }
  }
  // Where the response is near-linear is judged independently, from solves one sigma either side
  // along each parameter: the curvature kappa_i = c(p + sigma_i e_i) + c(p - sigma_i e_i) - 2 c(p)
  // against the linear change sigma_i |s_i| (r = max_i |kappa_i| / (sigma_i |s_i|); a log-normal
  // response c = exp(a d) has spread / band ~ 1 + 0.75 r^2). Where r <= 0.2 the ensemble's spread
  // matches the band within 10 % (measured: the interface, c ~ 0.1 to 0.9, within 6 %); in the
  // exponential tails (c ~ exp(-z / l), l set by the parameters) r exceeds 0.5 and the first-order
  // band is smaller than the spread (measured 1.3x to 2.2x at c ~ 1e-3).
  std::vector<double> r(n, 0.0);
  for (std::size_t i = 0; i < P.size(); ++i) {
    p = P.values;
    p[i] += P.sigma(i);
    const auto up = integrate(c.model.factory(p), c.setup.numerics, c0_of(m, c), c.setup.plan).fields.back();
    p[i] = P.values[i] - P.sigma(i);
    const auto down = integrate(c.model.factory(p), c.setup.numerics, c0_of(m, c), c.setup.plan).fields.back();
    for (std::size_t k = 0; k < n; ++k) {
      const double kappa = up[k] + down[k] - 2.0 * base.fields.back()[k];
      r[k] = std::max(r[k], std::fabs(kappa) / std::max(P.sigma(i) * std::fabs(S[i][k]), 1e-300));
    }
  }
  double big = 0.0;
  for (double v : lin2) big = std::max(big, v);
  int linear = 0, nonlinear = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (lin2[k] < 1e-4 * big) continue;
    const double ratio = std::sqrt(nl2[k] / lin2[k]);
    INFO("cell " << k << ", c = " << base.fields.back()[k] << ", r = " << r[k] << ", spread / band = " << ratio);
    if (r[k] <= 0.2) {
      ++linear;
      CHECK(ratio == Approx(1.0).margin(0.10));
    } else if (r[k] > 0.5) {
      ++nonlinear;
      CHECK(ratio > 1.0);
    }
  }
  CHECK(linear >= 2);
  CHECK(nonlinear >= 2);
}

TEST_CASE("measured drag: its coefficients carry their covariance into the band, CVODES agrees with difference "
          "quotients, and a zero covariance gives a zero band from that source",
          "[continuum][uncertainty][drag]") {
  // Fails if the drag's coefficients are not rebuilt into the operator from the parameter vector
  // (zero sensitivities), or if its covariance is dropped or misplaced in the parameter set.
  namespace fs = std::filesystem;
  const std::string shipped = std::string(SEGFLOW_SOURCE_DIR) + "/calibrate/data/transport_R2/drag.toml";
  auto shear_cell = [](const std::string& drag_file) {
    io::SceneOptions opt;
    opt.scene_path = std::string(SEGFLOW_SOURCE_DIR) + "/cases/shear_layer_1d.toml";
    opt.overrides = {"closure.models=[\"tanh\"]", "continuum.solver.cells_z=40", "continuum.solver.mode=\"transient\"",
                     "continuum.solver.end_time=5.0", "continuum.solver.outputs=5", "continuum.drag=\"measured\"",
                     "continuum.drag_file=\"" + drag_file + "\"", "continuum.top_pressure=471", "continuum.depth=0.0335"};
    const io::Scene scene = io::load_scene(opt);
    const io::ClosureSetup cs = io::closures_from_scene(scene, kClosure);
    Case c{continuum_from_scene(scene), {}, cs.closures.front()};
    c.model = uncertain_model(c.setup, c.closure, {});  // the drag's errors only
    return c;
  };
  Case c = shear_cell(shipped);
  c.setup.numerics.rtol = 1e-9;
  c.setup.numerics.atol = 1e-12;
  const ParameterSet& P = c.model.parameters;
  REQUIRE(P.names == std::vector<std::string>{"c_d[1]", "c_d[c_l]", "c_d[c_l^2]", "c_d[I]"});
  const Operator m = c.model.factory(P.values);
  const ParameterPerturbations pert(c.model.factory, P);
  RunPlan plan = c.setup.plan;
  plan.sensitivities = &pert;
  const Trajectory tr = integrate(m, c.setup.numerics, c0_of(m, c), plan);
  for (std::size_t i : {std::size_t{0}, std::size_t{1}}) {
    INFO(P.names[i]);
    const double d = 0.01 * P.sigma(i);
    std::vector<double> p = P.values;
    p[i] += d;
    const Trajectory up = integrate(c.model.factory(p), c.setup.numerics, c0_of(m, c), c.setup.plan);
    p[i] = P.values[i] - d;
    const Trajectory down = integrate(c.model.factory(p), c.setup.numerics, c0_of(m, c), c.setup.plan);
    const std::size_t t = tr.fields.size() - 1;
    std::vector<double> dq(up.fields[t].size()), err(dq.size());
    for (std::size_t k = 0; k < dq.size(); ++k) {
      dq[k] = (up.fields[t][k] - down.fields[t][k]) / (2.0 * d);
      err[k] = tr.sensitivities[t][i][k] - dq[k];
    }
    CHECK(max_abs_of(dq) > 1e-3);
    CHECK(max_abs_of(err) <= 2e-3 * max_abs_of(dq));
  }
  CHECK(max_abs_of(standard_deviation(tr.sensitivities.back(), P)) > 1e-3);
  // the same closure with a zero covariance: the parameters are there, their band is zero
  const fs::path dir = segflow::testing::fresh_dir("drag_zero_cov");
  std::ifstream in(shipped);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    out += (line.rfind("covariance", 0) == 0 ? "covariance = [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]" : line) + "\n";
  std::ofstream((dir / "drag.toml").string()) << out;
  Case z = shear_cell((dir / "drag.toml").string());
  REQUIRE(z.model.parameters.size() == 4);
  const Operator mz = z.model.factory(z.model.parameters.values);
  const ParameterPerturbations pz(z.model.factory, z.model.parameters);
  RunPlan pl = z.setup.plan;
  pl.sensitivities = &pz;
  const Trajectory tz = integrate(mz, z.setup.numerics, c0_of(mz, z), pl);
  CHECK(max_abs_of(standard_deviation(tz.sensitivities.back(), z.model.parameters)) == 0.0);
}
