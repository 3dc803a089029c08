// What a report is built from: the HDF5 files the other stages write, found and read without
// trusting them. Every file is classified by what it contains (not by its name); a file that
// cannot be read, or that no stage of segflow wrote, becomes a notice instead of an error, so a
// report of the sections that remain is always possible.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace segflow::report {

// Root attributes every segflow result carries (io::write_provenance).
struct Provenance {
  std::string file;  // as found (relative to where the user pointed)
  std::string kind;  // "calibration", "continuum fields", ...
  std::string version, git_revision, created, command, scene;
};

// calibration.h5 (segflow calibrate): one row per DEM point, and the fits.
struct Calibration {
  std::string file;
  std::vector<double> c_l, size_ratio, F_l, sigma_l, F_s, sigma_s, block_l, wall_seconds;
  std::vector<std::int64_t> quality_ok;
  // the two errors behind sigma_l and the replicas used (empty in files from before replicas)
  std::vector<double> sigma_autocorr_l, sigma_replica_l;
  std::vector<std::int64_t> replicas, replicas_used;
  struct Fit {
    double R = 0.0;
    std::string group;  // e.g. /fits/R2/tanh_large
    std::string model, species;
    std::vector<std::string> names;
    std::vector<double> values, errors, covariance;  // covariance row-major, empty when absent
    double reduced_chi2 = 0.0;
    std::int64_t points = 0;
  };
  std::vector<Fit> fits;
  std::vector<double> sigma_pooled_l;  // the pooled scale's sigma behind sigma_l (empty: not recorded)
  // /coverage/R<R>: the pooled error scale against held-out beds, one row per mixture
  // (calibrate/coverage.hpp); empty in files without it
  struct HeldOut {
    double R = 0.0;
    std::vector<double> c_l, mean_z2, lo, hi;
    std::vector<std::int64_t> beds;
    bool monte_carlo_range = false;  // false: an older file's F(n - 1, nu) range, each bed's own error its prediction
  };
  std::vector<HeldOut> held_out;
};

// fields_<closure>.h5 (segflow solve): one closure's concentration field over time.
struct Fields {
  std::string file;
  std::string closure;                            // /closure@model
  double size_ratio = 0.0;                        // mixture.size_ratio of the scene (0: unknown)
  std::size_t nt = 0, nx = 0, nz = 0;
  std::vector<double> time, x, z, c;              // c[t][x][z]
  std::vector<double> series_time, segregation_index;
  std::vector<std::int64_t> active;               // /fields/active [x][z] (empty: every cell)
  double wall_seconds = 0.0, mass_drift = 0.0;
  // an open domain (inflow, outflow) has no mass drift to report: its balance is the net boundary
  // flux against the inflow at the end (/solver@flux_imbalance)
  bool open_domain = false;
  double flux_imbalance = 0.0;
  std::int64_t steps = 0, rhs_evals = 0, steady = 0;
  // the uncertainty band (solve with a closure file that has errors): one sigma of c per output
  // [t][x][z] and of the segregation index per output; empty when the run has none
  std::vector<double> band_sigma, index_sigma;
  std::vector<std::string> band_parameters;
  std::vector<double> index_contribution;  // sigma_i |dS_final / dp_i| per parameter
};

// comparison.h5 (segflow segregate): free segregation in the DEM against each closure's prediction.
struct FreeSegregation {
  std::string file;
  std::vector<double> z, time, c, c_se, index, index_se, steady_c, steady_se;  // c: [window][bin]
  double steady_from = 0.0, steady_to = 0.0, D = 0.0, D_se = 0.0, b = 0.0, b_se = 0.0, dem_wall = 0.0;
  double c_l = 0.0;              // the beds' mean concentration
  std::string diffusivity_source;  // what D the predictions took (empty in older files)
  struct Prediction {
    std::string name, label;
    std::int64_t rank = 0;
    std::vector<double> time, c, c_sigma, index, index_sigma;  // c: [output][bin]
    double profile_error = 0, profile_error_sigma = 0, index_error = 0, index_error_sigma = 0, wall_seconds = 0;
  };
  std::vector<Prediction> predictions;  // by rank
};

// transport.h5 (segflow transport): the drag and the diffusivity measured by the species drive,
// one entry per setting (concentration, drive, shear rate) with its replicas' errors.
struct Transport {
  std::string file;
  double size_ratio = 0.0;
  std::vector<double> c_l, alpha, shear_rate, beds, inertial_number, pressure, K, K_se, K_bed, K_bed_se, c_d, c_d_se,
      D, D_se, D_scaled, D_scaled_se;
  std::vector<std::vector<double>> z, D_z, D_z_se;  // per setting, per depth bin
};

// bench_continuum.h5 (segflow bench continuum): error and cost per integrator x grid x rtol.
struct BenchTable {
  std::string file;
  std::vector<std::string> scene, integrator, reconstruction, error_norm;
  std::vector<std::int64_t> cells_x, cells_z, steps, pareto;
  std::vector<double> rtol, error, seconds;
};

// dem_run.h5 (segflow dem) that is not part of a calibration folder.
struct DemRun {
  std::string file;
  double c_l = 0, F_l = 0, F_l_se = 0, F_s = 0, F_s_se = 0, wall_seconds = 0;
  bool quality_ok = false;  // /quality/all_ok; a file without it counts as failing
};

// study_<kind>.h5 (segflow calibrate --study cost|independence): one point under changed settings.
struct Study {
  std::string file, kind;
  std::vector<std::string> dimension, setting;
  std::vector<double> value, F, sigma, bias, bias_error, wall_seconds, inertial_number;
  std::vector<std::int64_t> reference, quality_ok, failed;
};

struct Inputs {
  std::vector<Calibration> calibrations;
  std::vector<Fields> fields;
  std::vector<BenchTable> benches;
  std::vector<DemRun> dem_runs;
  std::vector<Study> studies;
  std::vector<FreeSegregation> free_segregation;
  std::vector<Transport> transport;
  std::vector<double> closure_table_ratios;  // size ratios of closure tables found (segflow closure table)
  std::vector<Provenance> provenance;        // one per file used
  std::vector<std::string> notices;          // files skipped and why
};

// Files named on the command line, and every *.h5 below the folders named (a calibration's
// per-point dem_run.h5 files are represented by its calibration.h5 and are not read again).
// Never throws for a bad file; throws std::invalid_argument for a path that does not exist.
Inputs read_inputs(const std::vector<std::filesystem::path>& paths);

// mixture.size_ratio from a resolved scene text; 0 when absent or unreadable.
double scene_size_ratio(const std::string& scene_text);

}  // namespace segflow::report
