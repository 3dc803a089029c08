#include "continuum/line_preconditioner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segflow::continuum {

std::vector<double> relaxation_rates(const Operator& model, const double* c) {
  const std::size_t n = static_cast<std::size_t>(model.size());
  std::vector<double> lo(n, 0.0), di(n, 0.0), up(n, 0.0);
  ColumnTridiagonalSink sink(model.physics().grid.nz, lo, di, up);
  model.jacobian(c, sink);
  for (double& d : di) d = std::fabs(d);
  return di;
}

double steady_distance(const std::vector<double>& f, const std::vector<double>& rate) {
  double worst = 0.0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (f[k] == 0.0) continue;
    worst = std::max(worst, rate[k] > 0.0 ? std::fabs(f[k]) / rate[k] : std::numeric_limits<double>::infinity());
  }
  return worst;
}

double steady_distance(const Operator& model, const double* c, const std::vector<double>& f) {
  return steady_distance(f, relaxation_rates(model, c));
}

}  // namespace segflow::continuum
