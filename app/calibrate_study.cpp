#include "app/calibrate_study.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "app/calibrate.hpp"
#include "dem/measure.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"

namespace fs = std::filesystem;

namespace segflow::app {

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
  std::size_t point = 0;  // index into the study's points
  double F = NAN, se = NAN, block = NAN, bias = NAN, bias_err = NAN, wall = NAN, I = NAN;
  bool quality_ok = false;
  bool failed = false;  // the DEM run did not finish (see its log.txt)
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
  const double Ks = s.real("dem.shear_stabilizer.gain"), Kr = s.real("dem.restoring_spring.stiffness");
  const double D = s.real("dem.box.depth"), gd = s.real("dem.flow.shear_rate");
  std::vector<Variant> v;
  v.push_back({"scene", "as the scene", 1.0, {}, true});
  for (double f : {0.25, 4.0}) v.push_back({"K_s", "K_s x " + g6(f), Ks * f, {"dem.shear_stabilizer.gain=" + g6(Ks * f)}, false});
  for (double f : {0.25, 4.0})
    v.push_back({"K_r", "K_r x " + g6(f), Kr * f, {"dem.restoring_spring.stiffness=" + g6(Kr * f)}, false});
  for (double f : {0.7, 1.3}) v.push_back({"depth", "bed depth x " + g6(f), D * f, {"dem.box.depth=" + g6(D * f)}, false});
  for (double f : {0.5, 2.0}) v.push_back({"shear_rate", "gammadot x " + g6(f), gd * f, {"dem.flow.shear_rate=" + g6(gd * f)}, false});
  // replicas (another random bed, nothing else changed): the run-to-run scatter every other row
  // must be read against, which a single run's autocorrelation error does not capture
  const auto seed = s.integer("dem.seed");
  for (std::int64_t k = 1; k <= 2; ++k)
    v.push_back({"seed", "seed " + std::to_string(seed + k), static_cast<double>(seed + k),
                 {"dem.seed=" + std::to_string(seed + k)}, false});
  return v;
}

SweepPoint point_for(const SceneOptions& base, const std::vector<std::string>& sets, const fs::path& dir) {
  SceneOptions o = base;
  o.overrides.insert(o.overrides.end(), sets.begin(), sets.end());
  o.overrides.push_back("calibrate.concentrations=[0.5]");
  std::vector<SweepPoint> pts = sweep_points(o, dir);
  if (pts.size() != 1)
    throw std::invalid_argument("--study runs one mixture: the scene's calibrate.size_ratios and calibrate.shear_rates "
                                "must hold at most one value each (or be absent)");
  return pts.front();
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
                  const std::vector<SweepPoint>& pts, const io::Scene& scene) {
  std::ostringstream csv;
  csv << "dimension,setting,value,reference,F_hat_l,se,block_std,bias,bias_error,wall_seconds,inertial_number,quality_ok,"
         "failed,point\n";
  std::vector<std::string> dim, set, point;
  std::vector<double> val, F, se, blk, bias, be, wall, I;
  std::vector<std::int64_t> ref, ok, failed;
  for (const Row& r : rows) {
    csv << r.v.dimension << ",\"" << r.v.setting << "\"," << g6(r.v.value) << "," << r.v.reference << "," << g6(r.F) << ","
        << g6(r.se) << "," << g6(r.block) << "," << g6(r.bias) << "," << g6(r.bias_err) << "," << g6(r.wall) << ","
        << g6(r.I) << "," << r.quality_ok << "," << r.failed << "," << pts[r.point].dir.filename().string() << "\n";
    dim.push_back(r.v.dimension);
    set.push_back(r.v.setting);
    point.push_back(pts[r.point].dir.filename().string());
    val.push_back(r.v.value);
    F.push_back(r.F);
    se.push_back(r.se);
    blk.push_back(r.block);
    bias.push_back(r.bias);
    be.push_back(r.bias_err);
    wall.push_back(r.wall);
    I.push_back(r.I);
    ref.push_back(r.v.reference);
    ok.push_back(r.quality_ok);
    failed.push_back(r.failed);
  }
  io::write_text_atomic(dir / ("study_" + kind + ".csv"), csv.str());
  io::H5Writer w(dir / ("study_" + kind + ".h5"));
  io::write_provenance(w, scene.resolved_toml(), command_line());
  w.write("/study/dimension", dim);
  w.write("/study/setting", set);
  w.write("/study/point", point);
  w.write("/study/value", val, "");
  w.write("/study/reference", ref, "1");
  w.write("/study/F_hat_l", F, "1");
  w.write("/study/sigma_l", se, "1");
  w.write("/study/block_std_l", blk, "1");
  w.write("/study/bias", bias, "1");
  w.write("/study/bias_error", be, "1");
  w.write("/study/wall_seconds", wall, "s");
  w.write("/study/inertial_number", I, "1");
  w.write("/study/quality_ok", ok, "1");
  w.write("/study/failed", failed, "1");
  w.attribute("/study", "kind", kind);
  w.commit();
}

}  // namespace

