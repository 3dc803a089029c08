#include "calibrate/extrapolation.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "closures/statistics.hpp"

namespace segflow::calibrate {

double ZeroLimit::z_from_limit(double y, double sigma) const {
  return (y - limit) / std::hypot(sigma, limit_error);
}

ZeroLimit extrapolate_to_zero(const std::vector<double>& x, const std::vector<double>& y,
                              const std::vector<double>& sigma) {
  if (x.size() != y.size() || x.size() != sigma.size())
    throw std::invalid_argument("extrapolate_to_zero: x, y and sigma differ in length");
  // sums of the weighted normal equations [S Sx; Sx Sxx] (y0, b) = (Sy, Sxy)
  double S = 0.0, Sx = 0.0, Sxx = 0.0, Sy = 0.0, Sxy = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!std::isfinite(x[k]) || !std::isfinite(y[k]) || !(sigma[k] > 0.0) || !std::isfinite(sigma[k]))
      throw std::invalid_argument("extrapolate_to_zero: point " + std::to_string(k + 1) +
                                  " has a non-finite value or a sigma that is not positive");
    const double w = 1.0 / (sigma[k] * sigma[k]);
    S += w;
    Sx += w * x[k];
    Sxx += w * x[k] * x[k];
    Sy += w * y[k];
    Sxy += w * x[k] * y[k];
  }
  const double det = S * Sxx - Sx * Sx;
  if (x.size() < 2 || !(det > 1e-12 * S * Sxx))
    throw std::invalid_argument("extrapolate_to_zero needs at least two distinct x");
  ZeroLimit r;
  r.limit = (Sxx * Sy - Sx * Sxy) / det;
  r.slope = (S * Sxy - Sx * Sy) / det;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double d = (y[k] - r.limit - r.slope * x[k]) / sigma[k];
    r.chi2 += d * d;
  }
  r.dof = static_cast<int>(x.size()) - 2;
  const double birge = r.dof > 0 ? std::max(1.0, r.chi2 / r.dof) : 1.0;
  r.limit_error = std::sqrt(Sxx / det * birge);
  r.slope_error = std::sqrt(S / det * birge);
  r.p_value = r.dof > 0 ? closures::chi2_upper_tail(r.chi2, r.dof) : 1.0;
  return r;
}

}  // namespace segflow::calibrate
