#include "continuum/integrate.hpp"
#include "continuum/boundary.hpp"
#include "continuum/jacobian_assembly.hpp"
#include "continuum/line_preconditioner.hpp"
#include "continuum/serial_vector_ops.hpp"
#include "continuum/steady_solver.hpp"

#include <arkode/arkode_arkstep.h>
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

namespace segflow::continuum {

namespace {

// ---- what the SUNDIALS callbacks see ------------------------------------------------------------

struct Context {
  const Operator* model;
  std::vector<Term> explicit_terms, implicit_terms, all_terms;
  const SparsePattern* pattern = nullptr;
  bool one_d = true;
  bool difference_quotients = false;
  bool dq_implicit = false;  // imex: an implicit term is reconstructed (its first-order Jacobian is not exact)
  bool closed = false;  // no flux crosses the boundary: the Jacobian's columns sum to zero
  double rtol = 1e-6, atol = 1e-10;
  LinePreconditioner line;
  DqScratch dq;  // scratch for the coloured difference quotients
  const ParameterPerturbations* sens = nullptr;
};

// Error weights symmetric in the two species: 1 / (rtol min(c, 1 - c) + atol). With the usual
// rtol |c| + atol, a cell near c = 1 may err by rtol while a cell near 0 errs by atol, and BDF then
// overshoots c = 1 at fronts (measured 3e-5 at rtol 1e-6); weighting by the smaller of the two
// species' concentrations treats 1 - c (the small species) as carefully as c.
int symmetric_weights(N_Vector y, N_Vector ewt, void* ud) {
  auto* cx = static_cast<Context*>(ud);
  const double* c = N_VGetArrayPointer(y);
  double* w = N_VGetArrayPointer(ewt);
  for (int k = 0; k < cx->model->size(); ++k) {
    const double smaller = std::min(std::fabs(c[k]), std::fabs(1.0 - c[k]));
    w[k] = 1.0 / (cx->rtol * smaller + cx->atol);
  }
  return 0;
}

int rhs_all(sunrealtype, N_Vector y, N_Vector ydot, void* ud) {
  auto* cx = static_cast<Context*>(ud);
  cx->model->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), cx->all_terms);
  for (int k = 0; k < cx->model->size(); ++k)
    if (!std::isfinite(N_VGetArrayPointer(ydot)[k])) return 1;  // recoverable: the step is retried smaller
  return 0;
}

// CVODES' sensitivity right-hand sides: ds_i/dt = J s_i + df/dp_i (sensitivity.hpp).
int sensitivity_rhs(int Ns, sunrealtype, N_Vector y, N_Vector, N_Vector* yS, N_Vector* ySdot, void* ud, N_Vector,
                    N_Vector) {
  auto* cx = static_cast<Context*>(ud);
  for (int i = 0; i < Ns; ++i)
    cx->sens->tangent(static_cast<std::size_t>(i), N_VGetArrayPointer(y), N_VGetArrayPointer(yS[i]),
                      N_VGetArrayPointer(ySdot[i]));
  return 0;
}

int rhs_explicit(sunrealtype, N_Vector y, N_Vector ydot, void* ud) {
  auto* cx = static_cast<Context*>(ud);
  if (cx->explicit_terms.empty()) N_VConst(0.0, ydot);
  else cx->model->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), cx->explicit_terms);
  return 0;
}

int rhs_implicit(sunrealtype, N_Vector y, N_Vector ydot, void* ud) {
  auto* cx = static_cast<Context*>(ud);
  if (cx->implicit_terms.empty()) N_VConst(0.0, ydot);
  else cx->model->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), cx->implicit_terms);
  return 0;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

