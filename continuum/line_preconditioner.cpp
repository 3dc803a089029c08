#include "continuum/line_preconditioner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segflow::continuum {

double steady_distance(const Operator& model, const double* c, const std::vector<double>& f) {
  const std::size_t n = f.size();
  std::vector<double> lo(n, 0.0), di(n, 0.0), up(n, 0.0);
  ColumnTridiagonalSink sink(model.physics().grid.nz, lo, di, up);
  model.jacobian(c, sink);
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (f[k] == 0.0) continue;
    const double rate = std::fabs(di[k]);
    worst = std::max(worst, rate > 0.0 ? std::fabs(f[k]) / rate : std::numeric_limits<double>::infinity());
  }
  return worst;
}


}  // namespace segflow::continuum
