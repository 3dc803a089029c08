// `segflow solve SCENE [--closure closure.toml] [--models a,b,...]`: one continuum scene with
// several closures side by side (physics.md section 4).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.hpp"
#include "continuum/fields_file.hpp"
#include "continuum/flows.hpp"
#include "continuum/prediction.hpp"
#include "continuum/scene_setup.hpp"
#include "io/atomic_file.hpp"
#include "io/closure_setup.hpp"
#include "io/progress.hpp"

namespace segflow::app {

namespace fs = std::filesystem;
using namespace continuum;

namespace {

// Each band's final segregation index with its one-sigma error, what each parameter alone
// contributes (sigma_i |dS/dp_i|), and the Monte Carlo check beside it.
void print_bands(const std::vector<Prediction>& done) {
  bool any = false;
  for (const Prediction& s : done) any = any || s.band.has_value();
  if (!any) return;
  std::printf("\n  uncertainty of the final segregation index S (first order, from the parameters' covariance):\n");
  for (const Prediction& s : done) {
    if (!s.band) continue;
    const Band& b = *s.band;
    std::printf("  %-13s S = %.4f +- %.4f  from", s.model.c_str(), b.index_final, b.index_sigma.back());
    for (std::size_t i = 0; i < b.parameters.size(); ++i)
      std::printf("  %s %.2g", b.parameters.names[i].c_str(), b.parameters.sigma(i) * std::fabs(b.index_gradient[i]));
    std::printf("\n");
    if (b.draws > 0) {
      std::printf("  %-13s Monte Carlo (%d draws, %d redrawn): S = %.4f +- %.4f; sigma ratio first-order / MC = %.3f (index)",
                  "", b.draws, b.rejected, b.mc_index_mean, b.mc_index_sigma,
                  b.mc_index_sigma > 0 ? b.index_sigma.back() / b.mc_index_sigma : 0.0);
      // the field: median ratio over the cells where the band is at least a tenth of its largest
      const std::vector<double>& lin = b.sigma.back();
      double mx = 0.0;
      for (double v : b.mc_sigma) mx = std::max(mx, v);
      std::vector<double> r;
      for (std::size_t k = 0; k < lin.size(); ++k)
        if (b.mc_sigma[k] >= 0.1 * mx && mx > 0) r.push_back(lin[k] / b.mc_sigma[k]);
      if (!r.empty()) {
        std::sort(r.begin(), r.end());
        std::printf(", %.3f (field, median over %zu cells; range %.3f-%.3f)", r[r.size() / 2], r.size(), r.front(), r.back());
      }
      std::printf("\n");
    }
  }
}

std::string join(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + v[i] + "\"";
  return s + "]";
}

int solve(SceneOptions opt, const std::vector<std::string>& models, const std::string& closure_file, int mc_draws,
          std::uint64_t mc_seed) {
  if (!models.empty()) opt.overrides.push_back("closure.models=" + join(models));
  const io::Scene scene = load_scene(opt);
  const io::ClosureSetup cs = io::closures_from_scene(scene, closure_file);
  const ContinuumSetup setup = continuum_from_scene(scene);
  const fs::path dir = output_dir(opt, scene);

  std::printf("segflow solve: %s, R = %.3g, %s, terms:", kinematics_name(setup.flow.kinematics), cs.R,
              integrator_name(setup.numerics.integrator));
  for (const std::string& t : scene.string_list("continuum.terms")) std::printf(" %s", t.c_str());
  std::printf("\n  grid %d x %d cells, %s reconstruction, rtol %.1e, %s\n", setup.flow.nx, setup.flow.nz,
              reconstruction_name(setup.numerics.reconstruction), setup.numerics.rtol,
              !setup.plan.until_steady                                  ? "transient"
              : setup.numerics.steady_method == SteadyMethod::newton ? "steady state by Newton-Krylov (pseudo-transient)"
                                                                       : "march to steady state");

  std::vector<Prediction> done;
  std::vector<std::unique_ptr<Operator>> models_built;
  for (std::size_t ci = 0; ci < cs.closures.size(); ++ci) {
    const closures::Closure& cl = cs.closures[ci];
    models_built.push_back(std::make_unique<Operator>(build_physics(setup.flow, cl), cl, setup.numerics.reconstruction));
    const Operator& m = *models_built.back();
    io::ProgressLine progress(std::string("  ") + cl.name());
    const double tmax = setup.plan.until_steady ? setup.plan.t_max : setup.plan.output_times.back();
    auto on_output = [&](double t, double, double distance) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "t = %.4g s, distance to steady state %.2e", t, distance);
      // Steady mode: progress in decades of the distance, from 1 down to the tolerance.
      const double frac = setup.plan.until_steady
                              ? std::min(1.0, std::log(std::max(distance, 1e-300)) / std::log(setup.numerics.steady_tol))
                              : t / tmax;
      progress.update(std::max(0.0, frac), buf);
    };
    Prediction s = predict(m, setup, cl, cs.covariance[ci], MonteCarloPlan{mc_draws, mc_seed}, on_output);
    if (!s.band && mc_draws > 0)
      std::printf("\n  %s: no uncertain parameter (no fitted errors in the closure file, no transport error): no band, "
                  "no Monte Carlo\n", cl.name());
    if (s.traj.method.rfind("march after", 0) == 0) std::printf("\n  %s: %s\n", cl.name(), s.traj.method.c_str());
    done.push_back(std::move(s));
  }