// The largest step the explicit terms allow, from the fastest signal of each (first-order
// estimates on the faces):
//   segregation  dz / max_f K_f max(|G'(c_a)|, |G'(c_b)|)     (the Engquist-Osher wave speed)
//   advection    dz / max |w|,  dx / max |u|
//   diffusion    dz^2 / (2 max D_z),  dx^2 / (2 max D_x)
// and 1 / h = sum of the listed terms' 1 / h_i: forward Euler's limit for the first-order scheme.
// The Runge-Kutta tableaux reach further (ARKODE's explicit ones about 2.5 on the negative real
// axis against Euler's 2), so 2 h is returned and ARKODE's cfl_fraction of 0.5 gives h. Without it the accuracy controller alone finds the
// stability limit by failing error tests: at a loose rtol it keeps stepping past the limit and
// back, and the noise it leaves holds |dc/dt| above the steady test (measured on the 1D chute,
// IMEX at rtol 1e-4: 30 000 steps, 5 500 failed, steady only at t = 3 500 s against 14 s at 1e-6).
int explicit_stability(N_Vector y, sunrealtype, sunrealtype* hstab, void* ud) {
  auto* cx = static_cast<Context*>(ud);
  const Operator& m = *cx->model;
  const Physics& p = m.physics();
  const Grid& g = p.grid;
  const double* c = N_VGetArrayPointer(y);
  auto listed = [&](Term t) {
    return std::find(cx->explicit_terms.begin(), cx->explicit_terms.end(), t) != cx->explicit_terms.end();
  };
  double rate = 0.0;  // 1 / h
  if (listed(Term::segregation) && !p.K_z.empty()) {
    double fastest = 0.0;
    for (int i = 0; i < g.nx; ++i)
      for (int j = 1; j < g.nz; ++j) {
        const double K = std::fabs(p.K_z[static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1) + static_cast<std::size_t>(j)]);
        const double a = std::fabs(m.flux().dG(c[g.index(i, j - 1)])), b = std::fabs(m.flux().dG(c[g.index(i, j)]));
        fastest = std::max(fastest, K * std::max(a, b));
      }
    rate += fastest / g.dz();
  }
  if (listed(Term::advection)) {
    if (!p.w_z.empty()) rate += max_abs(p.w_z) / g.dz();
    if (p.has_x_flux && !p.u_x.empty()) rate += max_abs(p.u_x) / g.dx();
  }
  if (listed(Term::diffusion)) {
    if (!p.D_z.empty()) rate += 2.0 * max_abs(p.D_z) / (g.dz() * g.dz());
    if (p.has_x_flux && !p.D_x.empty()) rate += 2.0 * max_abs(p.D_x) / (g.dx() * g.dx());
  }
  *hstab = rate > 0.0 ? 2.0 / rate : 0.0;  // 0: no limit
  return 0;
}

template <bool Implicit>
int jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
  auto* cx = static_cast<Context*>(ud);
  const std::vector<Term>& terms = Implicit ? cx->implicit_terms : cx->all_terms;
  if (cx->difference_quotients && (!Implicit || cx->dq_implicit)) {
    coloured_dq_jacobian(*cx->model, terms, N_VGetArrayPointer(y), J, cx->one_d ? nullptr : cx->pattern, cx->closed, cx->dq);
  } else if (cx->one_d) {
    SUNMatZero(J);
    BandSink sink(J, 1.0);
    cx->model->jacobian(N_VGetArrayPointer(y), sink, terms);
  } else {
    cx->pattern->install(J);
    SparseSink sink(J, *cx->pattern, 1.0);
    cx->model->jacobian(N_VGetArrayPointer(y), sink, terms);
  }
  return 0;
}

int precond_setup(sunrealtype, N_Vector y, N_Vector, sunbooleantype jok, sunbooleantype* jcur, sunrealtype gamma,
                  void* ud) {
  auto* cx = static_cast<Context*>(ud);
  if (!jok) {
    cx->line.assemble(*cx->model, N_VGetArrayPointer(y), cx->all_terms);
    *jcur = SUNTRUE;
  } else {
    *jcur = SUNFALSE;
  }
  cx->line.factor(gamma);
  return 0;
}

int precond_solve(sunrealtype, N_Vector, N_Vector, N_Vector r, N_Vector z, sunrealtype gamma, sunrealtype, int,
                  void* ud) {
  auto* cx = static_cast<Context*>(ud);
  cx->line.solve(N_VGetArrayPointer(r), N_VGetArrayPointer(z), gamma);
  return 0;
}

