// The calibration stage (physics.md 3): run a sweep's DEM runs (local processes, MPI ranks, or a
// SLURM job array it writes), combine each mixture's replicas into a point, fit the closures and
// write calibration.h5, calibration_points.csv and closure.toml -- or run one of the studies
// (study.hpp). The command line (app/cmd_calibrate.cpp) only parses into a CalibrationRequest.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "calibrate/sweep.hpp"
#include "io/scene_options.hpp"

namespace segflow::calibrate {

struct CalibrationRequest {
  io::SceneOptions scene;
  std::int64_t jobs = 0;  // 0: the scene's calibrate.jobs
  bool fit_only = false;
  bool dry_run = false;  // validate the sweep and every point's scene, print the runs; run and write nothing
  std::string emit_slurm;
  std::string study;  // cost, independence, box, spring, level or stabilizer: study.hpp
};

// Returns the exit status (0, or 1 when runs failed); throws io::SceneError / std::invalid_argument
// for bad input before anything is written.
int run_calibration(const CalibrationRequest& request);

}  // namespace segflow::calibrate
