// Closure invariants on dense grids: the sum rule, the intruder and monodisperse limits, smoothness
// and finiteness everywhere including R = 1, dG/dc against finite differences, and the paper's
// forms of the tanh model.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "closures/closure.hpp"
#include "closures/intruder.hpp"

using namespace segflow::closures;

namespace {

std::vector<double> concentrations() {
  std::vector<double> c;
  for (int i = 0; i <= 2000; ++i) c.push_back(i / 2000.0);
  for (double e : {1e-300, 1e-200, 1e-100, 1e-30, 1e-16, 1e-12, 1e-8, 1e-4}) {
    c.push_back(e);
    c.push_back(1.0 - e);
  }
  return c;
}

std::vector<double> size_ratios() {
  std::vector<double> R = {1.0, 1.0 + 1e-12, 1.0 + 1e-8, 1.0 + 1e-4, 1.01, 1.1, 1.3};
  for (int i = 0; i <= 40; ++i) R.push_back(1.0 + 4.0 * i / 40.0);
  return R;
}

// Intruder limits for tanh and quadratic: the built-in model where it is defined (R <= 3), and
// beyond it limits that keep growing with R like the paper's data (F_l0 - 1, 1 - F_s0 ~ R - 1).
IntruderLimits limits_for(double R) {
  if (R <= builtin_model_max_R) return builtin_intruder_limits(R);
  return {1.0 + 0.15 * (R - 1.0), 1.0 / (1.0 + 0.8 * (R - 1.0))};
}

std::vector<Closure> every_closure(double R) {
  const IntruderLimits lim = limits_for(R);
  return all_closures(R, lim, lim.F_l0 - 1.0);
}

}  // namespace

TEST_CASE("sum rule c_l F_l + c_s F_s = 1 to 1e-12 for every model, c in [0,1], R in [1,5]", "[closures]") {
  double worst = 0.0;
  for (double R : size_ratios())
    for (const Closure& cl : every_closure(R))
      for (double c : concentrations()) {
        const double fl = cl.F_l(c), fs = cl.F_s(c);
        REQUIRE(std::isfinite(fl));
        REQUIRE(std::isfinite(fs));
        REQUIRE(std::isfinite(cl.G(c)));
        REQUIRE(std::isfinite(cl.dG_dc(c)));
        const double residual = std::fabs(c * fl + (1.0 - c) * fs - 1.0);
        worst = std::max(worst, residual);
        if (residual > 1e-12) FAIL(cl.name() << " R=" << R << " c=" << c << " residual " << residual);
        REQUIRE(std::fabs(cl.f_l(c) + cl.f_s(c) - 1.0) <= 1e-12);
      }
  INFO("worst sum-rule residual " << worst);
  CHECK(worst <= 1e-12);
}

TEST_CASE("intruder limits at c_i -> 0 and monodisperse limits at c_i -> 1", "[closures]") {
  // Each model's limits derived by hand from its formula (physics.md 2), not from limits(): fails
  // if a model's F_l(0) or F_s(1) is not what its own definition gives there.
  for (double R : size_ratios()) {
    const IntruderLimits in = limits_for(R);
    const double B = in.F_l0 - 1.0;
    // tanh and the matched quadratic keep the limits they are built from; linear: 1 + B and 1 - B;
    // size-weighted: d_l/d_s and d_s/d_l; volume-weighted: their cubes; monodisperse: 1
    const std::vector<IntruderLimits> expected = {in, {1.0 + B, 1.0 - B}, in, {R, 1.0 / R}, {R * R * R, 1.0 / (R * R * R)},
                                                  {1.0, 1.0}};
    const std::vector<Closure> all = every_closure(R);
    REQUIRE(all.size() == expected.size());
    for (std::size_t m = 0; m < all.size(); ++m) {
      const Closure& cl = all[m];
      const IntruderLimits lim = expected[m];
      INFO(cl.name() << " R=" << R);
      CHECK(cl.F_l(0.0) == Approx(lim.F_l0).epsilon(1e-12));
      CHECK(cl.F_s(1.0) == Approx(lim.F_s0).epsilon(1e-12));
      CHECK(cl.limits().F_l0 == Approx(lim.F_l0).epsilon(1e-12));
      CHECK(cl.F_l(1.0) == 1.0);
      CHECK(cl.F_s(0.0) == 1.0);
      // Continuity into the end points: the limits are approached, not jumped to.
      CHECK(std::fabs(cl.F_l(1e-9) - lim.F_l0) < 1e-4);  // slope up to R^6 = 1.6e4 for "volume"
      CHECK(std::fabs(cl.F_s(1.0 - 1e-9) - lim.F_s0) < 1e-4);
      CHECK(std::fabs(cl.F_l(1.0 - 1e-9) - 1.0) < 1e-6);
      CHECK(std::fabs(cl.F_s(1e-9) - 1.0) < 1e-6);
    }
  }
}