// GMRES on a closed domain. The Newton system (I - gamma J) x = b has 1^T J = 0 there (no flux
// leaves), so its exact solution keeps the mass, 1^T x = 1^T b, and BDF's corrector then
// conserves mass to round-off; GMRES stops at a residual that moves mass by up to its tolerance
// (measured 1e-10 over ten tumbler revolutions). The defect is returned where x itself moves,
//   x <- x + (1^T b - 1^T x) |x| / sum |x|,
// which leaves cells the correction does not touch untouched.
int mass_conserving_spgmr_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol) {
  const int flag = SUNLinSolSolve_SPGMR(S, A, x, b, tol);
  if (flag < 0) return flag;
  const sunindextype n = N_VGetLength(x);
  double* xs = N_VGetArrayPointer(x);
  const double* bs = N_VGetArrayPointer(b);
  double defect = 0.0, weight = 0.0;
  for (sunindextype k = 0; k < n; ++k) {
    defect += bs[k] - xs[k];
    weight += std::fabs(xs[k]);
  }
  if (weight > 0.0)
    for (sunindextype k = 0; k < n; ++k) xs[k] += defect * std::fabs(xs[k]) / weight;
  return flag;
}

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("SUNDIALS ") + what + " failed with flag " + std::to_string(flag));
}

std::string capture_stats(const std::function<void(FILE*)>& print) {
  char* buf = nullptr;
  std::size_t len = 0;
  FILE* f = open_memstream(&buf, &len);
  if (!f) return "";
  print(f);
  std::fclose(f);
  std::string s(buf, len);
  std::free(buf);
  return s;
}


// RAII owners of the SUNDIALS objects (freed before the context).
struct Owned {
  N_Vector y = nullptr, constraints = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* cvode = nullptr;
  void* ark = nullptr;
  N_Vector* yS = nullptr;
  int ns = 0;
  ~Owned() {
    if (cvode) CVodeFree(&cvode);
    if (yS) N_VDestroyVectorArray(yS, ns);
    if (ark) ARKStepFree(&ark);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (constraints) N_VDestroy(constraints);
    if (y) N_VDestroy(y);
  }
};

}  // namespace

double characteristic_time(const Operator& model) {
  const Physics& p = model.physics();
  const Grid& g = p.grid;
  double t = std::numeric_limits<double>::infinity();
  if (p.has(Term::segregation) && !p.K_z.empty()) {
    const double speed = max_abs(p.K_z) * std::max(model.flux().max_wave_speed(), 1e-300);
    if (speed > 0.0) t = std::min(t, g.depth / speed);
  }
  if (p.has(Term::diffusion) && !p.D_z.empty()) {
    const double D = max_abs(p.D_z);
    if (D > 0.0) t = std::min(t, g.depth * g.depth / D);
  }
  if (p.has(Term::advection)) {
    if (p.has_x_flux && !p.u_x.empty() && max_abs(p.u_x) > 0.0) t = std::min(t, g.length / max_abs(p.u_x));
    if (!p.w_z.empty() && max_abs(p.w_z) > 0.0) t = std::min(t, g.depth / max_abs(p.w_z));
  }
  return std::isfinite(t) ? t : 1.0;
}

namespace {

// Closed domains conserve mass exactly; open ones balance inflow and outflow at steady state.
void measure_balance(const Operator& model, Trajectory& tr) {
  const double m0 = tr.mass.front();
  if (model.closed_domain()) {
    for (double m : tr.mass) tr.mass_drift = std::max(tr.mass_drift, std::fabs(m - m0) / std::max(std::fabs(m0), 1e-300));
    return;
  }
  // the scale of the boundary fluxes (boundary.hpp): the inflow, or without one the volume flux
  // through all open faces
  double inflow = 0.0, through = 0.0;
  for_each_boundary_face(model.physics(), [&](const BoundaryFace& b) {
    (b.feeds ? inflow : through) += std::fabs(b.inward) * b.area;
  });
  const double scale = inflow > 0.0 ? inflow : through;
  tr.flux_imbalance = std::fabs(model.boundary_inflow_rate(tr.fields.back().data())) / std::max(scale, 1e-300);
}

// The steady solver's answer as a trajectory: the initial field at t = 0 and the steady one at
// the pseudo time the continuation covered.
Trajectory steady_trajectory(const Operator& model, const std::vector<double>& c0, const SteadySolution& s) {
  Trajectory tr;
  std::vector<double> f(c0.size());
  for (const std::vector<double>* c : {&c0, &s.c}) {
    model.rhs(c->data(), f.data());
    tr.times.push_back(c == &c0 ? 0.0 : s.pseudo_time);
    tr.fields.push_back(*c);
    tr.mass.push_back(model.mass(c->data()));
    tr.residual.push_back(max_abs(f));
    tr.steady_distance.push_back(steady_distance(model, c->data(), f));
  }
  tr.steady = true;
  tr.method = "newton";
  tr.pseudo_steps = s.pseudo_steps;
  SolverStats& st = tr.stats;
  st.steps = s.pseudo_steps;
  st.nonlin_iters = s.newton_iters;
  st.lin_iters = s.lin_iters;
  st.rhs_implicit = s.residual_evals;
  st.lin_setups = s.prec_setups;
  st.nonlin_conv_fails = s.failed_solves;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "Pseudo-transient Newton-Krylov (KINSOL, SPGMR, line preconditioner)\n"
                "Pseudo steps                 = %d\nKept short of tolerance      = %d\n"
                "Retried with a line search   = %d\n"
                "Failed pseudo steps          = %d\n"
                "Pseudo time                  = %.6g\nNewton iterations            = %ld\n"
                "Linear iterations            = %ld\nResidual evaluations         = %ld\n"
                "Preconditioner setups        = %ld\nLine-search backtracks       = %ld\n"
                "Final distance to steady     = %.3e\n",
                s.pseudo_steps, s.kept_short_solves, s.retried_solves, s.failed_solves, s.pseudo_time, s.newton_iters, s.lin_iters, s.residual_evals,
                s.prec_setups, s.backtracks, s.distance);
  st.table = buf;
  measure_balance(model, tr);
  return tr;
}

}  // namespace

