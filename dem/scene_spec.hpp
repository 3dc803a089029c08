// The shear-cell protocol a scene asks for: the scene's [mixture] and [dem] keys (lengths in d_l
// or d_s there) as a ShearCellSpec in SI, with the checks that span several keys (a window inside
// the run, a box wider than two spheres, steps that resolve the stabilizer, a bed of bounded size).
// Shared by `segflow dem` and the calibration sweeps, which validate every point before any run.
#pragma once

#include <string>

#include "dem/shear_cell.hpp"
#include "io/scene.hpp"

namespace segflow::dem {

// The largest bed a scene may ask for (about 1 KiB per particle: 20 GB of memory).
constexpr double kMaxParticles = 2e7;

// Throws io::SceneError naming the key (and its file and line) for settings outside their range.
ShearCellSpec shear_cell_spec(const io::Scene& scene);

// The part of a resolved scene a DEM run reads ([mixture] and the [dem...] tables, key = value,
// without the resolver's help comments and the keys that only say how a run is carried out): a
// run's identity, for resuming its checkpoint and for the content hash of a calibration point.
std::string run_physics_text(const std::string& resolved_toml);

}  // namespace segflow::dem
