// Time integration of the method of lines with SUNDIALS (toolchain.md section 5):
//   bdf   CVODE BDF (orders 1-5), Newton with a banded direct solver (1D), and in 2D either
//         Newton-Krylov (GMRES with a line-implicit preconditioner, default) or sparse KLU;
//         Jacobians by coloured difference quotients of the full scheme or from dG/dc
//   imex  ARKODE ARKStep additive Runge-Kutta: the scene's implicit terms (Numerics::implicit_terms,
//         diffusion by default: an exact linear Jacobian) implicit, the others explicit
//   erk   ARKODE explicit Runge-Kutta on every term, the reference for smooth cases
// With RunPlan::sensitivities, BDF runs on CVODES and integrates the forward sensitivities with the
// state (staggered corrector, their errors controlled at the state's tolerances; sensitivity.hpp).
// Outputs are hit exactly (stop time set before each output). Optionally (Numerics::
// positivity_constraints) c >= 0 is enforced with the integrators' inequality constraints.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "continuum/sensitivity.hpp"
#include "continuum/terms.hpp"

namespace segflow::continuum {

struct SolverStats {
  long steps = 0, rhs_explicit = 0, rhs_implicit = 0, jac_evals = 0, lin_setups = 0;
  long nonlin_iters = 0, nonlin_conv_fails = 0, err_test_fails = 0, lin_rhs_evals = 0, lin_iters = 0;
  std::string table;  // SUNDIALS' own statistics table (PrintAllStats, table format)
};

struct Trajectory {
  std::vector<double> times;                // output times [s]
  std::vector<std::vector<double>> fields;  // c at each output
  std::vector<double> mass;                 // integral of c at each output
  std::vector<double> residual;             // max |dc/dt| at each output [1/s]
  std::vector<double> steady_distance;      // max_k |dc_k/dt| / |J_kk| at each output [-]
  double mass_drift = 0.0;     // closed domains: max |M - M0| / M0; open: 0 (see flux_imbalance)
  double flux_imbalance = 0.0; // open domains at the end: |net inflow rate| / inflow scale
  bool steady = false;
  // how it was computed: "march", "newton" (times are then 0 and the pseudo time), or
  // "march after newton stalled: <why>"
  std::string method = "march";
  int pseudo_steps = 0;
  double wall_seconds = 0.0;
  SolverStats stats;
  // dc/dp_i at each output, [output][parameter][cell], when the plan asked for them
  std::vector<std::vector<std::vector<double>>> sensitivities;
};

struct RunPlan {
  std::vector<double> output_times;  // fixed outputs (ascending, > 0); ignored when until_steady
  bool until_steady = false;
  double t_max = 1e9;        // [s] give up marching to steady after this time
  double first_output = 0.0; // [s] steady mode: first output time (0: from the problem's time scales)
  // Follow the sensitivities to these parameters (null: none): CVODES with BDF on the transient,
  // one linear solve per parameter at a steady state found by Newton. Refused for imex and erk.
  const ParameterPerturbations* sensitivities = nullptr;
};

// Called after each output with the time, the final time and the distance to steady state.
using Progress = std::function<void(double t, double t_end, double steady_distance)>;

// Throws std::runtime_error (naming the SUNDIALS flag) when the integrator fails. With
// plan.until_steady and Numerics::steady_method = newton the steady state is solved for directly
// (continuum/steady_solver.hpp) and the trajectory holds the initial and the steady field; if
// that stalls, the transient is marched from c0 instead and `method` says why.
Trajectory integrate(const Operator& model, const Numerics& numerics, std::vector<double> c0, const RunPlan& plan,
                     const Progress& progress = {});

// The shortest physical time scale of the listed terms [s] (segregation, diffusion, advection).
double characteristic_time(const Operator& model);

}  // namespace segflow::continuum
