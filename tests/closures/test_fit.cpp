// Fitting: recovery of known parameters from synthetic data (noise-free and noisy), and clear
// errors for data that cannot determine a fit.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "closures/fit.hpp"

using namespace segflow::closures;

namespace {

std::vector<ForcePoint> synthetic(const Closure& truth, const std::vector<double>& cs, double sigma,
                                  unsigned seed, bool noise) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ForcePoint> pts;
  for (double c : cs) {
    const double el = noise ? sigma * n01(rng) : 0.0;
    const double es = noise ? sigma * n01(rng) : 0.0;
    if (c > 0) pts.push_back({Species::large, c, truth.F_l(c) + el, sigma});
    if (c < 1) pts.push_back({Species::small, c, truth.F_s(c) + es, sigma});
  }
  return pts;
}

const std::vector<double> kConc = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95};

}  // namespace

TEST_CASE("noise-free synthetic data: parameters recovered to 1e-8", "[fit]") {
  struct Case {
    Model model;
    Closure truth;
    std::vector<double> params;
  };
  const std::vector<Case> cases = {
      {Model::tanh, Closure::tanh(1.35, 0.42), {1.35, 0.42}},
      {Model::tanh, Closure::tanh(1.08, 0.81), {1.08, 0.81}},
      {Model::linear, Closure::linear(0.27), {0.27}},
      {Model::quadratic, Closure::quadratic(0.55, -0.2), {0.55, -0.2}},
  };
  for (const Case& cs : cases)
    for (FitSpecies sp : {FitSpecies::large, FitSpecies::small, FitSpecies::both}) {
      const auto pts = synthetic(cs.truth, kConc, 0.01, 1, false);
      const FitResult r = fit_closure(cs.model, pts, sp);
      INFO(model_name(cs.model) << " species " << fit_species_name(sp));
      for (std::size_t j = 0; j < cs.params.size(); ++j) CHECK(std::fabs(r.values[j] - cs.params[j]) < 1e-8);
      CHECK(r.chi2 < 1e-12);
    }
}

TEST_CASE("noisy synthetic data (fixed seed): parameters within 3 sigma, pulls ~ N(0, 1)", "[fit]") {
  // 40 independent data sets; for each, fits to large, small and both species' points. If the
  // fit and its covariance are right, the pulls (fit - truth)/error are standard normal.
  const Closure truth = Closure::tanh(1.28, 0.37);
  const double truth_p[2] = {1.28, 0.37};
  std::vector<double> pulls;
  double mean_rchi2 = 0.0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const auto pts = synthetic(truth, kConc, 0.02, seed, true);
    for (FitSpecies sp : {FitSpecies::large, FitSpecies::small, FitSpecies::both}) {
      const FitResult r = fit_closure(Model::tanh, pts, sp);
      for (int j = 0; j < 2; ++j) pulls.push_back((r.values[j] - truth_p[j]) / r.errors[j]);
      mean_rchi2 += r.reduced_chi2 / 120.0;
    }
  }
  int within3 = 0, within1 = 0;
  double mean_sq = 0.0;
  for (double p : pulls) {
    within3 += std::fabs(p) <= 3.0;
    within1 += std::fabs(p) <= 1.0;
    mean_sq += p * p / static_cast<double>(pulls.size());
    REQUIRE(std::fabs(p) < 4.5);  // never a wild miss
  }
  const double n = static_cast<double>(pulls.size());
  INFO("mean pull^2 " << mean_sq << ", within 1 sigma " << within1 / n << ", within 3 sigma " << within3 / n);
  CHECK(within3 / n >= 0.98);               // 99.7 % expected
  CHECK(within1 / n == Approx(0.683).margin(0.12));
  CHECK(mean_sq == Approx(1.0).margin(0.35));
  CHECK(mean_rchi2 == Approx(1.0).margin(0.15));  // chi^2/dof of a right model with right sigmas
}

TEST_CASE("linear fit to tanh data reports the misfit in chi2", "[fit]") {
  const auto pts = synthetic(Closure::tanh(1.28, 0.37), kConc, 0.005, 3, true);
  const FitResult lin = fit_closure(Model::linear, pts, FitSpecies::both);
  const FitResult th = fit_closure(Model::tanh, pts, FitSpecies::both);
  CHECK(lin.reduced_chi2 > 10.0 * th.reduced_chi2);
  CHECK(th.residuals.size() == pts.size());
  CHECK(th.covariance.size() == 4);
  CHECK(th.covariance[1] == Approx(th.covariance[2]));
}

