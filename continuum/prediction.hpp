// One closure's prediction of a scene (physics.md section 4): the solve, the band of its
// uncertainty (first order: the parameters' covariance through the sensitivities of
// continuum/sensitivity.hpp), and on request a Monte Carlo check of that band (solves at
// parameters drawn from the same covariance).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "closures/closure.hpp"
#include "continuum/integrate.hpp"
#include "continuum/scene_setup.hpp"
#include "continuum/terms.hpp"

namespace segflow::continuum {

// The uncertainty band of one closure's prediction.
struct Band {
  ParameterSet parameters;
  std::vector<std::vector<double>> sigma;   // one standard deviation of c per output
  std::vector<double> index_sigma;          // of the segregation index per output
  std::vector<double> index_gradient;       // dS_final/dp_i
  double index_final = 0.0;                 // S of the final field
  // Monte Carlo check: the ensemble's standard deviation of the final field and of its
  // segregation index, from the draws that ran
  int draws = 0, rejected = 0;
  std::vector<double> mc_sigma;
  double mc_index_sigma = 0.0, mc_index_mean = 0.0;
};

struct Prediction {
  std::string model;
  Trajectory traj;
  std::vector<double> index;   // segregation index per output (1D) or of the final field per column (2D)
  double outflow_index = 0.0;  // 2D: of the stream leaving the domain (the heap's deposit), or of the
                               // whole domain when it is closed (the tumbler)
  std::optional<Band> band;    // none: the closure and the transport carry no errors
};

// The scalar a prediction is summarised by: the 1D profile's segregation index, or in 2D that of
// the outflow (open domains) or of the whole domain (closed: the tumbler).
double scene_index(const Operator& m, const std::vector<double>& c);

struct MonteCarloPlan {
  int draws = 0;           // 0: no check
  std::uint64_t seed = 1;
};

// Solves `m` (built from `closure` and the setup's flow) with its band when the closure's
// covariance or the transport's errors give one, and the Monte Carlo check when asked and a band
// exists. Draws the model refuses (F_l0 < 1, say) are redrawn and counted.
Prediction predict(const Operator& m, const ContinuumSetup& setup, const closures::Closure& closure,
                   const std::vector<double>& closure_covariance, const MonteCarloPlan& mc,
                   const Progress& progress = {});

}  // namespace segflow::continuum