namespace {

// ---- the march: one SUNDIALS integrator, set up, advanced output by output, and its counts ----

// What the callbacks see for this model and these numerics: which terms are implicit, whether the
// Jacobian is assembled from difference quotients, the 2D sparsity pattern.
struct MarchSetup {
  Context cx;
  bool implicit_nonlinear = false;  // an implicit term's Jacobian depends on the state
  std::unique_ptr<SparsePattern> pattern;
};

MarchSetup march_setup(const Operator& model, const Numerics& num) {
  MarchSetup m;
  Context& cx = m.cx;
  const Grid& g = model.physics().grid;
  cx.model = &model;
  cx.rtol = num.rtol;
  cx.atol = num.atol;
  cx.all_terms = model.listed_terms();
  cx.one_d = g.nx == 1;
  cx.difference_quotients = !num.analytic_jacobian && model.reconstruction() != Reconstruction::upwind;
  cx.closed = model.closed_domain();
  for (Term t : cx.all_terms) {
    const bool implicit = std::find(num.implicit_terms.begin(), num.implicit_terms.end(), t) != num.implicit_terms.end();
    (implicit ? cx.implicit_terms : cx.explicit_terms).push_back(t);
  }
  // segregation and advection are reconstructed (nonlinear through the limiter) unless upwind
  auto reconstructed = [&](Term t) { return t != Term::diffusion && model.reconstruction() != Reconstruction::upwind; };
  m.implicit_nonlinear = std::any_of(cx.implicit_terms.begin(), cx.implicit_terms.end(),
                                     [&](Term t) { return !Operator::is_linear(t) || reconstructed(t); });
  cx.dq_implicit = cx.difference_quotients && m.implicit_nonlinear;
  const bool dq_used = cx.difference_quotients && (num.integrator == Integrator::bdf ||
                                                   (num.integrator == Integrator::imex && cx.dq_implicit));
  if (!cx.one_d) {
    m.pattern = std::make_unique<SparsePattern>(g, dq_used ? 2 : 1);
    cx.pattern = m.pattern.get();
  }
  return m;
}

// The direct linear solver: banded in 1D (mu = ml = 2 covers the 5-point stencil of the
// reconstructed fluxes' difference quotients), sparse KLU in 2D.
void make_direct_solver(Owned& o, const Context& cx, int n, bool implicit_only, SUNContext sunctx) {
  if (cx.one_d) {
    const sunindextype bw = (cx.difference_quotients && (!implicit_only || cx.dq_implicit)) ? 2 : 1;
    o.A = SUNBandMatrix(n, bw, bw, sunctx);
    o.LS = SUNLinSol_Band(o.y, o.A, sunctx);
  } else {
    o.A = SUNSparseMatrix(n, n, static_cast<sunindextype>(cx.pattern->nnz()), CSR_MAT, sunctx);
    o.LS = SUNLinSol_KLU(o.y, o.A, sunctx);
  }
  if (!o.A || !o.LS) throw std::runtime_error("SUNDIALS: cannot create the linear solver");
}

// CVODES' BDF with the direct solver or, in 2D with num.krylov, Newton-Krylov; with forward
// sensitivities when asked (s_i(0) = 0).
void start_cvodes(Owned& o, Context& cx, const Numerics& num, const ParameterPerturbations* sens, int n,
                  SUNContext sunctx) {
  o.cvode = CVodeCreate(CV_BDF, sunctx);
  check(CVodeInit(o.cvode, rhs_all, 0.0, o.y), "CVodeInit");
  check(CVodeSetUserData(o.cvode, &cx), "CVodeSetUserData");
  check(CVodeWFtolerances(o.cvode, symmetric_weights), "CVodeWFtolerances");
  if (!cx.one_d && num.krylov) {
    // Newton-Krylov: exact Jacobian-vector products by difference quotients of the full scheme,
    // the line preconditioner above for the stiff vertical physics.
    const Grid& g = cx.model->physics().grid;
    cx.line.nx = g.nx;
    cx.line.nz = g.nz;
    o.LS = SUNLinSol_SPGMR(o.y, SUN_PREC_LEFT, 20, sunctx);
    if (!o.LS) throw std::runtime_error("SUNDIALS: cannot create SPGMR");
    if (cx.closed) o.LS->ops->solve = mass_conserving_spgmr_solve;
    check(CVodeSetLinearSolver(o.cvode, o.LS, nullptr), "CVodeSetLinearSolver");
    check(CVodeSetPreconditioner(o.cvode, precond_setup, precond_solve), "CVodeSetPreconditioner");
  } else {
    make_direct_solver(o, cx, n, false, sunctx);
    check(CVodeSetLinearSolver(o.cvode, o.LS, o.A), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(o.cvode, jac<false>), "CVodeSetJacFn");
  }
  check(CVodeSetMaxNumSteps(o.cvode, num.max_steps), "CVodeSetMaxNumSteps");
  if (sens) {
    // the error of sigma_i s_i is held to the state's tolerances: atol_i = atol / sigma_i
    cx.sens = sens;
    o.ns = static_cast<int>(sens->size());
    o.yS = N_VCloneVectorArray(o.ns, o.y);
    if (!o.yS) throw std::runtime_error("SUNDIALS: cannot allocate the sensitivity vectors");
    for (int i = 0; i < o.ns; ++i) N_VConst(0.0, o.yS[i]);
    check(CVodeSensInit(o.cvode, o.ns, CV_STAGGERED, sensitivity_rhs, o.yS), "CVodeSensInit");
    std::vector<double> atol_s;
    for (std::size_t i = 0; i < sens->size(); ++i) atol_s.push_back(num.atol / sens->scale(i));
    check(CVodeSensSStolerances(o.cvode, num.rtol, atol_s.data()), "CVodeSensSStolerances");
    check(CVodeSetSensErrCon(o.cvode, SUNTRUE), "CVodeSetSensErrCon");
  }
  if (num.positivity_constraints) check(CVodeSetConstraints(o.cvode, o.constraints), "CVodeSetConstraints");
}

// ARKODE's ARKStep: IMEX (the listed implicit terms by DIRK, the rest explicit) or explicit RK,
// the explicit part held to its stability limit.
void start_arkode(Owned& o, Context& cx, const Numerics& num, bool implicit_nonlinear, int n, SUNContext sunctx) {
  const bool imex = num.integrator == Integrator::imex;
  o.ark = imex ? ARKStepCreate(rhs_explicit, rhs_implicit, 0.0, o.y, sunctx)
               : ARKStepCreate(rhs_all, nullptr, 0.0, o.y, sunctx);
  if (!o.ark) throw std::runtime_error("SUNDIALS ARKStepCreate failed");
  if (!imex) cx.explicit_terms = cx.all_terms;  // every term is explicit (its stability limit below)
  check(ARKStepSetUserData(o.ark, &cx), "ARKStepSetUserData");
  check(ARKStepWFtolerances(o.ark, symmetric_weights), "ARKStepWFtolerances");
  if (imex) {
    make_direct_solver(o, cx, n, true, sunctx);
    check(ARKStepSetLinearSolver(o.ark, o.LS, o.A), "ARKStepSetLinearSolver");
    check(ARKStepSetJacFn(o.ark, jac<true>), "ARKStepSetJacFn");
    // linear implicit terms (diffusion; upwind advection) have a constant Jacobian: one Newton iteration
    if (!implicit_nonlinear) check(ARKStepSetLinear(o.ark, 0), "ARKStepSetLinear");
  }
  check(ARKStepSetMaxNumSteps(o.ark, num.max_steps), "ARKStepSetMaxNumSteps");
  check(ARKStepSetStabilityFn(o.ark, explicit_stability, &cx), "ARKStepSetStabilityFn");
  // IMEX: ARKODE's constraint test rejects the round-off-level values (|c| ~ 1e-20) that the DIRK
  // diffusion solves leave in cells that are exactly 0, shrinking the step until it gives up.
  // Positivity then rests on the fluxes alone (monotone, bounded reconstruction), which the
  // tests check at every output.
  if (num.positivity_constraints && num.integrator == Integrator::erk)
    check(ARKStepSetConstraints(o.ark, o.constraints), "ARKStepSetConstraints");
}

// Advances the started integrator to tout (stopping there exactly); returns the time reached and,
// with sensitivities, appends them at that time to `sensitivities`.
double advance_to(Owned& o, double tout, int n, std::vector<std::vector<std::vector<double>>>* sensitivities) {
  double t = 0.0;
  if (o.cvode) {
    check(CVodeSetStopTime(o.cvode, tout), "CVodeSetStopTime");
    check(CVode(o.cvode, tout, o.y, &t, CV_NORMAL), "CVode");
    if (o.ns > 0 && sensitivities) {
      double ts = 0.0;
      check(CVodeGetSens(o.cvode, &ts, o.yS), "CVodeGetSens");
      std::vector<std::vector<double>> out;
      for (int i = 0; i < o.ns; ++i) out.emplace_back(N_VGetArrayPointer(o.yS[i]), N_VGetArrayPointer(o.yS[i]) + n);
      sensitivities->push_back(std::move(out));
    }
  } else {
    check(ARKStepSetStopTime(o.ark, tout), "ARKStepSetStopTime");
    check(ARKStepEvolve(o.ark, tout, o.y, &t, ARK_NORMAL), "ARKStepEvolve");
  }
  return t;
}

SolverStats march_stats(Owned& o, const Numerics& num) {
  SolverStats st;
  if (o.cvode) {
    CVodeGetNumSteps(o.cvode, &st.steps);
    CVodeGetNumRhsEvals(o.cvode, &st.rhs_implicit);
    CVodeGetNumJacEvals(o.cvode, &st.jac_evals);
    CVodeGetNumLinSolvSetups(o.cvode, &st.lin_setups);
    CVodeGetNumNonlinSolvIters(o.cvode, &st.nonlin_iters);
    CVodeGetNumNonlinSolvConvFails(o.cvode, &st.nonlin_conv_fails);
    CVodeGetNumErrTestFails(o.cvode, &st.err_test_fails);
    CVodeGetNumLinRhsEvals(o.cvode, &st.lin_rhs_evals);
    CVodeGetNumLinIters(o.cvode, &st.lin_iters);
    st.table = capture_stats([&](FILE* fp) { CVodePrintAllStats(o.cvode, fp, SUN_OUTPUTFORMAT_TABLE); });
  } else {
    ARKStepGetNumSteps(o.ark, &st.steps);
    ARKStepGetNumRhsEvals(o.ark, &st.rhs_explicit, &st.rhs_implicit);
    ARKStepGetNumErrTestFails(o.ark, &st.err_test_fails);
    if (num.integrator == Integrator::imex) {
      ARKStepGetNumJacEvals(o.ark, &st.jac_evals);
      ARKStepGetNumLinSolvSetups(o.ark, &st.lin_setups);
      ARKStepGetNumNonlinSolvIters(o.ark, &st.nonlin_iters);
      ARKStepGetNumNonlinSolvConvFails(o.ark, &st.nonlin_conv_fails);
    }
    st.table = capture_stats([&](FILE* fp) { ARKStepPrintAllStats(o.ark, fp, SUN_OUTPUTFORMAT_TABLE); });
  }
  return st;
}

// The output times: the plan's, or toward a steady state a doubling sequence from a small
// fraction of the shortest time scale up to t_max.
std::vector<double> output_times(const Operator& model, const RunPlan& plan) {
  if (!plan.until_steady) return plan.output_times;
  std::vector<double> outs;
  const double t1 = plan.first_output > 0.0 ? plan.first_output : 1e-3 * characteristic_time(model);
  for (double t = t1; t < plan.t_max * 1.0000001; t *= 2.0) outs.push_back(t);
  if (outs.empty() || outs.back() < plan.t_max) outs.push_back(plan.t_max);
  return outs;
}

// Appends the state c at time t with its mass, residual and distance to steady state; returns
// that distance.
double record(Trajectory& tr, const Operator& model, double t, std::vector<double> c, std::vector<double>& f) {
  model.rhs(c.data(), f.data());
  const double d = steady_distance(model, c.data(), f);
  tr.times.push_back(t);
  tr.mass.push_back(model.mass(c.data()));
  tr.residual.push_back(max_abs(f));
  tr.steady_distance.push_back(d);
  tr.fields.push_back(std::move(c));
  return d;
}

}  // namespace

