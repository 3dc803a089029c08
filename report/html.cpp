#include "report/html.hpp"

#include <sys/utsname.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace segflow::report {

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += ch;
    }
  }
  return o;
}

Machine this_machine() {
  Machine m;
  m.cores = std::thread::hardware_concurrency();
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      m.cpu = line.substr(line.find(':') + 2);
      break;
    }
  std::ifstream mem("/proc/meminfo");
  for (std::string line; std::getline(mem, line);)
    if (line.rfind("MemTotal:", 0) == 0) m.memory_gib = std::strtod(line.c_str() + 9, nullptr) / (1024.0 * 1024.0);
  utsname u{};
  if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  return m;
}

namespace {

std::string num(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string abs_path(const std::string& file) { return fs::absolute(file).lexically_normal().string(); }

// A table cell holding a number read from an input file, with its source.
std::string src_cell(double v, const std::string& file, const std::string& source, const char* f = "%.4g") {
  char full[64];
  std::snprintf(full, sizeof full, "%.17g", v);
  return "<td class=\"n\" data-h5-file=\"" + html_escape(abs_path(file)) + "\" data-h5=\"" + html_escape(source) +
         "\" data-value=\"" + full + "\">" + num(v, f) + "</td>";
}
std::string cell(const std::string& text, bool numeric = false) {
  return std::string(numeric ? "<td class=\"n\">" : "<td>") + html_escape(text) + "</td>";
}
std::string pm(double v, double e) { return num(v) + (std::isfinite(e) ? " ± " + num(e, "%.2g") : ""); }

const char* kStyle = R"(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45;overflow-wrap:break-word}
h1{margin-bottom:.2em} h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.92em;display:block;max-width:100%;overflow-x:auto}
td,th{border:1px solid #ccc;padding:.25em .6em} code{overflow-wrap:anywhere}
th{background:#f3f3f3;text-align:left} td.n{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:1em 0} figure img{max-width:100%;height:auto;border:1px solid #eee} figcaption{font-size:.9em;color:#444}
.notice{background:#fff6dd;border-left:4px solid #e69f00;padding:.5em 1em;margin:.5em 0}
.warn{color:#a33} pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em} nav a{margin-right:1em}
)";

void figures_of(std::ostringstream& o, const PageInputs& p, const std::string& section, const std::string& prefix = "") {
  for (const FigureSpec& f : p.figures)
    if (f.section == section && f.name.rfind(prefix, 0) == 0)
      o << "<figure><img src=\"fig_" << html_escape(f.name) << ".png\" alt=\"" << html_escape(f.caption)
        << "\"><figcaption>" << html_escape(f.caption) << "</figcaption></figure>\n";
}

void study_table(std::ostringstream& o, const Study& st, const std::string& title) {
  o << "<h3>" << html_escape(title) << "</h3>\n<p>From " << html_escape(st.file) << ".</p>\n<table><tr><th>changed</th>"
       "<th>setting</th><th>F̂_l</th><th>σ</th><th>bias</th><th>± (bias)</th><th>|bias|/±</th><th>wall time [s]</th>"
       "<th>I</th><th>note</th></tr>\n";
  for (std::size_t k = 0; k < st.dimension.size(); ++k) {
    const std::string i = "[" + std::to_string(k) + "]";
    const double ratio = st.bias_error[k] > 0.0 ? std::abs(st.bias[k]) / st.bias_error[k] : NAN;
    std::string note = st.failed[k] ? "run failed" : st.reference[k] ? "reference" : "";
    if (!st.failed[k] && !st.quality_ok[k]) note += std::string(note.empty() ? "" : "; ") + "fails a quality check";
    o << "<tr>" << cell(st.dimension[k]) << cell(st.setting[k]) << src_cell(st.F[k], st.file, "/study/F_hat_l" + i)
      << src_cell(st.sigma[k], st.file, "/study/sigma_l" + i) << src_cell(st.bias[k], st.file, "/study/bias" + i, "%.3f")
      << src_cell(st.bias_error[k], st.file, "/study/bias_error" + i, "%.3f") << cell(num(ratio, "%.1f"), true)
      << src_cell(st.wall_seconds[k], st.file, "/study/wall_seconds" + i, "%.0f")
      << src_cell(st.inertial_number[k], st.file, "/study/inertial_number" + i, "%.3f")
      << (note.empty() || note == "reference" ? cell(note) : "<td class=\"warn\">" + html_escape(note) + "</td>") << "</tr>\n";
  }
  o << "</table>\n";
}

// The DEM settings a calibration's points share: its scene's [mixture] and [dem...] tables without
// the keys a sweep varies (seed, c_l, size ratio, shear rate), help comments dropped. Two
// calibrations measure the same thing when these agree.
std::vector<std::string> dem_settings(const std::string& scene) {
  std::istringstream in(scene);
  std::vector<std::string> out;
  std::string line, table;
  for (bool keep = false; std::getline(in, line);) {
    if (!line.empty() && line[0] == '[') {
      table = line;
      keep = line == "[mixture]" || line.rfind("[dem", 0) == 0;
      continue;
    }
    line = line.substr(0, line.find("  # "));
    const std::string key = line.substr(0, line.find(" ="));
    if (!keep || line.empty() || key == "seed" || key == "c_l" || key == "size_ratio" || key == "shear_rate") continue;
    out.push_back(table + " " + line);
  }
  return out;
}

// The first setting in which b's scene differs from a's ("" when they agree or a scene is unknown).
std::string first_difference(const Inputs& in, const std::string& a, const std::string& b) {
  const std::string* sa = nullptr;
  const std::string* sb = nullptr;
  for (const Provenance& p : in.provenance) {
    if (p.file == a) sa = &p.scene;
    if (p.file == b) sb = &p.scene;
  }
  if (!sa || !sb || sa->empty() || sb->empty()) return "";
  const auto x = dem_settings(*sa), y = dem_settings(*sb);
  for (std::size_t k = 0; k < std::max(x.size(), y.size()); ++k) {
    if (k >= x.size()) return y[k];
    if (k >= y.size() || x[k] != y[k]) return k < y.size() ? y[k] : x[k];
  }
  return "";
}

// Each calibration's point errors against beds held out of its pooled scale (calibrate/coverage.hpp),
// mixture by mixture, with what sets the point's sigma: the pooled scale, or the mixture's own
// replicas where they exceed it (the floor of calibrate.point_errors = "pooled_or_own").
void held_out_table(std::ostringstream& o, const Inputs& in) {
  bool any = false;
  for (const Calibration& cal : in.calibrations)
    for (const Calibration::HeldOut& h : cal.held_out) {
      if (h.c_l.empty()) continue;
      if (!any)
        o << "<h3>Point errors against held-out beds</h3>\n<p>Each bed left out of the pooled error scale in turn "
             "and compared with what the scale predicts for a new bed of its mixture: mean z² is 1 where one scale "
             "holds, inside the 95 % range shown where it does (Monte Carlo of the same procedure). A mixture above "
             "its range scatters more than the pool says; its point then carries its own replicas' error if the "
             "calibration floors it (calibrate.point_errors = pooled_or_own), and is too small otherwise.</p>\n";
      any = true;
      o << "<table><tr><th>dataset</th><th>R</th><th>c_l</th><th>beds</th><th>mean z²</th><th>95 % range</th>"
           "<th>verdict</th><th>the point's σ</th></tr>\n";
      for (std::size_t k = 0; k < h.c_l.size(); ++k) {
        // the mixture's point: same size ratio, nearest c_l
        std::size_t at = cal.c_l.size();
        for (std::size_t q = 0; q < cal.c_l.size(); ++q)
          if (std::fabs(cal.size_ratio[q] - h.R) < 1e-9 &&
              (at == cal.c_l.size() || std::fabs(cal.c_l[q] - h.c_l[k]) < std::fabs(cal.c_l[at] - h.c_l[k])))
            at = q;
        // which of its three errors the point's sigma is (the largest; calibrate/replicas.hpp)
        std::string source = "";
        if (at < cal.c_l.size() && at < cal.sigma_pooled_l.size() && at < cal.sigma_replica_l.size()) {
          const double s = cal.sigma_l[at];
          auto is = [s](double e) { return std::isfinite(e) && std::fabs(s - e) <= 1e-9 * s; };
          source = is(cal.sigma_pooled_l[at])    ? "pooled scale"
                   : is(cal.sigma_replica_l[at]) ? "own replicas"
                   : is(cal.sigma_autocorr_l[at]) ? "the runs' own errors"
                                                  : "";
        }
        const bool above = h.mean_z2[k] > h.hi[k], below = h.mean_z2[k] < h.lo[k];
        const std::string verdict = above   ? (source == "own replicas" ? "above: floored by its own replicas"
                                                                        : "above: σ too small")
                                    : below ? "below: σ conservative"
                                            : "inside";
        o << "<tr>" << cell(cal.file) << cell(num(h.R), true) << cell(num(h.c_l[k], "%.3f"), true)
          << cell(std::to_string(h.beds[k]), true) << cell(num(h.mean_z2[k], "%.2f"), true)
          << cell(num(h.lo[k], "%.2f") + " – " + num(h.hi[k], "%.2f"), true) << cell(verdict) << cell(source) << "</tr>\n";
      }
      o << "</table>\n";
      if (!h.monte_carlo_range)
        o << "<p>" << html_escape(cal.file) << " was written before this check predicted a mixture's beds alike: "
             "its z take each bed's own error and its range is F(n − 1, ν of the other mixtures).</p>\n";
    }
}

// Calibrations of one size ratio set side by side (a rerun beside the shipped dataset, or two
// disjoint sets of beds): each tanh fit's limits and critical concentrations, and every later row's
// difference from the first in combined standard errors, z = (a - b) / sqrt(sigma_a^2 + sigma_b^2).
void fit_agreement_table(std::ostringstream& o, const Inputs& in) {
  struct Row {
    const Calibration* cal;
    const Calibration::Fit* fit;
    double v[4], e[4];
  };
  std::map<double, std::vector<Row>> by_R;
  for (const Calibration& cal : in.calibrations)
    for (const Calibration::Fit& f : cal.fits) {
      if (f.model != "tanh" || f.species != "large" || f.values.size() != 2 || f.covariance.size() != 4) continue;
      Row r{&cal, &f, {}, {}};
      const closures::IntruderLimits lim{f.values[0], f.values[1]};
      try {
        const auto cc = closures::tanh_critical(lim);
        const auto ce = closures::tanh_critical_sigma(lim, f.covariance[0], f.covariance[1], f.covariance[3]);
        r.v[2] = cc.c_l;
        r.e[2] = ce.c_l;
        r.v[3] = cc.c_s;
        r.e[3] = ce.c_s;
      } catch (const std::domain_error&) {
        continue;
      }
      r.v[0] = f.values[0];
      r.e[0] = f.errors[0];
      r.v[1] = f.values[1];
      r.e[1] = f.errors[1];
      by_R[f.R].push_back(r);
    }
  for (const auto& [R, rows] : by_R) {
    if (rows.size() < 2) continue;
    o << "<h3>R = " << num(R) << ": calibrations side by side</h3>\n<table><tr><th>dataset</th><th>F_l0</th><th>F_s0</th>"
         "<th>c_l,crit</th><th>c_s,crit</th><th>z vs the first row (F_l0, F_s0, c_l,crit, c_s,crit)</th></tr>\n";
    for (const Row& r : rows) {
      o << "<tr>" << cell(r.cal->file);
      for (int k = 0; k < 4; ++k) o << cell(pm(r.v[k], r.e[k]), true);
      std::string z;
      const std::string differs = &r == &rows.front() ? "" : first_difference(in, rows.front().cal->file, r.cal->file);
      if (!differs.empty()) z = "another scene (" + differs + ")";
      else if (&r != &rows.front())
        for (int k = 0; k < 4; ++k)
          z += (k ? ", " : "") + num((r.v[k] - rows.front().v[k]) / std::hypot(r.e[k], rows.front().e[k]), "%+.1f");
      o << (z.empty() ? cell("(reference)") : cell(z, true)) << "</tr>\n";
    }
    o << "</table>\n<p>z is the difference over the combined stated error (shown where the DEM settings match the "
         "first row's but for seeds and the swept keys): two calibrations of the same scene on "
         "disjoint beds agree within |z| ≤ 2 in 95 % of reruns where the errors are right (calibrate measures that "
         "on a pool of four or more seeds, splitting it into disjoint calibrations every way it can: "
         "calibration.h5 /coverage/R…/seed_groups).</p>\n";
  }
}

void section_forces(std::ostringstream& o, const PageInputs& p) {
  const ReportData& d = *p.data;
  o << "<h2 id=\"forces\">1. Segregation forces F̂ vs concentration</h2>\n";
  if (d.panels.empty()) {
    o << "<p class=\"notice\">No size ratio in the inputs: nothing to show.</p>\n";
    return;
  }
  figures_of(o, p, "forces");
  for (const ClosurePanel& pan : d.panels) {
    o << "<h3>R = d_l/d_s = " << num(pan.R) << "</h3>\n<p>Intruder limits: F_l0 = " << pm(pan.limits.F_l0, pan.F_l0_error)
      << ", F_s0 = " << pm(pan.limits.F_s0, pan.F_s0_error) << " — " << html_escape(pan.limits_source) << ".</p>\n";
    if (pan.points.empty()) {
      o << "<p>No DEM points at this size ratio.</p>\n";
    } else {
      const bool replicas = std::any_of(pan.points.begin(), pan.points.end(), [](const MeasuredPoint& m) { return m.replicas > 0; });
      if (replicas)
        o << "<p>σ_l is the largest of the runs' own (autocorrelation) error, the replicas' scatter pooled over the "
             "fit's mixtures and, where the calibration floors it, the mixture's own replicas' scatter (each "
             "Student-t scaled to 68 % coverage); the first and the last are shown. A point of one run has only its "
             "own estimate.</p>\n";
      o << "<table><tr><th>dataset</th><th>c_l</th><th>F̂_l</th><th>σ_l</th>"
        << (replicas ? "<th>σ_l autocorr.</th><th>σ_l replicas</th><th>runs used</th>" : "")
        << "<th>block std_l</th><th>F̂_s</th><th>σ_s</th><th>wall time [s]</th><th>quality</th></tr>\n";
      for (const MeasuredPoint& mp : pan.points) {
        const std::string i = "[" + std::to_string(mp.index) + "]";
        o << "<tr>" << cell(mp.file) << src_cell(mp.c_l, mp.file, "/points/c_l" + i)
          << src_cell(mp.F_l, mp.file, "/points/F_hat_l" + i)
          << src_cell(mp.sigma_l, mp.file, "/points/sigma_l" + i);
        if (replicas)
          o << src_cell(mp.sigma_autocorr_l, mp.file, "/points/sigma_autocorr_l" + i)
            << (std::isfinite(mp.sigma_replica_l) ? src_cell(mp.sigma_replica_l, mp.file, "/points/sigma_replica_l" + i)
                                                  : cell("one run"))
            << cell(std::to_string(mp.replicas_used) + " of " + std::to_string(mp.replicas));
        o << src_cell(mp.block_l, mp.file, "/points/block_std_l" + i)
          << src_cell(mp.F_s, mp.file, "/points/F_hat_s" + i) << src_cell(mp.sigma_s, mp.file, "/points/sigma_s" + i)
          << src_cell(mp.wall_seconds, mp.file, "/points/wall_seconds" + i, "%.1f")
          << (mp.quality_ok ? cell("ok") : "<td class=\"warn\">failed a check (left out of the fits)</td>") << "</tr>\n";
      }
      o << "</table>\n";
    }
  }
  // the fits, as calibrate wrote them
  bool any = false;
  for (const Calibration& cal : p.inputs->calibrations)
    for (const Calibration::Fit& f : cal.fits) {
      if (!any) {
        o << "<h3>Closure fits (weighted least squares to the DEM points)</h3>\n<table><tr><th>dataset</th><th>R</th>"
             "<th>model</th><th>species</th><th>parameter</th><th>value</th><th>standard error</th><th>χ²/dof</th><th>points</th></tr>\n";
        any = true;
      }
      for (std::size_t k = 0; k < f.names.size(); ++k) {
        o << "<tr>" << cell(k == 0 ? cal.file : "") << cell(num(f.R), true) << cell(f.model) << cell(f.species)
          << cell(f.names[k])
          << src_cell(f.values[k], cal.file, f.group + "@" + f.names[k])
          << src_cell(f.errors[k], cal.file, f.group + "@" + f.names[k] + "_error");
        if (k == 0) o << src_cell(f.reduced_chi2, cal.file, f.group + "@reduced_chi2") << cell(std::to_string(f.points), true);
        else o << "<td></td><td></td>";
        o << "</tr>\n";
      }
    }
  if (any) o << "</table>\n";
  fit_agreement_table(o, *p.inputs);
  held_out_table(o, *p.inputs);
  if (any)
    o << "<p>The virtual spring is internal (N_l F_res,l + N_s F_res,s = 0 at every sample), so the "
         "small-species force of a run is a linear transform of its large-species force: fits to small-species "
         "data repeat the large-species fit, and the figure uses the large-species fits.</p>\n";
  for (const Study& st : p.inputs->studies)
    if (st.kind == "independence")
      study_table(o, st, "The paper's independence claims, checked: F̂_l with one control changed "
                         "(|bias|/± above about 2 means the claim fails in this box)");
}

void section_critical(std::ostringstream& o, const PageInputs& p) {
  const ReportData& d = *p.data;
  o << "<h2 id=\"ccrit\">3. Critical concentrations and regimes</h2>\n";
  figures_of(o, p, "ccrit");
  o << "<table><tr><th>R</th><th>source</th><th>dataset</th><th>c_l,crit</th><th>c_s,crit</th>"
       "<th>paper's correlation c_l,crit</th><th>c_s,crit</th></tr>\n";
  // every measured point of the figure (one per size ratio and tangential contact law), then the
  // built-in model where no DEM fit exists
  for (const CriticalMap::Fitted& f : d.critical.fitted) {
    const auto paper = closures::paper_critical(f.R);
    o << "<tr>" << cell(num(f.R), true)
      << cell(f.law == "viscous" ? "tanh fit to DEM, viscous tangential law (no spring)"
                                 : "tanh fit to DEM, tangential spring with history")
      << cell(f.file) << cell(pm(f.c_l, f.c_l_err), true) << cell(pm(f.c_s, f.c_s_err), true)
      << cell(num(paper.c_l), true) << cell(num(paper.c_s), true) << "</tr>\n";
  }
  for (const ClosurePanel& pan : d.panels)
    if (!pan.fitted)
      o << "<tr>" << cell(num(pan.R), true) << cell("built-in intruder model") << cell("")
        << cell(pm(pan.crit.c_l, pan.crit_error.c_l), true) << cell(pm(pan.crit.c_s, pan.crit_error.c_s), true)
        << cell(num(pan.paper_crit.c_l), true) << cell(num(pan.paper_crit.c_s), true) << "</tr>\n";
  o << "</table>\n<p>c_i,crit is where F̂_i − 1 has left its intruder value F_i0 − 1 by 5 % (tanh closure: "
       "tanh x = 0.95 for the large species, tanh(x)/x = 0.95 for the small). Errors propagate the fit's covariance.";
  std::vector<double> measured_R;
  for (const CriticalMap::Fitted& f : d.critical.fitted)
    if (std::find(measured_R.begin(), measured_R.end(), f.R) == measured_R.end()) measured_R.push_back(f.R);
  if (measured_R.size() < 2)
    o << " With DEM data at " << (measured_R.empty() ? "no" : "one") << " size ratio, the R dependence shown is "
      << "the models', not a measurement.";
  o << "</p>\n";
}

void band_table(std::ostringstream& o, const ContinuumComparison& cc);

void section_continuum(std::ostringstream& o, const PageInputs& p) {
  const ReportData& d = *p.data;
  o << "<h2 id=\"continuum\">5. Continuum predictions per closure</h2>\n";
  if (d.continuum.empty()) {
    o << "<p class=\"notice\">No continuum fields in the inputs (run <code>segflow solve SCENE --models ...</code>).</p>\n";
    return;
  }
  for (std::size_t k = 0; k < d.continuum.size(); ++k) {
    const ContinuumComparison& cc = d.continuum[k];
    o << "<h3>" << html_escape(cc.name) << "</h3>\n";
    figures_of(o, p, "continuum", "continuum_" + std::to_string(k));
    figures_of(o, p, "continuum", "segindex_" + std::to_string(k));
    o << "<table><tr><th>closure</th><th>final segregation index</th><th>final time [s]</th><th>steady</th>"
         "<th>max |Δc| vs " << html_escape(cc.reference) << "</th><th>mean |Δc|</th><th>steps</th><th>RHS evaluations</th>"
         "<th>mass balance</th><th></th><th>wall time [s]</th></tr>\n";
    for (const auto& r : cc.rows)
      o << "<tr>" << cell(r.closure) << src_cell(r.final_index, r.file, "/series/segregation_index[-1]")
        << src_cell(r.final_time, r.file, "/fields/time[-1]") << cell(r.steady ? "yes" : "no")
        << cell(num(r.max_diff, "%.3f"), true) << cell(num(r.mean_abs_diff, "%.3f"), true)
        << cell(std::to_string(r.steps), true) << cell(std::to_string(r.rhs_evals), true)
        // a closed domain keeps its mass (relative drift); an open one balances its boundary fluxes
        << cell(r.open_domain ? "open: net boundary flux / inflow" : "closed: relative mass drift")
        << src_cell(r.open_domain ? r.flux_imbalance : r.mass_drift, r.file,
                    r.open_domain ? "/solver@flux_imbalance" : "/solver@mass_drift", "%.1e")
        << src_cell(r.wall_seconds, r.file, "/solver@wall_seconds", "%.3g") << "</tr>\n";
    o << "</table>\n";
    band_table(o, cc);
  }
}

// The closures' bands: what each parameter alone contributes to the final segregation index.
void band_table(std::ostringstream& o, const ContinuumComparison& cc) {
  bool any = false;
  for (const Fields* f : cc.runs) any = any || !f->band_sigma.empty();
  if (!any) return;
  o << "<p>Uncertainty of the final segregation index from the calibrated parameters' covariance (first order, "
       "CVODES sensitivities; the bands in the figures are one and two sigma): what each parameter alone contributes, "
       "σ<sub>i</sub>·|∂S/∂p<sub>i</sub>|.</p>\n<table><tr><th>closure</th><th>S final</th><th>σ(S)</th><th>contributions</th></tr>\n";
  for (const Fields* f : cc.runs) {
    if (f->band_sigma.empty()) continue;
    std::string parts;
    std::size_t top = 0;
    for (std::size_t i = 0; i < f->band_parameters.size(); ++i)
      if (f->index_contribution[i] > f->index_contribution[top]) top = i;
    for (std::size_t i = 0; i < f->band_parameters.size(); ++i)
      parts += (i ? ", " : "") + std::string(i == top ? "<b>" : "") + html_escape(f->band_parameters[i]) + " " +
               num(f->index_contribution[i], "%.2g") + (i == top ? "</b>" : "");
    o << "<tr>" << cell(f->closure) << cell(num(f->segregation_index.back(), "%.4f"), true)
      << cell(num(f->index_sigma.back(), "%.2g"), true) << "<td>" << parts << "</td></tr>\n";
  }
  o << "</table>\n";
}

void section_free_segregation(std::ostringstream& o, const PageInputs& p) {
  o << "<h2 id=\"freeseg\">6. Does the closure predict segregation?</h2>\n";
  const auto& all = p.inputs->free_segregation;
  if (all.empty()) {
    o << "<p class=\"notice\">No free-segregation comparison in the inputs (run <code>segflow segregate</code> on the "
         "DEM runs of <code>cases/free_segregation_R2.toml</code>, or pass its shipped comparison.h5).</p>\n";
    return;
  }
  for (std::size_t k = 0; k < all.size(); ++k) {
    const FreeSegregation& f = all[k];
    o << "<h3>Mean concentration c_l = " << num(f.c_l, "%.3f") << "</h3>\n<p>The restoring spring released at shear onset, "
         "the bed un-mixes; the 1D shear-layer model predicts it from the same size ratio, shear rate, depth and mean "
         "concentration, started from the beds' own profile at their first snapshot, with "
      << (f.diffusivity_source.empty() || f.diffusivity_source == "free-segregation beds"
              ? "the diffusivity the DEM beds themselves measured (D = " + num(f.D, "%.3g") + " ± " + num(f.D_se, "%.1g") +
                    " m²/s, D/(γ̇ d̄²) = " + num(f.b, "%.4f") + " ± " + num(f.b_se, "%.4f") + ", against 0.042 in the Fan et al. model)"
              : "the diffusivity measured per depth bin in the species-drive runs (" + html_escape(f.diffusivity_source) +
                    "; the beds' own MSD gives D = " + num(f.D, "%.3g") + " ± " + num(f.D_se, "%.1g") + " m²/s)")
      << ". Drags: the Lueptow preset and the μ(I) form, borrowed, and, where given, the drag measured in the same DEM "
         "(section 7). Errors: root-mean-square difference from the DEM over the bins of the profile averaged over "
      << num(f.steady_from, "%.0f") << "–" << num(f.steady_to, "%.0f")
      << " s, and over time of the segregation index, each ± its uncertainty from the DEM's replica errors and the "
         "prediction's band. DEM cost: " << num(f.dem_wall, "%.0f") << " s of wall time.</p>\n";
    figures_of(o, p, "freeseg", "freeseg_" + std::to_string(k));
    o << "<table><tr><th>rank</th><th>closure + drag</th><th>steady profile rms error</th><th>segregation index rms error"
         "</th><th>S at the end</th><th>wall time [s]</th></tr>\n";
    for (const auto& q : f.predictions)
      o << "<tr>" << cell(std::to_string(q.rank), true) << cell(q.label)
        << cell(num(q.profile_error, "%.3f") + " ± " + num(q.profile_error_sigma, "%.3f"), true)
        << cell(num(q.index_error, "%.3f") + " ± " + num(q.index_error_sigma, "%.3f"), true)
        << cell(num(q.index.back(), "%.3f") + " ± " + num(q.index_sigma.back(), "%.3f"), true)
        << cell(num(q.wall_seconds, "%.3g"), true) << "</tr>\n";
    o << "<tr>" << cell("") << cell("DEM") << cell("") << cell("")
      << cell(num(f.index.back(), "%.3f") + " ± " + num(f.index_se.back(), "%.3f"), true) << cell("") << "</tr>\n</table>\n";
  }
}

void section_transport(std::ostringstream& o, const PageInputs& p) {
  o << "<h2 id=\"transport\">7. The drag and the diffusivity, measured</h2>\n";
  const auto& all = p.inputs->transport;
  if (all.empty()) {
    o << "<p class=\"notice\">No transport measurement in the inputs (run <code>segflow transport</code> on the DEM "
         "runs of <code>scripts/run_transport_sweep.sh</code>, or pass its shipped transport.h5).</p>\n";
    return;
  }
  for (std::size_t k = 0; k < all.size(); ++k) {
    const Transport& t = all[k];
    o << "<p>The species drive pushes every large grain along the vorticity direction with α times its weight and "
         "the small grains with the opposite total; the core's relative velocity gives the drag K = c_s (V_l − V_s) / α "
         "that the continuum's segregation velocity w_l = K (F̂_l − 1) needs, and the Stokes-like c_d it implies at the "
         "run's own I and pressure. Errors: standard errors over the independent beds.</p>\n";
    figures_of(o, p, "transport", "transport_" + std::to_string(k));
    o << "<table><tr><th>c_l</th><th>α</th><th>γ̇ [1/s]</th><th>beds</th><th>I</th><th>K core [mm/s]</th>"
         "<th>K whole bed [mm/s]</th><th>c_d</th><th>c_d of μ(I) form</th><th>D/(γ̇ d̄²)</th></tr>\n";
    for (std::size_t j = 0; j < t.c_l.size(); ++j) {
      const double cd_mu = 2.0 - 7.0 * std::exp(-2.6 * t.size_ratio) + 0.57 * t.inertial_number[j] * t.size_ratio;
      o << "<tr>" << cell(num(t.c_l[j], "%.3f"), true) << cell(num(t.alpha[j], "%g"), true)
        << cell(num(t.shear_rate[j], "%g"), true) << cell(num(t.beds[j], "%.0f"), true)
        << cell(num(t.inertial_number[j], "%.4f"), true)
        << cell(num(1e3 * t.K[j], "%.3f") + " ± " + num(1e3 * t.K_se[j], "%.3f"), true)
        << cell(num(1e3 * t.K_bed[j], "%.3f") + " ± " + num(1e3 * t.K_bed_se[j], "%.3f"), true)
        << cell(num(t.c_d[j], "%.3f") + " ± " + num(t.c_d_se[j], "%.3f"), true) << cell(num(cd_mu, "%.3f"), true)
        << cell(num(t.D_scaled[j], "%.4f") + " ± " + num(t.D_scaled_se[j], "%.4f"), true) << "</tr>\n";
    }
    o << "</table>\n";
  }
}

void section_cost(std::ostringstream& o, const PageInputs& p) {
  const ReportData& d = *p.data;
  o << "<h2 id=\"cost\">8. What accuracy costs</h2>\n";
  if (d.dem_cost.empty() && d.continuum_cost.empty() && p.inputs->studies.empty()) {
    o << "<p class=\"notice\">No DEM points and no continuum benchmark in the inputs.</p>\n";
    return;
  }
  figures_of(o, p, "cost");
  if (!d.dem_cost.empty()) {
    double total = 0.0;
    std::size_t failing = 0;
    for (const MeasuredPoint& mp : d.dem_cost) {
      total += mp.wall_seconds;
      failing += mp.quality_ok ? 0 : 1;
    }
    o << "<p>DEM: " << d.dem_cost.size() << " runs, " << num(total, "%.0f") << " s of wall time in all";
    if (failing > 0)
      o << "; <span class=\"warn\">" << failing << " failed a quality check</span> (grey crosses: their error is "
        << "not a measurement)";
    o << ". The standard "
      << "error falls as 1/√(window length) only once the window is long compared with the force's correlation "
      << "time; the block std (the paper's measure) is the spread of 1 s block means.</p>\n";
  }
  // the studies of what accuracy costs and what sets F_hat (the independence study stands in section 1)
  const std::map<std::string, std::string> study_titles = {
      {"cost", "DEM cost study: what each setting buys (bias against the dimension's most expensive setting)"},
      {"box", "Box study: F̂_l in larger and deeper boxes, each from independent replicas (bias against the deepest bed)"},
      {"stabilizer", "Stabilizer study: F̂_l with the stabilizer's gain changed, and in its mass-scaled form (bias "
                     "against the scene's gain)"},
      {"level", "What sets the level of F̂_l: one model or geometry choice changed at a time, each from independent "
                "replicas (bias against the scene)"},
      {"spring", "Spring study: F̂_l with the restoring spring's stiffness changed (bias against the scene's)"}};
  for (const Study& st : p.inputs->studies) {
    const auto title = study_titles.find(st.kind);
    if (title != study_titles.end()) study_table(o, st, title->second);
  }
  for (const CostTable& t : d.continuum_cost) {
    const BenchTable* b = nullptr;
    for (const BenchTable& x : p.inputs->benches)
      if (x.file == t.file) b = &x;
    const std::string norm = t.rows.empty() || b->error_norm[t.rows.front()].empty() ? "vs reference" : b->error_norm[t.rows.front()];
    o << "<h3>Continuum: " << html_escape(t.scene) << " (" << html_escape(t.file) << "): the Pareto front of " << t.rows.size()
      << " runs, cheapest first</h3>\n"
      << "<table><tr><th>integrator</th><th>reconstruction</th><th>cells</th><th>rtol</th><th>error (" << html_escape(norm)
      << ")</th><th>wall time [s]</th><th>steps</th></tr>\n";
    for (std::size_t r : t.rows) {
      if (!b->pareto[r]) continue;
      const std::string i = "[" + std::to_string(r) + "]";
      o << "<tr>" << cell(b->integrator[r]) << cell(b->reconstruction[r])
        << cell(std::to_string(b->cells_x[r] * b->cells_z[r]), true) << src_cell(b->rtol[r], b->file, "/table/rtol" + i, "%.0e")
        << src_cell(b->error[r], b->file, "/table/error" + i, "%.3g") << src_cell(b->seconds[r], b->file, "/table/seconds" + i, "%.3g")
        << cell(std::to_string(b->steps[r]), true) << "</tr>\n";
    }
    o << "</table>\n";
  }
}

void section_provenance(std::ostringstream& o, const PageInputs& p) {
  o << "<h2 id=\"provenance\">9. Provenance</h2>\n<table><tr><th>file</th><th>kind</th><th>segflow</th><th>git revision</th>"
       "<th>created (UTC)</th><th>command</th></tr>\n";
  for (const Provenance& pr : p.inputs->provenance)
    o << "<tr>" << cell(pr.file) << cell(pr.kind) << cell(pr.version) << cell(pr.git_revision) << cell(pr.created)
      << "<td><code>" << html_escape(pr.command) << "</code></td></tr>\n";
  o << "</table>\n";
  std::map<std::string, std::vector<std::string>> scenes;  // identical scenes shown once
  for (const Provenance& pr : p.inputs->provenance)
    if (!pr.scene.empty()) scenes[pr.scene].push_back(pr.file);
  for (const auto& [text, files] : scenes) {
    std::string names;
    for (const std::string& f : files) names += (names.empty() ? "" : ", ") + f;
    o << "<details><summary>Scene of " << html_escape(names) << "</summary><pre>" << html_escape(text) << "</pre></details>\n";
  }
  const Machine& m = p.machine;
  o << "<p>Report built on " << html_escape(m.cpu) << ", " << m.cores << " cores, " << num(m.memory_gib, "%.0f")
    << " GiB, " << html_escape(m.os) << " in " << num(p.seconds, "%.2f") << " s (figures " << num(p.plot_seconds, "%.1f")
    << " s), " << html_escape(p.generated_utc) << ". The inputs' own run times are in the tables above "
    << "(wall time columns); they were measured on the machine that ran them.</p>\n";
}

}  // namespace

std::string render_html(const PageInputs& p) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>segflow report</title><style>" << kStyle
    << "</style></head><body>\n<h1>segflow report</h1>\n<p>Segregation forces in size-bidisperse granular flows "
       "(Duan et al. 2022), from DEM measurements to continuum predictions. Generated "
    << html_escape(p.generated_utc) << " by <code>" << html_escape(p.command) << "</code>.</p>\n";
  o << "<nav><a href=\"#forces\">1 forces</a><a href=\"#partition\">2 pressure fractions</a><a href=\"#ccrit\">3 c_crit</a>"
       "<a href=\"#flux\">4 flux</a><a href=\"#continuum\">5 continuum</a><a href=\"#freeseg\">6 free segregation</a><a href=\"#transport\">7 transport</a>"
       "<a href=\"#cost\">8 cost</a><a href=\"#provenance\">9 provenance</a></nav>\n";
  for (const std::string& n : p.notices) o << "<p class=\"notice\">" << html_escape(n) << "</p>\n";
  section_forces(o, p);
  o << "<h2 id=\"partition\">2. Pressure fractions</h2>\n";
  figures_of(o, p, "partition");
  section_critical(o, p);
  o << "<h2 id=\"flux\">4. Segregation flux G(c)</h2>\n";
  figures_of(o, p, "flux");
  for (const ClosurePanel& pan : p.data->panels) {
    o << "<table><tr><th>R = " << num(pan.R) << ": closure</th><th>c_l at the maximum of G</th><th>max G</th></tr>\n";
    for (const ModelCurves& m : pan.models) {
      std::size_t at = 0;
      for (std::size_t k = 1; k < m.G.size(); ++k)
        if (m.G[k] > m.G[at]) at = k;
      o << "<tr>" << cell(m.label) << cell(m.G[at] > 0.0 ? num(pan.c[at], "%.3f") : "–", true) << cell(num(m.G[at], "%.4f"), true)
        << "</tr>\n";
    }
    o << "</table>\n";
  }
  section_continuum(o, p);
  section_free_segregation(o, p);
  section_transport(o, p);
  section_cost(o, p);
  section_provenance(o, p);
  o << "</body></html>\n";
  return o.str();
}

}  // namespace segflow::report
