#include "closures/closure.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace segflow::closures {

namespace {

// tanh x and sech^2 x for x >= 0.55 from one exponential, E = e^{-2x}:
//     tanh x = 1 - 2E / (1 + E),    sech^2 x = 4E / (1 + E)^2.
// While tanh x >= 1/2 (x >= atanh 1/2 = 0.549) the subtraction cancels nothing, so both carry the
// exp's and the divisions' rounding only: accurate to a few ulp. glibc's tanh goes through expm1,
// which took a quarter of a heap solve's samples (perf); its table-driven exp is several times
// cheaper. E underflows to 0 for large x, giving tanh = 1 and sech^2 = 0, as they round.
struct TanhSech2 {
  double tanh, sech2;
};
TanhSech2 tanh_sech2_far(double x) {
  const double E = std::exp(-2.0 * x), q = 1.0 / (1.0 + E);
  return {1.0 - 2.0 * E * q, 4.0 * E * q * q};
}
constexpr double kFar = 0.55;

// tanh x: the form above where it holds, glibc's tanh nearer zero (where that form would cancel).
double tanh_fast(double x) {
  const double ax = std::fabs(x);
  return ax < kFar ? std::tanh(x) : std::copysign(tanh_sech2_far(ax).tanh, x);
}

// tanh(x)/x, exact to round-off at x -> 0 (series) and x -> inf (tanh = 1, ratio -> 0).
double tanh_over_x(double x) {
  if (std::fabs(x) < 1e-3) {
    const double x2 = x * x;
    return 1.0 - x2 / 3.0 + 2.0 * x2 * x2 / 15.0;  // next term 17 x^6/315 < 1e-19
  }
  return tanh_fast(x) / x;
}

// Solvers may probe just outside [0, 1] (a Newton iterate, a limiter); the closures are defined
// on the closed interval, so evaluate at the nearest admissible concentration.
double clamp01(double c) { return std::min(1.0, std::max(0.0, c)); }

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be finite");
}

}  // namespace

const char* model_name(Model m) {
  switch (m) {
    case Model::tanh: return "tanh";
    case Model::linear: return "linear";
    case Model::quadratic: return "quadratic";
    case Model::size_weighted: return "size";
    case Model::volume_weighted: return "volume";
    case Model::monodisperse: return "monodisperse";
  }
  return "?";
}

const std::vector<Model>& all_models() {
  static const std::vector<Model> models = {Model::tanh,          Model::linear,
                                            Model::quadratic,     Model::size_weighted,
                                            Model::volume_weighted, Model::monodisperse};
  return models;
}

Model model_from_name(const std::string& name) {
  for (Model m : all_models())
    if (name == model_name(m)) return m;
  throw std::invalid_argument("unknown closure model '" + name +
                              "' (allowed: tanh, linear, quadratic, size, volume, monodisperse)");
}

Closure Closure::tanh(double F_l0, double F_s0) {
  require_finite(F_l0, "F_l0");
  require_finite(F_s0, "F_s0");
  const double a = F_l0 - 1.0, b = 1.0 - F_s0;
  if (a < 0.0 || b < 0.0)
    throw std::invalid_argument("tanh closure needs F_l0 >= 1 >= F_s0 (got F_l0 = " +
                                std::to_string(F_l0) + ", F_s0 = " + std::to_string(F_s0) + ")");
  // One limit at 1 and the other not contradicts the sum rule (F_hat_l = 1 forces F_hat_s = 1).
  if ((a == 0.0) != (b == 0.0))
    throw std::invalid_argument("tanh closure: F_l0 = 1 and F_s0 = 1 must hold together");
  return Closure(Model::tanh, a, b);
}

Closure Closure::linear(double B) {
  require_finite(B, "B");
  return Closure(Model::linear, B, 0.0);
}

Closure Closure::quadratic(double qa, double qb) {
  require_finite(qa, "a");
  require_finite(qb, "b");
  return Closure(Model::quadratic, qa, qb);
}

Closure Closure::quadratic_matching(IntruderLimits lim) {
  return quadratic(1.0 - lim.F_s0, lim.F_l0 + lim.F_s0 - 2.0);
}

Closure Closure::size_weighted(double R) {
  if (!(R >= 1.0) || !std::isfinite(R)) throw std::invalid_argument("size ratio R must be >= 1");
  return Closure(Model::size_weighted, R - 1.0, 0.0);
}

Closure Closure::volume_weighted(double R) {
  if (!(R >= 1.0) || !std::isfinite(R)) throw std::invalid_argument("size ratio R must be >= 1");
  return Closure(Model::volume_weighted, R * R * R - 1.0, 0.0);
}

