#include "calibrate/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "calibrate/extrapolation.hpp"
#include "calibrate/replicas.hpp"
#include "calibrate/sweep.hpp"
#include "dem/measure.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/scene_schema.hpp"

namespace fs = std::filesystem;

namespace segflow::calibrate {

namespace {

std::string g6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// One changed setting: the scene overrides that make it, and whether it is the dimension's
// reference (the most expensive setting for cost, the scene itself for independence).
struct Variant {
  std::string dimension, setting;
  double value = 0.0;
  std::vector<std::string> sets;
  bool reference = false;
  double window = NAN;  // duration rows: averaging window [s] cut from the long run
};

struct Row {
  Variant v;
  std::vector<std::size_t> runs;  // indices into the study's runs, one per replica
  double F = NAN, se = NAN, block = NAN, bias = NAN, bias_err = NAN, wall = NAN, I = NAN;
  double se_autocorr = NAN, se_replica = NAN, scatter = NAN;  // calibrate/replicas.hpp
  double delta_mean = NAN, delta_tau = NAN;                    // <Delta>/d_l, Delta's tau_int [s]
  double particles = NAN;
  double core_slope = NAN;  // the core's du/dz over the imposed shear rate, mean over the replicas (1: no lag)
  ReplicaStats stats;       // of the replicas used
  std::size_t used = 0;   // replicas that passed their quality checks (the row's statistics are theirs)
  bool quality_ok = false;  // every replica finished and passed
  bool failed = false;  // a DEM run did not finish (see its log.txt)
  // CPU seconds one would spend for sigma(F_hat_l) = 0.05 with runs of this setting: a run's wall
  // time times (its own error / 0.05)^2, its own error = max(replica std, autocorrelation error)
  double cost_for_005 = NAN;
};

std::vector<Variant> cost_variants(const io::Scene& s) {
  const double L = s.real("dem.box.length"), W = s.real("dem.box.width"), D = s.real("dem.box.depth");
  const double start = s.real("dem.run.average_start"), shear = s.real("dem.run.shear_time");
  const double window = shear - start;
  const double nc = static_cast<double>(s.integer("dem.numerics.steps_per_collision"));
  const double tc = s.real("dem.material.collision_time");
  std::vector<Variant> v;
  for (double f : {0.75, 1.0, 1.4})
    v.push_back({"box", "L, W, depth x " + g6(f), f,
                 {"dem.box.length=" + g6(L * f), "dem.box.width=" + g6(W * f), "dem.box.depth=" + g6(D * f)}, f == 1.4});
  // one run twice as long; the shorter windows are cut from its series
  const std::vector<std::string> long_run = {"dem.run.shear_time=" + g6(start + 2.0 * window)};
  for (double f : {0.25, 0.5, 1.0, 2.0}) {
    Variant x{"duration", "window " + g6(window * f) + " s", window * f, long_run, f == 2.0};
    x.window = window * f;
    v.push_back(x);
  }
  for (double n : {nc / 2.0, nc, nc * 2.0})
    v.push_back({"steps_per_collision", "dt = t_c/" + g6(n), n,
                 n == nc ? std::vector<std::string>{} : std::vector<std::string>{"dem.numerics.steps_per_collision=" + g6(n)},
                 n == nc * 2.0});
  for (double t : {tc * 2.0, tc, tc / 2.0})
    v.push_back({"collision_time", "t_c = " + g6(t * 1e3) + " ms", t,
                 t == tc ? std::vector<std::string>{} : std::vector<std::string>{"dem.material.collision_time=" + g6(t)},
                 t == tc / 2.0});
  return v;
}

std::vector<Variant> independence_variants(const io::Scene& s) {
  // the stabilizer as the scene sets it: one gain for every particle, or a relaxation time
  // (per particle or of the bed)
  std::string stab_key = "dem.shear_stabilizer.gain";
  for (const char* key : {"dem.shear_stabilizer.relaxation_time", "dem.shear_stabilizer.bed_relaxation_time"})
    if (s.has(key)) stab_key = key;
  const double Ks = s.real(stab_key);
  // the spring as the scene sizes it: kappa (K_r relative to the bed's weight) or a fixed K_r
  const std::string spring_key =
      s.has("dem.restoring_spring.stiffness") ? "dem.restoring_spring.stiffness" : "dem.restoring_spring.kappa";
  const double Kr = s.real(spring_key);
  const double D = s.real("dem.box.depth"), gd = s.real("dem.flow.shear_rate");
  std::vector<Variant> v;
  v.push_back({"scene", "as the scene", 1.0, {}, true});
  for (double f : {0.25, 4.0}) {
    // a relaxation time is the inverse of a gain: x4 stronger is tau / 4
    const double val = stab_key == "dem.shear_stabilizer.gain" ? Ks * f : Ks / f;
    v.push_back({"K_s", "K_s x " + g6(f), val, {stab_key + "=" + g6(val)}, false});
  }
  for (double f : {0.25, 4.0})
    v.push_back({"K_r", "K_r x " + g6(f), Kr * f, {spring_key + "=" + g6(Kr * f)}, false});
  for (double f : {0.7, 1.3}) v.push_back({"depth", "bed depth x " + g6(f), D * f, {"dem.box.depth=" + g6(D * f)}, false});
  for (double f : {0.5, 2.0}) v.push_back({"shear_rate", "gammadot x " + g6(f), gd * f, {"dem.flow.shear_rate=" + g6(gd * f)}, false});
  return v;
}

// Boxes at the scene's mixture: the scene's own, a larger area, deeper beds (wall layers a smaller
// share of the bed), measured by their replicas against their cost.
std::vector<Variant> box_variants(const io::Scene& s) {
  const double L = s.real("dem.box.length"), W = s.real("dem.box.width"), D = s.real("dem.box.depth");
  std::vector<Variant> v;
  v.push_back({"box", "the scene's box " + g6(L) + " x " + g6(W) + " x " + g6(D) + " d_l", 1.0, {}, false});
  v.push_back({"box", "area x 2.25: " + g6(1.5 * L) + " x " + g6(1.5 * W) + " x " + g6(D) + " d_l", 2.25,
               {"dem.box.length=" + g6(1.5 * L), "dem.box.width=" + g6(1.5 * W)}, false});
  for (double depth : {12.0, 16.0, 20.0})
    if (depth > D)
      v.push_back({"box", "depth " + g6(depth) + " d_l: " + g6(L) + " x " + g6(W) + " x " + g6(depth) + " d_l",
                   depth / D, {"dem.box.depth=" + g6(depth)}, depth == 20.0});
  return v;
}

// The spring's stiffness over a 4x range (and beyond): F_hat must not move, <Delta> must stay small.
std::vector<Variant> spring_variants(const io::Scene& s) {
  const std::string key =
      s.has("dem.restoring_spring.stiffness") ? "dem.restoring_spring.stiffness" : "dem.restoring_spring.kappa";
  const double k0 = s.real(key);
  const std::string name = key == "dem.restoring_spring.kappa" ? "kappa" : "K_r";
  std::vector<Variant> v;
  for (double f : {0.25, 0.5, 1.0, 2.0})
    v.push_back({name, name + " = " + g6(k0 * f), k0 * f, f == 1.0 ? std::vector<std::string>{}
                                                                    : std::vector<std::string>{key + "=" + g6(k0 * f)},
                 f == 1.0});
  return v;
}

// What sets the level of F_hat: one model or geometry choice changed at a time against the scene
// (the paper's Methods), each with its replicas.
std::vector<Variant> level_variants(const io::Scene& s) {
  const double L = s.real("dem.box.length"), W = s.real("dem.box.width"), gd = s.real("dem.flow.shear_rate");
  const double spread = s.real("dem.material.spread");
  std::vector<Variant> v;
  v.push_back({"scene", "as the scene", 1.0, {}, true});
  v.push_back({"tangential", "viscous tangential force (no spring)", 0.0, {"dem.material.tangential=viscous"}, false});
  v.push_back({"stiffness", "one stiffness for every pair", 0.0, {"dem.material.pair_stiffness=same_stiffness"}, false});
  v.push_back({"walls", "bumpy walls", 1.0, {"dem.walls.type=bumpy"}, false});
  if (spread != 0.2)
    v.push_back({"spread", "diameter spread +-20 %", 0.2, {"dem.material.spread=0.2"}, false});
  v.push_back({"length", "box length x 2", 2.0 * L, {"dem.box.length=" + g6(2.0 * L)}, false});
  v.push_back({"width", "box width x 2", 2.0 * W, {"dem.box.width=" + g6(2.0 * W)}, false});
  for (double f : {0.25, 2.5})
    v.push_back({"shear_rate", "gammadot x " + g6(f), gd * f, {"dem.flow.shear_rate=" + g6(gd * f)}, false});
  return v;
}

// The stabilizer's strength and form: one gain for every particle (the paper's form) from 1/4 to
// 16 times the scene's, and the mass-scaled form F_x = -(m_k / tau_s)(u - gammadot z) with tau_s
// the relaxation time the scene's gain gives a nominal large sphere, and 4x and 16x shorter.
// The scene's gain K_s and the mass of a nominal large sphere, for the stabilizer studies (which
// start from a gain).
struct StabilizerBase {
  double K_s = 0.0, m_l = 0.0;
};
StabilizerBase stabilizer_base(const io::Scene& s, const std::string& kind) {
  for (const char* key : {"dem.shear_stabilizer.relaxation_time", "dem.shear_stabilizer.bed_relaxation_time"})
    if (s.has(key))
      throw s.error(key, "--study " + kind + " starts from a scene with one gain (add --set dem.shear_stabilizer.gain=K)");
  const double pi = 3.14159265358979323846, d_l = s.real("dem.material.d_l");
  return {s.real("dem.shear_stabilizer.gain"), s.real("dem.material.density") * pi * d_l * d_l * d_l / 6.0};
}

// The gain form at the given multiples of the scene's K_s (1: the scene itself, the reference).
void add_gain_rows(std::vector<Variant>& v, double Ks, std::initializer_list<double> factors) {
  for (double f : factors)
    v.push_back({"gain", "K_s = " + g6(Ks * f) + " N s/m, every particle", Ks * f,
                 f == 1.0 ? std::vector<std::string>{} : std::vector<std::string>{"dem.shear_stabilizer.gain=" + g6(Ks * f)},
                 f == 1.0});
}

// Whether a stabilizer study takes a form (calibrate.study_stabilizer_forms).
bool takes_form(const io::Scene& s, const std::string& form) {
  const std::string forms = s.string("calibrate.study_stabilizer_forms");
  return forms == "both" || forms == form;
}

std::vector<Variant> stabilizer_variants(const io::Scene& s) {
  const auto [Ks, m_l] = stabilizer_base(s, "stabilizer");
  std::vector<Variant> v;
  if (takes_form(s, "gain")) add_gain_rows(v, Ks, {0.25, 0.5, 1.0, 2.0, 4.0, 16.0});
  if (takes_form(s, "mass-scaled"))
    for (double f : {1.0, 4.0, 16.0}) {
      const double tau = m_l / (Ks * f);
      v.push_back({"mass-scaled", "tau_s = " + g6(tau * 1e3) + " ms (K_s x " + g6(f) + " on a large sphere)", tau,
                   {"dem.shear_stabilizer.relaxation_time=" + g6(tau)}, false});
    }
  // without the gain rows the reference is the mass-scaled row of the scene's pull
  if (!v.empty() && !takes_form(s, "gain")) v.front().reference = true;
  return v;
}

// The stabilizer taken toward zero, in both forms, by its pull on a nominal large sphere (the
// value of each row, N s/m): the gain K_s at 1, 1/2, 1/4 and 1/10 of the scene's, and the
// mass-scaled form with tau_s = m_l / K_s (to three figures, as cases/calibrate_R_sweep.toml) at
// 1, 2 and 10 times that. Each form is extrapolated to zero pull (calibrate/extrapolation.hpp);
// both must reach the same limit, where no stabilizer acts.
std::vector<Variant> stabilizer_limit_variants(const io::Scene& s) {
  const auto [Ks, m_l] = stabilizer_base(s, "stabilizer_limit");
  auto g3 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  const double tau0 = std::stod(g3(m_l / Ks));
  std::vector<Variant> v;
  if (takes_form(s, "gain")) add_gain_rows(v, Ks, {1.0, 0.5, 0.25, 0.1});
  if (takes_form(s, "mass-scaled"))
    for (double f : {1.0, 2.0, 10.0})
      v.push_back({"mass-scaled", "tau_s = " + g6(tau0 * f * 1e3) + " ms (m_l / tau_s = " + g6(m_l / (tau0 * f)) + ")",
                   m_l / (tau0 * f), {"dem.shear_stabilizer.relaxation_time=" + g3(tau0 * f)}, false});
  // without the gain rows the reference is the mass-scaled row of the scene's pull
  if (!v.empty() && !takes_form(s, "gain")) v.front().reference = true;
  return v;
}

// Each form's rows taken to zero pull, with the error scale pooled over all the study's rows as
// their weights, formed as calibrate.point_errors says (calibrate/replicas.hpp: a row's own few
// replicas alone give too uncertain a weight; by default they are a floor under the pooled one).
struct FormLimit {
  std::string form;
  ZeroLimit limit;
  std::size_t rows = 0;
};

// A row's sigma with the error scale pooled over every row of the study.
double pooled_sigma(const std::vector<Row>& rows, const Row& r, PointErrors errors) {
  std::vector<const ReplicaStats*> all;
  for (const Row& q : rows)
    if (!q.failed) all.push_back(&q.stats);
  ReplicaStats st = r.stats;
  apply_pooled_scale(st, pooled_error_scale(all, errors));
  return st.sigma;
}

std::vector<FormLimit> form_limits(const std::vector<Row>& rows, PointErrors errors) {
  std::vector<FormLimit> out;
  for (const char* form : {"gain", "mass-scaled"}) {
    std::vector<double> x, y, sig;
    for (const Row& r : rows)
      if (r.v.dimension == form && !r.failed && std::isfinite(r.F)) {
        x.push_back(r.v.value);
        y.push_back(r.F);
        sig.push_back(pooled_sigma(rows, r, errors));
      }
    try {
      out.push_back({form, extrapolate_to_zero(x, y, sig), x.size()});
    } catch (const std::invalid_argument& e) {
      std::printf("  %s form: no limit (%s)\n", form, e.what());
    }
  }
  return out;
}

// The runs of one setting: its replicas (calibrate.replicas seeds) at c_l = 0.5.
std::vector<SweepPoint> points_for(const io::SceneOptions& base, const std::vector<std::string>& sets, const fs::path& dir) {
  io::SceneOptions o = base;
  // the variant's keys win over the command line's: drop a --set of the same key, or of the
  // quantity's alternative key (a gain given on the command line against a relaxation-time variant)
  const io::Schema& schema = io::scene_schema();
  auto key_of = [](const std::string& item) { return item.substr(0, item.find('=')); };
  for (const std::string& set : sets)
    o.overrides.erase(std::remove_if(o.overrides.begin(), o.overrides.end(),
                                     [&](const std::string& item) { return io::same_quantity(schema, key_of(item), key_of(set)); }),
                      o.overrides.end());
  o.overrides.insert(o.overrides.end(), sets.begin(), sets.end());
  o.overrides.push_back("calibrate.concentrations=[" + g6(io::load_scene(base).real("calibrate.study_concentration")) + "]");
  std::vector<SweepPoint> pts = sweep_points(o, dir, /*validate_dem=*/false);
  for (const SweepPoint& p : pts)
    if (p.size_ratio != pts.front().size_ratio || p.shear_rate != pts.front().shear_rate)
      throw std::invalid_argument("--study runs one mixture: the scene's calibrate.size_ratios and calibrate.shear_rates "
                                  "must hold at most one value each (or be absent)");
  return pts;
}

// The long run's F_hat_l series, cut to the first `window` seconds of its averaging window.
dem::SeriesStats window_stats(const fs::path& h5, double start, double window, double dt, double block) {
  const io::H5Reader r(h5);
  const auto t = r.doubles("/series/time"), F = r.doubles("/series/F_hat_l");
  std::vector<double> x;
  for (std::size_t k = 0; k < t.size() && k < F.size(); ++k)
    if (t[k] >= start - 1e-12 && t[k] <= start + window + 1e-9) x.push_back(F[k]);  // as the DEM: from average_start on
  if (x.size() < 4) throw std::runtime_error(h5.string() + ": too few samples in a " + g6(window) + " s window");
  return dem::analyze_series(x, dt, block);
}

void write_tables(const fs::path& dir, const std::string& kind, const std::vector<Row>& rows,
                  const std::vector<SweepPoint>& pts, const io::Scene& scene, const std::vector<FormLimit>& limits) {
  std::ostringstream csv;
  csv << "dimension,setting,value,reference,F_hat_l,sigma,sigma_autocorr,sigma_replica,replica_std,replicas,"
         "replicas_used,bias,bias_error,wall_seconds_per_run,cost_for_sigma_0.05,particles,delta_mean_over_d_l,"
         "delta_tau_int,inertial_number,core_slope_over_shear_rate,quality_ok,failed,runs\n";
  std::vector<std::string> dim, set, point;
  std::vector<double> val, F, se, sa, sr, sc, blk, bias, be, wall, cost, np, dm, dt, I, slope;
  std::vector<std::int64_t> ref, ok, failed, nrep, nused;
  for (const Row& r : rows) {
    std::string names;
    for (std::size_t k : r.runs) names += (names.empty() ? "" : " ") + pts[k].dir.filename().string();
    csv << r.v.dimension << ",\"" << r.v.setting << "\"," << g6(r.v.value) << "," << r.v.reference << "," << g6(r.F) << ","
        << g6(r.se) << "," << g6(r.se_autocorr) << "," << g6(r.se_replica) << "," << g6(r.scatter) << "," << r.runs.size()
        << "," << r.used << "," << g6(r.bias) << "," << g6(r.bias_err) << "," << g6(r.wall) << "," << g6(r.cost_for_005)
        << "," << g6(r.particles) << "," << g6(r.delta_mean) << "," << g6(r.delta_tau) << "," << g6(r.I) << ","
        << g6(r.core_slope) << ","
        << r.quality_ok << "," << r.failed << "," << names << "\n";
    dim.push_back(r.v.dimension);
    set.push_back(r.v.setting);
    point.push_back(names);
    val.push_back(r.v.value);
    F.push_back(r.F);
    se.push_back(r.se);
    sa.push_back(r.se_autocorr);
    sr.push_back(r.se_replica);
    sc.push_back(r.scatter);
    blk.push_back(r.block);
    bias.push_back(r.bias);
    be.push_back(r.bias_err);
    wall.push_back(r.wall);
    cost.push_back(r.cost_for_005);
    np.push_back(r.particles);
    dm.push_back(r.delta_mean);
    dt.push_back(r.delta_tau);
    I.push_back(r.I);
    slope.push_back(r.core_slope);
    ref.push_back(r.v.reference);
    ok.push_back(r.quality_ok);
    failed.push_back(r.failed);
    nrep.push_back(static_cast<std::int64_t>(r.runs.size()));
    nused.push_back(static_cast<std::int64_t>(r.used));
  }
  io::write_text_atomic(dir / ("study_" + kind + ".csv"), csv.str());
  io::H5Writer w(dir / ("study_" + kind + ".h5"));
  io::write_provenance(w, scene.resolved_toml(), io::command_line());
  w.write("/study/dimension", dim);
  w.write("/study/setting", set);
  w.write("/study/point", point);
  w.write("/study/value", val, "");
  w.write("/study/reference", ref, "1");
  w.write("/study/F_hat_l", F, "1");
  w.write("/study/sigma_l", se, "1");
  w.write("/study/sigma_autocorr_l", sa, "1");
  w.write("/study/sigma_replica_l", sr, "1");
  w.write("/study/replica_std_l", sc, "1");
  w.write("/study/replicas", nrep, "1");
  w.write("/study/replicas_used", nused, "1");
  w.write("/study/block_std_l", blk, "1");
  w.write("/study/bias", bias, "1");
  w.write("/study/bias_error", be, "1");
  w.write("/study/wall_seconds", wall, "s");
  w.write("/study/cost_for_sigma_0.05", cost, "s");
  w.write("/study/particles", np, "1");
  w.write("/study/delta_mean_over_d_l", dm, "1");
  w.write("/study/delta_tau_int", dt, "s");
  w.write("/study/inertial_number", I, "1");
  w.write("/study/core_slope_over_shear_rate", slope, "1");
  for (const FormLimit& f : limits) {
    const std::string g = "/study/limit_" + f.form;
    w.group(g);
    w.attribute(g, "F_hat_l", f.limit.limit);
    w.attribute(g, "F_hat_l_error", f.limit.limit_error);
    w.attribute(g, "slope", f.limit.slope);
    w.attribute(g, "slope_error", f.limit.slope_error);
    w.attribute(g, "chi2", f.limit.chi2);
    w.attribute(g, "dof", static_cast<std::int64_t>(f.limit.dof));
    w.attribute(g, "p_value", f.limit.p_value);
    w.attribute(g, "meaning", std::string("weighted line F_hat_l = limit + slope x (pull on a nominal large sphere, N s/m) "
                                          "through this form's rows, errors pooled over the study (calibrate/extrapolation.hpp)"));
  }
  w.write("/study/quality_ok", ok, "1");
  w.write("/study/failed", failed, "1");
  w.attribute("/study", "kind", kind);
  w.attribute("/study", "wall_seconds_meaning", std::string("mean wall time of one replica run"));
  w.commit();
}

}  // namespace

int run_study(const std::string& kind, const io::SceneOptions& opt, std::int64_t jobs) {
  if (kind != "cost" && kind != "independence" && kind != "box" && kind != "spring" && kind != "level" &&
      kind != "stabilizer" && kind != "stabilizer_limit")
    throw std::invalid_argument("--study " + kind +
                                ": allowed are cost, independence, box, spring, level, stabilizer, stabilizer_limit");
  if (opt.scene_path.empty()) throw std::invalid_argument("segflow calibrate --study needs a scene file");
  const io::Scene scene = io::load_scene(opt);
  const fs::path dir = io::output_dir(opt, scene) / ("study_" + kind);
  const std::vector<Variant> variants = kind == "cost"           ? cost_variants(scene)
                                        : kind == "independence" ? independence_variants(scene)
                                        : kind == "box"          ? box_variants(scene)
                                        : kind == "level"        ? level_variants(scene)
                                        : kind == "stabilizer"   ? stabilizer_variants(scene)
                                        : kind == "stabilizer_limit" ? stabilizer_limit_variants(scene)
                                                                 : spring_variants(scene);

  // distinct runs (variants that change nothing share the scene's own runs)
  std::vector<SweepPoint> pts;
  std::vector<Row> rows;
  for (const Variant& v : variants) {
    Row r;
    r.v = v;
    for (const SweepPoint& p : points_for(opt, v.sets, dir)) {
      std::size_t at = pts.size();
      for (std::size_t k = 0; k < pts.size(); ++k)
        if (pts[k].hash == p.hash) at = k;
      if (at == pts.size()) pts.push_back(p);
      r.runs.push_back(at);
    }
    rows.push_back(r);
  }
  const std::int64_t j = jobs > 0 ? jobs : scene.integer("calibrate.jobs");
  std::printf("segflow calibrate --study %s: %s at c_l = %g, %zu settings x %lld replica(s) in %zu DEM runs, %lld at once\n",
              kind.c_str(), opt.scene_path.c_str(), scene.real("calibrate.study_concentration"), rows.size(), static_cast<long long>(scene.integer("calibrate.replicas")),
              pts.size(), static_cast<long long>(j));
  try {
    run_sweep_points(pts, j, scene.integer("calibrate.threads_per_point"));
  } catch (const std::runtime_error& e) {
    // a setting the DEM refuses (a box too narrow, say) is a row of the table, not the end of it
    std::printf("  WARNING: %s; their rows are marked failed\n", e.what());
  }

  const double start = scene.real("dem.run.average_start"), settle = scene.real("dem.run.settle_time");
  const double dt = scene.real("dem.run.sample_interval"), block = scene.real("dem.run.block_time");
  // One replica as a row uses it.
  struct RunValues {
    bool ok = false;
    double F = NAN, se = NAN, block = NAN, wall = NAN, I = NAN, delta_mean = NAN, delta_tau = NAN, particles = NAN;
    double core_slope = NAN;
  };
  for (Row& r : rows) {
    std::vector<RunValues> got;
    for (std::size_t k : r.runs) {
      const auto res = read_point(pts[k]);
      if (!res) {
        r.failed = true;
        continue;
      }
      RunValues v;
      v.ok = res->quality_ok;
      v.I = res->inertial_number;
      v.delta_mean = res->delta_mean;
      v.delta_tau = res->delta_tau;
      if (std::isnan(r.v.window)) {
        v.F = res->F_hat_l;
        v.se = std::isfinite(res->se_l) && res->se_l > 0.0 ? res->se_l : res->block_l;  // as the calibration
        v.block = res->block_l;
        v.wall = res->wall_seconds;
      } else {
        const double long_shear = start + 2.0 * (scene.real("dem.run.shear_time") - start);
        try {
          const dem::SeriesStats st = window_stats(point_result_file(pts[k]), start, r.v.window, dt, block);
          v.F = st.mean;
          v.se = st.se;
          v.block = st.blocks >= 2 ? st.block_std : NAN;
        } catch (const std::runtime_error& e) {
          std::printf("  WARNING: %s: run left out\n", e.what());
          r.failed = true;
          continue;
        }
        // the run's own rate times the simulated time this window needs
        v.wall = res->wall_seconds * (settle + start + r.v.window) / (settle + long_shear);
      }
      try {
        const io::H5Reader h(point_result_file(pts[k]));
        v.particles = static_cast<double>(h.attribute_int("/results", "n_large") + h.attribute_int("/results", "n_small"));
        v.core_slope = h.attribute_double("/quality", "core_slope_over_shear_rate");
      } catch (const io::H5Error&) {
      }
      got.push_back(v);
    }
    // as the calibration: the statistics are over the replicas that passed their checks, at least
    // two where replicas were asked for; a row short of that shows all its runs, flagged
    got.erase(std::remove_if(got.begin(), got.end(), [](const RunValues& v) { return !std::isfinite(v.F) || !(v.se > 0.0); }),
              got.end());
    r.used = static_cast<std::size_t>(std::count_if(got.begin(), got.end(), [](const RunValues& v) { return v.ok; }));
    r.quality_ok = !got.empty() && r.used == got.size() && !r.failed;
    const bool passed_only = r.used >= std::min<std::size_t>(2, r.runs.size()) && r.used > 0;
    std::vector<double> F, se, blk, wall, I, dm, dtau, np, slope;
    for (const RunValues& v : got) {
      if (passed_only && !v.ok) continue;
      slope.push_back(v.core_slope);
      F.push_back(v.F);
      se.push_back(v.se);
      blk.push_back(v.block);
      wall.push_back(v.wall);
      I.push_back(v.I);
      dm.push_back(v.delta_mean);
      dtau.push_back(v.delta_tau);
      np.push_back(v.particles);
    }
    if (F.empty()) {
      r.failed = true;
      continue;
    }
    auto mean = [](const std::vector<double>& x) {
      double m = 0.0;
      for (double v : x) m += v;
      return x.empty() ? NAN : m / static_cast<double>(x.size());
    };
    const ReplicaStats st = combine_replicas(F, se);
    r.stats = st;
    r.F = st.mean;
    r.se = st.sigma;
    r.se_autocorr = st.se_autocorr;
    r.se_replica = st.replica_backed() ? st.se_replica : NAN;
    r.scatter = st.replica_backed() ? st.scatter : NAN;
    r.block = mean(blk);
    r.wall = mean(wall);
    r.I = mean(I);
    r.delta_mean = mean(dm);
    r.delta_tau = mean(dtau);
    r.particles = mean(np);
    r.core_slope = mean(slope);
    const double own = std::max(st.replica_backed() ? st.scatter : 0.0, st.se_autocorr * std::sqrt(double(st.n)));
    r.cost_for_005 = r.wall * (own / 0.05) * (own / 0.05);
  }
  for (Row& r : rows) {
    const Row* ref = nullptr;
    for (const Row& q : rows)
      // cost and box: each dimension has its own reference; the others compare every row with the scene's
      if (q.v.reference && (q.v.dimension == r.v.dimension || (kind != "cost" && kind != "box"))) ref = &q;
    if (!ref || r.failed || ref->failed) continue;
    r.bias = r.F - ref->F;
    // nested windows share samples: Var(mean_A - mean_B) = se_A^2 - se_B^2 for A inside B
    r.bias_err = std::isnan(r.v.window) ? std::hypot(r.se, ref->se) : std::sqrt(std::max(0.0, r.se * r.se - ref->se * ref->se));
    if (&r == ref) r.bias = r.bias_err = 0.0;
  }

  const PointErrors errors = point_errors_from_name(scene.string("calibrate.point_errors"));
  const std::vector<FormLimit> limits = kind == "stabilizer_limit" ? form_limits(rows, errors) : std::vector<FormLimit>{};

  std::printf("\n  %-20s %-34s %8s %7s %8s %8s %6s %8s %7s %8s %9s %7s %6s\n", "dimension", "setting", "F_hat_l", "+- sig",
              "autocorr", "replicas", "used", "bias", "+-", "wall s", "s @ 0.05", "Delta", "slope");
  for (const Row& r : rows)
    std::printf("  %-20s %-34s %8.4f %7.4f %8.4f %8.4f %3zu/%-2zu %8.4f %7.4f %8.0f %9.0f %7.4f %6.3f%s%s\n", r.v.dimension.c_str(),
                r.v.setting.c_str(), r.F, r.se, r.se_autocorr, r.se_replica, r.used, r.runs.size(), r.bias, r.bias_err, r.wall,
                r.cost_for_005, r.delta_mean, r.core_slope, r.v.reference ? "  (reference)" : "",
                r.failed ? "  RUN FAILED (see its log.txt)" : r.quality_ok ? "" : "  some replicas FAIL quality checks");
  for (const FormLimit& f : limits) {
    std::printf("\n  %s form, %zu settings: F_hat_l(pull -> 0) = %.4f +- %.4f (slope %.3g +- %.2g per N s/m, chi2 = %.2f on %d "
                "dof, p = %.2g)\n", f.form.c_str(), f.rows, f.limit.limit, f.limit.limit_error, f.limit.slope,
                f.limit.slope_error, f.limit.chi2, f.limit.dof, f.limit.p_value);
    for (const Row& r : rows)
      if (r.v.dimension == f.form && !r.failed)
        std::printf("    %-34s  %+.2f sigma from the limit\n", r.v.setting.c_str(), f.limit.z_from_limit(r.F, pooled_sigma(rows, r, errors)));
  }
  if (limits.size() == 2)
    std::printf("  the two forms' limits differ by %.2f combined sigma (both reach the no-stabilizer limit where they agree)\n",
                (limits[0].limit.limit - limits[1].limit.limit) / std::hypot(limits[0].limit.limit_error, limits[1].limit.limit_error));
  write_tables(dir, kind, rows, pts, scene, limits);
  std::printf("\nresults: %s\n         %s\n", (dir / ("study_" + kind + ".h5")).string().c_str(),
              (dir / ("study_" + kind + ".csv")).string().c_str());
  return 0;
}

}  // namespace segflow::calibrate