Trajectory integrate(const Operator& model, const Numerics& num, std::vector<double> c0, const RunPlan& plan,
                     const Progress& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  const int n = model.physics().grid.cells();
  if (static_cast<int>(c0.size()) != n) throw std::invalid_argument("continuum: initial field has the wrong size");

  const ParameterPerturbations* sens = plan.sensitivities && plan.sensitivities->size() ? plan.sensitivities : nullptr;
  if (sens && num.integrator != Integrator::bdf)
    throw std::invalid_argument(std::string("continuum: sensitivities (uncertainty bands) need integrator = \"bdf\" "
                                            "(CVODES); this scene uses \"") + integrator_name(num.integrator) + "\"");
  auto zero_sensitivities = [&] { return std::vector<std::vector<double>>(sens->size(), std::vector<double>(c0.size(), 0.0)); };

  // Toward a steady state with Newton: solved for directly, or, if that stalls, marched.
  std::string stalled;
  if (plan.until_steady && num.steady_method == SteadyMethod::newton) {
    SteadyOptions so;
    so.max_steps = num.max_pseudo_steps;
    const SteadySolution s = solve_steady(model, num, c0, so, [&](double tau, double d) {
      if (progress) progress(tau, plan.t_max, d);
    });
    if (s.converged) {
      Trajectory tr = steady_trajectory(model, c0, s);
      if (sens) tr.sensitivities = {zero_sensitivities(), steady_sensitivities(model, *sens, s.c)};
      tr.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      return tr;
    }
    stalled = "march after newton stalled: " + s.stall_reason;
  }

  sundials::Context sunctx;
  Owned o;
  MarchSetup setup = march_setup(model, num);
  o.y = N_VNew_Serial(n, sunctx);
  use_compiled_serial_ops(o.y);  // before any clone: the integrator's vectors inherit it
  std::copy(c0.begin(), c0.end(), N_VGetArrayPointer(o.y));
  o.constraints = N_VClone(o.y);
  N_VConst(1.0, o.constraints);  // c >= 0
  if (num.integrator == Integrator::bdf) start_cvodes(o, setup.cx, num, sens, n, sunctx);
  else start_arkode(o, setup.cx, num, setup.implicit_nonlinear, n, sunctx);

  const std::vector<double> outs = output_times(model, plan);
  std::vector<double> f(static_cast<std::size_t>(n));
  Trajectory tr;
  record(tr, model, 0.0, c0, f);
  if (sens) tr.sensitivities.push_back(zero_sensitivities());
  const double* y = N_VGetArrayPointer(o.y);
  for (double tout : outs) {
    const double t = advance_to(o, tout, n, sens ? &tr.sensitivities : nullptr);
    const double d = record(tr, model, t, std::vector<double>(y, y + n), f);
    if (progress) progress(t, plan.until_steady ? plan.t_max : outs.back(), d);
    if (plan.until_steady && d <= num.steady_tol) {
      tr.steady = true;
      break;
    }
  }
  tr.stats = march_stats(o, num);
  measure_balance(model, tr);
  if (!stalled.empty()) tr.method = stalled;
  tr.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return tr;
}

}  // namespace segflow::continuum
