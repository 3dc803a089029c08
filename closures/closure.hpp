// Segregation-force closures for a size-bidisperse mixture (physics.md section 2).
//
// Species l (large, d_l) and s (small, d_s = d_l / R). Every function takes the large-species
// volume concentration c = c_l in [0, 1]; c_s = 1 - c.
//
//   F_hat_i = F_seg,i / (m_i g)            scaled segregation force on one particle of species i
//   f_i     = c_i F_hat_i                  pressure (normal-stress) fraction, f_l + f_s = 1
//   G(c)    = c (F_hat_l(c) - 1)           segregation flux shape: J_seg = K G(c)
//
// Every model obeys the sum rule c_l F_hat_l + c_s F_hat_s = 1 identically, and F_hat_i -> 1 as
// c_i -> 1. The rows are written in "excess" form (F - 1 computed directly) so that nothing
// cancels as R -> 1 or at the concentration end points.
//
//   model          F_hat_l - 1                      F_hat_s - 1
//   tanh           a tanh(x)                        -b tanh(x)/x,  x = (b/a) c_s/c_l     (Duan et al. 2022, Eq. 5)
//   linear         B c_s                            -B c_l                               (Gray & Thornton 2005)
//   quadratic      c_s (qa + qb c_s)                -c_l (qa + qb c_s)                   (Gajjar & Gray 2014 type)
//   size           u c_s / (1 + u c_l), u = R - 1   -u c_l / (1 + u c_l)                 (Marks et al. 2012)
//   volume         same with u = R^3 - 1                                                 (Tunuguntla et al. 2014)
//   monodisperse   0                                0
//
// with a = F_l0 - 1 >= 0 and b = 1 - F_s0 >= 0 for tanh.
#pragma once

#include <string>
#include <vector>

namespace segflow::closures {

enum class Model { tanh, linear, quadratic, size_weighted, volume_weighted, monodisperse };

// Scene/closure-file names: "tanh", "linear", "quadratic", "size", "volume", "monodisperse".
const char* model_name(Model m);
// Throws std::invalid_argument listing the allowed names.
Model model_from_name(const std::string& name);
const std::vector<Model>& all_models();

struct IntruderLimits {
  double F_l0 = 1.0;  // F_hat_l as c_l -> 0 (one large intruder among small grains)
  double F_s0 = 1.0;  // F_hat_s as c_s -> 0
};

// A closure is a small value type (no virtual calls) so a solver's inner loop can evaluate it.
class Closure {
 public:
  static Closure tanh(double F_l0, double F_s0);
  static Closure linear(double B);
  // F_hat_l = 1 + c_s (qa + qb c_s); use quadratic_matching() to pin both intruder limits.
  static Closure quadratic(double qa, double qb);
  static Closure quadratic_matching(IntruderLimits lim);
  static Closure size_weighted(double R);
  static Closure volume_weighted(double R);
  static Closure monodisperse();

  Model model() const { return model_; }
  const char* name() const { return model_name(model_); }

  double F_l(double c) const { return 1.0 + excess_l(c); }
  double F_s(double c) const { return 1.0 + excess_s(c); }
  double f_l(double c) const { return c * F_l(c); }
  double f_s(double c) const { return (1.0 - c) * F_s(c); }
  double G(double c) const { return c * excess_l(c); }
  double dG_dc(double c) const;
  IntruderLimits limits() const;

  // Parameters as (name, value) pairs, in the order a fit reports them.
  std::vector<std::pair<std::string, double>> parameters() const;
  // The same model with other values of those parameters (same order); throws
  // std::invalid_argument for a count that differs or values the model refuses.
  Closure with_parameters(const std::vector<double>& values) const;

  double excess_l(double c) const;  // F_hat_l - 1
  double excess_s(double c) const;  // F_hat_s - 1

 private:
  Closure(Model m, double p0, double p1) : model_(m), p0_(p0), p1_(p1) {}
  Model model_;
  // tanh: a, b; linear: B, -; quadratic: qa, qb; size/volume: u; mono: -.
  double p0_ = 0.0;
  double p1_ = 0.0;
};

// All models at size ratio R, with the intruder limits `lim` for tanh and quadratic and the
// linear slope `B`.
std::vector<Closure> all_closures(double R, IntruderLimits lim, double B);

}  // namespace segflow::closures
