#include "report/sections.hpp"

#include <sstream>

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "io/h5.hpp"

namespace segflow::report {

using closures::Closure;
using closures::IntruderLimits;

namespace {

bool same_R(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); }

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string R_name(double R) { return "R" + fmt("%g", R); }

const Calibration::Fit* find_fit(const Inputs& in, double R, const std::string& model, const std::string** file) {
  for (const Calibration& cal : in.calibrations)
    for (const Calibration::Fit& f : cal.fits)
      if (same_R(f.R, R) && f.model == model && f.species == "large") {
        if (file) *file = &cal.file;
        return &f;
      }
  return nullptr;
}

std::vector<double> size_ratios(const Inputs& in) {
  std::vector<double> Rs;
  auto add = [&](double R) {
    if (!(R >= 1.0)) return;
    for (double r : Rs)
      if (same_R(r, R)) return;
    Rs.push_back(R);
  };
  for (const Calibration& c : in.calibrations)
    for (double R : c.size_ratio) add(R);
  for (double R : in.closure_table_ratios) add(R);
  for (const Fields& f : in.fields) add(f.size_ratio);
  std::sort(Rs.begin(), Rs.end());
  return Rs;
}

std::string parameter_text(const Closure& c) {
  std::string s;
  for (const auto& [n, v] : c.parameters()) s += (s.empty() ? "" : ", ") + n + " = " + fmt("%.3g", v);
  return s;
}

ClosurePanel make_panel(const Inputs& in, double R) {
  ClosurePanel p;
  p.R = R;
  const std::string* file = nullptr;
  const Calibration::Fit* tanh_fit = find_fit(in, R, "tanh", &file);
  if (tanh_fit) {
    p.fitted = true;
    p.limits = {tanh_fit->values[0], tanh_fit->values[1]};
    p.F_l0_error = tanh_fit->errors[0];
    p.F_s0_error = tanh_fit->errors[1];
    p.limits_source = "tanh fit to the large-species DEM points of " + *file;
  } else {
    p.limits = closures::builtin_intruder_limits(R);  // throws beyond its range: the caller notes it
    p.limits_source = "built-in intruder model (Jing et al. 2020); no DEM fit at this R";
  }
  try {
    p.crit = closures::tanh_critical(p.limits);
    if (tanh_fit) {
      const auto& e = tanh_fit->errors;
      const double cov = tanh_fit->covariance.size() == 4 ? tanh_fit->covariance[1] : 0.0;
      p.crit_error = closures::tanh_critical_sigma(p.limits, e[0] * e[0], cov, e[1] * e[1]);
    }
  } catch (const std::domain_error&) {
    // a monodisperse fit has no plateau: c_crit stays NaN
  }
  p.paper_crit = closures::paper_critical(R);

  const Calibration::Fit* lin = find_fit(in, R, "linear", nullptr);
  const Calibration::Fit* quad = find_fit(in, R, "quadratic", nullptr);
  std::vector<Closure> models = {
      Closure::tanh(p.limits.F_l0, p.limits.F_s0),
      lin ? Closure::linear(lin->values[0]) : Closure::linear(p.limits.F_l0 - 1.0),
      quad ? Closure::quadratic(quad->values[0], quad->values[1]) : Closure::quadratic_matching(p.limits),
      Closure::size_weighted(R), Closure::volume_weighted(R), Closure::monodisperse()};
  const std::vector<std::string> how = {
      tanh_fit ? "fitted" : "built-in limits", lin ? "fitted" : "matches F_l0", quad ? "fitted" : "matches both limits",
      "", "", ""};

  const int n = 201;
  for (int k = 0; k < n; ++k) p.c.push_back(static_cast<double>(k) / (n - 1));
  for (std::size_t m = 0; m < models.size(); ++m) {
    ModelCurves mc;
    mc.model = models[m].name();
    const std::string par = parameter_text(models[m]);
    mc.label = mc.model + (par.empty() && how[m].empty() ? "" : " (" + how[m] + (how[m].empty() || par.empty() ? "" : ": ") + par + ")");
    for (double c : p.c) {
      mc.F_l.push_back(models[m].F_l(c));  // the closures are exact at c = 0 and 1
      mc.F_s.push_back(models[m].F_s(c));
      mc.f_l.push_back(models[m].f_l(c));
      mc.G.push_back(models[m].G(c));
    }
    p.models.push_back(std::move(mc));
  }
  for (double c : p.c) {
    const double cs = 1.0 - c;
    p.plateau_l.push_back(c <= p.crit.c_l ? p.limits.F_l0 : NAN);
    p.plateau_s.push_back(cs <= p.crit.c_s ? p.limits.F_s0 : NAN);
    p.balance_l.push_back(c > 0.0 && c >= 1.0 - p.crit.c_s ? closures::balance_large_from_small(c, p.limits.F_s0) : NAN);
    p.balance_s.push_back(cs > 0.0 && c <= p.crit.c_l ? closures::balance_small_from_large(c, p.limits.F_l0) : NAN);
  }
  for (const Calibration& cal : in.calibrations)
    for (std::size_t k = 0; k < cal.c_l.size(); ++k)
      if (same_R(cal.size_ratio[k], R)) {
        // the same measurement in two files (a shipped dataset beside a rerun of its scene: the
        // DEM is deterministic) is listed once, from the first file that has it
        const bool seen = std::any_of(p.points.begin(), p.points.end(), [&](const MeasuredPoint& q) {
          return q.c_l == cal.c_l[k] && q.F_l == cal.F_l[k] && q.sigma_l == cal.sigma_l[k];
        });
        if (seen) continue;
        MeasuredPoint mp;
        mp.file = cal.file;
        mp.index = k;
        mp.c_l = cal.c_l[k];
        mp.F_l = cal.F_l[k];
        mp.sigma_l = cal.sigma_l[k];
        mp.F_s = cal.F_s[k];
        mp.sigma_s = cal.sigma_s[k];
        mp.block_l = cal.block_l[k];
        mp.wall_seconds = cal.wall_seconds[k];
        mp.quality_ok = cal.quality_ok[k] != 0;
        if (!cal.sigma_replica_l.empty()) {
          mp.sigma_autocorr_l = cal.sigma_autocorr_l[k];
          mp.sigma_replica_l = cal.sigma_replica_l[k];
          mp.replicas = cal.replicas[k];
          mp.replicas_used = cal.replicas_used[k];
        }
        p.points.push_back(mp);
      }
  return p;
}

// The tangential contact law a calibration ran with, from the scene it stores: "viscous" (a
// tangential dashpot, no spring) or "spring" (Cundall-Strack with history, the default).
std::string tangential_law(const Inputs& in, const std::string& file) {
  for (const Provenance& p : in.provenance) {
    if (p.file != file) continue;
    std::istringstream sc(p.scene);
    std::string line, table;
    while (std::getline(sc, line)) {
      line = line.substr(0, line.find("  # "));  // the value, not its help text
      if (!line.empty() && line[0] == '[') table = line;
      else if (table == "[dem.material]" && line.rfind("tangential = ", 0) == 0)
        return line.find("\"viscous\"") != std::string::npos ? "viscous" : "spring";
    }
  }
  return "spring";
}

CriticalMap make_critical_map(const Inputs& in) {
  CriticalMap m;
  for (double R = 1.05; R <= 4.0 + 1e-9; R += 0.05) {
    m.R.push_back(R);
    const auto paper = closures::paper_critical(R);
    m.paper_l.push_back(paper.c_l);
    m.paper_s.push_back(paper.c_s);
    if (R <= closures::builtin_model_max_R) {
      const auto b = closures::tanh_critical(closures::builtin_intruder_limits(R));
      m.builtin_l.push_back(b.c_l);
      m.builtin_s.push_back(b.c_s);
    } else {
      m.builtin_l.push_back(NAN);
      m.builtin_s.push_back(NAN);
    }
  }
  // One point per size ratio and tangential law: the first calibration with a tanh fit there (in
  // input order: the run's own before the shipped data).
  for (const Calibration& cal : in.calibrations) {
    const std::string law = tangential_law(in, cal.file);
    for (const Calibration::Fit& f : cal.fits) {
      if (f.model != "tanh" || f.species != "large" || f.values.size() != 2 || f.errors.size() != 2) continue;
      const bool seen = std::any_of(m.fitted.begin(), m.fitted.end(),
                                    [&](const CriticalMap::Fitted& q) { return same_R(q.R, f.R) && q.law == law; });
      if (seen) continue;
      const closures::IntruderLimits lim{f.values[0], f.values[1]};
      try {
        const auto cc = closures::tanh_critical(lim);
        // without a stored covariance (older files) the errors alone, uncorrelated, as the panels take them
        const bool cov = f.covariance.size() == 4;
        const auto ce = closures::tanh_critical_sigma(lim, cov ? f.covariance[0] : f.errors[0] * f.errors[0],
                                                      cov ? f.covariance[1] : 0.0,
                                                      cov ? f.covariance[3] : f.errors[1] * f.errors[1]);
        m.fitted.push_back({f.R, cc.c_l, ce.c_l, cc.c_s, ce.c_s, cal.file, law});
      } catch (const std::domain_error&) {
        // no plateau (a monodisperse fit): no critical concentration to draw
      }
    }
  }
  std::stable_sort(m.fitted.begin(), m.fitted.end(),
                   [](const CriticalMap::Fitted& a, const CriticalMap::Fitted& b) { return a.R < b.R; });
  return m;
}

double final_frame_value(const Fields& f, std::size_t ix, std::size_t iz) {
  return f.c[((f.nt - 1) * f.nx + ix) * f.nz + iz];
}

ContinuumComparison make_comparison(const std::string& name, std::vector<const Fields*> runs,
                                    std::vector<std::string>& notices) {
  ContinuumComparison cc;
  cc.name = name;
  // a fixed closure order so every report reads the same
  const auto order = [](const std::string& m) {
    const auto& all = closures::all_models();
    for (std::size_t k = 0; k < all.size(); ++k)
      if (m == closures::model_name(all[k])) return k;
    return all.size();
  };
  std::sort(runs.begin(), runs.end(), [&](const Fields* a, const Fields* b) { return order(a->closure) < order(b->closure); });
  cc.runs = runs;
  const Fields* ref = runs.front();
  for (const Fields* f : runs)
    if (f->closure == "tanh") ref = f;
  cc.reference = ref->closure;
  cc.two_d = ref->nx > 1;
  for (const Fields* f : runs) {
    ContinuumComparison::Row r{};
    r.closure = f->closure;
    r.file = f->file;
    r.final_index = f->segregation_index.empty() ? NAN : f->segregation_index.back();
    r.final_time = f->time.back();
    r.wall_seconds = f->wall_seconds;
    r.mass_drift = f->mass_drift;
    r.open_domain = f->open_domain;
    r.flux_imbalance = f->flux_imbalance;
    r.steps = f->steps;
    r.rhs_evals = f->rhs_evals;
    r.steady = f->steady;
    if (f->nx == ref->nx && f->nz == ref->nz) {
      double mx = 0.0, sum = 0.0;
      for (std::size_t i = 0; i < f->nx; ++i)
        for (std::size_t k = 0; k < f->nz; ++k) {
          const double dlt = std::abs(final_frame_value(*f, i, k) - final_frame_value(*ref, i, k));
          mx = std::max(mx, dlt);
          sum += dlt;
        }
      r.max_diff = mx;
      r.mean_abs_diff = sum / static_cast<double>(f->nx * f->nz);
    } else {
      r.max_diff = r.mean_abs_diff = NAN;
      notices.push_back(f->file + ": grid differs from " + ref->file + "; no difference computed");
    }
    cc.rows.push_back(r);
  }
  return cc;
}

}  // namespace