Closure Closure::monodisperse() { return Closure(Model::monodisperse, 0.0, 0.0); }

double Closure::excess_l(double c) const {
  c = clamp01(c);
  const double cs = 1.0 - c;
  switch (model_) {
    case Model::tanh: {
      const double a = p0_, b = p1_;
      if (a == 0.0) return 0.0;
      if (c == 0.0) return a;  // x -> inf
      return a * tanh_fast(b * cs / (a * c));
    }
    case Model::linear: return p0_ * cs;
    case Model::quadratic: return cs * (p0_ + p1_ * cs);
    case Model::size_weighted:
    case Model::volume_weighted: return p0_ * cs / (1.0 + p0_ * c);
    case Model::monodisperse: return 0.0;
  }
  return 0.0;
}

double Closure::excess_s(double c) const {
  c = clamp01(c);
  const double cs = 1.0 - c;
  switch (model_) {
    case Model::tanh: {
      const double a = p0_, b = p1_;
      if (a == 0.0 || c == 0.0) return 0.0;  // tanh(x)/x -> 0 as x -> inf
      return -b * tanh_over_x(b * cs / (a * c));
    }
    case Model::linear: return -p0_ * c;
    case Model::quadratic: return -c * (p0_ + p1_ * cs);
    case Model::size_weighted:
    case Model::volume_weighted: return -p0_ * c / (1.0 + p0_ * c);
    case Model::monodisperse: return 0.0;
  }
  return 0.0;
}

double Closure::dG_dc(double c) const {
  c = clamp01(c);
  const double cs = 1.0 - c;
  switch (model_) {
    case Model::tanh: {
      // G = c a tanh(x), x = (b/a) c_s/c  =>  dG/dc = a tanh(x) - b sech^2(x) / c
      const double a = p0_, b = p1_;
      if (a == 0.0) return 0.0;
      if (c == 0.0) return a;  // sech^2(x)/c ~ 4 exp(-2 b/(a c))/c -> 0
      const double x = b * cs / (a * c);
      if (x >= kFar) {
        const TanhSech2 f = tanh_sech2_far(x);
        return a * f.tanh - b * f.sech2 / c;
      }
      const double ch = std::cosh(x);
      return a * std::tanh(x) - b / (ch * ch * c);
    }
    case Model::linear: return p0_ * (1.0 - 2.0 * c);
    case Model::quadratic: return (1.0 - 2.0 * c) * (p0_ + p1_ * cs) - p1_ * c * cs;
    case Model::size_weighted:
    case Model::volume_weighted: {
      const double u = p0_, den = 1.0 + u * c;
      return u * (1.0 - 2.0 * c - u * c * c) / (den * den);
    }
    case Model::monodisperse: return 0.0;
  }
  return 0.0;
}

IntruderLimits Closure::limits() const { return {F_l(0.0), F_s(1.0)}; }

std::vector<std::pair<std::string, double>> Closure::parameters() const {
  switch (model_) {
    case Model::tanh: return {{"F_l0", 1.0 + p0_}, {"F_s0", 1.0 - p1_}};
    case Model::linear: return {{"B", p0_}};
    case Model::quadratic: return {{"a", p0_}, {"b", p1_}};
    case Model::size_weighted: return {{"R", 1.0 + p0_}};
    case Model::volume_weighted: return {{"R", std::cbrt(1.0 + p0_)}};
    case Model::monodisperse: return {};
  }
  return {};
}

Closure Closure::with_parameters(const std::vector<double>& v) const {
  if (v.size() != parameters().size())
    throw std::invalid_argument(std::string(name()) + " closure has " + std::to_string(parameters().size()) +
                                " parameters, not " + std::to_string(v.size()));
  switch (model_) {
    case Model::tanh: return tanh(v[0], v[1]);
    case Model::linear: return linear(v[0]);
    case Model::quadratic: return quadratic(v[0], v[1]);
    case Model::size_weighted: return size_weighted(v[0]);
    case Model::volume_weighted: return volume_weighted(v[0]);
    case Model::monodisperse: return monodisperse();
  }
  return *this;
}

std::vector<Closure> all_closures(double R, IntruderLimits lim, double B) {
  return {Closure::tanh(lim.F_l0, lim.F_s0), Closure::linear(B),
          Closure::quadratic_matching(lim),   Closure::size_weighted(R),
          Closure::volume_weighted(R),        Closure::monodisperse()};
}

}  // namespace segflow::closures
