// The wall time of a scene's steady or transient solve as `segflow solve SCENE --models tanh` runs
// it (the scene's numerics, one closure, its band when the scene gives transport errors), best of
// `repeats` on the calling thread: the figure the continuum's speed targets are stated in.
#pragma once

#include <string>

#include "closures/closure.hpp"
#include "io/scene.hpp"

namespace segflow::continuum {

struct SceneTiming {
  int nx = 1, nz = 0;
  std::string method;       // "newton", "march", ...
  int steps = 0;            // pseudo steps (newton) or integrator steps (march)
  double seconds = 0.0;     // best of the repeats (the solve's own wall time, as solve_summary.csv)
  double segregation_index = 0.0;  // of the final field (the scene's summary scalar)
};

SceneTiming time_scene(const io::Scene& scene, const closures::Closure& closure, int repeats);

}  // namespace segflow::continuum
