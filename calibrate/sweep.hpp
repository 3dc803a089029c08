// Calibration sweeps (physics.md section 3): one DEM shear-cell run per point of the sweep
// (concentration x size ratio x shear rate x replica), each its own result folder named by the hash
// of the point's resolved scene, so a rerun skips exactly the points already done for the same
// scene content and a changed parameter reruns only the points it changes. Points run as separate
// `segflow dem` processes (a pool of --jobs), so a killed sweep loses only the points in flight.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/coverage.hpp"
#include "calibrate/replicas.hpp"
#include "calibrate/stationarity.hpp"
#include "closures/fit.hpp"
#include "io/scene_options.hpp"

namespace segflow::calibrate {

// One DEM run of a sweep: a mixture (R, gammadot, c_l) in one random bed (replica k, seed
// dem.seed + k).
struct SweepPoint {
  double size_ratio = 2.0, c_l = 0.5, shear_rate = 10.0;
  std::int64_t replica = 0, seed = 1;
  double window_start = 0.0;  // dem.run.average_start [s after shear onset]
  double box_length = 0.0, box_width = 0.0, box_depth = 0.0;  // the point's box [d_l] (calibrate.dilute_box below
                                                              // calibrate.dilute_below, dem.box otherwise)
  std::string scene_text;  // the point's resolved scene (what its DEM run reads)
  std::string hash;        // of the physics in scene_text (not of [calibrate] or [output])
  double work = 1.0;       // the run's particle-steps as its scene asks for them (1 where the DEM
                           // would refuse it), the weight of its share of the sweep's ETA
  std::filesystem::path dir;
};

// A point's identity: the hash of the [mixture] and [dem] values of its resolved scene (help
// comments, run-control keys and other tables left out), so a finished run is reused exactly
// when a rerun would compute the same.
std::string point_hash(const std::string& resolved_scene);

// Throws io::SceneError for a bad sweep specification (naming the key), and, with validate_dem,
// for a point whose DEM settings `segflow dem` would refuse (dem/scene_spec.hpp). A study passes
// false: a setting the DEM refuses is one failed row of its table, not the end of the study.
std::vector<SweepPoint> sweep_points(const io::SceneOptions& opt, const std::filesystem::path& out_dir,
                                     bool validate_dem = true);

// What a finished run's dem_run.h5 says.
struct PointResult {
  double c_l = 0.0, F_hat_l = NAN, F_hat_s = NAN, se_l = NAN, se_s = NAN, block_l = NAN, block_s = NAN;
  double sum_rule_residual = NAN, inertial_number = NAN, solid_fraction = NAN, wall_seconds = NAN;
  double delta_mean = NAN, delta_tau = NAN;  // <Delta> / d_l and Delta's tau_int [s] (absent in old files: NaN)
  bool quality_ok = false;            // the run's own verdict (dem_run.h5 /quality/all_ok)
  bool other_checks_ok = false;       // its checks but stationarity: core slope, Delta, lid
  double stationarity_z = NAN;        // half_window_z of its force series (calibrate/stationarity.hpp)
  double stationarity_scale = 1.0;    // k_(-r) of the runs it was judged with
  bool stationary = false;            // |z| <= 3 k_(-r): set by judge_runs
  bool accepted() const { return other_checks_ok && stationary; }
  std::vector<double> z, u, phi, c_profile, pressure;
};

// Judges every run's stationarity against the other runs of its size ratio and shear rate
// (calibrate/stationarity.hpp); returns each group's verdict, keyed by (R, gammadot).
struct RunGroupStationarity {
  double size_ratio = 2.0, shear_rate = 10.0;
  EnsembleStationarity verdict;
};
std::vector<RunGroupStationarity> judge_runs(const std::vector<SweepPoint>& pts,
                                             std::vector<std::optional<PointResult>>& results);

// A mixture of the sweep measured by its replicas (calibrate/replicas.hpp). Runs that fail their
// quality checks (PointResult::accepted) are left out; the point is usable when two runs pass (one, for a sweep of one
// replica per point, whose error is then that run's own estimate).
struct MeasuredPoint {
  double size_ratio = 2.0, shear_rate = 10.0, c_target = 0.5;
  double c_l = 0.0;                      // mean realised concentration of the runs used
  ReplicaStats large, small;  // F_hat_l, F_hat_s over the runs used
  double block_l = NAN;                  // mean block std of F_hat_l over those runs
  std::size_t runs = 0, runs_used = 0;   // replicas of the sweep, and those used (0: the point is unusable)
  double wall_seconds = 0.0;             // all its runs
  double inertial_number = NAN, solid_fraction = NAN, sum_rule_residual = 0.0;
  std::vector<std::size_t> run_index;    // into the sweep's runs, in replica order
  PooledScale scale_l, scale_s;          // the pooled error scales its sigmas carry
  MixtureBeds beds_l, beds_s;            // the runs used: their means and own errors
  bool usable() const { return runs_used > 0; }
};

// Groups the runs (results[k] of pts[k]; nullopt: no result) by mixture, in sweep order, and sets
// each mixture's sigma from the error scale pooled over the mixtures of its size ratio and shear
// rate, formed as `errors` says (calibrate/replicas.hpp).
std::vector<MeasuredPoint> measured_points(const std::vector<SweepPoint>& pts,
                                           const std::vector<std::optional<PointResult>>& results, PointErrors errors);

std::filesystem::path point_result_file(const SweepPoint& p);
std::optional<PointResult> read_point(const SweepPoint& p);  // nullopt: not done (or unreadable)

// Runs the points that have no result yet, `jobs` `segflow dem` processes at a time, with a
// line per start and per finish (with an ETA). Throws if any point failed (finished ones stay).
void run_sweep_points(const std::vector<SweepPoint>& pts, std::int64_t jobs, std::int64_t threads);

// The wall time a sweep still needs, by replaying its schedule: a run of work w lasts w / rate,
// rate being the particle-steps per second one job has managed (the finished runs' work over
// their own durations); each run in progress has what it has not yet used of that left, and the
// queued runs go in order to whichever of the `jobs` slots frees first. Runs of unequal size (a
// sweep over c_l: 4 200 particles at c_l = 0.03, 660 at 0.97) are weighed by their work, where a
// count of runs would be several times off at the start; a last run alone leaves the other slots
// idle. 0 where nothing has finished yet (no rate).
struct SweepClock {
  double finished_work = 0.0, finished_seconds = 0.0;  // over the finished runs, each its own duration
  std::vector<double> running_work, running_elapsed;   // the runs in progress
  std::vector<double> queued_work;                     // in the order they will start
};
double sweep_time_remaining(const SweepClock& clock, std::size_t jobs);

// The force points of the usable mixtures; sigma is the replica-backed error of each.
std::vector<closures::ForcePoint> force_points(const std::vector<MeasuredPoint>& points);

}  // namespace segflow::calibrate
