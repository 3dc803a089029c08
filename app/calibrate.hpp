// Calibration sweeps (issue 4, physics.md section 3): one DEM shear-cell run per point of the
// sweep (concentration x size ratio x shear rate), each its own result folder named by the hash
// of the point's resolved scene, so a rerun skips exactly the points already done for the same
// scene content and a changed parameter reruns only the points it changes. Points run as separate
// `segflow dem` processes (a pool of --jobs), so a killed sweep loses only the points in flight.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "closures/fit.hpp"

namespace segflow::app {

struct SweepPoint {
  double size_ratio = 2.0, c_l = 0.5, shear_rate = 10.0;
  std::string scene_text;  // the point's resolved scene (what its DEM run reads)
  std::string hash;        // of the physics in scene_text (not of [calibrate] or [output])
  std::filesystem::path dir;
};

// Throws io::SceneError for a bad sweep specification (naming the key).
std::vector<SweepPoint> sweep_points(const SceneOptions& opt, const std::filesystem::path& out_dir);

// What a finished point's dem_run.h5 says.
struct PointResult {
  double c_l = 0.0, F_hat_l = NAN, F_hat_s = NAN, se_l = NAN, se_s = NAN, block_l = NAN, block_s = NAN;
  double sum_rule_residual = NAN, inertial_number = NAN, solid_fraction = NAN, wall_seconds = NAN;
  bool quality_ok = false;
  std::vector<double> z, u, phi, c_profile, pressure;
};

std::filesystem::path point_result_file(const SweepPoint& p);
std::optional<PointResult> read_point(const SweepPoint& p);  // nullopt: not done (or unreadable)

// Runs the points that have no result yet, `jobs` `segflow dem` processes at a time, with a
// line per start and per finish (with an ETA). Throws if any point failed (finished ones stay).
void run_sweep_points(const std::vector<SweepPoint>& pts, std::int64_t jobs, std::int64_t threads);

// The force points of finished runs that pass their quality checks; sigma is the tau_int
// standard error (the block std when tau_int could not be estimated).
std::vector<closures::ForcePoint> force_points(const std::vector<PointResult>& results);

}  // namespace segflow::app
