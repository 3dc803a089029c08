// From a scene to the continuum solver's inputs: flow, numerics and run plan, and what a
// prediction is uncertain in. The continuum's one door to the scene layer (io/): the solver
// itself (segflow_continuum) knows nothing of scene files.
#pragma once

#include "continuum/flows.hpp"
#include "closures/closure.hpp"
#include "continuum/integrate.hpp"
#include "io/scene.hpp"

namespace segflow::continuum {

struct ContinuumSetup {
  FlowSpec flow;
  Numerics numerics;
  RunPlan plan;
  InitialState initial = InitialState::uniform;
  // Standard errors of the transport coefficients (0: taken as exact).
  double lueptow_coefficient_error = 0.0, diffusion_coefficient_error = 0.0;
  // continuum.drag = "measured": the drag closure's coefficients carry their covariance into the band
  std::string drag_file;
};

// Throws io::SceneError naming the key for combinations the solver cannot run.
ContinuumSetup continuum_from_scene(const io::Scene& scene);

// What one closure's prediction is uncertain in: the closure's fitted parameters with their
// covariance (Closure::parameters() order; none when `closure_covariance` is empty), then the
// transport coefficients given an error; and the operator rebuilt at any of their values.
struct UncertainModel {
  ParameterSet parameters;  // empty: the prediction has no band
  OperatorFactory factory;
};
UncertainModel uncertain_model(const ContinuumSetup& setup, const closures::Closure& closure,
                               const std::vector<double>& closure_covariance);

}  // namespace segflow::continuum
