#include "calibrate/stationarity.hpp"

#include <algorithm>
#include <cmath>

#include "dem/measure.hpp"

namespace segflow::calibrate {

double half_window_z(const std::vector<double>& window) {
  if (window.size() < 4) return NAN;
  const dem::SeriesStats s = dem::analyze_series(window, 1.0, 0.0);
  const double e = std::hypot(s.half_se[0], s.half_se[1]);
  return e > 0.0 ? (s.half_mean[1] - s.half_mean[0]) / e : NAN;
}

EnsembleStationarity judge_stationarity(const std::vector<double>& z) {
  EnsembleStationarity e;
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (double v : z)
    if (std::isfinite(v)) {
      sum += v;
      sum2 += v * v;
      ++n;
    }
  for (double v : z) {
    StationarityVerdict r;
    r.z = v;
    if (std::isfinite(v)) {
      // the others' mean square; with fewer than two others there is no ensemble to judge by
      if (n >= 3) r.scale = std::max(1.0, std::sqrt((sum2 - v * v) / static_cast<double>(n - 1)));
      r.stationary = std::fabs(v) <= 3.0 * r.scale;
    }
    e.runs.push_back(r);
  }
  if (n > 0) {
    e.drift = sum / static_cast<double>(n);
    e.drift_error = std::sqrt(sum2 / static_cast<double>(n) / static_cast<double>(n));
    e.common_drift = n >= 3 && std::fabs(e.drift) > 3.0 * e.drift_error;
  }
  return e;
}

}  // namespace segflow::calibrate