int run_study(const std::string& kind, const SceneOptions& opt, std::int64_t jobs) {
  if (kind != "cost" && kind != "independence")
    throw std::invalid_argument("--study " + kind + ": allowed are cost, independence");
  if (opt.scene_path.empty()) throw std::invalid_argument("segflow calibrate --study needs a scene file");
  const io::Scene scene = load_scene(opt);
  const fs::path dir = output_dir(opt, scene) / ("study_" + kind);
  const std::vector<Variant> variants = kind == "cost" ? cost_variants(scene) : independence_variants(scene);

  // distinct runs (variants that change nothing share the scene's own point)
  std::vector<SweepPoint> pts;
  std::vector<Row> rows;
  for (const Variant& v : variants) {
    const SweepPoint p = point_for(opt, v.sets, dir);
    std::size_t at = pts.size();
    for (std::size_t k = 0; k < pts.size(); ++k)
      if (pts[k].hash == p.hash) at = k;
    if (at == pts.size()) pts.push_back(p);
    Row r;
    r.v = v;
    r.point = at;
    rows.push_back(r);
  }
  const std::int64_t j = jobs > 0 ? jobs : scene.integer("calibrate.jobs");
  std::printf("segflow calibrate --study %s: %s at c_l = 0.5, %zu settings in %zu DEM runs, %lld at once\n", kind.c_str(),
              opt.scene_path.c_str(), rows.size(), pts.size(), static_cast<long long>(j));
  try {
    run_sweep_points(pts, j, scene.integer("calibrate.threads_per_point"));
  } catch (const std::runtime_error& e) {
    // a setting the DEM refuses (a box too narrow, say) is a row of the table, not the end of it
    std::printf("  WARNING: %s; their rows are marked failed\n", e.what());
  }

  const double start = scene.real("dem.run.average_start"), settle = scene.real("dem.run.settle_time");
  const double dt = scene.real("dem.run.sample_interval"), block = scene.real("dem.run.block_time");
  for (Row& r : rows) {
    const auto res = read_point(pts[r.point]);
    if (!res) {
      r.failed = true;
      continue;
    }
    r.quality_ok = res->quality_ok;
    r.I = res->inertial_number;
    if (std::isnan(r.v.window)) {
      r.F = res->F_hat_l;
      r.se = res->se_l;
      r.block = res->block_l;
      r.wall = res->wall_seconds;
    } else {
      const double long_shear = start + 2.0 * (scene.real("dem.run.shear_time") - start);
      dem::SeriesStats st;
      try {
        st = window_stats(point_result_file(pts[r.point]), start, r.v.window, dt, block);
      } catch (const std::runtime_error& e) {
        std::printf("  WARNING: %s: row marked failed\n", e.what());
        r.failed = true;
        continue;
      }
      r.F = st.mean;
      r.se = st.se;
      r.block = st.blocks >= 2 ? st.block_std : NAN;
      // the run's own rate times the simulated time this window needs
      r.wall = res->wall_seconds * (settle + start + r.v.window) / (settle + long_shear);
    }
  }
  for (Row& r : rows) {
    const Row* ref = nullptr;
    for (const Row& q : rows)
      if (q.v.reference && (q.v.dimension == r.v.dimension || kind == "independence")) ref = &q;
    if (!ref || r.failed || ref->failed) continue;
    r.bias = r.F - ref->F;
    // nested windows share samples: Var(mean_A - mean_B) = se_A^2 - se_B^2 for A inside B
    r.bias_err = std::isnan(r.v.window) ? std::hypot(r.se, ref->se) : std::sqrt(std::max(0.0, r.se * r.se - ref->se * ref->se));
    if (&r == ref) r.bias = r.bias_err = 0.0;
  }

  std::printf("\n  %-20s %-24s %10s %8s %9s %9s %8s %7s\n", "dimension", "setting", "F_hat_l", "+- se", "bias", "+-", "wall s", "I");
  for (const Row& r : rows)
    std::printf("  %-20s %-24s %10.4f %8.4f %9.4f %9.4f %8.0f %7.4f%s%s\n", r.v.dimension.c_str(), r.v.setting.c_str(), r.F,
                r.se, r.bias, r.bias_err, r.wall, r.I, r.v.reference ? "  (reference)" : "",
                r.failed ? "  RUN FAILED (see its log.txt)" : r.quality_ok ? "" : "  FAILS quality checks");
  write_tables(dir, kind, rows, pts, scene);
  std::printf("\nresults: %s\n         %s\n", (dir / ("study_" + kind + ".h5")).string().c_str(),
              (dir / ("study_" + kind + ".csv")).string().c_str());
  return kExitOk;
}

}  // namespace segflow::app
