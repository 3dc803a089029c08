// `segflow bench continuum`: what accuracy costs in time for the continuum solver (the study of
// continuum/accuracy_cost.hpp), its table written to HDF5 and CSV; --json prints the rows.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.hpp"
#include "continuum/accuracy_cost.hpp"
#include "continuum/scene_timing.hpp"
#include "io/closure_setup.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"

namespace segflow::app {

namespace fs = std::filesystem;
using continuum::AccuracyRow;

namespace {

struct BenchOptions {
  continuum::AccuracyStudyOptions study;
  bool json = false;
  bool targets = false;  // time the shipped scenes the speed targets name instead
  std::string cases;     // folder of the shipped scenes (default: ./cases, else the source tree's)
  std::string output = "results/bench_continuum";
};

// The shipped scenes the continuum's speed targets are stated for, with the target [s]: the
// steady tanh solves of `segflow solve SCENE --models tanh`, one thread, best of three.
struct SceneTarget {
  const char* scene;
  double target_seconds;
};
constexpr SceneTarget kSceneTargets[] = {{"shear_layer_1d", 0.002}, {"tumbler_2d", 1.0}, {"heap_2d", 0.3}};

int run_targets(const BenchOptions& o) {
  std::ostringstream csv;
  csv.precision(6);
  csv << "scene,cells_x,cells_z,method,steps,seconds,target_seconds,segregation_index\n";
  if (o.json) std::printf("{\"machine_note\": \"wall times on the machine that ran this\", \"scenes\": [\n");
  bool first = true;
  for (const SceneTarget& t : kSceneTargets) {
    SceneOptions so;
    so.scene_path = (shipped_cases_folder(o.cases) / (std::string(t.scene) + ".toml")).string();
    so.overrides = {"closure.models=[\"tanh\"]"};
    const io::Scene scene = load_scene(so);
    const io::ClosureSetup cs = io::closures_from_scene(scene);
    const continuum::SceneTiming r = continuum::time_scene(scene, cs.closures.front(), 3);
    csv << t.scene << "," << r.nx << "," << r.nz << "," << r.method << "," << r.steps << "," << r.seconds << ","
        << t.target_seconds << "," << r.segregation_index << "\n";
    if (o.json)
      std::printf("%s  {\"scene\": \"%s\", \"cells_x\": %d, \"cells_z\": %d, \"method\": \"%s\", \"steps\": %d, "
                  "\"seconds\": %.6g, \"target_seconds\": %.6g}", first ? "" : ",\n", t.scene, r.nx, r.nz, r.method.c_str(),
                  r.steps, r.seconds, t.target_seconds);
    else
      std::printf("  %-15s %4d x %-4d %-8s %4d steps  %9.4f s (best of 3)  target %.3g s%s\n", t.scene, r.nx, r.nz,
                  r.method.c_str(), r.steps, r.seconds, t.target_seconds, r.seconds <= t.target_seconds ? "  met" : "");
    first = false;
    std::fflush(stdout);
  }
  if (o.json) std::printf("\n]}\n");
  fs::create_directories(o.output);
  io::write_text_atomic(fs::path(o.output) / "bench_continuum_scenes.csv", csv.str());
  if (!o.json) std::printf("\nresults: %s/bench_continuum_scenes.csv\n", o.output.c_str());
  return kExitOk;
}

int run_bench(const BenchOptions& o) {
  if (o.targets) return run_targets(o);
  auto log_row = [&](const AccuracyRow& r) {
    if (!o.json)
      std::printf("  %-16s %-9s %-8s %4d x %-5d rtol %.0e  error(%s) %-10.3e  %8.4f s  %6ld steps%s\n", r.scene.c_str(),
                  r.integrator.c_str(), r.reconstruction.c_str(), r.nx, r.nz, r.rtol, r.norm.c_str(), r.error, r.seconds, r.steps,
                  r.failure.empty() ? (r.steady ? "" : "  (not steady)") : ("  FAILED: " + r.failure).c_str());
    std::fflush(stdout);
  };
  const std::vector<AccuracyRow> rows = continuum::accuracy_cost_study(o.study, log_row);

  fs::create_directories(o.output);
  std::ostringstream csv;
  csv.precision(6);
  csv << "scene,integrator,reconstruction,cells_x,cells_z,cells,rtol,error,error_norm,seconds,steps,steady,observed_order,pareto,failure\n";
  for (const AccuracyRow& r : rows)
    csv << r.scene << "," << r.integrator << "," << r.reconstruction << "," << r.nx << "," << r.nz << "," << r.nx * r.nz << ","
        << r.rtol << "," << r.error << "," << r.norm << "," << r.seconds << "," << r.steps << "," << r.steady << "," << r.order << ","
        << r.pareto << ",\"" << r.failure << "\"\n";
  io::write_text_atomic(fs::path(o.output) / "bench_continuum.csv", csv.str());
  {
    io::H5Writer w(fs::path(o.output) / "bench_continuum.h5");
    write_provenance(w, "", command_line());
    std::vector<std::string> scene, integ, recon, norm;
    std::vector<std::int64_t> nx, nz, steps, steady, pareto;
    std::vector<double> rtol, err, sec, order;
    for (const AccuracyRow& r : rows) {
      scene.push_back(r.scene);
      integ.push_back(r.integrator);
      recon.push_back(r.reconstruction);
      norm.push_back(r.norm);
      nx.push_back(r.nx);
      nz.push_back(r.nz);
      steps.push_back(r.steps);
      steady.push_back(r.steady);
      pareto.push_back(r.pareto);
      rtol.push_back(r.rtol);
      err.push_back(r.error);
      sec.push_back(r.seconds);
      order.push_back(r.order);
    }
    w.write("/table/scene", scene);
    w.write("/table/integrator", integ);
    w.write("/table/reconstruction", recon);
    w.write("/table/cells_x", nx, "1");
    w.write("/table/cells_z", nz, "1");
    w.write("/table/rtol", rtol, "1");
    w.write("/table/error", err, "1");
    w.write("/table/error_norm", norm);
    w.write("/table/seconds", sec, "s");
    w.write("/table/steps", steps, "1");
    w.write("/table/steady", steady, "1");
    w.write("/table/observed_order", order, "1");
    w.write("/table/pareto", pareto, "1");
    w.commit();
  }
  if (o.json) {
    auto num = [](double v) {
      if (!std::isfinite(v)) return std::string("null");
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", v);
      return std::string(b);
    };
    std::printf("{\"machine_note\": \"wall times on the machine that ran this\", \"rows\": [\n");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const AccuracyRow& r = rows[k];
      std::printf("  {\"scene\": \"%s\", \"integrator\": \"%s\", \"reconstruction\": \"%s\", \"cells\": %d, \"cells_x\": %d, "
                  "\"cells_z\": %d, \"rtol\": %s, \"error\": %s, \"error_norm\": \"%s\", \"seconds\": %s, \"steps\": %ld, \"steady\": %s, "
                  "\"observed_order\": %s, \"pareto\": %s}%s\n",
                  r.scene.c_str(), r.integrator.c_str(), r.reconstruction.c_str(), r.nx * r.nz, r.nx, r.nz,
                  num(r.rtol).c_str(), num(r.error).c_str(), r.norm.c_str(), num(r.seconds).c_str(), r.steps, r.steady ? "true" : "false",
                  num(r.order).c_str(), r.pareto ? "true" : "false", k + 1 < rows.size() ? "," : "");
    }
    std::printf("]}\n");
  } else {
    std::printf("\nresults: %s/bench_continuum.h5\n         %s/bench_continuum.csv\n", o.output.c_str(), o.output.c_str());
  }
  return kExitOk;
}

}  // namespace

