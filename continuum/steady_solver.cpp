#include "continuum/steady_solver.hpp"

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sunlinsol/sunlinsol_spgmr.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "continuum/integrate.hpp"
#include "continuum/line_preconditioner.hpp"
#include "continuum/serial_vector_ops.hpp"

namespace segflow::continuum {

namespace {

struct PseudoStep {
  const Operator* model = nullptr;
  std::vector<Term> terms;
  std::vector<double> c_n;  // the state at the start of the pseudo step
  double dtau = 0.0;
  LinePreconditioner line;
  std::vector<double> scratch;
};

// G(u) = u - c_n - dtau L(u)
int residual(N_Vector uu, N_Vector gg, void* ud) {
  auto* p = static_cast<PseudoStep*>(ud);
  const double* u = N_VGetArrayPointer(uu);
  double* g = N_VGetArrayPointer(gg);
  p->model->rhs(u, g, p->terms);
  const std::size_t n = p->c_n.size();
  for (std::size_t k = 0; k < n; ++k) {
    g[k] = u[k] - p->c_n[k] - p->dtau * g[k];
    if (!std::isfinite(g[k])) return 1;  // recoverable: KINSOL halves the Newton step
  }
  return 0;
}

int precond_setup(N_Vector uu, N_Vector, N_Vector, N_Vector, void* ud) {
  auto* p = static_cast<PseudoStep*>(ud);
  p->line.assemble(*p->model, N_VGetArrayPointer(uu), p->terms);
  p->line.factor(p->dtau);
  return 0;
}

int precond_solve(N_Vector, N_Vector, N_Vector, N_Vector, N_Vector vv, void* ud) {
  auto* p = static_cast<PseudoStep*>(ud);
  double* v = N_VGetArrayPointer(vv);
  p->scratch.assign(v, v + p->c_n.size());
  p->line.solve(p->scratch.data(), v, p->dtau);
  return 0;
}

// Full Newton steps first, no line search: the pseudo step is the globalization (Kelley & Keyes
// 1998), and where the limited reconstruction makes G(u) non-smooth a line search rejects steps the
// pseudo-time term would have kept (docs/performance.md, the continuum solver). A full-step solve
// that does not converge is retried once at the same dtau with KINSOL's line search, and only if
// that fails too is dtau cut. Steep fluxes need the retry (the R = 4 volume-weighted hard case
// stalls without it). The caps are the tumbler's measured best (30 full-step iterations against
// 20 or 50).
//
// A full-step solve that stops short of its tolerance is not wasted when its last iterate is closer
// to steady state than the step's start (a lower rms distance d): pseudo-transient continuation
// needs each step to make progress toward L(u) = 0, not an exact backward-Euler step (inexact
// steps are within Kelley & Keyes's 1998 analysis; that a decrease of d by 0.1 % suffices is
// measured here, not proved). d is that of the iterate as it would be accepted (a closed
// domain's mass put back). That iterate is kept, dtau held, and
// only a solve without progress is retried. Measured on the tumbler under last-bit perturbations
// of its rotation rate (scripts/steady_path_ensemble.py, nine draws): without this rule the solve
// took 23 to 284 pseudo steps and one draw stalled into the march (368 s); with it 22 to 42, a
// median of 24. Progress must be strict: keeping iterates that leave d unchanged let a solve at
// d = 3e-8 (tolerance 1e-8) repeat itself until max_steps. And the kept iterate must lie in
// [0, 1] to within kOvershoot: a short solve of the h/lambda = 1e4 layer undershot to -2.4e-5
// and its state would have been carried to the end.
constexpr int kFullStepIters = 30, kLineSearchIters = 12;
// The distance rule alone holds dtau wherever d rises, as it does while a front crosses the
// domain (the heap's deposit filling it), however easily the steps are solved. So dtau also grows
// by at least kEasyGrowth after two pseudo steps in a row whose backward-Euler systems Newton
// solved in at most kEasySolveIters iterations (the system is easy at this dtau); a failed solve
// cuts dtau and starts the count again. Measured in docs/performance.md ("The pseudo step grows
// through a front"), with the one-easy-step variant that the hard cases' boundary layer refused.
constexpr long kEasySolveIters = 3;
constexpr double kEasyGrowth = 1.5;
// "Lower" means lower by at least this fraction of the step's start: kept steps hold dtau, so a
// run of them making vanishing progress would otherwise creep to max_steps.
constexpr double kKeptShortMargin = 1e-3;
// The steady state is bounded, so a converged iterate further outside [0, 1] than this is not
// taken as the answer (the caller then marches). Only the end is checked: the loose early solves
// of steep fluxes overshoot by more on their way (rejecting those stalls the R = 4
// volume-weighted hard case), and converged states do leave [0, 1] by a little where a boundary
// layer is far below a cell (2e-7 measured at h/lambda = 1e4, 1/50 cell).
constexpr double kOvershoot = 1e-6;

bool within_bounds(const double* u, int n) {
  const auto [lo, hi] = std::minmax_element(u, u + n);
  return *lo >= -kOvershoot && *hi <= 1.0 + kOvershoot;
}

bool finite_values(const double* u, int n) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(u[k])) return false;
  return true;
}

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("SUNDIALS ") + what + " failed with flag " + std::to_string(flag));
}

