// Engquist-Osher numerical flux for the segregation flux J_seg = K G(c), G(c) = c (F_hat_l(c) - 1)
// (physics.md section 4).
//
// G is non-convex and, for asymmetric closures, peaks away from c = 1/2; it may even change sign
// (a fitted quadratic). Engquist-Osher handles any shape: split G into its increasing and
// decreasing parts,
//     G+(c) = int_0^c max(G'(s), 0) ds,    G-(c) = int_0^c min(G'(s), 0) ds,    G = G+ + G-,
// and take  F_EO(a, b) = G+(a) + G-(b)  for the lower state a and the upper state b (K >= 0, so
// waves with G' > 0 travel up). It is monotone, consistent, and continuously differentiable, so
// Newton iterations of the implicit integrators see a smooth residual:
//     dF/da = max(G'(a), 0),   dF/db = min(G'(b), 0).
// The split is exact: the critical points of G are located once (bracketing on a fine grid, then
// bisection on dG/dc), and G+ is a sum of G differences over the increasing pieces.
// G+ and G- of every segment below c's own are tabulated at construction, so a flux costs at most
// two evaluations of G.
//
// A drag that depends on the concentration (the measured c_d(c_l), closures/drag.hpp) enters as a
// weight on G: J_seg = K(z) m(c) G(c) with m(c) = 1 / (q0 + q1 c + q2 c^2), the drag relative to its
// value where K(z) was evaluated; the split above is then of m G, whatever its shape.
#pragma once

#include <vector>

#include "closures/closure.hpp"

namespace segflow::continuum {

class SegregationFlux {
 public:
  // drag_weight: q0, q1, q2 of m(c) above (empty: m = 1)
  explicit SegregationFlux(const closures::Closure& closure, std::vector<double> drag_weight = {});

  double G(double c) const { return q_.empty() ? closure_.G(c) : closure_.G(c) * weight(c); }
  double dG(double c) const;
  double flux(double lower, double upper) const { return G_plus(lower) + G_minus(upper); }
  double dflux_dlower(double lower) const;
  double dflux_dupper(double upper) const;
  double G_plus(double c) const;
  double G_minus(double c) const;
  const closures::Closure& closure() const { return closure_; }
  const std::vector<double>& critical_points() const { return critical_; }  // interior extrema of G
  double max_wave_speed() const { return max_dG_; }  // max |G'| on [0, 1], for explicit step limits

 private:
  static double clamp(double c) { return c < 0.0 ? 0.0 : (c > 1.0 ? 1.0 : c); }
  double weight(double c) const { return 1.0 / (q_[0] + c * (q_[1] + c * q_[2])); }
  closures::Closure closure_;
  std::vector<double> q_;
  std::vector<double> critical_;  // sorted
  std::vector<double> breaks_;    // 0, critical..., 1
  std::vector<bool> rising_;      // G increasing on [breaks_[k], breaks_[k+1]]
  std::vector<double> G_break_, plus_break_, minus_break_;  // G, G+, G- at breaks_[k]
  std::size_t segment(double c) const;  // k with breaks_[k] <= c <= breaks_[k+1]
  double max_dG_ = 0.0;
};

}  // namespace segflow::continuum