void register_bench_continuum(CLI::App& app, int& status) {
  CLI::App* bench = bench_group(app);
  static BenchOptions o;
  CLI::App* cmd = bench->add_subcommand(
      "continuum",
      "accuracy vs time of the continuum solver: grid x rtol x integrator on the exact h/lambda = 20 shear layer,\n"
      "the periodic chute and the 2D heap (4x finer references); table, observed orders, Pareto front");
  cmd->add_flag("--json", o.json, "print the rows as JSON");
  cmd->add_flag("--quick", o.study.quick, "a few rows only (a smoke test)");
  cmd->add_option("--scenes", o.study.scenes, "which problems to sweep")
      ->delimiter(',')
      ->check(CLI::IsMember({"shear_layer_h20", "chute_1d", "heap_2d"}))
      ->capture_default_str();
  cmd->add_flag("--targets", o.targets,
                "instead: time the shipped scenes of the speed targets (shear_layer_1d, tumbler_2d, heap_2d; tanh, "
                "one thread, best of three) against their targets");
  cmd->add_option("--cases", o.cases, "folder of the shipped scenes (default: ./cases, else the source tree's)");
  cmd->add_option("-o,--output", o.output, "output folder")->capture_default_str();
  cmd->callback([&status] { status = run_guarded([] { return run_bench(o); }); });
}

}  // namespace segflow::app
