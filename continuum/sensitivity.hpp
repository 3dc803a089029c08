// How a prediction depends on the parameters it was built from (the closure's fitted parameters,
// the transport coefficients), and the uncertainty their covariance carries into it.
//
// Forward sensitivities s_i = dc/dp_i of the semi-discrete solution dc/dt = f(c; p):
//   ds_i/dt = J(c) s_i + df/dp_i,   s_i(0) = 0 (the initial field does not depend on p),
// integrated with the state by CVODES (continuum/integrate.hpp), or at a steady state
//   J s_i = -df/dp_i,
// with one row of a closed domain's (singular) system replaced by sum_k s_ik = 0: the mass is
// fixed whatever p is. The products J s_i + df/dp_i are central difference quotients of the
// right-hand side with the parameters perturbed along with the state,
//   [f(c + h_i s_i; p + h_i e_i) - f(c - h_i s_i; p - h_i e_i)] / (2 h_i),   error O(h_i^2),
// with h_i = 1e-4 sigma_i (1e-6 |p_i| for a parameter without uncertainty), far inside the range
// the linearisation uses.
//
// First-order (delta-method) variance of any output y(c) with dy/dp_i = g_i:
//   var y = sum_ij g_i Sigma_ij g_j,
// exact when y is linear in p; a Monte Carlo ensemble drawn from N(p, Sigma) shows where it is not.
#pragma once

#include <functional>
#include <random>
#include <string>
#include <vector>

#include "continuum/terms.hpp"

namespace segflow::continuum {

// The uncertain parameters of one prediction: a point estimate and its covariance.
struct ParameterSet {
  std::vector<std::string> names;
  std::vector<double> values;
  std::vector<double> covariance;  // m x m, row-major
  std::size_t size() const { return values.size(); }
  double sigma(std::size_t i) const;
  // Appends one parameter with no correlation to the others.
  void add_independent(const std::string& name, double value, double sigma);
  // Appends a block correlated within itself by `block_covariance` (k x k, row-major; empty: known
  // exactly, a zero band) and not with the parameters already held.
  void add_correlated(const std::vector<std::string>& block_names, const std::vector<double>& block_values,
                      const std::vector<double>& block_covariance);
  // Throws std::invalid_argument for a non-square, asymmetric or indefinite covariance.
  void validate() const;
};

// Draws from N(values, covariance), with the square root L (L L^T = Sigma) from the eigen-
// decomposition so a singular covariance (a parameter fixed by another) is fine.
class ParameterSampler {
 public:
  explicit ParameterSampler(const ParameterSet& params);
  std::vector<double> draw(std::mt19937_64& rng) const;

 private:
  std::vector<double> mean_, root_;  // root_: m x m row-major
};

// The discretised model at any parameter vector (the closure and the transport rebuilt from it).
using OperatorFactory = std::function<Operator(const std::vector<double>& p)>;

// The operators at p +- h_i e_i, built once, and the difference quotients above.
class ParameterPerturbations {
 public:
  ParameterPerturbations(const OperatorFactory& factory, const ParameterSet& params);
  std::size_t size() const { return h_.size(); }
  double step(std::size_t i) const { return h_[i]; }
  // The scale of parameter i: its sigma, or for a parameter given without uncertainty 1 % of its
  // magnitude (its sensitivity is still computed; it contributes nothing to the variance).
  double scale(std::size_t i) const { return h_[i] * 1e4; }
  const ParameterSet& parameters() const { return params_; }
  // out = J(c) s + df/dp_i (s = nullptr: df/dp_i alone).
  void tangent(std::size_t i, const double* c, const double* s, double* out) const;

 private:
  ParameterSet params_;
  std::vector<Operator> plus_, minus_;
  std::vector<double> h_;
  mutable std::vector<double> y_, f_;
};

// Sensitivities of a steady state c of `model` (one linear solve per parameter; the Jacobian by
// difference quotients of the full scheme, factorised once by sparse LU). Inactive cells get 0.
std::vector<std::vector<double>> steady_sensitivities(const Operator& model, const ParameterPerturbations& perturbed,
                                                      const std::vector<double>& c);

// sigma_k = sqrt(sum_ij s_ik Sigma_ij s_jk) for every cell k; sens[i] is dc/dp_i.
std::vector<double> standard_deviation(const std::vector<std::vector<double>>& sens, const ParameterSet& params);

// Derivatives dy/dp_i of a scalar output y(c) of the field (a segregation index), by central
// differences along each sensitivity, with a step that moves c by 1e-6 at most.
std::vector<double> output_gradient(const std::function<double(const std::vector<double>&)>& y,
                                    const std::vector<double>& c, const std::vector<std::vector<double>>& sens);
// sqrt(g^T Sigma g).
double standard_deviation(const std::vector<double>& gradient, const ParameterSet& params);

}  // namespace segflow::continuum
