// The drag closure measured in the DEM (docs/physics.md section 5): the coefficient c_d of the
// Stokes-like drag on a large grain relative to the mixture,
//   f_drag = c_d pi eta d_l w_l,  eta = mu(I) p / gammadot,
// so that a net force (F_hat_l - 1) m_l g drives w_l = K (F_hat_l - 1) with
//   K = rho g d_l^2 gammadot / (6 c_d mu(I) p)                                            [m/s]
// (the continuum's mu_I drag, continuum/flows.hpp, with the borrowed c_d replaced). mu(I) here only
// converts a measured K into c_d and back at the same I, p and gammadot, so at a measured point
// the prediction uses the measured K exactly; between points c_d is the fitted surface
//   c_d(c_l, I) = sum_k a_k b_k(c_l, I),  b_k in {1, c_l, c_l^2, I, c_l I}
// with the coefficients' covariance from a weighted linear least-squares fit. Pure math, no I/O.
#pragma once

#include <string>
#include <vector>

namespace segflow::closures {

// The rheology of the drag's viscosity eta = mu(I) p / gammadot (Duan et al., JFM 2025, as
// continuum/flows.hpp's mu_I drag): mu(I) = mu_s + (mu_2 - mu_s) / (I_c / I + 1),
// mu_s = 0.364, mu_2 = 0.772, I_c = 0.434.
double drag_mu_of_I(double I);
// K = rho g d_l^2 gammadot / (6 c_d mu(I) p) [m/s], and its inverse for c_d.
double stokes_drag_K(double c_d, double rho, double g, double d_l, double gammadot, double p, double I);
double stokes_drag_c_d(double K, double rho, double g, double d_l, double gammadot, double p, double I);

enum class DragTerm { one, c_l, c_l2, I, c_l_I };
const char* drag_term_name(DragTerm t);            // "1", "c_l", "c_l^2", "I", "c_l*I"
DragTerm drag_term_from_name(const std::string& s);  // throws std::invalid_argument naming the allowed ones

struct DragClosure {
  std::vector<DragTerm> terms;
  std::vector<double> coefficients;  // a_k, one per term
  std::vector<double> covariance;    // row-major, terms x terms (empty: no errors)
  double c_d(double c_l, double I) const;
  // d c_d / d a_k at (c_l, I): the basis functions themselves
  std::vector<double> basis(double c_l, double I) const;
  // Throws std::invalid_argument unless terms and coefficients match, every term once, the
  // covariance square and symmetric, and c_d > 0 over c_l in [0, 1] and I in [I_min, I_max].
  void validate(double I_min, double I_max) const;
};

struct DragPoint {
  double c_l = 0.5, I = 0.04;  // where it was measured
  double c_d = 2.0;            // measured
  double sigma = 0.0;          // its standard error (> 0)
};

struct DragFit {
  DragClosure closure;
  std::vector<double> errors;     // sqrt(diag(covariance))
  std::vector<double> residuals;  // (c_d - model) / sigma per point
  double chi2 = 0.0;
  int dof = 0;
  double reduced_chi2 = 0.0, p_value = 1.0;
  double error_scale = 1.0;       // sqrt(max(1, chi2/dof)), already in the covariance (as closures/fit.hpp)
};
// Weighted linear least squares; throws std::invalid_argument with fewer points than terms, a
// non-positive sigma, or a singular design (e.g. every point at one I with an I term).
DragFit fit_drag(const std::vector<DragPoint>& points, const std::vector<DragTerm>& terms);

}  // namespace segflow::closures