TEST_CASE("each model's own intruder limits", "[closures]") {
  const double R = 2.0;
  CHECK(Closure::size_weighted(R).limits().F_l0 == Approx(2.0));
  CHECK(Closure::size_weighted(R).limits().F_s0 == Approx(0.5));
  CHECK(Closure::volume_weighted(R).limits().F_l0 == Approx(8.0));
  CHECK(Closure::volume_weighted(R).limits().F_s0 == Approx(0.125));
  CHECK(Closure::linear(0.3).limits().F_l0 == Approx(1.3));
  CHECK(Closure::linear(0.3).limits().F_s0 == Approx(0.7));
  const auto q = Closure::quadratic_matching({1.4, 0.3}).limits();
  CHECK(q.F_l0 == Approx(1.4));
  CHECK(q.F_s0 == Approx(0.3));
  // size-weighted is f_l = c_l d_l / d_bar (Marks et al. 2012), volume-weighted the d^3 analogue
  const double c = 0.37, dl = 2.0, ds = 1.0;
  CHECK(Closure::size_weighted(R).f_l(c) == Approx(c * dl / (c * dl + (1 - c) * ds)));
  CHECK(Closure::volume_weighted(R).f_l(c) == Approx(c * 8.0 / (c * 8.0 + (1 - c) * 1.0)));
}

TEST_CASE("R -> 1: every model tends smoothly to monodisperse", "[closures]") {
  for (double R : {1.0, 1.0 + 1e-12, 1.0 + 1e-8, 1.0 + 1e-6}) {
    for (const Closure& cl : every_closure(R))
      for (double c : concentrations()) {
        INFO(cl.name() << " R=" << R << " c=" << c);
        REQUIRE(std::fabs(cl.F_l(c) - 1.0) <= 20.0 * (R - 1.0) + 1e-15);
        REQUIRE(std::fabs(cl.F_s(c) - 1.0) <= 20.0 * (R - 1.0) + 1e-15);
      }
  }
  const auto lim = builtin_intruder_limits(1.0);
  CHECK(lim.F_l0 == 1.0);
  CHECK(lim.F_s0 == 1.0);
}

TEST_CASE("dG/dc equals a centred finite difference of G", "[closures]") {
  for (double R : {1.1, 1.5, 2.0, 3.0, 4.5})
    for (const Closure& cl : every_closure(R))
      for (int i = 1; i < 200; ++i) {
        const double c = i / 200.0, h = 1e-6;
        const double fd = (cl.G(c + h) - cl.G(c - h)) / (2 * h);
        INFO(cl.name() << " R=" << R << " c=" << c);
        REQUIRE(cl.dG_dc(c) == Approx(fd).margin(1e-6).epsilon(1e-5));
      }
}

TEST_CASE("tanh: the closure's values agree with libm's tanh and cosh to 4 ulp", "[closures]") {
  // The closure evaluates tanh and sech^2 from one exponential away from zero; the reference
  // here is the textbook form with std::tanh and std::cosh, on dense concentrations and on a
  // sweep of x = (b/a) c_s/c through the switch at 0.55 and out to where tanh rounds to 1.
  auto ulp = [](double v) { return std::nextafter(std::fabs(v), INFINITY) - std::fabs(v); };
  for (const auto& [Fl0, Fs0] : std::vector<std::pair<double, double>>{{1.7, 0.05}, {2.0, 0.1}, {1.3, 0.37}, {1.05, 0.9}}) {
    const Closure cl = Closure::tanh(Fl0, Fs0);
    const double a = Fl0 - 1.0, b = 1.0 - Fs0;
    std::vector<double> cs = concentrations();
    for (int i = 0; i <= 4000; ++i) {  // x from 0 to 25
      const double x = 25.0 * i / 4000.0;
      cs.push_back(b / (a * x + b));  // c with (b/a)(1 - c)/c = x
    }
    for (double c : cs) {
      if (c <= 0.0 || c >= 1.0) continue;
      const double x = b * (1.0 - c) / (a * c), ch = std::cosh(x);
      const double el = a * std::tanh(x);
      const double es = x < 1e-3 ? -b * (1.0 - x * x / 3.0 + 2.0 * std::pow(x, 4) / 15.0) : -b * std::tanh(x) / x;
      const double dG = a * std::tanh(x) - b / (ch * ch * c);
      INFO("F_l0 " << Fl0 << " F_s0 " << Fs0 << " c " << c << " x " << x);
      CHECK(std::fabs(cl.excess_l(c) - el) <= 4.0 * ulp(el));
      CHECK(std::fabs(cl.excess_s(c) - es) <= 4.0 * ulp(es));
      // dG/dc is a difference of two terms, each within 4 ulp
      CHECK(std::fabs(cl.dG_dc(c) - dG) <= 4.0 * (ulp(a * std::tanh(x)) + ulp(b / (ch * ch * c))));
    }
  }
}

