// A measured quantity taken to the limit where a numerical aid vanishes (the shear stabilizer's
// pull K_s -> 0): the weighted straight line
//   y_k = y_0 + b x_k,   weights 1/sigma_k^2,
// by the normal equations, its intercept y_0 the limit. The covariance (A^T W A)^-1 is scaled by
// max(1, chi^2/dof) (as the closure fits, closures/fit.hpp): where the points scatter about the
// line more than their errors allow, the limit is no better known than that scatter. A curved
// approach to the limit shows as a small p_value; the straight line then understates the error.
#pragma once

#include <vector>

namespace segflow::calibrate {

struct ZeroLimit {
  double limit = 0.0, limit_error = 0.0;  // y_0 and its standard error
  double slope = 0.0, slope_error = 0.0;  // b
  double chi2 = 0.0;
  int dof = 0;
  double p_value = 1.0;
  // how far a point sits from the limit in its own and the limit's combined error
  double z_from_limit(double y, double sigma) const;
};

// Throws std::invalid_argument for fewer than two distinct x, sizes that differ, a sigma that is
// not positive, or a non-finite value.
ZeroLimit extrapolate_to_zero(const std::vector<double>& x, const std::vector<double>& y,
                              const std::vector<double>& sigma);

}  // namespace segflow::calibrate
