// The distribution functions behind the fit's p-value and the replicas' t factor, against closed
// forms and tabulated quantiles, and a Monte Carlo check that the t factor gives 1-sigma coverage.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "closures/statistics.hpp"

using namespace segflow::closures;

TEST_CASE("chi^2 tail: closed form for 2 dof, tabulated critical values", "[statistics]") {
  // P(chi^2_2 >= x) = exp(-x/2) exactly
  for (double x : {0.0, 0.1, 1.0, 3.0, 10.0, 40.0}) CHECK(chi2_upper_tail(x, 2) == Approx(std::exp(-0.5 * x)).epsilon(1e-12));
  // P(chi^2_1 >= x) = erfc(sqrt(x/2))
  for (double x : {0.01, 0.5, 2.0, 9.0}) CHECK(chi2_upper_tail(x, 1) == Approx(std::erfc(std::sqrt(0.5 * x))).epsilon(1e-10));
  // tabulated 5 % and 1 % points (Abramowitz & Stegun table 26.8)
  CHECK(chi2_upper_tail(3.841459, 1) == Approx(0.05).epsilon(1e-5));
  CHECK(chi2_upper_tail(18.307038, 10) == Approx(0.05).epsilon(1e-5));
  CHECK(chi2_upper_tail(23.209251, 10) == Approx(0.01).epsilon(1e-5));
  CHECK(chi2_upper_tail(63.690740, 40) == Approx(0.01).epsilon(1e-5));
  // a chi^2/dof of 16.7 on 8 dof is no statistical fluctuation
  CHECK(chi2_upper_tail(16.7 * 8, 8) < 1e-20);
  CHECK_THROWS_AS(chi2_upper_tail(1.0, 0), std::invalid_argument);
}

TEST_CASE("Student t: closed forms for 1 and 2 dof, quantiles invert the cdf", "[statistics]") {
  const double pi = std::acos(-1.0);
  for (double t : {-5.0, -1.0, -0.2, 0.0, 0.3, 1.0, 2.5, 40.0}) {
    CHECK(student_t_cdf(t, 1) == Approx(0.5 + std::atan(t) / pi).epsilon(1e-12));                  // Cauchy
    CHECK(student_t_cdf(t, 2) == Approx(0.5 + t / (2.0 * std::sqrt(2.0 + t * t))).epsilon(1e-12));
  }
  const double p1 = 0.5 * (1.0 + one_sigma_coverage());
  CHECK(one_sigma_coverage() == Approx(0.6826894921).epsilon(1e-9));
  CHECK(student_t_quantile(p1, 1) == Approx(std::tan(pi * (p1 - 0.5))).epsilon(1e-10));  // 1.8373
  CHECK(student_t_quantile(0.975, 10) == Approx(2.228139).epsilon(1e-6));
  CHECK(student_t_quantile(0.975, 30) == Approx(2.042272).epsilon(1e-6));
  CHECK(student_t_quantile(p1, 1000000) == Approx(1.0).epsilon(1e-5));  // the normal limit
  CHECK(student_t_quantile(1.0 - p1, 4) == Approx(-student_t_quantile(p1, 4)).epsilon(1e-12));
}

TEST_CASE("mean +- t s/sqrt(n) covers the true mean 68.3 % of the time (Monte Carlo)", "[statistics]") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(3.0, 0.7);
  const double p1 = 0.5 * (1.0 + one_sigma_coverage());
  for (int n : {2, 3, 5}) {
    const double t = student_t_quantile(p1, n - 1);
    int covered = 0, covered_plain = 0;
    const int trials = 20000;
    for (int k = 0; k < trials; ++k) {
      double x[5], m = 0.0, ss = 0.0;
      for (int j = 0; j < n; ++j) m += (x[j] = g(rng)) / n;
      for (int j = 0; j < n; ++j) ss += (x[j] - m) * (x[j] - m);
      const double se = std::sqrt(ss / (n - 1) / n);
      covered += std::fabs(m - 3.0) <= t * se;
      covered_plain += std::fabs(m - 3.0) <= se;
    }
    INFO("n = " << n);
    CHECK(covered / double(trials) == Approx(0.6827).margin(0.012));
    // without the factor, a few replicas promise more than they deliver (50 % at n = 2)
    CHECK(covered_plain / double(trials) < 0.66);
  }
}

TEST_CASE("chi^2 quantiles and the t distribution at any positive dof", "[statistics]") {
  CHECK(chi2_quantile(0.95, 1) == Approx(3.841459).epsilon(1e-6));
  CHECK(chi2_quantile(0.975, 5) == Approx(12.832502).epsilon(1e-6));
  CHECK(chi2_quantile(0.025, 5) == Approx(0.831212).epsilon(1e-6));
  CHECK(chi2_quantile(0.5, 2) == Approx(2.0 * std::log(2.0)).epsilon(1e-10));  // exp(-x/2) = 1/2
  // F: tabulated 97.5 % points, F(2, 2) = x / (1 + x) in closed form, and the chi^2 limit d2 -> inf
  CHECK(f_quantile(0.975, 2, 20) == Approx(4.4613).epsilon(1e-4));
  CHECK(f_quantile(0.975, 5, 10) == Approx(4.2361).epsilon(1e-4));
  for (double x : {0.1, 1.0, 7.0}) CHECK(f_cdf(x, 2, 2) == Approx(x / (1.0 + x)).epsilon(1e-12));
  CHECK(f_quantile(0.9, 3, 1e7) == Approx(chi2_quantile(0.9, 3) / 3.0).epsilon(1e-5));
  // infinite dof: the normal distribution; between whole dof, t quantiles fall between theirs
  const double p1 = 0.5 * (1.0 + one_sigma_coverage());
  CHECK(student_t_quantile(p1, INFINITY) == Approx(1.0).epsilon(1e-10));
  CHECK(student_t_cdf(1.0, INFINITY) == Approx(p1).epsilon(1e-12));
  const double t2 = student_t_quantile(p1, 2.0), t25 = student_t_quantile(p1, 2.5), t3 = student_t_quantile(p1, 3.0);
  CHECK(t25 < t2);
  CHECK(t25 > t3);
  CHECK_THROWS_AS(student_t_cdf(1.0, 0.0), std::invalid_argument);
}
