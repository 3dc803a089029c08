// The measured drag closure's file (drag.toml): c_d(c_l, I) of the Stokes-like drag with the
// covariance of its coefficients (closures/drag.hpp), written by `segflow transport` and read by
// the continuum (`segflow segregate --drag`).
#pragma once

#include <string>

#include "closures/drag.hpp"

namespace segflow::io {

struct DragFile {
  closures::DragClosure closure;
  double size_ratio = 2.0;
  double I_min = 0.0, I_max = 0.0;  // the inertial numbers it was measured over
  std::string resolved_text;
};

std::string drag_file_text(const closures::DragFit& fit, double size_ratio, double I_min, double I_max, int points,
                           const std::string& source);

// Throws SceneError naming the file and the key: a bad or missing key, coefficients that do not
// match the terms, a covariance that is not terms x terms or not symmetric, c_d <= 0 anywhere
// in c_l in [0, 1] over the measured I range.
DragFile read_drag_file(const std::string& path);

}  // namespace segflow::io
