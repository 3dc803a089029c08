// `segflow calibrate SCENE --study KIND`: one DEM mixture (the scene's, at calibrate.study_concentration, default 0.5) run under
// variants of its settings, one setting changed at a time, each setting in calibrate.replicas
// independent beds (calibrate/replicas.hpp), so every row's error covers the run-to-run scatter.
//
//   cost          box size, averaging duration, dt = t_c/n_c and t_c itself: F_hat_l, its error,
//                 the bias against the most expensive setting of the same dimension, and the wall
//                 time per run -- what accuracy each setting buys
//   independence  the paper's claims: K_s and the spring x4 either way, bed depth +-30 %, gammadot
//                 halved and doubled -- F_hat_l should not move beyond its error
//   box           the scene's box, 2.25x its area, beds 12, 16 and 20 d_l deep: the replica scatter
//                 of F_hat_l against a run's cost, and the CPU time a sigma of 0.05 would take
//   spring        the spring's stiffness (kappa or K_r) x1/4, x1/2, x1, x2: F_hat_l, <Delta> / d_l
//                 and Delta's relaxation (its integrated autocorrelation time)
//   level         what sets the level of F_hat: viscous vs spring tangential force, bumpy vs flat
//                 walls, +-20 % vs the scene's diameter spread, box length and width x2, gammadot
//                 x1/4 and x2.5 (I from ~0.01 to ~0.1)
//   stabilizer    its gain x1/4 ... x16 (the paper's per-particle form) and the mass-scaled form
//                 F_x = -(m_k / tau_s)(u - gammadot z) at three tau_s
// Biases are against each dimension's reference for cost and box, against the scene's own row
// for the others.
//
// Variants are ordinary calibration runs (content-hashed folders, resumable, run --jobs at a
// time); the averaging-duration rows are shorter windows of the longest runs' own series, so they
// cost no extra run and their wall time is that run's rate times the simulated time needed.
#pragma once

#include <string>

#include "io/scene_options.hpp"

namespace segflow::calibrate {

// Runs (or reuses) the study's points, prints the table and writes OUT/study_<kind>.{h5,csv}.
int run_study(const std::string& kind, const io::SceneOptions& scene, std::int64_t jobs);

}  // namespace segflow::calibrate
