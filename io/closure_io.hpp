// Files of the closure stage: measured force points in (CSV or HDF5), fitted closures out
// (closure.toml), and closure files back in for later stages.
//
// Force-point CSV: a header naming the columns species, c_l (or c), F_hat, sigma in any order;
// species is "large"/"l" or "small"/"s"; c_l is the large-species volume concentration of the
// mixture for both species' rows; lines starting with '#' are comments.
// Force-point HDF5: datasets /points/c_l, /points/F_hat_l, /points/sigma_l, /points/F_hat_s,
// /points/sigma_s of equal length (one DEM run per entry), as calibration writes them.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "closures/fit.hpp"

namespace segflow::io {

// Throws SceneError (bad content, naming file and line) or std::runtime_error (unreadable file).
std::vector<closures::ForcePoint> read_force_points(const std::string& path);

struct ClosureFile {
  closures::Model model = closures::Model::tanh;  // the closure later stages use by default
  std::map<closures::Model, closures::Closure> closures;
  // The fitted parameters' covariance (row-major, Closure::parameters() order), for each model whose
  // table gives every parameter's _error (and, with two parameters, their covariance).
  std::map<closures::Model, std::vector<double>> covariance;
  std::optional<double> size_ratio;
  std::string resolved_text;  // the file as validated, defaults filled in
};

// The closure.toml text for a set of fits. `model` is the default for later stages.
std::string closure_file_text(const std::vector<closures::FitResult>& fits, closures::Model model,
                              const std::string& source, std::optional<double> size_ratio);

// Reads and validates a closure file. Throws SceneError naming file, line and key.
ClosureFile read_closure_file(const std::string& path);

}  // namespace segflow::io
