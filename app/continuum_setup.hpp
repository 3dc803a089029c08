// From a scene to the continuum solver's inputs: flow, numerics and run plan.
#pragma once

#include "continuum/flows.hpp"
#include "closures/closure.hpp"
#include "continuum/integrate.hpp"
#include "io/scene.hpp"

namespace segflow::app {

struct ContinuumSetup {
  continuum::FlowSpec flow;
  continuum::Numerics numerics;
  continuum::RunPlan plan;
  continuum::InitialState initial = continuum::InitialState::uniform;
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
  continuum::ParameterSet parameters;  // empty: the prediction has no band
  continuum::OperatorFactory factory;
};
UncertainModel uncertain_model(const ContinuumSetup& setup, const closures::Closure& closure,
                               const std::vector<double>& closure_covariance);

}  // namespace segflow::app
