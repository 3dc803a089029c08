// Transport coefficients from DEM runs of the species drive (cases/drag_R2.toml): each run reduced
// to its drag coefficient K (dem/transport.hpp), the Stokes-like c_d that K implies at the run's
// own I and pressure (closures/drag.hpp), and its vertical diffusivity, whole-bed and per depth
// bin; runs of one setting (c_l, alpha, gammadot, box) grouped as replicas whose scatter is the
// error; the drag closure c_d(c_l, I) fitted to the groups.
#pragma once

#include <string>
#include <vector>

#include "calibrate/dem_run_file.hpp"
#include "closures/drag.hpp"

namespace segflow::calibrate {

// Lags of the mean-square displacement, in strains gammadot tau: past the caged start (~1) and
// short against the depth (docs/physics.md 5).
inline constexpr double kMsdStrainMin = 3.0, kMsdStrainMax = 10.0;
// The drift's own error: the scatter of the rates of this many sub-windows.
inline constexpr int kDriftBlocks = 4;

struct TransportRun {
  std::string source;
  std::int64_t seed = 0;
  double c_l_nominal = 0.0, c_l = 0.0, alpha = 0.0, shear_rate = 0.0;  // the setting and the realised c_l
  double R = 2.0, d_l = 0.0, density = 0.0, gravity = 0.0;
  double pressure = 0.0, inertial_number = 0.0, solid_fraction = 0.0, height = 0.0;
  double window_start = 0.0, window_end = 0.0;  // the drift's fit window [s]
  double w_l = 0.0, K = 0.0, K_block_se = 0.0;         // the core's [m/s]
  double K_bed = 0.0;                                  // the whole bed's, walls included [m/s]
  double V_mixture = 0.0;                              // the whole bed's volume-averaged y velocity [m/s]
  double excluded_moves = 0.0;                         // moves near half the box left out (dem/transport.hpp)
  std::vector<double> K_z;                             // per depth bin [m/s]
  double c_d = 0.0;                                    // the Stokes-like coefficient K implies
  double D_large = 0.0, D_small = 0.0, D_all = 0.0;    // whole bed [m^2/s]
  std::vector<double> z, D_z, D_z_large, D_z_small;    // per depth bin (centres) [m], [m^2/s]
  double F_hat_l = 0.0;                                // the force meter's reading in the same run
  double wall_seconds = 0.0;
  bool quality_ok = false;
};
// Throws io::SceneError naming the file when the run did not list species_drive, took no
// snapshots, or its snapshots are too sparse for the MSD's lags.
TransportRun reduce_transport_run(const DemRunFile& run);

// Replicas of one setting: means and standard errors over the beds.
struct TransportPoint {
  double c_l_nominal = 0.0, alpha = 0.0, shear_rate = 0.0;
  int beds = 0;
  double c_l = 0.0, pressure = 0.0, inertial_number = 0.0;
  double K = 0.0, K_se = 0.0;            // the core's
  double K_bed = 0.0, K_bed_se = 0.0;    // the whole bed's
  double c_d = 0.0, c_d_se = 0.0;
  double D_all = 0.0, D_all_se = 0.0, D_large = 0.0, D_large_se = 0.0, D_small = 0.0, D_small_se = 0.0;
  double D_scaled = 0.0, D_scaled_se = 0.0;  // D_all / (gammadot d_bar^2), d_bar = c_l d_l + c_s d_s
  double block_se_over_replica_se = 0.0;     // a run's own drift error against the replicas' (per bed)
  std::vector<double> z, D_z, D_z_se, K_z, K_z_se;  // per depth bin
  std::vector<double> D_z_large, D_z_large_se, D_z_small, D_z_small_se;  // per depth bin and species
  double F_hat_l = 0.0, F_hat_l_se = 0.0;
};
// Groups by (nominal c_l, alpha, gammadot); a group of one bed has no error and is refused
// (io::SceneError naming the setting), since one bed's own error understates the scatter.
std::vector<TransportPoint> group_replicas(const std::vector<TransportRun>& runs);

// The c_d points of the groups, for fit_drag.
std::vector<closures::DragPoint> drag_points(const std::vector<TransportPoint>& points);

}  // namespace segflow::calibrate

namespace segflow::calibrate {

struct TransportRequest {
  std::vector<std::string> runs;               // dem_run.h5 of the species-drive runs
  std::string out_dir = "results/transport";
  std::vector<std::string> terms = {"1", "c_l", "I"};  // the drag closure's basis
};
// Reduces the runs, groups the replicas, fits c_d(c_l, I), prints the table and writes
// OUT/transport.h5 (every run and every point, with the D and K profiles), OUT/transport.csv (the
// points) and OUT/drag.toml (the fit), each atomically. Returns the exit status (0).
int run_transport(const TransportRequest& request);

}  // namespace segflow::calibrate

namespace segflow::calibrate {

// The measured D(z) of a transport.h5 at concentration c_l and shear rate gammadot, for the
// continuum: linear in c_l between the two nearest measured points at that gammadot (and alpha),
// errors likewise. Throws io::SceneError naming the file when no point has that gammadot or c_l
// lies outside the measured range by more than 0.05.
struct DiffusivityAt {
  std::vector<double> z, D, D_se;  // [m], [m^2/s]
  std::string description;
};
DiffusivityAt measured_diffusivity(const std::string& transport_h5, double c_l, double shear_rate);

}  // namespace segflow::calibrate