bool has_study(const Inputs& in, const std::string& kind) {
  for (const Study& st : in.studies)
    if (st.kind == kind) return true;
  return false;
}

ReportData compute_report(const Inputs& in) {
  ReportData d;
  for (double R : size_ratios(in)) {
    try {
      d.panels.push_back(make_panel(in, R));
    } catch (const std::exception& e) {
      d.notices.push_back("R = " + fmt("%g", R) + ": no closure panel (" + e.what() + ")");
    }
  }
  if (in.calibrations.empty())
    d.notices.push_back("No DEM calibration in the inputs: sections 1-4 show the closures with the built-in "
                        "intruder limits and no measured points (run `segflow calibrate` for them).");
  if (d.panels.empty())
    d.notices.push_back("No size ratio found in the inputs: sections 1, 2 and 4 are empty.");
  d.critical = make_critical_map(in);

  std::map<std::string, std::vector<const Fields*>> groups;
  for (const Fields& f : in.fields) groups[std::filesystem::path(f.file).parent_path().string()].push_back(&f);
  for (auto& [name, runs] : groups) {
    // one closure per comparison: a second file with the same closure is another run
    std::vector<const Fields*> uniq;
    for (const Fields* f : runs) {
      bool dup = false;
      for (const Fields* u : uniq) dup = dup || u->closure == f->closure;
      if (dup) d.notices.push_back(f->file + ": a second " + f->closure + " run in the same folder; left out");
      else uniq.push_back(f);
    }
    // named by its folder, as the user named the run (`segflow solve ... -o FOLDER`)
    const std::string shown = std::filesystem::path(name).filename().string();
    d.continuum.push_back(make_comparison(shown.empty() ? name : shown, uniq, d.notices));
  }
  if (in.fields.empty()) d.notices.push_back("No continuum fields in the inputs: section 5 is empty (run `segflow solve`).");

  for (const ClosurePanel& p : d.panels)
    for (const MeasuredPoint& mp : p.points) d.dem_cost.push_back(mp);
  for (const DemRun& r : in.dem_runs) {
    MeasuredPoint mp;
    mp.file = r.file;
    mp.c_l = r.c_l;
    mp.F_l = r.F_l;
    mp.sigma_l = r.F_l_se;
    mp.F_s = r.F_s;
    mp.sigma_s = r.F_s_se;
    mp.wall_seconds = r.wall_seconds;
    mp.quality_ok = r.quality_ok;
    d.dem_cost.push_back(mp);
  }
  for (const BenchTable& b : in.benches) {
    std::vector<std::string> scenes;
    for (const std::string& s : b.scene)
      if (std::find(scenes.begin(), scenes.end(), s) == scenes.end()) scenes.push_back(s);
    for (const std::string& s : scenes) {
      CostTable t;
      t.file = b.file;
      t.scene = s;
      bool measured = false;  // --quick rows of a problem without a reference have no error
      for (std::size_t k = 0; k < b.scene.size(); ++k)
        if (b.scene[k] == s) {
          t.rows.push_back(k);
          measured = measured || std::isfinite(b.error[k]);
        }
      // cheapest first: the Pareto table then reads as "what more accuracy costs"
      std::sort(t.rows.begin(), t.rows.end(), [&](std::size_t a, std::size_t c) { return b.seconds[a] < b.seconds[c]; });
      if (measured) d.continuum_cost.push_back(t);
      else d.notices.push_back(b.file + ": no error measured for " + s + " (no reference solution in this run); "
                               "left out of section 6");
    }
  }
  if (d.dem_cost.empty() && d.continuum_cost.empty() && in.studies.empty())
    d.notices.push_back("No DEM points and no continuum benchmark in the inputs: section 6 is empty "
                        "(run `segflow calibrate` and `segflow bench continuum`).");
  return d;
}

