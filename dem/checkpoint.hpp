// Checkpoints of a shear-cell run: everything a killed `segflow dem` needs to continue
// as if it had never stopped. With the same thread count the resumed run is bit-identical to the
// uninterrupted one (tested), because the file holds the whole state, not a summary of it:
//  - the particles (every structure-of-arrays member: positions, velocities, forces, torques,
//    predicted velocities, wall springs, positions at the last neighbour build, properties, ids),
//  - the neighbour list in its storage order with each pair's m_eff and tangential spring,
//  - the lid (height, velocity, predicted velocity, force), the clock, the step and call
//    counters, the species sums and the neighbour-rebuild state,
//  - the protocol's phase (prepare / shear / done) and steps done in it, and every measurement
//    so far (series, window-profile sums, snapshots, contact counts, Delta at the window start).
// The bed generator's RNG is used only before the first step, so no RNG state exists later.
//
// The file is HDF5, written atomically (io::H5Writer: temporary + rename), so a kill during a
// write leaves the previous checkpoint intact. `identity` is the text of the scene that the run's
// physics depends on; a checkpoint is refused for any other scene (CheckpointMismatch names the
// first line that differs). This file layer links the I/O library; the DEM core does not.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "dem/shear_cell.hpp"

namespace segflow::dem {

class CheckpointMismatch : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CheckpointInfo {
  std::string identity;       // scene text the run was started with
  int threads = 1;            // OpenMP threads of the run that wrote it
  double wall_seconds = 0.0;  // wall time spent before the checkpoint [s]
  std::string device = "cpu";
};

// Writes the state of `cell` to `file` atomically (an accelerated run is synchronized first).
void write_checkpoint(const std::filesystem::path& file, ShearCell& cell, const CheckpointInfo& info);

// Restores `cell`, which must have been constructed from the same spec, from `file`. Throws
// CheckpointMismatch when `identity` differs from the checkpoint's, std::runtime_error (io::H5Error)
// when the file is unreadable or not a checkpoint. Returns what the checkpoint records.
CheckpointInfo read_checkpoint(const std::filesystem::path& file, ShearCell& cell, const std::string& identity);

}  // namespace segflow::dem
