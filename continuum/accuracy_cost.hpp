// What accuracy costs in time for the continuum solver: grid x rtol x integrator x
// reconstruction on three steady problems, each solve's error against the exact solution (the 1D
// shear layer at h/lambda = 20 with the linear closure: a logistic profile) or against a
// reference on a grid at least 4x finer (the periodic chute and the 2D heap, tanh closure), with
// its wall time (median of repeats for the fast ones), the observed order of convergence between
// successive grids and the Pareto front (error against time). `segflow bench continuum` runs it.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace segflow::continuum {

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();  // no value (a failed solve, no order)

struct AccuracyRow {
  std::string scene, integrator, reconstruction;
  int nx = 1, nz = 0;
  double rtol = 0.0, error = kNone, seconds = 0.0, order = kNone;
  std::string failure;       // empty when the solve succeeded
  std::string norm = "max";  // of the error column
  long steps = 0;
  bool steady = false, pareto = false;
};

struct AccuracyStudyOptions {
  std::vector<std::string> scenes = {"shear_layer_h20", "chute_1d", "heap_2d"};
  bool quick = false;  // a few rows only (a smoke test)
};

// The rows in order; on_row is called as each is measured.
std::vector<AccuracyRow> accuracy_cost_study(const AccuracyStudyOptions& options,
                                             const std::function<void(const AccuracyRow&)>& on_row = {});

}  // namespace segflow::continuum