TEST_CASE("tanh: the small-particle row equals the paper's Eq. 5 second branch", "[closures]") {
  // Paper, i = s (d_i/d_j < 1), j = l: F_s = 1 - (F_l0 - 1) tanh(x) c_l/c_s,
  // x = (1 - F_s0)/(F_l0 - 1) c_s/c_l.
  for (double R : {1.1, 1.3, 2.0, 3.0}) {
    const IntruderLimits lim = builtin_intruder_limits(R);
    const Closure cl = Closure::tanh(lim.F_l0, lim.F_s0);
    for (int i = 1; i < 100; ++i) {
      const double c = i / 100.0, cs = 1 - c;
      const double x = (1 - lim.F_s0) / (lim.F_l0 - 1) * cs / c;
      const double paper_s = 1 - (lim.F_l0 - 1) * std::tanh(x) * c / cs;
      const double paper_l = 1 + (lim.F_l0 - 1) * std::tanh(x);
      CHECK(cl.F_s(c) == Approx(paper_s).epsilon(1e-12));
      CHECK(cl.F_l(c) == Approx(paper_l).epsilon(1e-12));
    }
  }
}

TEST_CASE("tanh c_crit satisfies its 5 % definition", "[closures]") {
  for (double R : {1.05, 1.3, 2.0, 3.0}) {
    const IntruderLimits lim = builtin_intruder_limits(R);
    const Closure cl = Closure::tanh(lim.F_l0, lim.F_s0);
    const CriticalConcentrations cc = tanh_critical(lim);
    INFO("R=" << R);
    // large: F_hat_l - 1 = 0.95 (F_l0 - 1) at c_l = c_l,crit
    CHECK(cl.excess_l(cc.c_l) == Approx(0.95 * (lim.F_l0 - 1)).epsilon(1e-12));
    // small: F_hat_s - 1 = 0.95 (F_s0 - 1) at c_s = c_s,crit, i.e. c_l = 1 - c_s,crit
    CHECK(cl.excess_s(1.0 - cc.c_s) == Approx(0.95 * (lim.F_s0 - 1)).epsilon(1e-12));
    // and the plateau really is a plateau below it
    CHECK(cl.excess_l(0.5 * cc.c_l) > 0.95 * (lim.F_l0 - 1));
  }
  CHECK_THROWS_AS(tanh_critical({1.0, 1.0}), std::domain_error);
}

TEST_CASE("paper's c_crit correlation and the built-in intruder model", "[closures]") {
  const auto p = paper_critical(2.0);
  CHECK(p.c_l == Approx(0.74 * (1 - std::exp(-1.08))));
  CHECK(p.c_s == Approx(0.74 * (1 - std::exp(-0.27))));
  // The formula, evaluated by hand at R = 2: f(2) = (1 - 1.43 e^{-2/0.92})(1 + 3.55 e^{-2/2.94}).
  auto f = [](double R) { return (1 - 1.43 * std::exp(-R / 0.92)) * (1 + 3.55 * std::exp(-R / 2.94)); };
  CHECK(builtin_intruder_limits(2.0).F_l0 == Approx(f(2.0) / f(1.0)).epsilon(1e-14));
  CHECK(builtin_intruder_limits(2.0).F_s0 == Approx(f(0.5) / f(1.0)).epsilon(1e-14));
  // Over the fitted range large intruders rise (F_l0 > 1), small ones sink (F_s0 < 1), and F_s0
  // falls monotonically with R; F_l0 peaks near R = 2 (f(R) is not monotone).
  double prev_s = 1.0;
  for (double R = 1.05; R <= 3.0; R += 0.05) {
    const auto lim = builtin_intruder_limits(R);
    CHECK(lim.F_l0 > 1.0);
    CHECK(lim.F_s0 < prev_s);
    CHECK(lim.F_s0 > 0.0);
    prev_s = lim.F_s0;
  }
  CHECK_THROWS_AS(builtin_intruder_limits(3.5), std::invalid_argument);
  CHECK_THROWS_AS(builtin_intruder_limits(0.9), std::invalid_argument);
  CHECK_THROWS_AS(builtin_intruder_limits(std::nan("")), std::invalid_argument);
}

TEST_CASE("Eq. 4 balance curves are the sum rule with one species at its intruder limit", "[closures]") {
  const double Fl0 = 1.3, Fs0 = 0.4;
  for (double c : {0.1, 0.5, 0.9}) {
    CHECK(c * balance_large_from_small(c, Fs0) + (1 - c) * Fs0 == Approx(1.0));
    CHECK(c * Fl0 + (1 - c) * balance_small_from_large(c, Fl0) == Approx(1.0));
  }
}

TEST_CASE("closure constructors refuse parameters outside the model's domain", "[closures]") {
  CHECK_THROWS_AS(Closure::tanh(0.9, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(Closure::tanh(1.2, 1.1), std::invalid_argument);
  CHECK_THROWS_AS(Closure::tanh(1.0, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(Closure::tanh(std::nan(""), 0.5), std::invalid_argument);
  CHECK_THROWS_AS(Closure::size_weighted(0.5), std::invalid_argument);
  CHECK_THROWS_AS(Closure::linear(INFINITY), std::invalid_argument);
  CHECK_NOTHROW(Closure::tanh(1.0, 1.0));
  CHECK_THROWS_AS(model_from_name("tanhh"), std::invalid_argument);
  for (Model m : all_models()) CHECK(model_from_name(model_name(m)) == m);
}