TEST_CASE("degenerate data give clear errors, not garbage fits", "[fit]") {
  const std::vector<ForcePoint> one = {{Species::large, 0.3, 1.2, 0.01}};
  CHECK_THROWS_WITH(fit_closure(Model::tanh, one, FitSpecies::large), Catch::Contains("needs more than 2 points"));
  std::vector<ForcePoint> same_c;
  for (int k = 0; k < 5; ++k) same_c.push_back({Species::large, 0.4, 1.2 + 0.01 * k, 0.01});
  CHECK_THROWS_WITH(fit_closure(Model::tanh, same_c, FitSpecies::large), Catch::Contains("distinct concentrations"));
  CHECK_THROWS_WITH(fit_closure(Model::tanh, same_c, FitSpecies::small), Catch::Contains("needs more than 2 points"));
  CHECK_THROWS_WITH(fit_closure(Model::size_weighted, same_c, FitSpecies::both), Catch::Contains("no free parameters"));
  auto bad_sigma = synthetic(Closure::linear(0.3), kConc, 0.01, 1, false);
  bad_sigma[2].sigma = 0.0;
  CHECK_THROWS_WITH(fit_closure(Model::linear, bad_sigma, FitSpecies::both), Catch::Contains("sigma"));
  auto bad_c = synthetic(Closure::linear(0.3), kConc, 0.01, 1, false);
  bad_c[0].c_l = 1.5;
  CHECK_THROWS_WITH(fit_closure(Model::linear, bad_c, FitSpecies::both), Catch::Contains("outside [0, 1]"));
  auto nan_F = synthetic(Closure::linear(0.3), kConc, 0.01, 1, false);
  nan_F[1].F_hat = std::nan("");
  CHECK_THROWS_WITH(fit_closure(Model::linear, nan_F, FitSpecies::both), Catch::Contains("finite"));
  // Points only at c_l = 1 (large) carry no information about F_l0, F_s0: F_hat_l = 1 there for any parameters.
  std::vector<ForcePoint> uninformative = {{Species::large, 1.0, 1.0, 0.01}, {Species::large, 0.999999999, 1.0, 0.01},
                                           {Species::large, 0.99999999, 1.0, 0.01}};
  CHECK_THROWS_AS(fit_closure(Model::tanh, uninformative, FitSpecies::large), std::invalid_argument);
}

TEST_CASE("errors understated 4x: chi2/dof ~ 16, p-value tiny, parameter errors scaled to cover the truth", "[fit]") {
  // the points scatter with sd 0.02 but claim 0.005: the fit must say so, and its errors must
  // still cover the true parameters as often as 1-sigma errors should
  const Closure truth = Closure::tanh(1.28, 0.37);
  const double truth_p[2] = {1.28, 0.37};
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  int within1 = 0, n = 0;
  double mean_scale = 0.0;
  for (int set = 0; set < 60; ++set) {
    std::vector<ForcePoint> pts;
    for (double c : kConc) pts.push_back({Species::large, c, truth.F_l(c) + 0.02 * n01(rng), 0.005});
    const FitResult r = fit_closure(Model::tanh, pts, FitSpecies::large);
    CHECK(r.p_value < 1e-6);
    CHECK(r.error_scale == Approx(std::sqrt(r.reduced_chi2)));
    mean_scale += r.error_scale / 60.0;
    for (int j = 0; j < 2; ++j) {
      within1 += std::fabs(r.values[j] - truth_p[j]) <= r.errors[j];
      ++n;
    }
  }
  INFO("mean error scale " << mean_scale << ", within 1 sigma " << within1 / double(n));
  CHECK(mean_scale == Approx(4.0).margin(0.6));
  CHECK(within1 / double(n) == Approx(0.683).margin(0.12));
  // right sigmas: no scaling beyond 1, and a p-value that is no alarm
  std::vector<ForcePoint> ok;
  for (double c : kConc) ok.push_back({Species::large, c, truth.F_l(c) + 0.02 * n01(rng), 0.02});
  const FitResult r = fit_closure(Model::tanh, ok, FitSpecies::large);
  CHECK(r.error_scale >= 1.0);
  CHECK(r.error_scale < 1.8);
  CHECK(r.p_value > 1e-3);
}
