// `segflow dem SCENE.toml`: the sheared bidisperse bed and its virtual-spring force meter
// (physics.md 1). Prints a parameter header, a progress line and a closing summary; writes
// DIR/dem_run.h5 (series, profiles, snapshots, results, quality flags, provenance) and the
// ParaView sidecar DIR/dem_run.xdmf, each atomically.
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "app/commands.hpp"
#include "calibrate/dem_run_file.hpp"
#include "io/progress.hpp"
#include "dem/checkpoint.hpp"
#include "dem/lammps_scene.hpp"
#include "io/atomic_file.hpp"
#include "dem/cuda/backend.hpp"
#include "dem/scene_spec.hpp"
#include "dem/shear_cell.hpp"
#include "io/scene_schema.hpp"

namespace segflow::app {

namespace fs = std::filesystem;

namespace {

std::string fmt_g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

struct DemOptions {
  int threads = 0;
  std::string device;  // "cpu" or "gpu"; empty: the scene's dem.device
  bool resume = false;
  bool dry_run = false;  // validate and print the plan; run and write nothing
  std::string engine;              // "segflow" or "lammps" (docs/lammps.md); empty: the scene's dem.engine
  int ranks = 0;                   // MPI ranks of the LAMMPS run (0: --threads, else 1)
  bool write_input = false;        // with --engine lammps: write the run's files, run nothing
  std::int64_t kill_after_step = 0;  // hidden, for the resume test: checkpoint after this step, then SIGKILL
};

// The scene run by LAMMPS (dem/lammps_scene.hpp): its files in DIR/lammps/, `lmp` (under mpirun
// with --ranks > 1), and its output read back into the same analysis and dem_run.h5.
int run_dem_lammps(const std::string& scene_path, const io::Scene& scene, const dem::ShearCellSpec& spec, const fs::path& dir,
                   const DemOptions& dopt) {
  if (dopt.resume) throw std::invalid_argument("--resume: not available with --engine lammps (LAMMPS writes no segflow checkpoint)");
  const auto t_start = std::chrono::steady_clock::now();
  const dem::ShearCell cell(spec);  // the bed generated from the scene's seed, as the own engine starts it
  const dem::LammpsFiles files = dem::lammps_shear_cell(cell);
  const fs::path ldir = dir / "lammps";
  fs::create_directories(ldir);
  io::write_text_atomic(ldir / dem::kLammpsData, files.data);
  io::write_text_atomic(ldir / dem::kLammpsInput, files.input);
  // --threads gives the MPI ranks here (what a calibration's points pass), unless --ranks does.
  const int ranks = dopt.ranks > 0 ? dopt.ranks : std::max(1, dopt.threads);
  const std::string run = dem::lammps_shell_command(ldir, ranks);
  if (dopt.write_input) {
    std::printf("segflow dem --engine lammps --write-input: %s and %s in %s\n  run it with: %s\n", dem::kLammpsInput,
                dem::kLammpsData, ldir.string().c_str(), run.c_str());
    return kExitOk;
  }
  if (!dem::lmp_installed())
    throw std::invalid_argument("--engine lammps: lmp not found (Debian: apt-get install lammps; the input is in " +
                                ldir.string() + ")");
  std::printf("segflow dem --engine lammps: %s\n  bed        N_l = %zu  N_s = %zu (the scene's seed, as segflow generates it)\n"
              "  running    %s\n", scene_path.c_str(), cell.system().n_large(), cell.system().n_small(), run.c_str());
  std::fflush(stdout);
  if (std::system(run.c_str()) != 0)
    throw std::runtime_error("LAMMPS failed: see " + (ldir / "log.lammps").string());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const dem::ShearRecord rec = dem::read_lammps_record(ldir, cell);
  const dem::ShearCellResult r = dem::analyze_shear_record(spec, rec, cell.bed_facts());
  const fs::path h5 = dir / "dem_run.h5", xdmf = dir / "dem_run.xdmf";
  const double dt = cell.system().dt();
  std::string version;  // "LAMMPS (29 Sep 2021 - Update 2)": the first line of its log
  std::getline(std::ifstream(ldir / "log.lammps"), version);
  const dem::ProtocolSteps st = dem::protocol_steps(spec, dt);
  calibrate::DemRunEngine engine{"lammps", st.settle + st.shear, ranks, version};
  calibrate::write_dem_run(h5, xdmf, scene.resolved_toml(), command_line(), cell, r, wall, engine);
  std::printf("\nsegflow dem --engine lammps: results over [%.3g, %.3g] s after shear onset (%zu samples)\n",
              spec.average_start, spec.shear_time, r.stats_l.n);
  std::printf("  F_hat_l = %.4f +- %.4f (tau_int)\n  F_hat_s = %.4f +- %.4f (tau_int)\n", r.F_hat_l, r.F_hat_l_se,
              r.F_hat_s, r.F_hat_s_se);
  std::printf("  lid height %.5g m   core slope of u(z) = %.4f gammadot   %.1f s of wall time\n", r.lid_mean,
              r.quality.core_slope, wall);
  if (!r.quality.all_ok())
    for (const auto& f : r.quality.failures()) std::printf("  WARNING:   %s\n", f.c_str());
  std::printf("\nresults: %s\n", h5.string().c_str());
  return kExitOk;
}

int run_dem(const SceneOptions& opt, const DemOptions& dopt) {
  if (opt.scene_path.empty()) throw std::invalid_argument("segflow dem needs a scene file (e.g. cases/shear_cell_quick.toml)");
  // --engine is the scene's dem.engine: validated with it, and recorded in the run's scene.
  std::vector<std::string> overrides = opt.overrides;
  if (!dopt.engine.empty()) overrides.push_back("dem.engine=" + dopt.engine);
  const io::Scene scene = io::load_scene_file(opt.scene_path, io::scene_schema(), overrides);
  const dem::ShearCellSpec spec = dem::shear_cell_spec(scene);
  if (dopt.threads > 0) omp_set_num_threads(dopt.threads);
  const fs::path dir = opt.output_dir.empty() ? fs::path(scene.string("output.dir")) : fs::path(opt.output_dir);
  const fs::path ckpt = dir / "dem_checkpoint.h5";
  const std::string device = dopt.device.empty() ? scene.string("dem.device") : dopt.device;
  const std::string engine = scene.has("dem.engine") ? scene.string("dem.engine") : std::string("segflow");
  if (engine == "lammps" && device == "gpu")
    throw std::invalid_argument(std::string(dopt.device.empty() ? "dem.device = \"gpu\"" : "--device gpu") +
                                ": the LAMMPS engine runs on the CPU (its own GPU packages are not used here)");
  if (dopt.write_input && engine != "lammps") throw std::invalid_argument("--write-input: only with --engine lammps");
  if (dopt.ranks > 0 && engine != "lammps")
    throw std::invalid_argument("--ranks: only with --engine lammps (segflow's own engine takes --threads)");
  if (device == "gpu") {  // refuse before any work when no GPU can be had
    const dem::CudaStatus st = dem::cuda_status();
    if (!st.device)
      throw std::invalid_argument(std::string(dopt.device.empty() ? "dem.device = \"gpu\"" : "--device gpu") + ": " +
                                  st.detail);
  }
  if (engine == "lammps" && !dopt.dry_run) return run_dem_lammps(opt.scene_path, scene, spec, dir, dopt);
  const std::string identity = dem::run_physics_text(scene.resolved_toml());
  if (dopt.resume && !fs::exists(ckpt))
    throw std::invalid_argument("--resume: no checkpoint " + ckpt.string() +
                                " (one is written every dem.checkpoint_interval seconds of wall time; this scene "
                                "has " + fmt_g(scene.real("dem.checkpoint_interval")) + ", and 0 writes none)");

  if (dopt.dry_run) {
    const dem::BedCounts n = dem::bed_counts(spec.bed);
    const dem::RunPlan plan = dem::run_plan(spec);
    std::printf("segflow dem --dry-run: %s (valid)\n", opt.scene_path.c_str());
    std::printf("  bed      R = %.3g  c_l = %.3g  N_l ~ %zu  N_s ~ %zu  in %.4g x %.4g m, ~%.4g m deep\n",
                spec.bed.size_ratio, spec.bed.c_l, n.n_large, n.n_small, spec.bed.length, spec.bed.width, spec.bed.depth);
    std::printf("  run      %.3g s preparation + %.3g s shear at dt = %.3g s: %.4g steps, %.4g particle-steps\n",
                spec.settle_time, spec.shear_time, plan.dt, plan.steps, plan.particle_steps());
    std::string names;
    for (const auto& e : spec.effects.names()) names += (names.empty() ? "" : ", ") + e;
    std::printf("  effects  %s\n", names.c_str());
    std::printf("  engine   %s\n", engine.c_str());
    std::printf("  device   %s\n  output   %s (nothing was run or written)\n", device.c_str(), dir.string().c_str());
    return kExitOk;
  }
  const auto t_start = std::chrono::steady_clock::now();
  dem::ShearCell cell(spec);
  dem::System& sys = cell.system();
  double wall_before = 0.0;  // wall time of the run before the checkpoint it resumes
  if (dopt.resume) {
    try {
      const dem::CheckpointInfo info = dem::read_checkpoint(ckpt, cell, identity);
      wall_before = info.wall_seconds;
      if (info.threads != sys.threads())
        std::printf("segflow dem: note: the checkpoint was written with %d thread(s), resuming with %d: the run "
                    "continues correctly but not bit for bit\n", info.threads, sys.threads());
    } catch (const dem::CheckpointMismatch& e) {
      throw std::invalid_argument(std::string("--resume: ") + e.what());
    }
  }
  if (device == "gpu") sys.attach(dem::make_cuda_accelerator(sys));  // after a restore: it takes the state
  const auto& ph = sys.physics();
  const auto& b = spec.bed;
  std::printf("segflow dem: %s\n", opt.scene_path.c_str());
  std::printf("  mixture    R = %.3g  c_l = %.4f (target %.3g)  N_l = %zu  N_s = %zu  N = %zu\n", b.size_ratio,
              cell.bed().c_l, b.c_l, sys.n_large(), sys.n_small(), sys.particles().size());
  std::printf("  material   d_l = %.4g m  d_s = %.4g m  spread +-%.0f%%  rho = %.0f kg/m^3\n", b.d_l,
              b.d_l / b.size_ratio, 100 * b.spread, b.density);
  char tangential[96];
  if (ph.tangential_spring)
    std::snprintf(tangential, sizeof tangential, "k_t/k_n = %.4g  eta_t/eta_n = %.4g", ph.tangential_stiffness_ratio,
                  ph.tangential_damping_ratio);
  else
    std::snprintf(tangential, sizeof tangential, "viscous tangential (k_t = 0)");
  std::printf("  contacts   t_c = %.3g s%s  e = %.3g  mu = %.3g  %s  dt = t_c/%d = %.3g s  skin = %.3g m\n",
              ph.collision_time, ph.one_stiffness ? " (lightest pair; one k_n for every pair)" : " (every pair)",
              ph.restitution, ph.friction,
              tangential, sys.numerics().steps_per_collision, sys.dt(),
              sys.numerics().skin);
  std::printf("  box        L = %.4g m  W = %.4g m  depth ~ %.4g m   P_wall = %.4g Pa (H_w = %.3g m, phi = %.3g)\n",
              b.length, b.width, b.depth, ph.P_wall, spec.overburden_depth, spec.overburden_solid_fraction);
  if (ph.K_s_per_mass > 0.0)
    std::printf("  flow       gammadot = %.4g 1/s  stabilizer gain m_k / tau_s, tau_s = %.3g s  g = %.4g m/s^2\n",
                ph.shear_rate, 1.0 / ph.K_s_per_mass, ph.gravity);
  else
    std::printf("  flow       gammadot = %.4g 1/s  K_s = %.3g N s/m%s  g = %.4g m/s^2\n", ph.shear_rate, ph.K_s,
                scene.has("dem.shear_stabilizer.bed_relaxation_time")
                    ? (" = m_mean / tau_b, tau_b = " + fmt_g(scene.real("dem.shear_stabilizer.bed_relaxation_time")) + " s")
                          .c_str()
                    : "",
                ph.gravity);
  if (spec.effects.restoring_spring && ph.gravity > 0.0)
    std::printf("  spring     K_r = %.4g N/m = kappa M g / d_l with kappa = %.3g (%s; M = %.4g kg, the bed's mass)\n",
                ph.K_r, ph.K_r * b.d_l / (sys.total_mass() * ph.gravity),
                std::isfinite(spec.spring_kappa) ? "kappa as given" : "stiffness as given", sys.total_mass());
  else if (spec.effects.restoring_spring)
    std::printf("  spring     K_r = %.4g N/m\n", ph.K_r);
  std::string names;
  for (const auto& n : spec.effects.names()) names += (names.empty() ? "" : ", ") + n;
  std::printf("  effects    %s\n", names.c_str());
  std::printf("  protocol   prepare %.3g s (spring on, no shear), shear %.3g s, average from %.3g s, sample every %.3g s\n",
              spec.settle_time, spec.shear_time, spec.average_start, spec.sample_interval);
  const double interval = scene.real("dem.checkpoint_interval");
  if (interval > 0)
    std::printf("  checkpoint every %.4g s of wall time to %s\n", interval, ckpt.string().c_str());
  if (dopt.resume)
    std::printf("  resumed    from %s: %s, %.4g s done (%lld steps, %.1f s of wall time before)\n",
                ckpt.string().c_str(), cell.phase() == dem::Phase::prepare ? "preparing" : "shearing", cell.phase_time(),
                static_cast<long long>(sys.counters().steps), wall_before);
  if (device == "gpu")
    std::printf("  device     GPU: %s (CUDA backend; the CPU thread only drives it)\n\n", dem::cuda_status().detail.c_str());
  else
    std::printf("  device     CPU, %d thread%s\n\n", sys.threads(), sys.threads() > 1 ? "s" : "");
  std::fflush(stdout);

  auto wall_now = [&] { return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
  auto save = [&] {
    fs::create_directories(dir);
    dem::CheckpointInfo info;
    info.identity = identity;
    info.threads = sys.threads();
    info.wall_seconds = wall_now();
    info.device = device;
    dem::write_checkpoint(ckpt, cell, info);
  };
  auto last_save = std::chrono::steady_clock::now();
  const dem::ShearCell::StepHook hook = [&] {
    if (dopt.kill_after_step > 0 && sys.counters().steps == dopt.kill_after_step) {
      save();
      std::fflush(stdout);
      std::raise(SIGKILL);  // a real kill: nothing after the checkpoint survives
    }
    if (interval <= 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_save).count() < interval) return;
    save();
    last_save = std::chrono::steady_clock::now();
  };

  io::PhaseProgress progress("dem ", sys.particles().size(), sys.dt());
  if (cell.phase() == dem::Phase::prepare) {
    cell.prepare(std::ref(progress), hook);
    std::printf("  prepared: Delta = %+.3g d_l, lid at %.4g m\n", sys.spring().delta / b.d_l, sys.lid_z());
  }
  cell.shear(std::ref(progress), hook);
  const double wall = wall_now();
  const dem::ShearCellResult r = cell.analyze();

  fs::create_directories(dir);
  const fs::path h5 = dir / "dem_run.h5", xdmf = dir / "dem_run.xdmf";
  calibrate::write_dem_run(h5, xdmf, scene.resolved_toml(), command_line(), cell, r, wall);
  fs::remove(ckpt);  // the results supersede it

  const auto& q = r.quality;
  const double steps = static_cast<double>(sys.counters().steps), n = static_cast<double>(sys.particles().size());
  std::printf("\nsegflow dem: results over [%.3g, %.3g] s after shear onset (%zu samples)\n", spec.average_start,
              spec.shear_time, r.stats_l.n);
  std::printf("  F_hat_l = %.4f +- %.4f (tau_int)  +- %.4f (std of %zu block means of %.3g s)\n", r.F_hat_l,
              r.F_hat_l_se, r.F_hat_l_block, r.stats_l.blocks, spec.block_time);
  std::printf("  F_hat_s = %.4f +- %.4f (tau_int)  +- %.4f (std of %zu block means of %.3g s)\n", r.F_hat_s,
              r.F_hat_s_se, r.F_hat_s_block, r.stats_s.blocks, spec.block_time);
  std::printf("  bookkeeping |c_l F_hat_l + c_s F_hat_s - 1| <= %.3g (every sample; zero by construction)\n",
              r.sum_rule_residual);
  std::printf("  inertial number I = %.4g (core sigma_zz = %.4g Pa)  solid fraction (core) = %.4f\n",
              r.inertial_number, r.core_pressure, r.solid_fraction);
  std::printf("  lid height %.5g m +- %.3g%%   core slope of u(z) = %.4f gammadot (R^2 = %.4f)\n", r.lid_mean,
              100 * q.lid_fluctuation, q.core_slope, q.core_r2);
  std::printf("  Delta at window start = %+.4f d_l; window Delta = %+.4f +- %.4f d_l\n", q.delta_at_start / b.d_l,
              r.stats_delta.mean / b.d_l, r.stats_delta.se / b.d_l);
  const std::string where = sys.accelerated() ? std::string("GPU") : std::to_string(sys.threads()) + " threads";
  std::printf("  contacts per particle %.3f   neighbour rebuilds %lld   %.1f ns of wall time per particle-step (%.2f M/s, %s, %.1f s)\n",
              r.contacts_per_particle, static_cast<long long>(sys.counters().neighbor_builds), 1e9 * wall / (steps * n),
              steps * n / wall / 1e6, where.c_str(), wall);
  if (!q.all_ok()) {
    std::printf("\n  WARNING: this F_hat fails quality checks; do not use it as a measurement:\n");
    for (const auto& f : q.failures()) std::printf("  WARNING:   %s\n", f.c_str());
    std::fprintf(stderr, "segflow dem: WARNING: quality checks failed (see /quality in %s)\n", h5.string().c_str());
  } else {
    std::printf("  quality checks: all passed\n");
  }
  std::printf("\nresults: %s\n         %s\n", h5.string().c_str(), xdmf.string().c_str());
  return kExitOk;
}

}  // namespace

void register_bench_dem(CLI::App& app, int& status);  // cmd_bench.cpp

void register_dem_commands(CLI::App& app, int& status) {
  register_bench_dem(app, status);
  static SceneOptions opt;
  static DemOptions dopt;
  CLI::App* dem = app.add_subcommand(
      "dem", "shear a bidisperse bed and measure the segregation forces F_hat_l, F_hat_s with the\n"
             "virtual-spring force meter (physics.md 1); writes dem_run.h5 and dem_run.xdmf");
  add_scene_options(dem, opt);
  dem->add_option("--threads", dopt.threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::Range(1, 1024));
  dem->add_flag("--resume", dopt.resume,
                "continue a killed run from DIR/dem_checkpoint.h5 (written every dem.checkpoint_interval s of wall "
                "time); refused for a checkpoint of another scene");
  dem->add_option("--device", dopt.device, "cpu (OpenMP) or gpu (the CUDA backend); default: the scene's dem.device")
      ->check(CLI::IsMember({"cpu", "gpu"}));
  dem->add_option("--engine", dopt.engine,
                  "segflow (this DEM) or lammps (the scene as a LAMMPS run, docs/lammps.md); default: the scene's "
                  "dem.engine, else segflow")
      ->check(CLI::IsMember({"segflow", "lammps"}));
  dem->add_option("--ranks", dopt.ranks, "with --engine lammps: MPI ranks (mpirun -np N lmp; default: --threads, else 1)")->check(CLI::Range(1, 4096));
  dem->add_flag("--write-input", dopt.write_input,
                "with --engine lammps: write DIR/lammps/in.segflow and bed.data for a cluster job; run nothing");
  dem->add_flag("--dry-run", dopt.dry_run, "validate the scene and print the plan (bed, steps, output); run and write nothing");
  dem->add_option("--debug-kill-after-step", dopt.kill_after_step)->group("");  // tests only
  dem->callback([&status] { status = run_guarded([] { return run_dem(opt, dopt); }); });
}

}  // namespace segflow::app
