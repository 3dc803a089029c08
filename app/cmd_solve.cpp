// `segflow solve SCENE [--closure closure.toml] [--models a,b,...]`: one continuum scene with
// several closures side by side (physics.md section 4).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <random>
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

// The uncertainty band of one closure's prediction (continuum/sensitivity.hpp).
struct Band {
  ParameterSet parameters;
  std::vector<std::vector<double>> sigma;   // one standard deviation of c per output
  std::vector<double> index_sigma;          // of the segregation index per output
  std::vector<double> index_gradient;       // dS_final/dp_i
  double index_final = 0.0;                 // S of the final field
  // Monte Carlo check (--monte-carlo N): the ensemble's standard deviation of the final field and
  // of its segregation index, from the draws that ran
  int draws = 0, rejected = 0;
  std::vector<double> mc_sigma;
  double mc_index_sigma = 0.0, mc_index_mean = 0.0;
};

struct Solved {
  std::string model;
  Trajectory traj;
  std::vector<double> index;  // segregation index per output (1D) or of the final field per column (2D)
  double outflow_index = 0.0; // 2D: of the stream leaving the domain (deposit for the heap)
  std::optional<Band> band;
};

// The scalar the report follows: the 1D profile's segregation index, or in 2D that of the outflow
// (open domains) or of the whole domain (closed: the tumbler).
double scene_index(const Operator& m, const std::vector<double>& c) {
  const Grid& g = m.physics().grid;
  if (g.nx == 1) return segregation_index(c.data(), g.nz);
  return m.closed_domain() ? domain_segregation_index(m.physics(), c) : outflow_segregation_index(m.physics(), c);
}

