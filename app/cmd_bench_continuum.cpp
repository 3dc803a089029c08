// `segflow bench continuum`: what accuracy costs in time for the continuum solver. Sweeps grid x
// rtol x integrator x reconstruction on three steady problems and measures the error against the
// exact solution (the 1D shear layer at h/lambda = 20 with the linear closure: logistic profile)
// or against a reference computed on a grid at least 4x finer (the periodic chute and the 2D
// heap, tanh closure), with the wall time of each solve (median of repeats for fast ones).
// Writes the table with the observed order of convergence and the Pareto front (error vs time)
// to HDF5 and CSV; --json prints the rows.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.hpp"
#include "closures/intruder.hpp"
#include "continuum/exact.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"

namespace segflow::app {

namespace fs = std::filesystem;
using namespace continuum;
using closures::Closure;

namespace {

struct Row {
  std::string scene, integrator, reconstruction;
  int nx = 1, nz = 0;
  double rtol = 0.0, error = NAN, seconds = 0.0, order = NAN;
  std::string failure;
  std::string norm = "max";  // of the error column
  long steps = 0;
  bool steady = false, pareto = false;
};

struct Variant {
  Integrator integrator;
  bool krylov;
  Reconstruction reconstruction;
  const char* label;
  SteadyMethod steady = SteadyMethod::march;  // newton: the steady solver (rtol does not apply; one row)
};

Numerics numerics_for(const Variant& v, double rtol) {
  Numerics num;
  num.integrator = v.integrator;
  num.krylov = v.krylov;
  num.reconstruction = v.reconstruction;
  num.rtol = rtol;
  num.atol = rtol * 1e-4;
  num.steady_method = v.steady;
  return num;
}

struct Solve {
  std::string failure;  // empty when the solve succeeded
  std::vector<double> c;
  double seconds = 0.0;
  long steps = 0;
  bool steady = false;
};

// A table row for one solve; `error` is ignored when the solve failed.
Row make_row(const char* scene, const Variant& v, int nx, int nz, double rtol, const Solve& r, double error) {
  Row row;
  row.scene = scene;
  row.integrator = v.label;
  row.reconstruction = reconstruction_name(v.reconstruction);
  row.nx = nx;
  row.nz = nz;
  row.rtol = rtol;
  row.error = r.failure.empty() ? error : NAN;
  row.seconds = r.seconds;
  row.steps = r.steps;
  row.steady = r.steady;
  row.failure = r.failure;
  return row;
}

Solve solve_steady(const FlowSpec& spec, const Closure& cl, const Numerics& num, int repeats) {
  Operator m(build_physics(spec, cl), cl, num.reconstruction);
  RunPlan plan;
  plan.until_steady = true;
  plan.t_max = 1e4 * characteristic_time(m) + 1e3;
  const auto c0 = initial_field(m.physics().grid, InitialState::uniform, spec.c_mean);
  std::vector<double> times;
  Solve out;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    Trajectory tr;
    try {
      tr = integrate(m, num, c0, plan);
    } catch (const std::runtime_error& e) {  // e.g. an explicit method's step budget: a row, not an abort
      out.failure = e.what();
      out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    out.c = tr.fields.back();
    out.steps = tr.stats.steps;
    out.steady = tr.steady;
  }
  std::sort(times.begin(), times.end());
  out.seconds = times[times.size() / 2];
  return out;
}

// Cell means of a field on a grid refined by (fx, fz) in x and z, restricted to the coarse grid.
std::vector<double> restrict_to(const std::vector<double>& fine, int nx, int nz, int fx, int fz) {
  std::vector<double> coarse(static_cast<std::size_t>(nx * nz), 0.0);
  const int fnz = nz * fz;
  for (int i = 0; i < nx * fx; ++i)
    for (int j = 0; j < fnz; ++j)
      coarse[static_cast<std::size_t>((i / fx) * nz + j / fz)] += fine[static_cast<std::size_t>(i * fnz + j)] / (fx * fz);
  return coarse;
}

// Mean absolute difference: the norm that converges for the heap, whose deposit has a front that
// is a near-discontinuity in x (a max-norm error there stays O(1) whatever the grid).
double l1_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) e += std::fabs(a[k] - b[k]);
  return e / static_cast<double>(a.size());
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) e = std::max(e, std::fabs(a[k] - b[k]));
  return e;
}