std::vector<FigureSpec> figure_list(const ReportData& d, const Inputs& in) {
  std::vector<FigureSpec> f;
  if (!d.panels.empty()) {
    f.push_back({"forces", "forces",
                 "Scaled segregation force F̂ vs large-species concentration c_l, one panel per size ratio: DEM points "
                 "(error bars: each point's σ, the larger of its runs' own error and its replicas' scatter; open symbols failed a quality check), the tanh, "
                 "linear and quadratic closures, and the paper's Eq. 4 plateau and sum-rule curves."});
    f.push_back({"partition", "partition",
                 "Pressure fraction f_l = c_l F̂_l of the large species for each partition, with the DEM points; "
                 "f_s = 1 − f_l. The monodisperse partition is the diagonal f_l = c_l."});
    f.push_back({"flux", "flux",
                 "Segregation flux shape G(c) = c_l (F̂_l − 1) of every closure (J_seg = K G): the position of its "
                 "maximum shows each closure's asymmetry."});
  }
  f.push_back({"ccrit", "ccrit",
               "Critical concentrations c_l,crit and c_s,crit vs size ratio R, with the regimes they bound: "
               "large grains intruder-like below c_l,crit, small grains intruder-like above 1 − c_s,crit."});
  for (std::size_t k = 0; k < d.continuum.size(); ++k) {
    f.push_back({"continuum_" + std::to_string(k), "continuum",
                 d.continuum[k].two_d ? "Final concentration fields c_l(x, z) per closure and their difference from " +
                                            d.continuum[k].reference
                                      : "Concentration profiles c_l(z) at several times, per closure; the last panel "
                                        "shows each closure's final profile minus that of " + d.continuum[k].reference + "."});
    f.push_back({"segindex_" + std::to_string(k), "continuum",
                 "Segregation index vs time for each closure (" + d.continuum[k].name + ")."});
  }
  for (std::size_t k = 0; k < in.free_segregation.size(); ++k)
    f.push_back({"freeseg_" + std::to_string(k), "freeseg",
                 "Free segregation: DEM (symbols: the mean of independent beds, error bars one standard error of "
                 "that mean) against each closure's 1D continuum prediction (curves; shaded: one and two sigma of the "
                 "calibrated parameters and of the measured diffusivity). Left: the profile averaged over the steady "
                 "window; middle: the segregation index of the 1 s window profiles against time; right: the profile at "
                 "several times for the best-ranked prediction."});
  for (std::size_t k = 0; k < in.transport.size(); ++k)
    f.push_back({"transport_" + std::to_string(k), "transport",
                 "The drag and the diffusivity measured in the DEM by the species drive (symbols: the mean of "
                 "independent beds, error bars one standard error of that mean). Left: the Stokes-like drag coefficient c_d "
                 "the measured K implies, against c_l, at each shear rate (filled: alpha = 1; open: alpha = 0.5), beside "
                 "the mu(I) form's c_d = 2 − 7 exp(−2.6 R) + 0.57 I R at the same inertial number (lines). Middle: "
                 "D/(γ̇ d̄²) of the whole bed against c_l (dashed: the Fan et al. model's 0.042). Right: D(z) per depth "
                 "bin of one large diameter, at γ̇ = 10/s."});
  if (!d.dem_cost.empty())
    f.push_back({"cost_dem", "cost", "DEM: standard error of F̂_l vs wall time per point. Each point is one run at its own concentration, "
                 "so this shows what each point cost (low c_l: more, smaller grains); the cost study below "
                 "shows what a setting buys."});
  if (has_study(in, "cost"))
    f.push_back({"study_cost", "cost",
                 "DEM cost study (one point, c_l = 0.5, one setting changed at a time): standard error (filled) and "
                 "|bias| against the dimension's most expensive setting (open) of F̂_l vs wall time per point."});
  if (!d.continuum_cost.empty())
    f.push_back({"cost_continuum", "cost",
                 "Continuum: error vs wall time for every integrator × grid × tolerance; the line joins the Pareto "
                 "front (no other run is both faster and more accurate)."});
  return f;
}

