// A finished `segflow dem` run read back from its dem_run.h5: the scene it ran, the protocol that
// scene resolves to, the particle snapshots, and the results the run measured. Shared by the
// stages that reduce DEM runs after the fact (free segregation, transport coefficients).
#pragma once

#include <filesystem>
#include <string>

#include "dem/free_segregation.hpp"
#include "dem/shear_cell.hpp"
#include "io/scene.hpp"

namespace segflow::calibrate {

struct DemRunFile {
  std::string path;
  io::Scene scene;
  dem::ShearCellSpec spec;
  dem::SnapshotSeries snapshots;  // empty when the run took none
  double c_l = 0.0;               // realised large-species volume concentration
  double inertial_number = 0.0, core_pressure = 0.0, solid_fraction = 0.0;  // the window's, as measured
  double lid_height = 0.0;        // mean over the run's samples [m]
  double F_hat_l = 0.0, F_hat_l_se = 0.0;
  double wall_seconds = 0.0;
  bool quality_ok = false;
};

// Throws io::SceneError naming the file when it is not a dem_run.h5 or lacks what is asked for.
DemRunFile read_dem_run(const std::filesystem::path& path, bool need_snapshots);

}  // namespace segflow::calibrate
