// The limit K_s -> 0 on synthetic data with a known limit: exact for points on a line, unbiased
// with the coverage its Birge factor gives, and its error grows with the scatter beyond the errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "calibrate/extrapolation.hpp"

using namespace segflow;

TEST_CASE("extrapolation to zero: exact on a line, refuses what cannot define one", "[extrapolation]") {
  const auto r = calibrate::extrapolate_to_zero({0.01, 0.02, 0.04, 0.08}, {1.91, 1.92, 1.94, 1.98}, {0.05, 0.05, 0.05, 0.05});
  CHECK(r.limit == Approx(1.90).epsilon(1e-12));
  CHECK(r.slope == Approx(1.0).epsilon(1e-10));
  CHECK(r.chi2 == Approx(0.0).margin(1e-20));
  CHECK(r.dof == 2);
  // two points: the line through them, with the errors propagated (no scatter to judge)
  const auto two = calibrate::extrapolate_to_zero({1.0, 2.0}, {3.0, 5.0}, {0.1, 0.1});
  CHECK(two.limit == Approx(1.0));
  CHECK(two.limit_error == Approx(std::sqrt(0.01 * 5.0)));  // y0 = 2 y1 - y2
  CHECK_THROWS_AS(calibrate::extrapolate_to_zero({0.1, 0.1}, {1.0, 1.1}, {0.1, 0.1}), std::invalid_argument);
  CHECK_THROWS_AS(calibrate::extrapolate_to_zero({0.1, 0.2}, {1.0, 1.1}, {0.1, 0.0}), std::invalid_argument);
  CHECK_THROWS_AS(calibrate::extrapolate_to_zero({0.1, 0.2}, {1.0, NAN}, {0.1, 0.1}), std::invalid_argument);
}

TEST_CASE("extrapolation to zero: the known limit is covered as often as the errors promise", "[extrapolation]") {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  const std::vector<double> x = {0.008, 0.02, 0.04, 0.08}, sig = {0.06, 0.05, 0.05, 0.04};
  int covered = 0, covered_inflated = 0;
  double mean = 0.0;
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> y, y2;
    for (std::size_t k = 0; k < x.size(); ++k) {
      y.push_back(1.85 - 2.0 * x[k] + sig[k] * n01(rng));
      y2.push_back(1.85 - 2.0 * x[k] + 2.0 * sig[k] * n01(rng));  // scatter twice the stated errors
    }
    const auto r = calibrate::extrapolate_to_zero(x, y, sig);
    covered += std::fabs(r.limit - 1.85) <= r.limit_error;
    mean += r.limit / trials;
    const auto r2 = calibrate::extrapolate_to_zero(x, y2, sig);
    covered_inflated += std::fabs(r2.limit - 1.85) <= r2.limit_error;
  }
  CHECK(mean == Approx(1.85).margin(0.003));
  // with right errors the Birge factor max(1, chi^2/2) only adds: E[2 Phi(sqrt(max(1, X/2))) - 1],
  // X ~ chi^2_2, = 0.7308 (the residuals are independent of the line's parameters)
  CHECK(double(covered) / trials == Approx(0.7308).margin(0.02));
  // errors stated half the scatter: without the Birge factor 38 %; with it 0.606 by the same integral
  CHECK(double(covered_inflated) / trials == Approx(0.606).margin(0.025));
}
