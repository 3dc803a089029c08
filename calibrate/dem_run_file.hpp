// dem_run.h5, the file of a finished `segflow dem` run, in one place both ways: written by the run
// (series, profiles, snapshots, results, quality flags, provenance, and its ParaView sidecar), and
// read back (the scene it ran, the protocol that scene resolves to, the particle snapshots, the
// results) by the stages that reduce DEM runs after the fact (calibration points, free
// segregation, transport coefficients).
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

// Writes DIR/dem_run.h5 and its XDMF sidecar, each atomically. wall_seconds: the whole run's
// wall time (preparation, sampling and output included).
// Which engine ran the steps: empty name: the cell's own System (its counters, threads, device);
// otherwise another engine's name ("lammps"), its step count and MPI ranks.
struct DemRunEngine {
  std::string name;
  long long steps = 0;
  int ranks = 1;
  std::string version;  // the engine's own version line (LAMMPS: its log's first line)
};
void write_dem_run(const std::filesystem::path& h5, const std::filesystem::path& xdmf, const std::string& resolved_scene,
                   const std::string& command, const dem::ShearCell& cell, const dem::ShearCellResult& result,
                   double wall_seconds, const DemRunEngine& engine = {});

// Throws io::SceneError naming the file when it is not a dem_run.h5 or lacks what is asked for.
DemRunFile read_dem_run(const std::filesystem::path& path, bool need_snapshots);

}  // namespace segflow::calibrate