  fs::create_directories(dir);
  std::printf("\n  %-13s %-9s %-10s %-8s %-8s %-9s %-10s %s\n", "closure", "S_final", "t_final/s", "steady", "steps",
              "rhs", "mass err", "wall/s");
  std::ostringstream csv;
  csv.precision(10);
  csv << "closure,segregation_index,t_final,steady,steps,rhs_evals,jac_evals,mass_drift,flux_imbalance,wall_seconds,"
         "method,segregation_index_sigma\n";
  for (std::size_t k = 0; k < done.size(); ++k) {
    const Prediction& s = done[k];
    const bool one_d = models_built[k]->physics().grid.nx == 1;
    const double S = one_d ? s.index.back() : s.outflow_index;
    const double err = models_built[k]->closed_domain() ? s.traj.mass_drift : s.traj.flux_imbalance;
    // the steady solver has no physical time: its row says so instead of printing the pseudo time
    const bool newton = s.traj.method == "newton";
    char t_final[32];
    std::snprintf(t_final, sizeof t_final, newton ? "(newton)" : "%.4g", s.traj.times.back());
    std::printf("  %-13s %-9.4f %-10s %-8s %-8ld %-9ld %-10.2e %.3f\n", s.model.c_str(), S, t_final,
                s.traj.steady ? "yes" : "no", s.traj.stats.steps, s.traj.stats.rhs_explicit + s.traj.stats.rhs_implicit,
                err, s.traj.wall_seconds);
    csv << s.model << "," << S << ",";
    if (!newton) csv << s.traj.times.back();
    csv << "," << s.traj.steady << "," << s.traj.stats.steps << ","
        << s.traj.stats.rhs_explicit + s.traj.stats.rhs_implicit << "," << s.traj.stats.jac_evals << ","
        << s.traj.mass_drift << "," << s.traj.flux_imbalance << "," << s.traj.wall_seconds << ",\"" << s.traj.method
        << "\",";
    if (s.band) csv << s.band->index_sigma.back();
    csv << "\n";
    write_fields(dir / ("fields_" + s.model + ".h5"), scene.resolved_toml(), command_line(), *models_built[k],
                 cs.closures[k], s, setup.numerics);
  }
  if (setup.plan.until_steady && setup.numerics.steady_method == SteadyMethod::newton)
    std::printf("  ((newton): solved for the steady state directly; its steps are pseudo steps, with no physical time)\n");
  std::printf("  (S_final: segregation index of the final %s; mass err: %s)\n",
              setup.flow.kinematics == Kinematics::tumbler_2d ? "field over the drum"
              : setup.flow.nx > 1 ? "outflow, weighted by its flux (for the heap: the deposit)" : "profile",
              setup.flow.nx > 1 && setup.flow.kinematics != Kinematics::tumbler_2d ? "net boundary flux / inflow at the end"
                                                                                    : "relative mass drift");
  print_bands(done);
  for (const Prediction& s : done) std::printf("\nSUNDIALS statistics, %s closure:\n%s", s.model.c_str(), s.traj.stats.table.c_str());
  io::write_text_atomic(dir / "solve_summary.csv", csv.str());
  std::printf("\nresults: %s\n", dir.string().c_str());
  for (const Prediction& s : done) std::printf("         fields_%s.h5 (+ .xdmf)\n", s.model.c_str());
  std::printf("         solve_summary.csv\n");
  return kExitOk;
}

}  // namespace

void register_bench_continuum(CLI::App& app, int& status);  // cmd_bench_continuum.cpp

void register_solve_commands(CLI::App& app, int& status) {
  register_bench_continuum(app, status);
  static SceneOptions opt;
  static std::vector<std::string> models;
  static std::string closure_file;
  CLI::App* cmd = app.add_subcommand(
      "solve",
      "continuum advection-diffusion-segregation of one scene with several closures side by side;\n"
      "writes fields_<closure>.h5 (+ .xdmf for ParaView) and solve_summary.csv");
  add_scene_options(cmd, opt);
  cmd->add_option("--models", models, "closures to compare (default: the scene's closure.models)")
      ->delimiter(',')
      ->check(CLI::IsMember({"tanh", "linear", "quadratic", "size", "volume", "monodisperse"}));
  cmd->add_option("--closure", closure_file, "closure file (closure.toml) with fitted tanh/linear/quadratic parameters")
      ->check(CLI::ExistingFile);
  static int mc_draws = 0;
  static std::uint64_t mc_seed = 1;
  cmd->add_option("--monte-carlo", mc_draws,
                  "check the first-order bands against N solves with parameters drawn from their covariance")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--seed", mc_seed, "seed of the Monte Carlo draws");
  cmd->callback([&status] { status = run_guarded([] { return solve(opt, models, closure_file, mc_draws, mc_seed); }); });
}

}  // namespace segflow::app