// Draws p ~ N(p_hat, Sigma), solves each, and returns the ensemble's standard deviations of the final field and index.
// Draws the model refuses (F_l0 < 1, say) are redrawn and counted.
void monte_carlo(Band& band, const UncertainModel& um, const Numerics& num, const RunPlan& plan,
                 const std::vector<double>& c0, int draws, std::uint64_t seed) {
  const ParameterSampler sampler(band.parameters);
  std::mt19937_64 rng(seed);
  RunPlan quiet = plan;
  quiet.sensitivities = nullptr;
  std::vector<double> sum, sum2;
  double s_sum = 0.0, s_sum2 = 0.0;
  ProgressLine line("  monte carlo");
  while (band.draws < draws) {
    const std::vector<double> p = sampler.draw(rng);
    std::optional<Operator> op;
    try {
      op.emplace(um.factory(p));
    } catch (const std::invalid_argument&) {
      if (++band.rejected > 10 * draws) throw std::runtime_error("monte carlo: the model refuses most draws of its covariance");
      continue;
    }
    const Trajectory t = integrate(*op, num, c0, quiet);
    const std::vector<double>& c = t.fields.back();
    if (sum.empty()) sum.assign(c.size(), 0.0), sum2.assign(c.size(), 0.0);
    for (std::size_t k = 0; k < c.size(); ++k) sum[k] += c[k], sum2[k] += c[k] * c[k];
    const double S = scene_index(*op, c);
    s_sum += S;
    s_sum2 += S * S;
    ++band.draws;
    line.update(static_cast<double>(band.draws) / draws, std::to_string(band.draws) + " / " + std::to_string(draws) + " draws");
  }
  line.finish(std::to_string(band.draws) + " draws, " + std::to_string(band.rejected) + " redrawn");
  const double n = band.draws;
  for (std::size_t k = 0; k < sum.size(); ++k)
    band.mc_sigma.push_back(std::sqrt(std::max(0.0, (sum2[k] - sum[k] * sum[k] / n) / (n - 1.0))));
  band.mc_index_mean = s_sum / n;
  band.mc_index_sigma = std::sqrt(std::max(0.0, (s_sum2 - s_sum * s_sum / n) / (n - 1.0)));
}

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
  if (s.band) {
    const Band& b = *s.band;
    const std::size_t np = b.parameters.size();
    std::vector<double> sig, sens;
    for (const auto& f : b.sigma) sig.insert(sig.end(), f.begin(), f.end());
    for (const auto& f : s.traj.sensitivities.back()) sens.insert(sens.end(), f.begin(), f.end());
    w.write("/bands/sigma", sig, "1", {T, nx, nz});
    w.attribute("/bands/sigma", "definition", std::string("first-order standard deviation of c from the parameters' "
                                                          "covariance: sqrt(s^T Sigma s), s = dc/dp (CVODES)"));
    w.write("/bands/parameters", b.parameters.names);
    w.write("/bands/values", b.parameters.values, "1");
    w.write("/bands/covariance", b.parameters.covariance, "1", {np, np});
    w.write("/bands/sensitivity", sens, "1", {np, nx, nz});
    w.attribute("/bands/sensitivity", "definition", std::string("dc/dp_i of the final field, per parameter"));
    w.write("/bands/index_gradient", b.index_gradient, "1");
    w.write("/series/segregation_index_sigma", b.index_sigma, "1");
    if (b.draws > 0) {
      w.write("/bands/monte_carlo_sigma", b.mc_sigma, "1", {nx, nz});
      w.attribute("/bands/monte_carlo_sigma", "draws", std::int64_t{b.draws});
      w.attribute("/bands/monte_carlo_sigma", "redrawn", std::int64_t{b.rejected});
      w.attribute("/bands/monte_carlo_sigma", "index_sigma", b.mc_index_sigma);
      w.attribute("/bands/monte_carlo_sigma", "index_mean", b.mc_index_mean);
    }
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
  w.attribute("/solver", "closed_domain", std::int64_t{m.closed_domain() ? 1 : 0});  // which of the two balances applies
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

// Each band's final segregation index with its one-sigma error, what each parameter alone
// contributes (sigma_i |dS/dp_i|), and the Monte Carlo check beside it.
void print_bands(const std::vector<Solved>& done) {
  bool any = false;
  for (const Solved& s : done) any = any || s.band.has_value();
  if (!any) return;
  std::printf("\n  uncertainty of the final segregation index S (first order, from the parameters' covariance):\n");
  for (const Solved& s : done) {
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
  for (std::size_t ci = 0; ci < cs.closures.size(); ++ci) {
    const closures::Closure& cl = cs.closures[ci];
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
    const UncertainModel um = uncertain_model(setup, cl, cs.covariance[ci]);
    std::optional<ParameterPerturbations> perturbed;
    RunPlan plan = setup.plan;
    if (um.parameters.size()) {
      perturbed.emplace(um.factory, um.parameters);
      plan.sensitivities = &*perturbed;
    }
    s.traj = integrate(m, setup.numerics, c0, plan, on_output);
    if (perturbed) {
      Band b;
      b.parameters = um.parameters;
      const auto index = [&](const std::vector<double>& c) { return scene_index(m, c); };
      for (std::size_t t = 0; t < s.traj.fields.size(); ++t) {
        b.sigma.push_back(standard_deviation(s.traj.sensitivities[t], b.parameters));
        b.index_gradient = output_gradient(index, s.traj.fields[t], s.traj.sensitivities[t]);
        b.index_sigma.push_back(standard_deviation(b.index_gradient, b.parameters));
      }
      b.index_final = index(s.traj.fields.back());
      if (mc_draws > 0) monte_carlo(b, um, setup.numerics, setup.plan, c0, mc_draws, mc_seed);
      s.band = std::move(b);
    } else if (mc_draws > 0) {
      std::printf("\n  %s: no uncertain parameter (no fitted errors in the closure file, no transport error): no band, "
                  "no Monte Carlo\n", cl.name());
    }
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
         "method,segregation_index_sigma\n";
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
        << "\",";
    if (s.band) csv << s.band->index_sigma.back();
    csv << "\n";
    write_fields(dir / ("fields_" + s.model + ".h5"), scene, *models_built[k], cs.closures[k], s, setup);
  }
  if (setup.plan.until_steady && setup.numerics.steady_method == SteadyMethod::newton)
    std::printf("  ((newton): solved for the steady state directly; its steps are pseudo steps, with no physical time)\n");
  std::printf("  (S_final: segregation index of the final %s; mass err: %s)\n",
              setup.flow.kinematics == Kinematics::tumbler_2d ? "field over the drum"
              : setup.flow.nx > 1 ? "outflow, weighted by its flux (for the heap: the deposit)" : "profile",
              setup.flow.nx > 1 && setup.flow.kinematics != Kinematics::tumbler_2d ? "net boundary flux / inflow at the end"
                                                                                    : "relative mass drift");
  print_bands(done);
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
  static int mc_draws = 0;
  static std::uint64_t mc_seed = 1;
  cmd->add_option("--monte-carlo", mc_draws,
                  "check the first-order bands against N solves with parameters drawn from their covariance")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--seed", mc_seed, "seed of the Monte Carlo draws");
  cmd->callback([&status] { status = run_guarded([] { return solve(opt, models, closure_file, mc_draws, mc_seed); }); });
}

}  // namespace segflow::app
