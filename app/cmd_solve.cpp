// `segflow solve SCENE [--closure closure.toml] [--models a,b,...]`: one continuum scene with
// several closures side by side (physics.md section 4).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/closure_setup.hpp"
#include "app/commands.hpp"
#include "app/continuum_setup.hpp"
#include "app/progress.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/xdmf.hpp"

namespace segflow::app {

namespace fs = std::filesystem;
using namespace continuum;

namespace {

struct Solved {
  std::string model;
  Trajectory traj;
  std::vector<double> index;  // segregation index per output (1D) or of the final field per column (2D)
  double outflow_index = 0.0; // 2D: of the stream leaving the domain (deposit for the heap)
};

std::vector<double> node_coordinates(const Grid& g) {
  // 1D columns are drawn one layer-depth wide so ParaView shows a readable strip.
  const double width = g.nx == 1 ? g.depth : g.length;
  std::vector<double> xz;
  for (int i = 0; i <= g.nx; ++i)
    for (int j = 0; j <= g.nz; ++j) {
      xz.push_back(width * i / g.nx);
      xz.push_back(g.zf(j));
    }
  return xz;
}

void write_fields(const fs::path& h5, const io::Scene& scene, const Operator& m, const closures::Closure& cl,
                  const Solved& s, const ContinuumSetup& setup) {
  const Grid& g = m.physics().grid;
  const std::size_t nx = static_cast<std::size_t>(g.nx), nz = static_cast<std::size_t>(g.nz);
  const std::size_t T = s.traj.times.size();
  io::H5Writer w(h5);
  io::write_provenance(w, scene.resolved_toml(), command_line());
  std::vector<double> xc, zc, xf, zf;
  for (int i = 0; i < g.nx; ++i) xc.push_back(g.xc(i));
  for (int i = 0; i <= g.nx; ++i) xf.push_back(g.xf(i));
  for (int j = 0; j < g.nz; ++j) zc.push_back(g.zc(j));
  for (int j = 0; j <= g.nz; ++j) zf.push_back(g.zf(j));
  w.write("/grid/x", xc, "m");
  w.write("/grid/z", zc, "m");
  w.write("/grid/x_faces", xf, "m");
  w.write("/grid/z_faces", zf, "m");
  w.write("/grid/nodes", node_coordinates(g), "m", {(nx + 1) * (nz + 1), 2});
  std::vector<double> all;
  for (const auto& f : s.traj.fields) all.insert(all.end(), f.begin(), f.end());
  w.write("/fields/c", all, "1", {T, nx, nz});
  w.write("/fields/time", s.traj.times, "s");
  w.write("/fields/u", m.physics().u_cell, "m/s", {nx, nz});
  w.write("/fields/shear_rate", m.physics().shear_rate, "1/s", {nx, nz});
  if (!m.physics().active.empty()) {  // cells outside the domain (the tumbler's corners)
    std::vector<std::int64_t> act(m.physics().active.begin(), m.physics().active.end());
    w.write("/fields/active", act, "1", {nx, nz});
  }
  w.write("/series/time", s.traj.times, "s");
  w.write("/series/mass", s.traj.mass, g.nx == 1 ? "m" : "m^2");
  w.write("/series/residual", s.traj.residual, "1/s");
  if (g.nx == 1) {
    w.write("/series/segregation_index", s.index, "1");
  } else {
    // 2D: of the outflow (open domains) or of the whole domain (closed: the tumbler), per output
    std::vector<double> series;
    for (const auto& f : s.traj.fields)
      series.push_back(m.closed_domain() ? domain_segregation_index(m.physics(), f) : outflow_segregation_index(m.physics(), f));
    w.write("/series/segregation_index", series, "1");
    w.write("/profiles/x", xc, "m");
    w.write("/profiles/segregation_index", s.index, "1");
    w.attribute("/profiles/segregation_index", "outflow_segregation_index", s.outflow_index);
  }
  w.group("/closure");
  w.attribute("/closure", "model", std::string(cl.name()));
  for (const auto& [k, v] : cl.parameters()) w.attribute("/closure", k, v);
  w.attribute("/closure", "F_l0", cl.limits().F_l0);
  w.attribute("/closure", "F_s0", cl.limits().F_s0);
  w.group("/solver");
  const SolverStats& st = s.traj.stats;
  w.attribute("/solver", "integrator", std::string(integrator_name(setup.numerics.integrator)));
  w.attribute("/solver", "reconstruction", std::string(reconstruction_name(setup.numerics.reconstruction)));
  w.attribute("/solver", "rtol", setup.numerics.rtol);
  w.attribute("/solver", "atol", setup.numerics.atol);
  w.attribute("/solver", "steps", std::int64_t{st.steps});
  w.attribute("/solver", "rhs_evals_explicit", std::int64_t{st.rhs_explicit});
  w.attribute("/solver", "rhs_evals_implicit", std::int64_t{st.rhs_implicit});
  w.attribute("/solver", "jacobian_evals", std::int64_t{st.jac_evals});
  w.attribute("/solver", "linear_setups", std::int64_t{st.lin_setups});
  w.attribute("/solver", "nonlinear_iterations", std::int64_t{st.nonlin_iters});
  w.attribute("/solver", "nonlinear_convergence_failures", std::int64_t{st.nonlin_conv_fails});
  w.attribute("/solver", "error_test_failures", std::int64_t{st.err_test_fails});
  w.attribute("/solver", "steady", std::int64_t{s.traj.steady});
  w.attribute("/solver", "method", s.traj.method);  // newton: /fields/time holds 0 and the pseudo time
  w.attribute("/solver", "mass_drift", s.traj.mass_drift);
  w.attribute("/solver", "flux_imbalance", s.traj.flux_imbalance);
  w.attribute("/solver", "wall_seconds", s.traj.wall_seconds);
  w.attribute("/solver", "sundials_statistics", st.table);
  w.commit();

  io::XdmfGrid x;
  x.h5_file = h5.filename().string();
  x.nx = g.nx;
  x.nz = g.nz;
  x.nodes = "/grid/nodes";
  x.times = s.traj.times;
  x.fields = {{"c_l", "/fields/c"}};
  x.static_fields = {{"u", "/fields/u"}, {"shear_rate", "/fields/shear_rate"}};
  fs::path xdmf = h5;
  xdmf.replace_extension(".xdmf");
  io::write_text_atomic(xdmf, io::xdmf_structured_2d(x));
}

std::string join(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + v[i] + "\"";
  return s + "]";
}

int solve(SceneOptions opt, const std::vector<std::string>& models, const std::string& closure_file) {
  if (!models.empty()) opt.overrides.push_back("closure.models=" + join(models));
  const io::Scene scene = load_scene(opt);
  const ClosureSetup cs = closures_from_scene(scene, closure_file);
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

  std::vector<Solved> done;
  std::vector<std::unique_ptr<Operator>> models_built;
  for (const closures::Closure& cl : cs.closures) {
    models_built.push_back(std::make_unique<Operator>(build_physics(setup.flow, cl), cl, setup.numerics.reconstruction));
    const Operator& m = *models_built.back();
    const auto c0 = initial_field(m.physics(), setup.initial, setup.flow.c_mean);
    ProgressLine progress(std::string("  ") + cl.name());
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
    Solved s;
    s.model = cl.name();
    s.traj = integrate(m, setup.numerics, c0, setup.plan, on_output);
    if (s.traj.method.rfind("march after", 0) == 0) std::printf("\n  %s: %s\n", cl.name(), s.traj.method.c_str());
    const Grid& g = m.physics().grid;
    if (g.nx == 1)
      for (const auto& f : s.traj.fields) s.index.push_back(segregation_index(f.data(), g.nz));
    else
      s.index = segregation_index_by_column(g, s.traj.fields.back());
    // a closed 2D domain (the tumbler) has no outflow: its index is over the whole domain
    s.outflow_index = g.nx > 1 && m.closed_domain() ? domain_segregation_index(m.physics(), s.traj.fields.back())
                                                     : outflow_segregation_index(m.physics(), s.traj.fields.back());
    done.push_back(std::move(s));
  }

  fs::create_directories(dir);
  std::printf("\n  %-13s %-9s %-10s %-8s %-8s %-9s %-10s %s\n", "closure", "S_final", "t_final/s", "steady", "steps",
              "rhs", "mass err", "wall/s");
  std::ostringstream csv;
  csv.precision(10);
  csv << "closure,segregation_index,t_final,steady,steps,rhs_evals,jac_evals,mass_drift,flux_imbalance,wall_seconds,"
         "method\n";
  for (std::size_t k = 0; k < done.size(); ++k) {
    const Solved& s = done[k];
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
        << "\"\n";
    write_fields(dir / ("fields_" + s.model + ".h5"), scene, *models_built[k], cs.closures[k], s, setup);
  }
  if (setup.plan.until_steady && setup.numerics.steady_method == SteadyMethod::newton)
    std::printf("  ((newton): solved for the steady state directly; its steps are pseudo steps, with no physical time)\n");
  std::printf("  (S_final: segregation index of the final %s; mass err: %s)\n",
              setup.flow.kinematics == Kinematics::tumbler_2d ? "field over the drum"
              : setup.flow.nx > 1 ? "outflow, weighted by its flux (for the heap: the deposit)" : "profile",
              setup.flow.nx > 1 && setup.flow.kinematics != Kinematics::tumbler_2d ? "net boundary flux / inflow at the end"
                                                                                    : "relative mass drift");
  for (const Solved& s : done) std::printf("\nSUNDIALS statistics, %s closure:\n%s", s.model.c_str(), s.traj.stats.table.c_str());
  io::write_text_atomic(dir / "solve_summary.csv", csv.str());
  std::printf("\nresults: %s\n", dir.string().c_str());
  for (const Solved& s : done) std::printf("         fields_%s.h5 (+ .xdmf)\n", s.model.c_str());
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
  cmd->callback([&status] { status = run_guarded([] { return solve(opt, models, closure_file); }); });
}

}  // namespace segflow::app