// The root mean square of |L_k| / |J_kk| over the cells that evolve: the norm the pseudo step
// follows. The maximum (the stopping test) jumps between cells as fronts move and would shrink
// the step on a transient that is only moving, not failing.
double rms_distance(const std::vector<double>& f, const std::vector<double>& rate) {
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (f[k] == 0.0) continue;
    const double r = rate[k] > 0.0 ? f[k] / rate[k] : 0.0;
    s += r * r;
    ++n;
  }
  return n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
}

// A closed domain's mass is fixed, but each Newton solve leaves sum_k G_k = mass change at its
// residual (~1e-11 relative per step). The defect is put back where both species are present,
//   u_k += (M_n - M_u) w_k / sum_j w_j,   w_k = u_k (1 - u_k)   (uniform cells),
// so pure cells stay pure and the bounds hold.
void keep_mass(std::vector<double>& u, const std::vector<double>& c_n) {
  double defect = 0.0, wsum = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    defect += c_n[k] - u[k];
    wsum += std::max(0.0, u[k] * (1.0 - u[k]));
  }
  if (wsum <= 0.0) return;
  for (double& v : u) v += defect * std::max(0.0, v * (1.0 - v)) / wsum;
}

// KINSOL reports a Newton solve that ran out of iterations as an error; here it is an expected
// outcome (the pseudo step is then shortened), so its messages are kept, not printed.
void keep_error(int, const char*, const char*, char* msg, void* ud) { *static_cast<std::string*>(ud) = msg; }

struct KinsolOwned {
  N_Vector u = nullptr, uscale = nullptr, fscale = nullptr;
  SUNLinearSolver LS = nullptr;
  void* kin = nullptr;
  ~KinsolOwned() {
    if (kin) KINFree(&kin);
    if (LS) SUNLinSolFree(LS);
    for (N_Vector v : {u, uscale, fscale})
      if (v) N_VDestroy(v);
  }
};

}  // namespace

