// The closures a scene asks for: intruder limits (built-in or given), the linear slope, and
// fitted parameters from a closure file when one is passed.
#pragma once

#include <string>
#include <vector>

#include "closures/closure.hpp"
#include "io/scene.hpp"

namespace segflow::io {

struct ClosureSetup {
  double R = 1.0;
  closures::IntruderLimits limits;
  std::string limits_source;      // "builtin (Jing et al. 2020)", "scene", or the closure file
  std::vector<closures::Closure> closures;  // in the order of closure.models
  // each closure's parameter covariance from the closure file (row-major; empty: none given)
  std::vector<std::vector<double>> covariance;
};

// Throws io::SceneError for inconsistent keys (naming the key) or a bad closure file.
ClosureSetup closures_from_scene(const Scene& scene, const std::string& closure_file = "");

}  // namespace segflow::io