void mark_orders_and_pareto(std::vector<Row>& rows) {
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const Row &a = rows[k - 1], &b = rows[k];
    if (a.scene == b.scene && a.integrator == b.integrator && a.reconstruction == b.reconstruction && a.rtol == b.rtol &&
        std::isfinite(a.error) && std::isfinite(b.error) && b.error > 0 && a.error > 0)
      rows[k].order = std::log(a.error / b.error) / std::log(static_cast<double>(b.nz) / a.nz);
  }
  for (Row& r : rows) {
    if (!std::isfinite(r.error)) continue;
    r.pareto = std::none_of(rows.begin(), rows.end(), [&](const Row& o) {
      return o.scene == r.scene && std::isfinite(o.error) && o.error <= r.error && o.seconds <= r.seconds &&
             (o.error < r.error || o.seconds < r.seconds);
    });
  }
}

struct BenchOptions {
  std::vector<std::string> scenes = {"shear_layer_h20", "chute_1d", "heap_2d"};
  bool json = false;
  bool quick = false;
  std::string output = "results/bench_continuum";
};

int run_bench(const BenchOptions& o) {
  std::vector<Row> rows;
  const std::vector<Variant> variants_1d = {{Integrator::bdf, false, Reconstruction::vanleer, "bdf"},
                                            {Integrator::bdf, false, Reconstruction::upwind, "bdf"},
                                            {Integrator::imex, false, Reconstruction::vanleer, "imex"},
                                            {Integrator::erk, false, Reconstruction::vanleer, "erk"},
                                            {Integrator::bdf, false, Reconstruction::vanleer, "newton", SteadyMethod::newton}};
  const std::vector<double> rtols = o.quick ? std::vector<double>{1e-6} : std::vector<double>{1e-4, 1e-6, 1e-8};
  auto log_row = [&](const Row& r) {
    if (!o.json)
      std::printf("  %-16s %-9s %-8s %4d x %-5d rtol %.0e  error(%s) %-10.3e  %8.4f s  %6ld steps%s\n", r.scene.c_str(),
                  r.integrator.c_str(), r.reconstruction.c_str(), r.nx, r.nz, r.rtol, r.norm.c_str(), r.error, r.seconds, r.steps,
                  r.failure.empty() ? (r.steady ? "" : "  (not steady)") : ("  FAILED: " + r.failure).c_str());
    std::fflush(stdout);
  };

  auto wanted = [&](const char* name) { return std::find(o.scenes.begin(), o.scenes.end(), name) != o.scenes.end(); };
  // 1. Shear layer, h/lambda = 20, linear closure, constant K and D: exact logistic profile.
  if (wanted("shear_layer_h20")) {
    FlowSpec s;
    s.kinematics = Kinematics::shear_layer;
    s.depth = 0.05;
    s.drag = Drag::constant;
    s.K = 1e-3;
    s.diffusion_from_shear = false;
    const double B = 0.3;
    s.D = s.K * B * s.depth / 20.0;
    const Closure lin = Closure::linear(B);
    const LogisticProfile exact(s.depth, s.D / (s.K * B), s.c_mean);
    for (const Variant& v : variants_1d)
      for (double rtol : rtols) {
        if (v.steady == SteadyMethod::newton && rtol != 1e-6) continue;
        std::vector<int> grids = {25, 50, 100, 200, 400};
        if (v.reconstruction == Reconstruction::upwind) grids = {25, 50, 100, 200, 400, 800, 1600, 3200};
        if (v.integrator != Integrator::bdf) grids = {25, 50, 100, 200};  // explicit stability limits: cost ~ n^2
        if (o.quick) grids = {50, 100, 200};
        for (int n : grids) {
          s.nz = n;
          const Solve r = solve_steady(s, lin, numerics_for(v, rtol), 5);
          std::vector<double> ref(static_cast<std::size_t>(n));
          for (int j = 0; j < n; ++j) ref[static_cast<std::size_t>(j)] = exact.mean(j * s.depth / n, (j + 1) * s.depth / n);
          rows.push_back(make_row("shear_layer_h20", v, 1, n, rtol, r, r.failure.empty() ? max_diff(r.c, ref) : NAN));
          log_row(rows.back());
        }
      }
  }

  const auto lim = closures::builtin_intruder_limits(2.0);
  const Closure tanh2 = Closure::tanh(lim.F_l0, lim.F_s0);

  // 2. Periodic chute (tanh closure, Lueptow drag): reference on a 4x finer grid than the finest.
  if (wanted("chute_1d")) {
    FlowSpec s;
    s.kinematics = Kinematics::chute_periodic;
    s.depth = 0.04;
    s.shear_rate = 20.0;
    const std::vector<int> grids = o.quick ? std::vector<int>{50, 100} : std::vector<int>{25, 50, 100, 200, 400};
    FlowSpec fine = s;
    fine.nz = grids.back() * 4;
    Numerics ref_num;
    ref_num.rtol = 1e-10;
    ref_num.atol = 1e-14;
    ref_num.steady_tol = 1e-11;
    const Solve ref = solve_steady(fine, tanh2, ref_num, 1);
    for (const Variant& v : variants_1d)
      for (double rtol : rtols)
        for (int n : grids) {
          if (v.steady == SteadyMethod::newton && rtol != 1e-6) continue;
          s.nz = n;
          const Solve r = solve_steady(s, tanh2, numerics_for(v, rtol), 3);
          const double err = r.failure.empty() ? max_diff(r.c, restrict_to(ref.c, 1, n, 1, fine.nz / n)) : NAN;
          rows.push_back(make_row("chute_1d", v, 1, n, rtol, r, err));
          log_row(rows.back());
        }
  }

  // 3. 2D heap (tanh closure): errors against a 320 x 80 reference for grids at least 4x coarser;
  //    200 x 50 (the timing target) is timed against the same reference, only 1.6x finer, so its
  //    error column is left empty.
  if (wanted("heap_2d")) {
    FlowSpec s;
    s.kinematics = Kinematics::heap_2d;
    s.terms = {Term::advection, Term::segregation, Term::diffusion};
    s.depth = 0.02;
    s.length = 0.5;
    FlowSpec fine = s;
    fine.nx = 320;
    fine.nz = 80;
    Numerics ref_num;
    ref_num.rtol = 1e-8;
    ref_num.atol = 1e-12;
    ref_num.steady_tol = 1e-9;
    const Solve ref = o.quick ? Solve{} : solve_steady(fine, tanh2, ref_num, 1);
    const std::vector<Variant> variants_2d = {{Integrator::bdf, true, Reconstruction::vanleer, "bdf-gmres"},
                                              {Integrator::bdf, false, Reconstruction::vanleer, "bdf-klu"},
                                              {Integrator::bdf, true, Reconstruction::upwind, "bdf-gmres"},
                                              {Integrator::bdf, true, Reconstruction::vanleer, "newton", SteadyMethod::newton}};
    const std::vector<std::pair<int, int>> grids = o.quick ? std::vector<std::pair<int, int>>{{200, 50}}
                                                           : std::vector<std::pair<int, int>>{{20, 5}, {40, 10}, {80, 20}, {200, 50}};
    for (const Variant& v : variants_2d)
      for (double rtol : std::vector<double>{1e-4, 1e-6}) {
        if (o.quick && (rtol != 1e-6 || !v.krylov || v.reconstruction != Reconstruction::vanleer)) continue;
        if (v.steady == SteadyMethod::newton && rtol != 1e-6) continue;
        for (auto [nx, nz] : grids) {
          s.nx = nx;
          s.nz = nz;
          const Solve r = solve_steady(s, tanh2, numerics_for(v, rtol), 1);
          const bool comparable = r.failure.empty() && !ref.c.empty() && fine.nx % nx == 0 && fine.nz % nz == 0 &&
                                  fine.nx / nx >= 4;
          rows.push_back(make_row("heap_2d", v, nx, nz, rtol, r,
                                  comparable ? l1_diff(r.c, restrict_to(ref.c, nx, nz, fine.nx / nx, fine.nz / nz)) : NAN));
          rows.back().norm = "L1";
          log_row(rows.back());
        }
      }
  }

  mark_orders_and_pareto(rows);

  fs::create_directories(o.output);
  std::ostringstream csv;
  csv.precision(6);
  csv << "scene,integrator,reconstruction,cells_x,cells_z,cells,rtol,error,error_norm,seconds,steps,steady,observed_order,pareto,failure\n";
  for (const Row& r : rows)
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
    for (const Row& r : rows) {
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
      const Row& r = rows[k];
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
  cmd->add_flag("--quick", o.quick, "a few rows only (a smoke test)");
  cmd->add_option("--scenes", o.scenes, "which problems to sweep")
      ->delimiter(',')
      ->check(CLI::IsMember({"shear_layer_h20", "chute_1d", "heap_2d"}))
      ->capture_default_str();
  cmd->add_option("-o,--output", o.output, "output folder")->capture_default_str();
  cmd->callback([&status] { status = run_guarded([] { return run_bench(o); }); });
}

}  // namespace segflow::app
