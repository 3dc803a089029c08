// `segflow pipeline`: the main job. Each stage is this same executable run on a shipped scene,
// as a user would run it by hand, so every stage leaves the files it always leaves and a failed
// stage costs only what depends on it:
//   1. calibrate  cases/calibrate_R2.toml   (DEM sweep + fits; skipped with --no-dem)
//   2. solve      cases/chute_1d.toml, every closure (the fitted ones when stage 1 succeeded)
//   3. bench continuum on the shear layer and the chute (accuracy vs time)
//   4. report     everything above -> OUT/report/index.html
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace segflow::app {

namespace {

struct PipelineCli {
  std::string output = "results/pipeline";
  std::string cases;  // folder of the shipped scenes; empty: ./cases, else the source tree's
  bool no_dem = false;
  std::int64_t jobs = 2;
};

// Runs `segflow ARGS...` with this process's stdout/stderr (its progress shows); returns its status.
int run_stage(const std::string& title, const std::vector<std::string>& args) {
  std::printf("\n=== %s\n    segflow", title.c_str());
  for (const std::string& a : args) std::printf(" %s", a.c_str());
  std::printf("\n");
  std::fflush(stdout);
  const std::string exe = self_executable();
  std::vector<char*> argv = {const_cast<char*>(exe.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int st = 0;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return -1;  // only a signal may interrupt the wait
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int pipeline(const PipelineCli& o) {
  const fs::path cases = shipped_cases_folder(o.cases);
  const fs::path out = o.output;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> failed;
  std::printf("segflow pipeline: %s -> %s%s\n", cases.string().c_str(), out.string().c_str(),
              o.no_dem ? " (built-in closure, no DEM)" : " (about 25 minutes on 2 cores)");

  std::string closure_file;
  if (!o.no_dem) {
    const int rc = run_stage("1/4 DEM calibration at R = 2 (the quick box's area, 12 d_l deep; see docs/calibration.md for what it is worth)",
                             {"calibrate", (cases / "calibrate_R2.toml").string(), "-o", (out / "calibrate").string(),
                              "--jobs", std::to_string(o.jobs)});
    if (rc == 0) closure_file = (out / "calibrate" / "closure.toml").string();
    else failed.push_back("calibrate (the continuum stage used the built-in closure)");
  } else {
    std::printf("\n=== 1/4 DEM calibration skipped (--no-dem): the closures use the built-in intruder limits\n");
  }

  std::vector<std::string> solve = {"solve", (cases / "chute_1d.toml").string(), "--models", "tanh", "linear",
                                    "quadratic", "size", "volume", "monodisperse", "-o", (out / "chute_1d").string()};
  if (!closure_file.empty()) {
    solve.push_back("--closure");
    solve.push_back(closure_file);
  }
  if (run_stage("2/4 continuum: the 1D chute with every closure", solve) != 0) failed.push_back("solve");

  std::vector<std::string> bench = {"bench", "continuum", "--scenes", "shear_layer_h20", "chute_1d", "-o",
                                    (out / "bench_continuum").string()};
  if (o.no_dem) bench.insert(bench.begin() + 2, "--quick");
  if (run_stage("3/4 what continuum accuracy costs (integrators x grids x tolerances)", bench) != 0)
    failed.push_back("bench continuum");

  // the measured dataset shipped with segflow (R = 1.3, 2, 3) goes beside this run's results
  std::vector<std::string> report = {"report", out.string()};
  const fs::path shipped = cases.parent_path() / "calibrate" / "data";
  if (fs::exists(shipped / "calibration.h5")) report.push_back(shipped.string());
  report.insert(report.end(), {"-o", (out / "report").string()});
  const int rc = run_stage("4/4 report", report);
  if (rc != 0) failed.push_back("report");

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\nsegflow pipeline: %.0f s", wall);
  if (!failed.empty()) {
    std::printf(", stages that failed:");
    for (const std::string& f : failed) std::printf(" [%s]", f.c_str());
  }
  std::printf("\n");
  if (rc == 0) std::printf("report: %s\n", fs::absolute(out / "report" / "index.html").lexically_normal().string().c_str());
  return failed.empty() ? kExitOk : kExitFailure;
}

}  // namespace

void register_pipeline_commands(CLI::App& app, int& status) {
  static PipelineCli cli;
  CLI::App* cmd = app.add_subcommand(
      "pipeline",
      "the main job: DEM calibration at R = 2 (24 runs), the 1D chute with every closure, the continuum\n"
      "accuracy-vs-time benchmark, and the report (about 25 minutes on 2 cores; --no-dem: under a minute)");
  cmd->add_option("-o,--output", cli.output, "results folder")->capture_default_str();
  cmd->add_option("--cases", cli.cases, "folder of the shipped scenes (default: ./cases, else the source tree's)");
  cmd->add_flag("--no-dem", cli.no_dem, "skip the DEM: built-in closure, quick benchmark (under a minute)");
  cmd->add_option("--jobs", cli.jobs, "DEM points run at once")->check(CLI::Range(1, 256))->capture_default_str();
  cmd->callback([&status] { status = run_guarded([] { return pipeline(cli); }); });
}

}  // namespace segflow::app
