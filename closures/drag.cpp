#include "closures/drag.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "closures/statistics.hpp"

namespace segflow::closures {

double drag_mu_of_I(double I) {
  constexpr double mu_s = 0.364, mu_2 = 0.772, I_c = 0.434;
  return I > 0.0 ? mu_s + (mu_2 - mu_s) / (I_c / I + 1.0) : mu_s;
}

double stokes_drag_K(double c_d, double rho, double g, double d_l, double gammadot, double p, double I) {
  return rho * g * d_l * d_l * gammadot / (6.0 * c_d * drag_mu_of_I(I) * p);
}

double stokes_drag_c_d(double K, double rho, double g, double d_l, double gammadot, double p, double I) {
  return rho * g * d_l * d_l * gammadot / (6.0 * K * drag_mu_of_I(I) * p);
}

const char* drag_term_name(DragTerm t) {
  switch (t) {
    case DragTerm::one: return "1";
    case DragTerm::c_l: return "c_l";
    case DragTerm::c_l2: return "c_l^2";
    case DragTerm::I: return "I";
    case DragTerm::c_l_I: return "c_l*I";
  }
  return "?";
}

DragTerm drag_term_from_name(const std::string& s) {
  for (DragTerm t : {DragTerm::one, DragTerm::c_l, DragTerm::c_l2, DragTerm::I, DragTerm::c_l_I})
    if (s == drag_term_name(t)) return t;
  throw std::invalid_argument("unknown drag term \"" + s + "\" (allowed: \"1\", \"c_l\", \"c_l^2\", \"I\", \"c_l*I\")");
}

namespace {
double basis_value(DragTerm t, double c_l, double I) {
  switch (t) {
    case DragTerm::one: return 1.0;
    case DragTerm::c_l: return c_l;
    case DragTerm::c_l2: return c_l * c_l;
    case DragTerm::I: return I;
    case DragTerm::c_l_I: return c_l * I;
  }
  return 0.0;
}
}  // namespace

std::vector<double> DragClosure::basis(double c_l, double I) const {
  std::vector<double> b;
  for (DragTerm t : terms) b.push_back(basis_value(t, c_l, I));
  return b;
}

double DragClosure::c_d(double c_l, double I) const {
  double v = 0.0;
  for (std::size_t k = 0; k < terms.size() && k < coefficients.size(); ++k)
    v += coefficients[k] * basis_value(terms[k], c_l, I);
  return v;
}

void DragClosure::validate(double I_min, double I_max) const {
  if (terms.empty()) throw std::invalid_argument("drag closure: no terms");
  if (coefficients.size() != terms.size()) throw std::invalid_argument("drag closure: one coefficient per term");
  for (std::size_t a = 0; a < terms.size(); ++a)
    for (std::size_t b = a + 1; b < terms.size(); ++b)
      if (terms[a] == terms[b]) throw std::invalid_argument(std::string("drag closure: term \"") +
                                                            drag_term_name(terms[a]) + "\" given twice");
  for (double a : coefficients)
    if (!std::isfinite(a)) throw std::invalid_argument("drag closure: a coefficient is not finite");
  const std::size_t n = terms.size();
  if (!covariance.empty()) {
    if (covariance.size() != n * n) throw std::invalid_argument("drag closure: the covariance is not terms x terms");
    for (std::size_t a = 0; a < n; ++a) {
      if (!(covariance[a * n + a] >= 0.0)) throw std::invalid_argument("drag closure: a negative variance");
      for (std::size_t b = 0; b < n; ++b)
        if (!(std::fabs(covariance[a * n + b] - covariance[b * n + a]) <=
              1e-9 * (std::fabs(covariance[a * n + b]) + std::fabs(covariance[b * n + a])) + 1e-300))
          throw std::invalid_argument("drag closure: the covariance is not symmetric");
    }
  }
  // c_d is affine in I for each c_l and quadratic in c_l: its minimum over the box lies on an I
  // end, at a c_l corner or the quadratic's vertex, so a fine grid of c_l at both I ends finds it.
  for (double I : {I_min, I_max})
    for (int k = 0; k <= 200; ++k)
      if (!(c_d(k / 200.0, I) > 0.0))
        throw std::invalid_argument("drag closure: c_d <= 0 at c_l = " + std::to_string(k / 200.0) +
                                    ", I = " + std::to_string(I));
}

DragFit fit_drag(const std::vector<DragPoint>& points, const std::vector<DragTerm>& terms) {
  const auto n = static_cast<Eigen::Index>(points.size()), p = static_cast<Eigen::Index>(terms.size());
  if (p == 0 || n < p) throw std::invalid_argument("fit_drag: fewer points than terms");
  DragClosure base{terms, std::vector<double>(terms.size(), 0.0), {}};
  Eigen::MatrixXd A(n, p);
  Eigen::VectorXd y(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const DragPoint& q = points[static_cast<std::size_t>(k)];
    if (!(q.sigma > 0.0) || !std::isfinite(q.c_d)) throw std::invalid_argument("fit_drag: a point without a positive sigma");
    const std::vector<double> b = base.basis(q.c_l, q.I);
    for (Eigen::Index j = 0; j < p; ++j) A(k, j) = b[static_cast<std::size_t>(j)] / q.sigma;
    y(k) = q.c_d / q.sigma;
  }
  const Eigen::MatrixXd N = A.transpose() * A;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(N);
  if (lu.rank() < p || lu.rcond() < 1e-14) throw std::invalid_argument("fit_drag: the points cannot determine every term");
  const Eigen::VectorXd a = lu.solve(A.transpose() * y);
  Eigen::MatrixXd C = lu.inverse();
  DragFit f;
  f.closure = base;
  const Eigen::VectorXd r = y - A * a;
  f.chi2 = r.squaredNorm();
  f.dof = static_cast<int>(n - p);
  f.reduced_chi2 = f.dof > 0 ? f.chi2 / f.dof : 0.0;
  f.p_value = f.dof > 0 ? chi2_upper_tail(f.chi2, f.dof) : 1.0;
  f.error_scale = std::sqrt(std::max(1.0, f.reduced_chi2));
  C *= f.error_scale * f.error_scale;
  for (Eigen::Index j = 0; j < p; ++j) {
    f.closure.coefficients[static_cast<std::size_t>(j)] = a(j);
    f.errors.push_back(std::sqrt(C(j, j)));
    for (Eigen::Index i = 0; i < p; ++i) f.closure.covariance.push_back(C(j, i));
  }
  for (Eigen::Index k = 0; k < n; ++k) f.residuals.push_back(r(k));
  return f;
}

}  // namespace segflow::closures
