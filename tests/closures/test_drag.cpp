// The measured drag closure: the weighted fit recovers known coefficients with errors that cover
// (Monte Carlo over noisy data sets), the Stokes-like conversion K <-> c_d is the continuum's
// mu(I) drag, and invalid closures are refused.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "closures/drag.hpp"

using namespace segflow::closures;

TEST_CASE("drag fit: known c_d(c_l, I) comes back, and its 1-sigma errors cover about 68 % of noisy refits", "[drag]") {
  // Fails if the covariance is not (A^T W A)^-1 (wrong weights or a missing inverse: coverage far
  // from 0.68) or if the basis is evaluated at the wrong variable (the recovered values drift).
  const DragClosure truth{{DragTerm::one, DragTerm::c_l, DragTerm::I}, {1.6, 0.5, 3.0}, {}};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  const int sets = 400;
  int covered[3] = {0, 0, 0};
  for (int s = 0; s < sets; ++s) {
    std::vector<DragPoint> pts;
    for (double I : {0.04, 0.1})
      for (double c : {0.1, 0.3, 0.5, 0.7, 0.9}) {
        const double sigma = 0.03 + 0.05 * c;  // errors that differ point by point
        pts.push_back(DragPoint{c, I, truth.c_d(c, I) + sigma * g(rng), sigma});
      }
    const DragFit f = fit_drag(pts, truth.terms);
    for (int k = 0; k < 3; ++k)
      if (std::fabs(f.closure.coefficients[k] - truth.coefficients[k]) <= f.errors[k] / f.error_scale) ++covered[k];
  }
  // binomial: 0.683 +- 3 sqrt(0.683 0.317 / 400) = 0.683 +- 0.070
  for (int k = 0; k < 3; ++k) {
    INFO("coefficient " << k << ": covered " << covered[k] << " of " << sets);
    CHECK(std::fabs(covered[k] / static_cast<double>(sets) - 0.683) < 0.07);
  }
  // without noise the fit is exact and chi^2 vanishes
  std::vector<DragPoint> exact;
  for (double I : {0.04, 0.1})
    for (double c : {0.1, 0.5, 0.9}) exact.push_back(DragPoint{c, I, truth.c_d(c, I), 0.01});
  const DragFit e = fit_drag(exact, truth.terms);
  for (int k = 0; k < 3; ++k) CHECK(e.closure.coefficients[k] == Approx(truth.coefficients[k]).epsilon(1e-10));
  CHECK(e.chi2 < 1e-18);
  // one I only cannot determine an I term
  std::vector<DragPoint> one_I;
  for (double c : {0.1, 0.5, 0.9}) one_I.push_back(DragPoint{c, 0.04, 2.0, 0.01});
  one_I.push_back(DragPoint{0.3, 0.04, 2.0, 0.01});
  CHECK_THROWS_AS(fit_drag(one_I, truth.terms), std::invalid_argument);
}

TEST_CASE("drag: K and c_d convert into each other, and the mu(I) rheology has its limits", "[drag]") {
  // Fails if the conversion loses the factor 6 (pi d^3 / 6 against pi d) or mu(I) its bounds.
  const double rho = 1000.0, g = 9.81, d = 0.004, gd = 10.0, p = 560.0, I = 0.04;
  const double K = stokes_drag_K(2.0, rho, g, d, gd, p, I);
  CHECK(stokes_drag_c_d(K, rho, g, d, gd, p, I) == Approx(2.0).epsilon(1e-14));
  // Stokes: the drag on a sphere of weight m g moving at w is c_d pi eta d w with eta = mu p / gammadot;
  // a unit excess force (F_hat - 1 = 1) drives w = K, so m g = c_d pi eta d K
  const double m = rho * 3.14159265358979323846 * d * d * d / 6.0, eta = drag_mu_of_I(I) * p / gd;
  CHECK(m * g == Approx(2.0 * 3.14159265358979323846 * eta * d * K).epsilon(1e-12));
  CHECK(drag_mu_of_I(1e-9) == Approx(0.364).epsilon(1e-6));
  CHECK(drag_mu_of_I(1e9) == Approx(0.772).epsilon(1e-6));
}

TEST_CASE("drag closure: refused when c_d changes sign, a term repeats or the covariance is not symmetric", "[drag]") {
  DragClosure ok{{DragTerm::one, DragTerm::c_l}, {2.0, -0.5}, {0.01, 0.001, 0.001, 0.02}};
  CHECK_NOTHROW(ok.validate(0.03, 0.1));
  DragClosure negative{{DragTerm::one, DragTerm::c_l}, {0.3, -0.5}, {}};
  CHECK_THROWS_WITH(negative.validate(0.03, 0.1), Catch::Contains("c_d <= 0"));
  DragClosure repeated{{DragTerm::one, DragTerm::one}, {1.0, 1.0}, {}};
  CHECK_THROWS_WITH(repeated.validate(0.03, 0.1), Catch::Contains("twice"));
  DragClosure asym{{DragTerm::one, DragTerm::c_l}, {2.0, 0.1}, {0.01, 0.002, 0.001, 0.02}};
  CHECK_THROWS_WITH(asym.validate(0.03, 0.1), Catch::Contains("symmetric"));
  CHECK_THROWS_WITH(drag_term_from_name("c"), Catch::Contains("allowed"));
}
