// The error model against beds it has not seen: on synthetic sweeps drawn from a known scatter,
// the held-out check stays inside its 95 % range as often as it promises, and flags a mixture
// that scatters more than the pooled scale says.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "calibrate/coverage.hpp"
#include "calibrate/replicas.hpp"

using namespace segflow;

namespace {

// A sweep of mixtures at c = 0.03 ... 0.97, `beds` runs each, run j with its own error se_p (the
// mixture's, from 0.005 to 0.5 as the sweep's large-rich and dilute ends differ) and true scatter
// k_p se_p about the truth 1.5.
std::vector<calibrate::MixtureBeds> synthetic_sweep(std::mt19937_64& rng, const std::vector<double>& k, std::size_t beds) {
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<calibrate::MixtureBeds> out;
  for (std::size_t p = 0; p < k.size(); ++p) {
    calibrate::MixtureBeds m;
    m.c_l = 0.03 + 0.94 * static_cast<double>(p) / static_cast<double>(k.size() - 1);
    const double se = 0.5 * std::pow(0.01, static_cast<double>(p) / static_cast<double>(k.size() - 1));
    for (std::size_t j = 0; j < beds; ++j) {
      m.se.push_back(se * (j % 2 == 0 ? 0.9 : 1.1));
      m.F.push_back(1.5 + k[p] * m.se.back() * n01(rng));
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace

TEST_CASE("held-out scatter: mean z^2 ~ 1 and inside its 95 % range ~95 % of the time when the model is right",
          "[coverage]") {
  std::mt19937_64 rng(2027);
  const std::vector<double> k(8, 1.4);
  double z2 = 0.0;
  int inside = 0, rows = 0;
  const int sweeps = 1500;
  for (int t = 0; t < sweeps; ++t) {
    const auto held = calibrate::held_out_scatter(synthetic_sweep(rng, k, 4));
    REQUIRE(held.size() == 8);
    for (const auto& h : held) {
      z2 += h.mean_z2;
      inside += h.within();
      ++rows;
      CHECK(h.lo < 1.0);
      CHECK(h.hi > 1.0);
    }
  }
  INFO("mean z^2 " << z2 / rows << ", rows inside " << double(inside) / rows);
  // k is estimated without the held-out bed from ~23 dof: E z^2 ~ nu/(nu - 2) = 1.1
  CHECK(z2 / rows == Approx(1.08).margin(0.06));
  CHECK(double(inside) / rows == Approx(0.95).margin(0.02));
}

TEST_CASE("held-out scatter: a mixture that scatters 3x the rest is flagged", "[coverage]") {
  std::mt19937_64 rng(7);
  std::vector<double> k(8, 1.0);
  k[2] = 3.0;
  int above = 0;
  const int sweeps = 400;
  for (int t = 0; t < sweeps; ++t) {
    const auto held = calibrate::held_out_scatter(synthetic_sweep(rng, k, 6));
    above += held[2].mean_z2 > held[2].hi;
  }
  INFO("share of sweeps with c_l = " << 0.03 + 0.94 * 2 / 7 << " flagged: " << double(above) / sweeps);
  CHECK(double(above) / sweeps > 0.5);
}

TEST_CASE("held-out scatter refuses mismatched input", "[coverage]") {
  calibrate::MixtureBeds bad;
  bad.F = {1.0, 2.0};
  bad.se = {0.1};
  CHECK_THROWS_AS(calibrate::held_out_scatter({bad}), std::invalid_argument);
}

TEST_CASE("split-half fit coverage: disjoint halves of synthetic tanh sweeps differ by their stated errors",
          "[coverage]") {
  // the truth: a tanh closure (F_l0 = 1.9, F_s0 = 0.09), eight mixtures of six beds, each bed
  // scattering k = 2 times its own error about the truth; the pooled scale must learn the 2
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto truth = closures::Closure::tanh(1.9, 0.09);
  std::vector<calibrate::MixtureBeds> mix;
  for (double c : {0.03, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 0.97}) {
    calibrate::MixtureBeds m;
    m.c_l = c;
    const double se = 0.004 / c;  // dilute mixtures: few large spheres, large own errors
    for (int j = 0; j < 6; ++j) {
      m.se.push_back(se);
      m.F.push_back(truth.F_l(c) + 2.0 * se * n01(rng));
    }
    mix.push_back(m);
  }
  const auto cov = calibrate::split_fit_coverage(mix, closures::Model::tanh, 300, 5);
  REQUIRE(cov.splits > 250);
  REQUIRE(cov.names.size() == 2);
  INFO("rms z: " << cov.names[0] << " " << cov.rms_z[0] << ", " << cov.names[1] << " " << cov.rms_z[1]);
  for (double z : cov.rms_z) {
    CHECK(z > 0.6);
    CHECK(z < 1.45);  // own errors alone (k not learned) would give ~2
  }
  // one given split: the z are what the two fits say
  std::vector<std::vector<bool>> half(mix.size(), std::vector<bool>{true, true, true, false, false, false});
  const auto h = calibrate::fit_halves(mix, half, closures::Model::tanh);
  CHECK(h.z[0] == Approx((h.a.values[0] - h.b.values[0]) / std::hypot(h.a.errors[0], h.b.errors[0])));
  mix[3].F.resize(3);
  mix[3].se.resize(3);
  CHECK_THROWS_AS(calibrate::split_fit_coverage(mix, closures::Model::tanh, 10, 1), std::invalid_argument);
}
