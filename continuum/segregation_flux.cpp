#include "continuum/segregation_flux.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace segflow::continuum {

double SegregationFlux::dG(double c) const {
  if (q_.empty()) return closure_.dG_dc(c);
  // (m G)' = m G' + G m',  m' = -(q1 + 2 q2 c) m^2
  const double m = weight(c);
  return m * closure_.dG_dc(c) - closure_.G(c) * (q_[1] + 2.0 * q_[2] * c) * m * m;
}

SegregationFlux::SegregationFlux(const closures::Closure& closure, std::vector<double> drag_weight)
    : closure_(closure), q_(std::move(drag_weight)) {
  if (!q_.empty()) {
    if (q_.size() != 3) throw std::invalid_argument("segregation flux: the drag weight needs q0, q1, q2");
    for (int k = 0; k <= 100; ++k)
      if (!(q_[0] + (k / 100.0) * (q_[1] + (k / 100.0) * q_[2]) > 0.0))
        throw std::invalid_argument("segregation flux: the drag weight's denominator is not positive on [0, 1]");
  }
  constexpr int kScan = 4096;
  double prev = dG(0.0);
  max_dG_ = std::fabs(prev);
  for (int i = 1; i <= kScan; ++i) {
    const double c = static_cast<double>(i) / kScan;
    const double d = dG(c);
    max_dG_ = std::max(max_dG_, std::fabs(d));
    if ((prev > 0.0 && d < 0.0) || (prev < 0.0 && d > 0.0)) {
      double lo = static_cast<double>(i - 1) / kScan, hi = c;
      const bool lo_positive = prev > 0.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        if ((dG(mid) > 0.0) == lo_positive) lo = mid;
        else hi = mid;
      }
      critical_.push_back(0.5 * (lo + hi));
    }
    if (d != 0.0) prev = d;
  }
  breaks_.push_back(0.0);
  for (double c : critical_) breaks_.push_back(c);
  breaks_.push_back(1.0);
  double plus = 0.0, minus = 0.0;
  for (std::size_t k = 0; k + 1 < breaks_.size(); ++k) {
    const double g0 = G(breaks_[k]), g1 = G(breaks_[k + 1]);
    rising_.push_back(g1 >= g0);
    G_break_.push_back(g0);
    plus_break_.push_back(plus);
    minus_break_.push_back(minus);
    (g1 >= g0 ? plus : minus) += g1 - g0;
  }
}

std::size_t SegregationFlux::segment(double c) const {
  std::size_t k = 0;
  while (k + 2 < breaks_.size() && c > breaks_[k + 1]) ++k;
  return k;
}

// One G evaluation at most: the increasing (decreasing) pieces below c's segment are tabulated.
double SegregationFlux::G_plus(double c) const {
  c = clamp(c);
  const std::size_t k = segment(c);
  return plus_break_[k] + (rising_[k] ? G(c) - G_break_[k] : 0.0);
}

double SegregationFlux::G_minus(double c) const {
  c = clamp(c);
  const std::size_t k = segment(c);
  return minus_break_[k] + (rising_[k] ? 0.0 : G(c) - G_break_[k]);
}

double SegregationFlux::dflux_dlower(double lower) const {
  if (lower < 0.0 || lower > 1.0) return 0.0;  // the flux is flat outside [0, 1] (clamped)
  return std::max(dG(lower), 0.0);
}

double SegregationFlux::dflux_dupper(double upper) const {
  if (upper < 0.0 || upper > 1.0) return 0.0;
  return std::min(dG(upper), 0.0);
}

}  // namespace segflow::continuum