void write_report_data(const ReportData& d, const Inputs& in, const std::vector<FigureSpec>& figs,
                       const std::filesystem::path& file) {
  io::H5Writer w(file);
  for (const ClosurePanel& p : d.panels) {
    const std::string g = "/panels/" + R_name(p.R);
    w.write(g + "/c", p.c, "1");
    w.attribute(g, "R", p.R);
    w.attribute(g, "limits_source", p.limits_source);
    w.attribute(g, "F_l0", p.limits.F_l0);
    w.attribute(g, "F_s0", p.limits.F_s0);
    w.attribute(g, "c_l_crit", p.crit.c_l);
    w.attribute(g, "c_s_crit", p.crit.c_s);
    std::vector<std::string> order;
    for (const ModelCurves& m : p.models) {
      const std::string mg = g + "/models/" + m.model;
      w.write(mg + "/F_l", m.F_l, "1");
      w.write(mg + "/F_s", m.F_s, "1");
      w.write(mg + "/f_l", m.f_l, "1");
      w.write(mg + "/G", m.G, "1");
      w.attribute(mg, "label", m.label);
      order.push_back(m.model);
    }
    w.write(g + "/model_order", order);
    w.write(g + "/plateau_l", p.plateau_l, "1");
    w.write(g + "/plateau_s", p.plateau_s, "1");
    w.write(g + "/balance_l", p.balance_l, "1");
    w.write(g + "/balance_s", p.balance_s, "1");
    std::vector<double> c, Fl, sl, Fs, ss;
    std::vector<std::int64_t> ok;
    for (const MeasuredPoint& mp : p.points) {
      c.push_back(mp.c_l);
      Fl.push_back(mp.F_l);
      sl.push_back(mp.sigma_l);
      Fs.push_back(mp.F_s);
      ss.push_back(mp.sigma_s);
      ok.push_back(mp.quality_ok);
    }
    w.write(g + "/points/c_l", c, "1");
    w.write(g + "/points/F_l", Fl, "1");
    w.write(g + "/points/sigma_l", sl, "1");
    w.write(g + "/points/F_s", Fs, "1");
    w.write(g + "/points/sigma_s", ss, "1");
    w.write(g + "/points/quality_ok", ok, "1");
  }
  const CriticalMap& m = d.critical;
  w.write("/critical/R", m.R, "1");
  w.write("/critical/builtin_l", m.builtin_l, "1");
  w.write("/critical/builtin_s", m.builtin_s, "1");
  w.write("/critical/paper_l", m.paper_l, "1");
  w.write("/critical/paper_s", m.paper_s, "1");
  {
    std::vector<double> R, cl, el, cs, es;
    for (const auto& f : m.fitted) {
      R.push_back(f.R);
      cl.push_back(f.c_l);
      el.push_back(f.c_l_err);
      cs.push_back(f.c_s);
      es.push_back(f.c_s_err);
    }
    w.write("/critical/fitted/R", R, "1");
    w.write("/critical/fitted/c_l", cl, "1");
    w.write("/critical/fitted/c_l_err", el, "1");
    w.write("/critical/fitted/c_s", cs, "1");
    w.write("/critical/fitted/c_s_err", es, "1");
    std::vector<std::string> law, dataset;
    for (const auto& f : m.fitted) {
      law.push_back(f.law);
      dataset.push_back(f.file);
    }
    w.write("/critical/fitted/law", law);
    w.write("/critical/fitted/dataset", dataset);
  }
  for (std::size_t k = 0; k < d.continuum.size(); ++k) {
    const ContinuumComparison& cc = d.continuum[k];
    const std::string g = "/continuum/" + std::to_string(k);
    w.group(g);
    w.attribute(g, "name", cc.name);
    w.attribute(g, "reference", cc.reference);
    w.attribute(g, "two_d", static_cast<std::int64_t>(cc.two_d));
    std::vector<std::string> order;
    for (const Fields* f : cc.runs) {
      const std::string rg = g + "/runs/" + f->closure;
      w.write(rg + "/time", f->time, "s");
      w.write(rg + "/x", f->x, "m");
      w.write(rg + "/z", f->z, "m");
      w.write(rg + "/c", f->c, "1", {f->nt, f->nx, f->nz});
      if (!f->active.empty()) w.write(rg + "/active", f->active, "1", {f->nx, f->nz});
      w.write(rg + "/series_time", f->series_time, "s");
      w.write(rg + "/segregation_index", f->segregation_index, "1");
      if (!f->band_sigma.empty()) {
        w.write(rg + "/band_sigma", f->band_sigma, "1", {f->nt, f->nx, f->nz});
        w.write(rg + "/index_sigma", f->index_sigma, "1");
      }
      order.push_back(f->closure);
    }
    w.write(g + "/order", order);
  }
  for (std::size_t k = 0; k < in.free_segregation.size(); ++k) {
    const FreeSegregation& f = in.free_segregation[k];
    const std::string g = "/free_segregation/" + std::to_string(k);
    const std::size_t nb = f.z.size();
    w.write(g + "/z", f.z, "m");
    w.write(g + "/time", f.time, "s");
    w.write(g + "/c", f.c, "1", {f.time.size(), nb});
    w.write(g + "/c_se", f.c_se, "1", {f.time.size(), nb});
    w.write(g + "/index", f.index, "1");
    w.write(g + "/index_se", f.index_se, "1");
    w.write(g + "/steady_c", f.steady_c, "1");
    w.write(g + "/steady_se", f.steady_se, "1");
    w.attribute(g, "steady_from", f.steady_from);
    w.attribute(g, "steady_to", f.steady_to);
    w.attribute(g, "c_l", f.c_l);
    std::vector<std::string> order;
    for (const FreeSegregation::Prediction& p : f.predictions) {
      const std::string pg = g + "/predictions/" + p.name;
      w.write(pg + "/time", p.time, "s");
      w.write(pg + "/c", p.c, "1", {p.time.size(), nb});
      w.write(pg + "/c_sigma", p.c_sigma, "1", {p.time.size(), nb});
      w.write(pg + "/index", p.index, "1");
      w.write(pg + "/index_sigma", p.index_sigma, "1");
      w.attribute(pg, "label", p.label);
      order.push_back(p.name);
    }
    w.write(g + "/order", order);
  }
  for (std::size_t k = 0; k < in.transport.size(); ++k) {
    const Transport& t = in.transport[k];
    const std::string g = "/transport/" + std::to_string(k);
    // the borrowed drag's c_d at each point's own I: what the measurement replaces
    std::vector<double> mu_I_cd;
    for (double I : t.inertial_number)
      mu_I_cd.push_back(2.0 - 7.0 * std::exp(-2.6 * t.size_ratio) + 0.57 * I * t.size_ratio);
    w.write(g + "/c_l", t.c_l, "1");
    w.write(g + "/alpha", t.alpha, "1");
    w.write(g + "/shear_rate", t.shear_rate, "1/s");
    w.write(g + "/inertial_number", t.inertial_number, "1");
    w.write(g + "/c_d", t.c_d, "1");
    w.write(g + "/c_d_se", t.c_d_se, "1");
    w.write(g + "/c_d_mu_I", mu_I_cd, "1");
    w.write(g + "/D_scaled", t.D_scaled, "1");
    w.write(g + "/D_scaled_se", t.D_scaled_se, "1");
    for (std::size_t j = 0; j < t.c_l.size(); ++j) {
      w.write(g + "/profile_" + std::to_string(j) + "/z", t.z[j], "m");
      w.write(g + "/profile_" + std::to_string(j) + "/D", t.D_z[j], "m^2/s");
      w.write(g + "/profile_" + std::to_string(j) + "/D_se", t.D_z_se[j], "m^2/s");
    }
  }
  {
    std::vector<double> wall, sig, blk, c;
    std::vector<std::int64_t> ok;
    for (const MeasuredPoint& mp : d.dem_cost) {
      wall.push_back(mp.wall_seconds);
      sig.push_back(mp.sigma_l);
      blk.push_back(mp.block_l);
      c.push_back(mp.c_l);
      ok.push_back(mp.quality_ok);
    }
    w.write("/cost/dem/wall_seconds", wall, "s");
    w.write("/cost/dem/sigma_l", sig, "1");
    w.write("/cost/dem/block_std_l", blk, "1");
    w.write("/cost/dem/c_l", c, "1");
    w.write("/cost/dem/quality_ok", ok, "1");
  }
  for (std::size_t k = 0; k < d.continuum_cost.size(); ++k) {
    const CostTable& t = d.continuum_cost[k];
    const BenchTable* b = nullptr;
    for (const BenchTable& x : in.benches)
      if (x.file == t.file) b = &x;
    const std::string g = "/cost/continuum/" + std::to_string(k);
    std::vector<double> sec, err, rtol;
    std::vector<std::int64_t> cells, pareto;
    std::vector<std::string> integ, recon;
    for (std::size_t r : t.rows) {
      sec.push_back(b->seconds[r]);
      err.push_back(b->error[r]);
      rtol.push_back(b->rtol[r]);
      cells.push_back(b->cells_x[r] * b->cells_z[r]);
      pareto.push_back(b->pareto[r]);
      integ.push_back(b->integrator[r]);
      recon.push_back(b->reconstruction[r]);
    }
    w.write(g + "/seconds", sec, "s");
    w.write(g + "/error", err, "1");
    w.write(g + "/rtol", rtol, "1");
    w.write(g + "/cells", cells, "1");
    w.write(g + "/pareto", pareto, "1");
    w.write(g + "/integrator", integ);
    w.write(g + "/reconstruction", recon);
    w.attribute(g, "scene", t.scene);
    w.attribute(g, "file", t.file);
    w.attribute(g, "error_norm", t.rows.empty() ? std::string() : b->error_norm[t.rows.front()]);
  }
  for (std::size_t k = 0; k < in.studies.size(); ++k) {
    const Study& st = in.studies[k];
    const std::string g = "/studies/" + std::to_string(k);
    w.write(g + "/dimension", st.dimension);
    w.write(g + "/setting", st.setting);
    w.write(g + "/F_hat_l", st.F, "1");
    w.write(g + "/sigma_l", st.sigma, "1");
    w.write(g + "/bias", st.bias, "1");
    w.write(g + "/wall_seconds", st.wall_seconds, "s");
    w.write(g + "/reference", st.reference, "1");
    w.write(g + "/failed", st.failed, "1");
    w.attribute(g, "kind", st.kind);
  }
  std::vector<std::string> names, sections, captions;
  for (const FigureSpec& f : figs) {
    names.push_back(f.name);
    sections.push_back(f.section);
    captions.push_back(f.caption);
  }
  w.write("/figures/name", names);
  w.write("/figures/section", sections);
  w.write("/figures/caption", captions);
  w.commit();
}

}  // namespace segflow::report
