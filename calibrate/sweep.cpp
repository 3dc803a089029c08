#include "calibrate/sweep.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <sstream>

#include "dem/scene_spec.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/scene_schema.hpp"

extern char** environ;

namespace segflow::calibrate {

namespace fs = std::filesystem;

namespace {

// FNV-1a, 64 bit: a stable content hash (std::hash is not stable across builds).
std::string fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

namespace {
// Particles times steps of a point's run; 1 (a negligible weight) where the DEM would refuse its
// scene, a study's row that fails at once.
double expected_work(const io::Scene& s) {
  try {
    const double work = dem::run_plan(dem::shear_cell_spec(s)).particle_steps();
    return work > 0.0 && std::isfinite(work) ? work : 1.0;
  } catch (const std::exception&) {
    return 1.0;
  }
}
}  // namespace

std::vector<SweepPoint> sweep_points(const io::SceneOptions& opt, const fs::path& out_dir, bool validate_dem) {
  const io::Scene base = io::load_scene(opt);
  const auto& cs = base.real_list("calibrate.concentrations");
  std::vector<double> Rs = base.real_list("calibrate.size_ratios");
  std::vector<double> gds = base.real_list("calibrate.shear_rates");
  if (Rs.empty()) Rs = {base.real("mixture.size_ratio")};
  if (gds.empty()) gds = {base.real("dem.flow.shear_rate")};
  const std::int64_t replicas = base.integer("calibrate.replicas"), seed0 = base.integer("dem.seed");
  if (seed0 + replicas - 1 > 2147483647)
    throw base.error("calibrate.replicas", "seeds dem.seed ... dem.seed + replicas - 1 run past 2147483647");
  // The dilute end in its own box: both keys or neither.
  const bool dilute = base.has("calibrate.dilute_below");
  if (dilute != base.has("calibrate.dilute_box"))
    throw base.error(dilute ? "calibrate.dilute_below" : "calibrate.dilute_box",
                     std::string("needs ") + (dilute ? "calibrate.dilute_box" : "calibrate.dilute_below") +
                         " too (which mixtures run in which box)");
  std::vector<double> dilute_box;
  double dilute_below = 0.0;
  if (dilute) {
    dilute_box = base.real_list("calibrate.dilute_box");
    dilute_below = base.real("calibrate.dilute_below");
    if (dilute_box.size() != 3)
      throw base.error("calibrate.dilute_box", "needs three numbers: length, width and depth in d_l (it has " +
                                                   std::to_string(dilute_box.size()) + ")");
  }
  std::vector<SweepPoint> pts;
  for (double R : Rs)
    for (double gd : gds)
      for (double c : cs)
        for (std::int64_t k = 0; k < replicas; ++k) {
          io::SceneOptions o = opt;
          o.overrides.push_back("mixture.size_ratio=" + fmt(R));
          o.overrides.push_back("dem.flow.shear_rate=" + fmt(gd));
          o.overrides.push_back("dem.c_l=" + fmt(c));
          o.overrides.push_back("dem.seed=" + std::to_string(seed0 + k));
          if (dilute && c < dilute_below) {
            o.overrides.push_back("dem.box.length=" + fmt(dilute_box[0]));
            o.overrides.push_back("dem.box.width=" + fmt(dilute_box[1]));
            o.overrides.push_back("dem.box.depth=" + fmt(dilute_box[2]));
          }
          const io::Scene s = io::load_scene(o);
          // before any run starts; a spring released at shear onset measures no force
          if (validate_dem && dem::shear_cell_spec(s).release_spring_at_shear)
            throw s.error("dem.restoring_spring.acts", "is \"prepare\": the force meter needs the spring during "
                                                       "shear (\"always\"); this scene is for free segregation");
          SweepPoint p;
          p.size_ratio = R;
          p.shear_rate = gd;
          p.c_l = c;
          p.replica = k;
          p.seed = seed0 + k;
          p.window_start = s.real("dem.run.average_start");
          p.box_length = s.real("dem.box.length");
          p.box_width = s.real("dem.box.width");
          p.box_depth = s.real("dem.box.depth");
          p.scene_text = s.resolved_toml();
          p.hash = point_hash(p.scene_text);
          p.work = expected_work(s);
          p.dir = out_dir / "points" /
                  ("R" + fmt(R) + "_gd" + fmt(gd) + "_c" + fmt(c) + "_seed" + std::to_string(p.seed) + "_" +
                   p.hash.substr(0, 12));
          pts.push_back(std::move(p));
        }
  return pts;
}

std::string point_hash(const std::string& resolved_scene) { return fnv1a(dem::run_physics_text(resolved_scene)); }

fs::path point_result_file(const SweepPoint& p) { return p.dir / "dem_run.h5"; }

std::optional<PointResult> read_point(const SweepPoint& p) {
  const fs::path f = point_result_file(p);
  if (!fs::exists(f)) return std::nullopt;
  try {
    io::H5Reader r(f);
    PointResult out;
    auto A = [&](const char* name) { return r.attribute_double("/results", name); };
    out.c_l = A("c_l");
    out.F_hat_l = A("F_hat_l");
    out.F_hat_s = A("F_hat_s");
    out.se_l = A("F_hat_l_se");
    out.se_s = A("F_hat_s_se");
    out.block_l = A("F_hat_l_block_std");
    out.block_s = A("F_hat_s_block_std");
    out.sum_rule_residual = A("sum_rule_residual");
    out.inertial_number = A("inertial_number");
    out.solid_fraction = A("solid_fraction");
    out.wall_seconds = A("wall_seconds");
    out.quality_ok = r.attribute_int("/quality", "all_ok") == 1;
    out.other_checks_ok = out.quality_ok;
    if (r.has_attribute("/quality", "slope_ok"))
      out.other_checks_ok = r.attribute_int("/quality", "slope_ok") == 1 && r.attribute_int("/quality", "delta_ok") == 1 &&
                            r.attribute_int("/quality", "lid_ok") == 1;
    // the force meter's series over the averaging window; by the sum rule N_l F_res,l = -N_s F_res,s
    // either species' series gives the same z
    if (r.exists("/series/time")) {
      const std::vector<double> t = r.doubles("/series/time");
      const std::vector<double> F = r.doubles(out.c_l > 0.0 ? "/series/F_res_l" : "/series/F_res_s");
      std::vector<double> window;
      for (std::size_t k = 0; k < t.size() && k < F.size(); ++k)
        if (t[k] >= p.window_start - 1e-12) window.push_back(F[k]);  // as the DEM: from average_start on
      out.stationarity_z = half_window_z(window);
    }
    if (r.has_attribute("/results", "delta_mean_over_d_l")) out.delta_mean = A("delta_mean_over_d_l");
    if (r.has_attribute("/results", "delta_tau_int_seconds")) out.delta_tau = A("delta_tau_int_seconds");
    if (r.exists("/profiles/z")) {
      out.z = r.doubles("/profiles/z");
      out.u = r.doubles("/profiles/u");
      out.phi = r.doubles("/profiles/solid_fraction");
      out.c_profile = r.doubles("/profiles/c_l");
      out.pressure = r.doubles("/profiles/pressure");
    }
    return out;
  } catch (const io::H5Error&) {
    return std::nullopt;  // a foreign or damaged file is rerun, not trusted
  }
}

std::vector<MeasuredPoint> measured_points(const std::vector<SweepPoint>& pts,
                                           const std::vector<std::optional<PointResult>>& results, PointErrors errors) {
  std::vector<MeasuredPoint> out;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const SweepPoint& p = pts[k];
    auto it = std::find_if(out.begin(), out.end(), [&](const MeasuredPoint& m) {
      return m.size_ratio == p.size_ratio && m.shear_rate == p.shear_rate && m.c_target == p.c_l;
    });
    if (it == out.end()) {
      MeasuredPoint m;
      m.size_ratio = p.size_ratio;
      m.shear_rate = p.shear_rate;
      m.c_target = p.c_l;
      out.push_back(m);
      it = out.end() - 1;
    }
    it->run_index.push_back(k);
  }
  // a run's own error: the autocorrelation one, or its block std where that could not be estimated
  auto own_error = [](double se, double block) { return std::isfinite(se) && se > 0.0 ? se : block; };
  for (MeasuredPoint& m : out) {
    std::vector<double> Fl, sl, Fs, ss;
    std::vector<std::int64_t> seeds;
    std::vector<double> bed_c;
    double c = 0.0, blk = 0.0, I = 0.0, phi = 0.0;
    for (std::size_t k : m.run_index) {
      ++m.runs;
      const auto& r = results[k];
      if (!r) continue;
      if (std::isfinite(r->wall_seconds)) m.wall_seconds += r->wall_seconds;
      const double el = own_error(r->se_l, r->block_l), es = own_error(r->se_s, r->block_s);
      // a species present in the bed needs a finite force and a positive error to count
      const bool l_ok = !(r->c_l > 0.0) || (std::isfinite(r->F_hat_l) && el > 0.0);
      const bool s_ok = !(r->c_l < 1.0) || (std::isfinite(r->F_hat_s) && es > 0.0);
      if (!r->accepted() || !l_ok || !s_ok) continue;
      ++m.runs_used;
      Fl.push_back(r->F_hat_l);
      sl.push_back(el);
      Fs.push_back(r->F_hat_s);
      ss.push_back(es);
      seeds.push_back(pts[k].seed);
      bed_c.push_back(r->c_l);
      c += r->c_l;
      blk += r->block_l;
      I += r->inertial_number;
      phi += r->solid_fraction;
      m.sum_rule_residual = std::max(m.sum_rule_residual, r->sum_rule_residual);
    }
    // a point the sweep asked replicas of needs two that passed: one run's own error understates
    // the run-to-run scatter (2-4x in the quick box), and would weigh the point far too much
    if (m.runs_used == 0 || (m.runs >= 2 && m.runs_used < 2)) {
      m.runs_used = 0;
      m.sum_rule_residual = NAN;
      continue;
    }
    const double n = static_cast<double>(m.runs_used);
    m.c_l = c / n;
    m.block_l = blk / n;
    m.inertial_number = I / n;
    m.solid_fraction = phi / n;
    // a species absent from the bed (c_l = 0 or 1) has no force to average
    const bool has_l = m.c_l > 0.0 && std::all_of(Fl.begin(), Fl.end(), [](double v) { return std::isfinite(v); });
    const bool has_s = m.c_l < 1.0 && std::all_of(Fs.begin(), Fs.end(), [](double v) { return std::isfinite(v); });
    if (has_l) {
      m.large = combine_replicas(Fl, sl);
      m.beds_l = {m.c_l, Fl, sl, seeds, bed_c};
    }
    if (has_s) {
      m.small = combine_replicas(Fs, ss);
      m.beds_s = {m.c_l, Fs, ss, seeds, bed_c};
    }
  }
  // one error scale per fit: the usable mixtures of one size ratio and shear rate
  std::map<std::pair<double, double>, std::pair<std::vector<const ReplicaStats*>, std::vector<const ReplicaStats*>>> fit;
  for (const MeasuredPoint& m : out)
    if (m.usable()) {
      auto& [l, s] = fit[{m.size_ratio, m.shear_rate}];
      l.push_back(&m.large);
      s.push_back(&m.small);
    }
  std::map<std::pair<double, double>, std::pair<PooledScale, PooledScale>> scale;
  for (const auto& [key, lists] : fit) scale[key] = {pooled_error_scale(lists.first, errors), pooled_error_scale(lists.second, errors)};
  for (MeasuredPoint& m : out) {
    const auto it = scale.find({m.size_ratio, m.shear_rate});
    if (it == scale.end()) continue;
    m.scale_l = it->second.first;
    m.scale_s = it->second.second;
  }
  for (MeasuredPoint& m : out) {
    if (!m.usable()) continue;
    apply_pooled_scale(m.large, m.scale_l);
    apply_pooled_scale(m.small, m.scale_s);
  }
  return out;
}

std::vector<RunGroupStationarity> judge_runs(const std::vector<SweepPoint>& pts,
                                             std::vector<std::optional<PointResult>>& results) {
  std::vector<RunGroupStationarity> groups;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const bool seen = std::any_of(groups.begin(), groups.end(), [&](const RunGroupStationarity& g) {
      return g.size_ratio == pts[k].size_ratio && g.shear_rate == pts[k].shear_rate;
    });
    if (seen) continue;
    RunGroupStationarity g;
    g.size_ratio = pts[k].size_ratio;
    g.shear_rate = pts[k].shear_rate;
    std::vector<std::size_t> members;
    std::vector<double> z;
    for (std::size_t q = 0; q < pts.size(); ++q)
      if (pts[q].size_ratio == g.size_ratio && pts[q].shear_rate == g.shear_rate && results[q]) {
        members.push_back(q);
        // a run that failed another check is no sample of a good run's z
        z.push_back(results[q]->other_checks_ok ? results[q]->stationarity_z : NAN);
      }
    g.verdict = judge_stationarity(z);
    for (std::size_t j = 0; j < members.size(); ++j) {
      PointResult& r = *results[members[j]];
      r.stationarity_scale = g.verdict.runs[j].scale;
      // a file without the series (older) keeps its own verdict
      r.stationary = std::isfinite(r.stationarity_z) ? g.verdict.runs[j].stationary : r.quality_ok;
    }
    groups.push_back(std::move(g));
  }
  return groups;
}