SteadySolution solve_steady(const Operator& model, const Numerics& num, const std::vector<double>& c0,
                            const SteadyOptions& opt, const std::function<void(double, double)>& progress) {
  const Grid& g = model.physics().grid;
  const int n = g.cells();
  if (static_cast<int>(c0.size()) != n) throw std::invalid_argument("continuum: initial field has the wrong size");

  SteadySolution out;
  out.c = c0;
  std::vector<double> f(static_cast<std::size_t>(n));
  model.rhs(out.c.data(), f.data());
  std::vector<double> rate = relaxation_rates(model, out.c.data());  // of out.c, kept current below
  out.distance = steady_distance(f, rate);
  if (out.distance <= num.steady_tol) {
    out.converged = true;
    return out;
  }

  sundials::Context sunctx;
  KinsolOwned o;
  PseudoStep ps;
  ps.model = &model;
  ps.terms = model.listed_terms();
  ps.line.nx = g.nx;
  ps.line.nz = g.nz;
  o.u = N_VNew_Serial(n, sunctx);
  use_compiled_serial_ops(o.u);  // before any clone: KINSOL's and GMRES's vectors inherit it
  o.uscale = N_VClone(o.u);
  o.fscale = N_VClone(o.u);
  N_VConst(1.0, o.uscale);
  o.kin = KINCreate(sunctx);
  if (!o.kin) throw std::runtime_error("SUNDIALS KINCreate failed");
  check(KINInit(o.kin, residual, o.u), "KINInit");
  check(KINSetUserData(o.kin, &ps), "KINSetUserData");
  std::string last_message;
  check(KINSetErrHandlerFn(o.kin, keep_error, &last_message), "KINSetErrHandlerFn");
  o.LS = SUNLinSol_SPGMR(o.u, SUN_PREC_RIGHT, 30, sunctx);  // KINSOL preconditions from the right
  if (!o.LS) throw std::runtime_error("SUNDIALS: cannot create SPGMR");
  check(SUNLinSol_SPGMRSetMaxRestarts(o.LS, 2), "SUNLinSol_SPGMRSetMaxRestarts");
  check(KINSetLinearSolver(o.kin, o.LS, nullptr), "KINSetLinearSolver");
  check(KINSetPreconditioner(o.kin, precond_setup, precond_solve), "KINSetPreconditioner");
  check(KINSetMaxSetupCalls(o.kin, 1), "KINSetMaxSetupCalls");  // the preconditioner follows the iterate
  check(KINSetScaledStepTol(o.kin, 1e-15), "KINSetScaledStepTol");

  const bool closed = model.closed_domain();
  const double tau0 = opt.first_step > 0.0 ? opt.first_step : 0.1 * characteristic_time(model);
  ps.dtau = tau0;
  double d_prev = rms_distance(f, rate);
  double* u = N_VGetArrayPointer(o.u);
  double* fs = N_VGetArrayPointer(o.fscale);
  bool line_search = false;  // the retry of a pseudo step whose full-step solve failed
  bool previous_easy = false;  // the last step was accepted, not retried, in at most kEasySolveIters, no failure since
  std::vector<double> trial_f(static_cast<std::size_t>(n));  // L of a short solve's last iterate
  std::vector<double> trial_u;                                // that iterate as it would be accepted
  while (out.pseudo_steps < opt.max_steps) {
    ps.c_n = out.c;
    std::copy(out.c.begin(), out.c.end(), u);
    // G_k / (1 + dtau |J_kk|): a change of concentration while dtau is small, the distance to
    // steady state |L_k| / |J_kk| once it is large, so one tolerance serves both ends
    for (int k = 0; k < n; ++k) fs[k] = 1.0 / (1.0 + ps.dtau * rate[static_cast<std::size_t>(k)]);
    // inexact early steps: a hundredth of the step's own starting residual, never below the goal
    const double start = ps.dtau * out.distance;
    const double solve_tol = std::max(0.5 * num.steady_tol, 1e-2 * std::min(start, out.distance));
    check(KINSetFuncNormTol(o.kin, solve_tol), "KINSetFuncNormTol");
    check(KINSetNumMaxIters(o.kin, line_search ? kLineSearchIters : kFullStepIters), "KINSetNumMaxIters");
    const int flag = KINSol(o.kin, o.u, line_search ? KIN_LINESEARCH : KIN_NONE, o.uscale, o.fscale);
    long v = 0;
    KINGetNumNonlinSolvIters(o.kin, &v);
    out.newton_iters += v;
    const long step_newton_iters = v;
    KINGetNumLinIters(o.kin, &v);
    out.lin_iters += v;
    KINGetNumFuncEvals(o.kin, &v);
    out.residual_evals += v;
    KINGetNumPrecEvals(o.kin, &v);
    out.prec_setups += v;
    KINGetNumBacktrackOps(o.kin, &v);
    out.backtracks += v;
    bool finite = flag >= 0;
    for (int k = 0; k < n && finite; ++k) finite = std::isfinite(u[k]);
    bool kept_short = false;
    if (flag < 0 && !line_search && finite_values(u, n)) {
      // Judged as it would be accepted (a closed domain's mass put back first), and only for a
      // real decrease: a run of kept steps holds dtau, so vanishing decreases must not count.
      trial_u.assign(u, u + n);
      if (closed) keep_mass(trial_u, ps.c_n);
      if (within_bounds(trial_u.data(), n)) {
        model.rhs(trial_u.data(), trial_f.data());
        kept_short = rms_distance(trial_f, relaxation_rates(model, trial_u.data())) < (1.0 - kKeptShortMargin) * d_prev;
      }
      if (kept_short) {
        ++out.kept_short_solves;
        finite = true;
      }
    }
    if (!finite) {
      if (!line_search) {  // the same step again, with a line search
        ++out.retried_solves;
        line_search = true;
        continue;
      }
      ++out.failed_solves;
      line_search = false;
      previous_easy = false;
      ps.dtau *= 0.25;
      if (ps.dtau < 1e-8 * tau0) {
        out.stall_reason = "the pseudo step shrank below 1e-8 of its start (KINSOL: " +
                           (last_message.empty() ? "flag " + std::to_string(flag) : last_message) + ")";
        return out;
      }
      continue;
    }
    const bool retried = line_search || kept_short;
    line_search = false;
    out.c.assign(u, u + n);
    if (closed) keep_mass(out.c, ps.c_n);
    out.pseudo_time += ps.dtau;
    ++out.pseudo_steps;
    model.rhs(out.c.data(), f.data());
    rate = relaxation_rates(model, out.c.data());
    out.distance = steady_distance(f, rate);
    out.distance_history.push_back(out.distance);
    if (progress) progress(out.pseudo_time, out.distance);
    if (out.distance <= num.steady_tol) {
      const auto [lo, hi] = std::minmax_element(out.c.begin(), out.c.end());
      out.converged = *lo >= -kOvershoot && *hi <= 1.0 + kOvershoot;
      if (!out.converged)
        out.stall_reason = "the steady iterate left [0, 1] (c from " + std::to_string(*lo) + " to " +
                           std::to_string(*hi) + ")";
      return out;
    }
    const double d_rms = rms_distance(f, rate);
    // a step that needed the line search, or kept a short solve, holds dtau: growing it invites
    // the next failure; the second of two easy steps in a row grows it by kEasyGrowth or more
    const bool easy = !retried && step_newton_iters <= kEasySolveIters;
    const double least = easy && previous_easy ? kEasyGrowth : 1.0;
    previous_easy = easy;
    if (!retried) ps.dtau *= std::clamp(d_prev / std::max(d_rms, 1e-300), least, 10.0);
    d_prev = d_rms;
  }
  out.stall_reason = "no steady state after " + std::to_string(opt.max_steps) + " pseudo steps (distance " +
                     std::to_string(out.distance) + ")";
  return out;
}

}  // namespace segflow::continuum
