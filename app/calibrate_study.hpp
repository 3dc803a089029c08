// `segflow calibrate SCENE --study cost|independence` (issue 4): one DEM point (the scene's
// mixture at c_l = 0.5) run under variants of its settings, one setting changed at a time.
//
//   cost          box size, averaging duration, dt = t_c/n_c and t_c itself: F_hat_l, its
//                 standard error, the bias against the most expensive setting of the same
//                 dimension, and the wall time per point -- what accuracy each setting buys
//   independence  the paper's claims: K_s and K_r x4 either way, bed depth +-30 %, gammadot
//                 halved and doubled -- F_hat_l should not move beyond its error
//
// Variants are ordinary calibration points (content-hashed folders, resumable, run --jobs at a
// time); the averaging-duration rows are shorter windows of the longest run's own series, so they
// cost no extra run and their wall time is that run's rate times the simulated time needed.
#pragma once

#include <string>

#include "app/commands.hpp"

namespace segflow::app {

// Runs (or reuses) the study's points, prints the table and writes OUT/study_<kind>.{h5,csv}.
int run_study(const std::string& kind, const SceneOptions& scene, std::int64_t jobs);

}  // namespace segflow::app