std::vector<closures::ForcePoint> force_points(const std::vector<MeasuredPoint>& points) {
  std::vector<closures::ForcePoint> pts;
  for (const MeasuredPoint& m : points) {
    if (!m.usable()) continue;
    if (m.large.n > 0 && m.large.sigma > 0.0) pts.push_back({closures::Species::large, m.c_l, m.large.mean, m.large.sigma});
    if (m.small.n > 0 && m.small.sigma > 0.0) pts.push_back({closures::Species::small, m.c_l, m.small.mean, m.small.sigma});
  }
  return pts;
}

namespace {

// Starts `segflow dem` for one point, its output in the point's folder; returns the pid.
pid_t start_point(const SweepPoint& p, std::int64_t threads) {
  fs::create_directories(p.dir);
  io::write_text_atomic(p.dir / "scene.toml", p.scene_text);
  const std::string exe = io::self_executable(), scene = (p.dir / "scene.toml").string(), out = p.dir.string();
  const std::string log = (p.dir / "log.txt").string(), th = std::to_string(threads);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  std::vector<std::string> args = {exe, "dem", scene, "-o", out, "--threads", th};
  // a point killed mid-run (a stopped sweep) continues from its checkpoint instead of restarting,
  // and its log keeps the first part
  const bool resume = fs::exists(p.dir / "dem_checkpoint.h5");
  if (resume) args.push_back("--resume");
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | (resume ? O_APPEND : O_TRUNC), 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + exe + " for point " + p.dir.string());
  return pid;
}

}  // namespace

