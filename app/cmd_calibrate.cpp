// `segflow calibrate SCENE`: the command line of the calibration stage (calibrate/calibration.hpp).
#include "app/commands.hpp"
#include "calibrate/calibration.hpp"

namespace segflow::app {

void register_calibrate_commands(CLI::App& app, int& status) {
  static calibrate::CalibrationRequest o;
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "DEM sweep over the scene's [calibrate] concentrations (and size ratios, shear rates), resumable, then the\n"
      "closure fits of physics.md 3; writes calibration.h5 and closure.toml");
  add_scene_options(cmd, o.scene);
  cmd->add_option("--jobs", o.jobs, "points run at once (default: calibrate.jobs)")->check(CLI::Range(1, 256));
  cmd->add_flag("--fit-only", o.fit_only, "fit the finished points only (after a SLURM array, say)");
  cmd->add_flag("--dry-run", o.dry_run, "validate the sweep and every point's DEM scene, list the runs; run and write nothing");
  cmd->add_option("--emit-slurm", o.emit_slurm, "write a SLURM job-array script (one task per point, then the fit)");
  cmd->add_option("--study", o.study,
                  "instead of the sweep, one mixture (calibrate.study_concentration, default c_l = 0.5) under changed settings,\n"
                  "each with calibrate.replicas "
                  "beds: cost (box, window, dt, t_c: accuracy vs wall time), independence (K_s, spring x4 either way,\n"
                  "depth +-30 %, gammadot x0.5, x2), box (larger area, deeper beds: sigma from replicas vs cost) or\n"
                  "spring (its stiffness x1/4 ... x2: F_hat, <Delta>, relaxation) or level (tangential model, one stiffness,\n"
                  "bumpy walls, spread, box length and width, gammadot: what sets the level of F_hat) or stabilizer\n"
                  "(its gain x1/4 ... x16 and the mass-scaled form) or stabilizer_limit (both forms weakened tenfold,\n"
                  "each extrapolated to no stabilizer); the mixture: calibrate.study_concentration")
      ->check(CLI::IsMember({"cost", "independence", "box", "spring", "level", "stabilizer", "stabilizer_limit"}));
  static std::string engine;
  cmd->add_option("--engine", engine,
                  "run every point on this DEM: segflow or lammps (sets dem.engine; LAMMPS points are other points "
                  "than segflow's, each resumable)")
      ->check(CLI::IsMember({"segflow", "lammps"}));
  cmd->callback([&status] {
    if (!engine.empty()) o.scene.overrides.push_back("dem.engine=" + engine);
    status = run_guarded([] { return calibrate::run_calibration(o); });
  });
}

}  // namespace segflow::app
