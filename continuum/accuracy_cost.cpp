#include "continuum/accuracy_cost.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "closures/intruder.hpp"
#include "continuum/exact.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"

namespace segflow::continuum {

using closures::Closure;

namespace {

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
AccuracyRow make_row(const char* scene, const Variant& v, int nx, int nz, double rtol, const Solve& r, double error) {
  AccuracyRow row;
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

void mark_orders_and_pareto(std::vector<AccuracyRow>& rows) {
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const AccuracyRow &a = rows[k - 1], &b = rows[k];
    if (a.scene == b.scene && a.integrator == b.integrator && a.reconstruction == b.reconstruction && a.rtol == b.rtol &&
        std::isfinite(a.error) && std::isfinite(b.error) && b.error > 0 && a.error > 0)
      rows[k].order = std::log(a.error / b.error) / std::log(static_cast<double>(b.nz) / a.nz);
  }
  for (AccuracyRow& r : rows) {
    if (!std::isfinite(r.error)) continue;
    r.pareto = std::none_of(rows.begin(), rows.end(), [&](const AccuracyRow& o) {
      return o.scene == r.scene && std::isfinite(o.error) && o.error <= r.error && o.seconds <= r.seconds &&
             (o.error < r.error || o.seconds < r.seconds);
    });
  }
}

}  // namespace

std::vector<AccuracyRow> accuracy_cost_study(const AccuracyStudyOptions& o, const std::function<void(const AccuracyRow&)>& on_row) {
  std::vector<AccuracyRow> rows;
  const std::vector<Variant> variants_1d = {{Integrator::bdf, false, Reconstruction::vanleer, "bdf"},
                                            {Integrator::bdf, false, Reconstruction::upwind, "bdf"},
                                            {Integrator::imex, false, Reconstruction::vanleer, "imex"},
                                            {Integrator::erk, false, Reconstruction::vanleer, "erk"},
                                            {Integrator::bdf, false, Reconstruction::vanleer, "newton", SteadyMethod::newton}};
  const std::vector<double> rtols = o.quick ? std::vector<double>{1e-6} : std::vector<double>{1e-4, 1e-6, 1e-8};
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
          if (on_row) on_row(rows.back());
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
          if (on_row) on_row(rows.back());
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
          if (on_row) on_row(rows.back());
        }
      }
  }
  mark_orders_and_pareto(rows);
  return rows;
}

}  // namespace segflow::continuum
