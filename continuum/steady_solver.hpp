// The steady state of dc/dt = L(c) found directly, without following the physical transient:
// pseudo-transient continuation (Kelley & Keyes, SIAM J. Numer. Anal. 35, 1998) with switched
// evolution relaxation (Mulder & van Leer, J. Comput. Phys. 59, 1985). Each pseudo step is one
// backward-Euler step in a pseudo time,
//   G(u) = u - c_n - dtau_n L(u) = 0,
// solved by KINSOL's inexact Newton (full steps; a line search only to retry a failed solve) with
// GMRES, right-preconditioned by the line preconditioner P = I - dtau_n (J_z + J_west)
// (continuum/line_preconditioner.hpp), Jacobian-vector products by difference quotients of the
// full reconstructed scheme. The pseudo step grows as the distance to steady state falls,
// measured as the root mean square d of |L_k| / |J_kk| (the march's stopping measure is its
// maximum):
//   dtau_{n+1} = dtau_n clamp(d_{n-1} / d_n, g, 10),  g = 1.5 when this step and the one accepted
//                before it were each solved in at most 3 Newton iterations, neither retried and no
//                failed solve between them; g = 1 otherwise
// (held after a step that needed the line-search retry or kept a solve short of its tolerance),
// and shrinks fourfold only after a failed Newton solve and its retry. (With the two-sided rule, min(10, ratio), a front moving through the
// R = 4 volume-weighted column made d rise and fall by half and held dtau there for 300 pseudo
// steps; the solves themselves never failed.) As dtau -> infinity the step is Newton on L(u) = 0
// itself, converging quadratically; a small dtau early keeps the iterate on the physical path, so
// it finds the state the march would reach. Backward Euler conserves a closed domain's mass up to
// each solve's residual (sum_k G_k = mass change when sum_k L_k = 0); that drift is measured and
// reported like the march's.
//
// It stops when d <= Numerics::steady_tol (converged), or gives up (stalled) after max_steps
// pseudo steps or when dtau has shrunk below 1e-8 of its start; the caller then marches.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "continuum/terms.hpp"

namespace segflow::continuum {

struct SteadySolution {
  std::vector<double> c;             // the last iterate (the steady state when converged)
  bool converged = false;
  double distance = 0.0;             // d of c
  double pseudo_time = 0.0;          // sum of the pseudo steps taken [s]
  int pseudo_steps = 0;
  int kept_short_solves = 0;  // full-step solves short of tolerance whose last iterate was kept (closer to steady)
  int retried_solves = 0;  // full-step solves that failed and were retried with a line search
  int failed_solves = 0;   // solves that failed with the line search too (each cut dtau fourfold)
  long newton_iters = 0, lin_iters = 0, residual_evals = 0, prec_setups = 0, backtracks = 0;
  std::vector<double> distance_history;  // d after each accepted pseudo step
  std::string stall_reason;              // when not converged
};

struct SteadyOptions {
  int max_steps = 300;
  double first_step = 0.0;  // [s] first pseudo step (0: a tenth of the problem's shortest time scale)
};

SteadySolution solve_steady(const Operator& model, const Numerics& numerics, const std::vector<double>& c0,
                            const SteadyOptions& options = {},
                            const std::function<void(double pseudo_time, double distance)>& progress = {});

}  // namespace segflow::continuum