double sweep_time_remaining(const SweepClock& c, std::size_t jobs) {
  if (!(c.finished_work > 0.0) || !(c.finished_seconds > 0.0) || jobs == 0) return 0.0;
  const double rate = c.finished_work / c.finished_seconds;
  std::vector<double> free_at(std::max(jobs, c.running_work.size()), 0.0);
  for (std::size_t k = 0; k < c.running_work.size(); ++k)
    free_at[k] = std::max(0.0, c.running_work[k] / rate - c.running_elapsed[k]);
  for (double w : c.queued_work) *std::min_element(free_at.begin(), free_at.end()) += w / rate;
  return *std::max_element(free_at.begin(), free_at.end());
}

void run_sweep_points(const std::vector<SweepPoint>& pts, std::int64_t jobs, std::int64_t threads) {
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (read_point(pts[k]))
      std::printf("  run %zu/%zu  R = %g  gammadot = %g  c_l = %g  seed %lld: done before (same scene), skipped\n", k + 1,
                  pts.size(), pts[k].size_ratio, pts[k].shear_rate, pts[k].c_l, static_cast<long long>(pts[k].seed));
    else todo.push_back(k);
  }
  std::fflush(stdout);
  std::map<pid_t, std::size_t> running;
  std::map<pid_t, std::chrono::steady_clock::time_point> started;
  std::vector<std::string> failed;
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  std::size_t next = 0, finished = 0;
  SweepClock clock;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<std::int64_t>(running.size()) < jobs) {
      const std::size_t k = todo[next++];
      const pid_t pid = start_point(pts[k], threads);
      running[pid] = k;
      started[pid] = std::chrono::steady_clock::now();
      std::printf("  run %zu/%zu  R = %g  gammadot = %g  c_l = %g  seed %lld: running (log: %s)\n", k + 1, pts.size(),
                  pts[k].size_ratio, pts[k].shear_rate, pts[k].c_l, static_cast<long long>(pts[k].seed),
                  (pts[k].dir / "log.txt").string().c_str());
      std::fflush(stdout);
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t k = it->second;
    running.erase(it);
    ++finished;
    const double wall = seconds_since(t0);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (ok) {  // a failed run's duration says nothing of the rate
      clock.finished_work += pts[k].work;
      clock.finished_seconds += seconds_since(started[pid]);
    }
    started.erase(pid);
    clock.running_work.clear();
    clock.running_elapsed.clear();
    for (const auto& [p, kk] : running) {
      clock.running_work.push_back(pts[kk].work);
      clock.running_elapsed.push_back(seconds_since(started[p]));
    }
    clock.queued_work.clear();
    for (std::size_t q = next; q < todo.size(); ++q) clock.queued_work.push_back(pts[todo[q]].work);
    const double eta = sweep_time_remaining(clock, static_cast<std::size_t>(jobs));
    const auto r = read_point(pts[k]);
    if (ok && r) {
      std::printf("  run %zu/%zu  c_l = %.3f  seed %lld: F_hat_l = %.4f +- %.4f, F_hat_s = %.4f +- %.4f (this run's own "
                  "error)%s  [%zu/%zu new runs, %.0f s, ETA %.0f s]\n",
                  k + 1, pts.size(), r->c_l, static_cast<long long>(pts[k].seed), r->F_hat_l, r->se_l, r->F_hat_s, r->se_s,
                  r->quality_ok ? "" : "  (FAILS quality checks)", finished, todo.size(), wall, eta);
    } else {
      failed.push_back(pts[k].dir.string());
      std::printf("  run %zu/%zu: FAILED (see %s)\n", k + 1, pts.size(), (pts[k].dir / "log.txt").string().c_str());
    }
    std::fflush(stdout);
  }
  if (!failed.empty())
    throw std::runtime_error(std::to_string(failed.size()) + " run(s) failed; fix and rerun (finished runs are kept)");
}

}  // namespace segflow::calibrate
