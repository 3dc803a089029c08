// The calibration stage: run the sweep's DEM points (skipping those already done for the same
// scene content), then fit the closures of physics.md section 3 to the points and write
// calibration.h5 and closure.toml.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "calibrate/calibration.hpp"
#include "calibrate/mpi_session.hpp"
#include "calibrate/study.hpp"
#include "calibrate/sweep.hpp"
#include "closures/intruder.hpp"
#include "io/shell_word.hpp"
#include "io/atomic_file.hpp"
#include "io/closure_io.hpp"
#include "io/h5.hpp"
#include "io/scene_options.hpp"
#include "io/version.hpp"

namespace segflow::calibrate {

namespace fs = std::filesystem;
using closures::FitResult;
using closures::FitSpecies;
using closures::Model;

namespace {

// What a point's sigma is, as calibrate.point_errors forms it (calibrate/replicas.hpp).
std::string sigma_definition(const io::Scene& scene) {
  const bool own = point_errors_from_name(scene.string("calibrate.point_errors")) == PointErrors::pooled_or_own;
  return std::string(own ? "sigma = max(sigma_autocorr, sigma_pooled, sigma_replica)" : "sigma = max(sigma_autocorr, sigma_pooled)") +
         ": sigma_autocorr = sqrt(sum se_k^2)/n of the runs' autocorrelation errors; sigma_pooled = t_nu(0.8413) k "
         "sigma_autocorr, k^2 the replicas' variance over n sigma_autocorr^2 pooled over the mixtures of this size ratio "
         "(nu degrees of freedom, error_scale; calibrate/replicas.hpp); sigma_replica = t_{n-1}(0.8413) std/sqrt(n) of "
         "this mixture's run means alone" +
         (own ? std::string(" (a floor: a mixture that scatters more than the pool keeps its own error)")
              : std::string(" (shown, not used; calibrate.point_errors = pooled)"));
}

// The points as a table anyone can open: one row per mixture, both errors behind sigma, with the
// provenance and the scene that made them in '#' comment lines.
void write_points_csv(const fs::path& file, const io::Scene& scene, const std::vector<MeasuredPoint>& measured) {
  std::ostringstream o;
  o << "# segflow calibration points, segflow " << segflow::version() << " (" << segflow::git_revision() << "), command: "
    << io::command_line()
    << "\n# " << sigma_definition(scene) << "; empty: no value\n";
  std::istringstream sc(scene.resolved_toml());
  for (std::string line; std::getline(sc, line);) o << "# scene: " << line << "\n";
  o << "size_ratio,shear_rate,c_l,F_hat_l,sigma_l,sigma_autocorr_l,sigma_replica_l,F_hat_s,sigma_s,sigma_autocorr_s,"
       "sigma_replica_s,replicas,replicas_used,inertial_number,wall_seconds,sigma_pooled_l,sigma_pooled_s,error_scale,"
       "error_scale_dof\n";
  auto v = [](bool has, double x) {
    if (!has || !std::isfinite(x)) return std::string();
    char b[32];
    std::snprintf(b, sizeof b, "%.8g", x);
    return std::string(b);
  };
  for (const MeasuredPoint& m : measured) {
    const bool hl = m.usable() && m.large.n > 0, hs = m.usable() && m.small.n > 0;
    o << v(true, m.size_ratio) << "," << v(true, m.shear_rate) << "," << v(true, m.usable() ? m.c_l : m.c_target) << ","
      << v(hl, m.large.mean) << "," << v(hl, m.large.sigma) << "," << v(hl, m.large.se_autocorr) << ","
      << v(hl && m.large.replica_backed(), m.large.se_replica) << "," << v(hs, m.small.mean) << "," << v(hs, m.small.sigma)
      << "," << v(hs, m.small.se_autocorr) << "," << v(hs && m.small.replica_backed(), m.small.se_replica) << ","
      << m.runs << "," << m.runs_used << "," << v(m.usable(), m.inertial_number) << "," << v(true, m.wall_seconds) << ","
      << v(hl, m.large.se_pooled) << "," << v(hs, m.small.se_pooled) << ","
      << v(m.scale_l.dof > 0 || m.scale_s.dof > 0, m.scale_l.dof > 0 ? m.scale_l.k : m.scale_s.k) << ","
      << std::max(m.scale_l.dof, m.scale_s.dof) << "\n";
  }
  io::write_text_atomic(file, o.str());
}

// The group of one size ratio under root, e.g. /fits/R2.
std::string per_R(const char* root, double R) {
  char b[64];
  std::snprintf(b, sizeof b, "%s/R%g", root, R);
  return b;
}

// What the coverage checks of one size ratio's tanh fit found (calibrate/coverage.hpp).
struct SeedGroupCheck {
  std::size_t group = 0;    // seeds per calibration
  double partitions = 0.0;  // how many partitions the pool's seeds have
  SeedGroupCoverage measured;
  SplitFitCoverage if_right;
};
struct FitCoverage {
  std::vector<HeldOutScatter> held_out;
  std::optional<SplitFitCoverage> split, split_if_right;
  std::vector<SeedGroupCheck> seed_groups;
};

// The seed-group check's sampling: partitions drawn where a pool has more than
// kAllPartitions, and synthetic pools for its reference.
constexpr int kRandomPartitions = 2000;
constexpr int kSeedGroupNullPools = 20;

void write_calibration(const fs::path& dir, const io::Scene& scene, const std::vector<SweepPoint>& pts,
                       const std::vector<std::optional<PointResult>>& runs, const std::vector<MeasuredPoint>& measured,
                       const std::map<double, std::vector<FitResult>>& fits,
                       const std::map<double, FitCoverage>& coverage) {
  io::H5Writer w(dir / "calibration.h5");
  io::write_provenance(w, scene.resolved_toml(), io::command_line());
  // /runs: every DEM run as it came out (one bed each)
  {
    std::vector<double> c, R, gd, Fl, sl, Fs, ss, wall, dmean, dtau, zst, kst, bl, bw, bd;
    std::vector<std::int64_t> seed, ok, own_ok, mixture;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const PointResult r = runs[k].value_or(PointResult{});
      c.push_back(r.c_l);
      R.push_back(pts[k].size_ratio);
      gd.push_back(pts[k].shear_rate);
      bl.push_back(pts[k].box_length);
      bw.push_back(pts[k].box_width);
      bd.push_back(pts[k].box_depth);
      Fl.push_back(r.F_hat_l);
      sl.push_back(r.se_l);
      Fs.push_back(r.F_hat_s);
      ss.push_back(r.se_s);
      wall.push_back(r.wall_seconds);
      dmean.push_back(r.delta_mean);
      dtau.push_back(r.delta_tau);
      seed.push_back(pts[k].seed);
      zst.push_back(r.stationarity_z);
      kst.push_back(r.stationarity_scale);
      ok.push_back(r.accepted());
      own_ok.push_back(r.quality_ok);
      std::int64_t at = -1;
      for (std::size_t m = 0; m < measured.size(); ++m)
        for (std::size_t q : measured[m].run_index)
          if (q == k) at = static_cast<std::int64_t>(m);
      mixture.push_back(at);
    }
    w.write("/runs/c_l", c, "1");
    w.write("/runs/size_ratio", R, "1");
    w.write("/runs/shear_rate", gd, "1/s");
    w.write("/runs/seed", seed, "1");
    w.write("/runs/box_length", bl, "d_l");
    w.write("/runs/box_width", bw, "d_l");
    w.write("/runs/box_depth", bd, "d_l");
    w.write("/runs/point", mixture, "1");
    w.write("/runs/F_hat_l", Fl, "1");
    w.write("/runs/sigma_autocorr_l", sl, "1");
    w.write("/runs/F_hat_s", Fs, "1");
    w.write("/runs/sigma_autocorr_s", ss, "1");
    w.write("/runs/delta_mean_over_d_l", dmean, "1");
    w.write("/runs/delta_tau_int", dtau, "s");
    w.write("/runs/wall_seconds", wall, "s");
    w.write("/runs/stationarity_z", zst, "1");
    w.write("/runs/stationarity_scale", kst, "1");
    w.write("/runs/quality_ok", ok, "1");
    w.write("/runs/own_quality_ok", own_ok, "1");
    w.attribute("/runs", "quality_ok_definition",
                std::string("core slope, Delta at the window start and lid checks passed, and |stationarity_z| <= 3 "
                            "stationarity_scale (the other runs' rms z at this size ratio); own_quality_ok: the run's "
                            "own verdict, stationarity against its own autocorrelation errors"));
  }
  // /points: each mixture from its replicas (calibrate/replicas.hpp); sigma_* is what the fits use
  std::vector<double> c, R, gd, Fl, sl, sal, srl, spl, Fs, ss, sas, srs, sps, kl, ks, bl, sum, I, phi, wall;
  std::vector<std::int64_t> ok, nrun, nused;
  auto nan_if = [](bool has, double v) { return has ? v : NAN; };
  for (std::size_t m = 0; m < measured.size(); ++m) {
    const MeasuredPoint& p = measured[m];
    const bool hl = p.large.n > 0, hs = p.small.n > 0;
    c.push_back(p.usable() ? p.c_l : p.c_target);
    R.push_back(p.size_ratio);
    gd.push_back(p.shear_rate);
    Fl.push_back(nan_if(hl, p.large.mean));
    sl.push_back(nan_if(hl, p.large.sigma));
    sal.push_back(nan_if(hl, p.large.se_autocorr));
    srl.push_back(nan_if(hl && p.large.replica_backed(), p.large.se_replica));
    spl.push_back(nan_if(hl, p.large.se_pooled));
    kl.push_back(nan_if(p.scale_l.dof > 0, p.scale_l.k));
    Fs.push_back(nan_if(hs, p.small.mean));
    ss.push_back(nan_if(hs, p.small.sigma));
    sas.push_back(nan_if(hs, p.small.se_autocorr));
    srs.push_back(nan_if(hs && p.small.replica_backed(), p.small.se_replica));
    sps.push_back(nan_if(hs, p.small.se_pooled));
    ks.push_back(nan_if(p.scale_s.dof > 0, p.scale_s.k));
    bl.push_back(p.block_l);
    sum.push_back(p.sum_rule_residual);
    I.push_back(p.inertial_number);
    phi.push_back(p.solid_fraction);
    wall.push_back(p.wall_seconds);
    ok.push_back(p.usable());
    nrun.push_back(static_cast<std::int64_t>(p.runs));
    nused.push_back(static_cast<std::int64_t>(p.runs_used));
    // the profiles of the mixture's first run that passed its checks
    for (std::size_t k : p.run_index) {
      const auto& r = runs[k];
      if (!r || !r->accepted() || r->z.empty()) continue;
      const std::string g = "/points/profiles/" + std::to_string(m);
      w.write(g + "/z", r->z, "m");
      w.write(g + "/u", r->u, "m/s");
      w.write(g + "/solid_fraction", r->phi, "1");
      w.write(g + "/c_l", r->c_profile, "1");
      w.write(g + "/pressure", r->pressure, "Pa");
      break;
    }
  }
  w.write("/points/c_l", c, "1");
  w.write("/points/size_ratio", R, "1");
  w.write("/points/shear_rate", gd, "1/s");
  w.write("/points/F_hat_l", Fl, "1");
  w.write("/points/sigma_l", sl, "1");
  w.write("/points/sigma_autocorr_l", sal, "1");
  w.write("/points/sigma_replica_l", srl, "1");
  w.write("/points/sigma_pooled_l", spl, "1");
  w.write("/points/error_scale_l", kl, "1");
  w.write("/points/F_hat_s", Fs, "1");
  w.write("/points/sigma_s", ss, "1");
  w.write("/points/sigma_autocorr_s", sas, "1");
  w.write("/points/sigma_replica_s", srs, "1");
  w.write("/points/sigma_pooled_s", sps, "1");
  w.write("/points/error_scale_s", ks, "1");
  w.write("/points/block_std_l", bl, "1");
  w.write("/points/sum_rule_residual", sum, "1");
  w.write("/points/inertial_number", I, "1");
  w.write("/points/solid_fraction", phi, "1");
  w.write("/points/wall_seconds", wall, "s");
  w.write("/points/quality_ok", ok, "1");
  w.write("/points/replicas", nrun, "1");
  w.write("/points/replicas_used", nused, "1");
  write_points_csv(dir / "calibration_points.csv", scene, measured);
  w.attribute("/points", "sigma_definition", sigma_definition(scene));
  for (const auto& [Rv, list] : fits) {
    const std::string gname = per_R("/fits", Rv);
    for (const FitResult& f : list) {
      const std::string g = gname + "/" + f.closure.name() + "_" + closures::fit_species_name(f.species);
      w.group(g);
      for (std::size_t j = 0; j < f.values.size(); ++j) {
        w.attribute(g, f.names[j], f.values[j]);
        w.attribute(g, f.names[j] + "_error", f.errors[j]);
      }
      w.attribute(g, "reduced_chi2", f.reduced_chi2);
      w.attribute(g, "chi2_p_value", f.p_value);
      w.attribute(g, "error_scale", f.error_scale);
      w.attribute(g, "points", static_cast<std::int64_t>(f.points.size()));
      w.write(g + "/residuals", f.residuals, "1");
      // The full covariance: c_crit's error needs the F_l0-F_s0 correlation, not just the errors.
      w.write(g + "/covariance", f.covariance, "1", {f.values.size(), f.values.size()});
    }
  }
  for (const auto& [Rv, cov] : coverage) {
    const std::string g = per_R("/coverage", Rv);
    w.group(g);
    if (!cov.held_out.empty()) {
      std::vector<double> cs, z2, lo, hi;
      std::vector<std::int64_t> beds;
      for (const HeldOutScatter& h : cov.held_out) {
        cs.push_back(h.c_l);
        beds.push_back(static_cast<std::int64_t>(h.beds));
        z2.push_back(h.mean_z2);
        lo.push_back(h.lo);
        hi.push_back(h.hi);
      }
      w.write(g + "/c_l", cs, "1");
      w.write(g + "/beds", beds, "1");
      w.write(g + "/mean_z2_l", z2, "1");
      w.write(g + "/range_lo", lo, "1");
      w.write(g + "/range_hi", hi, "1");
      w.attribute(g, "definition",
                  std::string("each bed held out of the error model in turn: z = (F_j - mean of the others) / "
                              "(sigma_bed sqrt(1 + 1/(n - 1))), sigma_bed the mixture's bed scatter as the error model "
                              "states it from everything but bed j; mean_z2 ~ 1 where the model is right, range_lo/hi "
                              "its central 95 % from Monte Carlo pools drawn from the model (calibrate/coverage.hpp)"));
    }
    if (cov.split) {
      for (std::size_t k = 0; k < cov.split->names.size(); ++k) {
        w.attribute(g, "split_rms_z_" + cov.split->names[k], cov.split->rms_z[k]);
        w.attribute(g, "split_share_beyond_2_" + cov.split->names[k], cov.split->share_beyond_2[k]);
      }
      w.attribute(g, "splits", static_cast<std::int64_t>(cov.split->splits));
    }
    if (cov.split_if_right)
      for (std::size_t k = 0; k < cov.split_if_right->names.size(); ++k) {
        w.attribute(g, "split_rms_z_if_right_" + cov.split_if_right->names[k], cov.split_if_right->rms_z[k]);
        w.attribute(g, "split_rms_z_if_right_spread_" + cov.split_if_right->names[k],
                    cov.split_if_right->rms_z_spread[k]);
      }
    if (!cov.seed_groups.empty() && !cov.seed_groups.front().measured.pairs.names.empty()) {
      // one row per group size: the disjoint seed-group calibrations against their stated errors
      const std::string sg = g + "/seed_groups";
      std::vector<std::int64_t> group, pairs, taken, all, not_fitted;
      std::vector<double> partitions;
      for (const SeedGroupCheck& row : cov.seed_groups) {
        group.push_back(static_cast<std::int64_t>(row.group));
        pairs.push_back(row.measured.pairs.splits);
        taken.push_back(row.measured.partitions);
        all.push_back(row.measured.all_partitions ? 1 : 0);
        not_fitted.push_back(row.measured.groups_not_fitted);
        partitions.push_back(row.partitions);
      }
      w.write(sg + "/group", group, "1");
      w.write(sg + "/pairs", pairs, "1");
      w.write(sg + "/partitions_taken", taken, "1");
      w.write(sg + "/all_partitions", all, "1");
      w.write(sg + "/partitions_possible", partitions, "1");
      w.write(sg + "/groups_not_fitted", not_fitted, "1");
      const std::vector<std::string>& names = cov.seed_groups.front().measured.pairs.names;
      for (std::size_t k = 0; k < names.size(); ++k) {
        std::vector<double> rms, beyond, mx, blocks, rms_right, spread, beyond_right;
        for (const SeedGroupCheck& row : cov.seed_groups) {
          const SplitFitCoverage& m = row.measured.pairs;
          rms.push_back(m.rms_z[k]);
          beyond.push_back(m.share_beyond_2[k]);
          mx.push_back(m.max_abs_z[k]);
          blocks.push_back(row.measured.z_seed_blocks.empty() ? NAN : row.measured.z_seed_blocks[k]);
          rms_right.push_back(row.if_right.rms_z.empty() ? NAN : row.if_right.rms_z[k]);
          spread.push_back(row.if_right.rms_z_spread.empty() ? NAN : row.if_right.rms_z_spread[k]);
          beyond_right.push_back(row.if_right.share_beyond_2.empty() ? NAN : row.if_right.share_beyond_2[k]);
        }
        w.write(sg + "/rms_z_" + names[k], rms, "1");
        w.write(sg + "/share_beyond_2_" + names[k], beyond, "1");
        w.write(sg + "/max_abs_z_" + names[k], mx, "1");
        w.write(sg + "/z_seed_blocks_" + names[k], blocks, "1");
        w.write(sg + "/rms_z_if_right_" + names[k], rms_right, "1");
        w.write(sg + "/rms_z_if_right_spread_" + names[k], spread, "1");
        w.write(sg + "/share_beyond_2_if_right_" + names[k], beyond_right, "1");
      }
      w.attribute(sg, "definition",
                  std::string("the pool's seeds partitioned into disjoint groups of `group` seeds (every partition, "
                              "else partitions_taken at random), each group calibrated on its own, every pair of "
                              "groups of a partition compared: z = (p_A - p_B) / sqrt(sigma_A^2 + sigma_B^2); rms z ~ "
                              "the if_right value (synthetic pools drawn from the fit, the same partitions) where the "
                              "stated errors cover a rerun; z_seed_blocks: the largest-|z| pair of the partition into "
                              "consecutive blocks of the sorted seeds (what dem.seed = 1, 4, 7 makes); the checks reuse "
                              "the pool's beds, they are not independent reruns "
                              "(calibrate/coverage.hpp)"));
    }
  }
  w.commit();
}

// The fit's errors against disjoint halves of the beds, where every mixture has four or more,
// beside what the same procedure gives on synthetic pools drawn from the fit and its error scale.
std::optional<SplitFitCoverage> report_split_coverage(const std::vector<MixtureBeds>& beds, const FitResult* fit,
                                                      double k, PointErrors errors, SplitFitCoverage* null_out) {
  if (!fit || beds.size() < 3 || std::any_of(beds.begin(), beds.end(), [](const MixtureBeds& b) { return b.F.size() < 4; }))
    return std::nullopt;
  const SplitFitCoverage cov = split_fit_coverage(beds, Model::tanh, 400, 1, errors);
  if (cov.splits == 0) return std::nullopt;
  *null_out = split_fit_null(beds, Model::tanh, fit->closure, k, 40, 50, 2, errors);
  std::printf("    tanh fit errors against disjoint halves of the beds (%d random splits, each half calibrated on its\n"
              "    own; rms z of the halves' difference over their combined stated error is ~1 where the errors are right):\n     ",
              cov.splits);
  for (std::size_t q = 0; q < cov.names.size(); ++q)
    std::printf(" %s: rms z = %.2f (|z| > 2 in %.1f %%)", cov.names[q].c_str(), cov.rms_z[q], 100.0 * cov.share_beyond_2[q]);
  std::printf("\n      the same splits of %d synthetic pools drawn from this fit with k = %.2f (the errors right by "
              "construction):\n     ", 40, k);
  for (std::size_t q = 0; q < null_out->names.size(); ++q)
    std::printf(" %s: rms z = %.2f, +- %.2f between pools (|z| > 2 in %.1f %%)", null_out->names[q].c_str(),
                null_out->rms_z[q], null_out->rms_z_spread[q], 100.0 * null_out->share_beyond_2[q]);
  std::printf("\n");
  return cov;
}

// The fit's errors against disjoint calibrations of the pool's seeds, `group` seeds each, for
// every group size from 2 to half the seeds, beside the same check on synthetic pools.
std::vector<SeedGroupCheck> report_seed_groups(const std::vector<MixtureBeds>& beds, const FitResult* fit, double k,
                                               PointErrors errors) {
  std::vector<SeedGroupCheck> rows;
  const std::size_t seeds = pool_seeds(beds).size();
  if (!fit || beds.size() < 3) return rows;
  for (std::size_t g = 2; 2 * g <= seeds; ++g) {
    SeedGroupCheck c;
    c.group = g;
    c.partitions = seed_partition_count(seeds, g);
    c.measured = seed_group_coverage(beds, Model::tanh, g, kRandomPartitions, 10 + g, errors);
    if (c.measured.pairs.splits == 0) continue;
    c.if_right = seed_group_null(beds, Model::tanh, fit->closure, k, g, kSeedGroupNullPools, kRandomPartitions, 20 + g, errors);
    rows.push_back(c);
  }
  if (rows.empty()) return rows;
  std::printf("    tanh fit errors against disjoint calibrations of the pool's %zu seeds (each group of seeds calibrated on\n"
              "    its own, every pair of groups compared: rms z of their difference over the combined stated error,\n"
              "    beside the same partitions of %d synthetic pools drawn from this fit with k = %.2f, where the errors\n"
              "    are right; the checks reuse these beds, they are not independent reruns):\n",
              seeds, kSeedGroupNullPools, k);
  for (const SeedGroupCheck& c : rows) {
    const SplitFitCoverage& m = c.measured.pairs;
    std::printf("      %zu seeds a calibration, %d pairs from %s%d partitions", c.group, m.splits,
                c.measured.all_partitions ? "all " : "random draws: ", c.measured.partitions);
    if (c.measured.groups_not_fitted > 0) std::printf(" (%d groups without a fit left out)", c.measured.groups_not_fitted);
    std::printf(":\n");
    for (std::size_t q = 0; q < m.names.size(); ++q)
      std::printf("        %s: rms z = %.2f (%.2f +- %.2f if right), |z| > 2 in %.1f %% (%.1f %% if right), max |z| %.2f, "
                  "seeds in consecutive blocks: %+.2f\n",
                  m.names[q].c_str(), m.rms_z[q], c.if_right.rms_z.empty() ? NAN : c.if_right.rms_z[q],
                  c.if_right.rms_z_spread.empty() ? NAN : c.if_right.rms_z_spread[q], 100.0 * m.share_beyond_2[q],
                  c.if_right.share_beyond_2.empty() ? NAN : 100.0 * c.if_right.share_beyond_2[q], m.max_abs_z[q],
                  c.measured.z_seed_blocks.empty() ? NAN : c.measured.z_seed_blocks[q]);
  }
  return rows;
}

// The point errors of one fit against the beds held out of them, and the fit's errors against
// disjoint parts of the beds (calibrate/coverage.hpp).
FitCoverage report_coverage(const std::vector<MeasuredPoint>& list, const FitResult* fit, PointErrors errors) {
  FitCoverage out;
  std::vector<MixtureBeds> beds;
  std::vector<const MeasuredPoint*> of_bed;  // the point each entry of beds belongs to
  double k = 1.0;
  for (const MeasuredPoint& m : list)
    if (m.usable() && m.large.n > 0) {
      beds.push_back(m.beds_l);
      of_bed.push_back(&m);
      if (m.scale_l.dof > 0) k = m.scale_l.k;
    }
  const std::vector<HeldOutScatter> rows = held_out_scatter(beds);
  SplitFitCoverage null_cov;
  out.split = report_split_coverage(beds, fit, k, errors, &null_cov);
  if (out.split) out.split_if_right = null_cov;
  out.seed_groups = report_seed_groups(beds, fit, k, errors);
  out.held_out = rows;
  if (rows.empty()) return out;
  std::printf("    the pooled error scale against held-out beds (each bed left out of the scale in turn; mean z^2 is 1\n"
              "    where one scale holds and stays inside the range shown 95 %% of the time):\n");
  for (const HeldOutScatter& h : rows) {
    // whether the mixture's own replicas set its sigma (the floor of "pooled_or_own")
    const ReplicaStats& st = of_bed[h.mixture]->large;
    const bool floored = errors == PointErrors::pooled_or_own && st.replica_backed() &&
                         st.se_replica > st.se_pooled && st.se_replica >= st.se_autocorr;
    const char* verdict = h.within()            ? ""
                          : h.mean_z2 < h.lo    ? "  BELOW: scatters less than the pool says (sigma conservative here)"
                          : floored             ? "  ABOVE the pool: its own replicas set its sigma (the floor)"
                                                : "  ABOVE: sigma too small here";
    std::printf("      c_l = %.3f  %zu beds  mean z^2 = %5.2f  [%.2f, %.2f]%s\n", h.c_l, h.beds, h.mean_z2, h.lo, h.hi, verdict);
  }
  return out;
}

// The stationarity of each fit's runs, judged together (calibrate/stationarity.hpp).
void report_stationarity(const std::vector<RunGroupStationarity>& groups) {
  std::printf("\n  stationarity of the averaging windows (z: the halves' difference over its autocorrelation error;\n"
              "  a run passes at |z| <= 3 k, k the rms z of the other runs of its size ratio):\n");
  for (const RunGroupStationarity& g : groups) {
    double kmin = INFINITY, kmax = 0.0;
    std::size_t out = 0, n = 0;
    for (const StationarityVerdict& v : g.verdict.runs) {
      if (!std::isfinite(v.z)) continue;
      ++n;
      kmin = std::min(kmin, v.scale);
      kmax = std::max(kmax, v.scale);
      out += v.stationary ? 0 : 1;
    }
    if (n == 0) continue;
    std::printf("    R = %g  gammadot = %g: %zu runs, k = %.2f-%.2f, %zu non-stationary; mean z = %+.2f +- %.2f%s\n",
                g.size_ratio, g.shear_rate, n, kmin, kmax, out, g.verdict.drift, g.verdict.drift_error,
                g.verdict.common_drift ? "  WARNING: the runs drift together (a transient outlasts the settling time: "
                                         "lengthen dem.run.average_start)"
                                       : "");
  }
}

// A fit the points contradict (chi^2 far above its degrees of freedom) is announced, with what was
// done about it: its parameter errors already carry the factor sqrt(chi2/dof) (closures/fit.hpp).
void warn_fit(const FitResult& f) {
  if (f.p_value >= 0.01) return;
  std::printf("      WARNING: %s fit, chi2/dof = %.3g on %d dof (p = %.2g): the model does not describe these points "
              "within their errors, or the errors are too small; its parameter errors are scaled by %.2f to "
              "include the excess scatter\n", f.closure.name(), f.reduced_chi2, f.dof, f.p_value, f.error_scale);
}

// The sweep's --set overrides for the fit job's command line, which sits inside --wrap="...":
// each a wrapped shell word. Without
// them the fit would look for another scene's points.
std::string slurm_set_options(const std::vector<std::string>& overrides) {
  std::string out;
  for (const std::string& v : overrides) out += " --set " + io::wrapped_shell_word(v);
  return out;
}

}  // namespace

int run_calibration(const CalibrationRequest& o) {
  if (o.scene.scene_path.empty()) throw std::invalid_argument("segflow calibrate needs a scene file (e.g. cases/calibrate_R2.toml)");
  if (!o.study.empty() && o.dry_run) throw std::invalid_argument("--dry-run plans a sweep; it does not combine with --study");
  if (!o.study.empty()) return run_study(o.study, o.scene, o.jobs);
  const io::Scene scene = io::load_scene(o.scene);
  const fs::path dir = io::output_dir(o.scene, scene);
  const std::vector<SweepPoint> pts = sweep_points(o.scene, dir);
  const std::int64_t jobs = o.jobs > 0 ? o.jobs : scene.integer("calibrate.jobs");
  const std::int64_t threads = scene.integer("calibrate.threads_per_point");
  const PointErrors errors = point_errors_from_name(scene.string("calibrate.point_errors"));
  std::printf("segflow calibrate: %s, %zu DEM runs (%lld bed(s) per mixture), %lld at once, %lld thread(s) each\n",
              o.scene.scene_path.c_str(), pts.size(), static_cast<long long>(scene.integer("calibrate.replicas")),
              static_cast<long long>(jobs), static_cast<long long>(threads));

  if (o.dry_run) {
    std::size_t done = 0;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const SweepPoint& p = pts[k];
      const bool finished = read_point(p).has_value();
      done += finished ? 1 : 0;
      // a sweep with its dilute end in another box (calibrate.dilute_box) says which box each run has
      char box[64] = "";
      if (scene.has("calibrate.dilute_box"))
        std::snprintf(box, sizeof box, "  box %g x %g x %g d_l", p.box_length, p.box_width, p.box_depth);
      std::printf("  run %zu/%zu  R = %g  gammadot = %g  c_l = %g  seed %lld%s: %s\n", k + 1, pts.size(), p.size_ratio,
                  p.shear_rate, p.c_l, static_cast<long long>(p.seed), box,
                  finished ? "done before (same scene)" : "to run");
    }
    std::printf("segflow calibrate --dry-run: valid; %zu of %zu runs to do into %s (nothing was run or written)\n",
                pts.size() - done, pts.size(), dir.string().c_str());
    return 0;
  }
  if (!o.emit_slurm.empty()) {
    if (o.emit_slurm.find('\n') != std::string::npos)  // it is named in the script's comment lines
      throw std::invalid_argument("--emit-slurm: the script's path holds a newline");
    std::ostringstream s;
    s << "#!/bin/bash\n# written by segflow calibrate --emit-slurm: one array task per DEM point, then the fit.\n"
      << "# Submit: sbatch " << o.emit_slurm << "\n#SBATCH --job-name=segflow-points\n#SBATCH --array=0-" << pts.size() - 1
      << "\n#SBATCH --cpus-per-task=" << threads << "\nset -euo pipefail\npoints=(\n";
    for (const SweepPoint& p : pts) {
      fs::create_directories(p.dir);
      io::write_text_atomic(p.dir / "scene.toml", p.scene_text);
      s << "  " << io::shell_word(fs::absolute(p.dir).string()) << "\n";
    }
    s << ")\nif [ \"${SLURM_ARRAY_TASK_ID}\" = 0 ]; then\n"
      << "  # the fit runs after every point has finished\n"
      << "  sbatch --dependency=afterok:${SLURM_ARRAY_JOB_ID} --job-name=segflow-fit --wrap=\""
      << io::wrapped_shell_word(io::self_executable()) << " calibrate "
      << io::wrapped_shell_word(fs::absolute(o.scene.scene_path).string()) << slurm_set_options(o.scene.overrides)
      << " --fit-only -o " << io::wrapped_shell_word(fs::absolute(dir).string()) << "\"\nfi\n"
      << "p=${points[$SLURM_ARRAY_TASK_ID]}\n"
      << "resume=\"\"; [ -f \"$p/dem_checkpoint.h5\" ] && resume=--resume  # a preempted task continues\n"
      << "[ -f \"$p/dem_run.h5\" ] || " << io::shell_word(io::self_executable()) << " dem \"$p/scene.toml\" -o \"$p\" --threads " << threads
      << " $resume >> \"$p/log.txt\" 2>&1\n";
    io::write_text_atomic(o.emit_slurm, s.str());
    std::printf("results: %s (SLURM job array of %zu points + the fit)\n", o.emit_slurm.c_str(), pts.size());
    return 0;
  }

  if (!o.fit_only) {
    const MpiSession mpi;
    if (mpi.size() > 1) {
      std::vector<SweepPoint> mine;
      for (std::size_t k = 0; k < pts.size(); ++k)
        if (static_cast<int>(k % static_cast<std::size_t>(mpi.size())) == mpi.rank()) mine.push_back(pts[k]);
      std::printf("  MPI rank %d of %d: %zu of the %zu points\n", mpi.rank(), mpi.size(), mine.size(), pts.size());
      std::fflush(stdout);
      long long failed = 0;
      try {
        run_sweep_points(mine, jobs, threads);
      } catch (const std::runtime_error& e) {
        std::printf("  MPI rank %d: %s\n", mpi.rank(), e.what());
        failed = 1;
      }
      const long long ranks_failed = mpi.all_failures(failed);  // also the barrier before the fit
      if (mpi.rank() != 0) return failed ? 1 : 0;
      if (ranks_failed > 0)
        throw std::runtime_error(std::to_string(ranks_failed) + " rank(s) had failed points; fix and rerun (finished points are kept)");
    } else {
      run_sweep_points(pts, jobs, threads);
    }
  }

  std::vector<std::optional<PointResult>> runs;
  std::size_t missing = 0;
  for (const SweepPoint& p : pts) {
    runs.push_back(read_point(p));
    if (!runs.back()) ++missing;
  }
  if (missing > 0)
    throw std::runtime_error(std::to_string(missing) + " of " + std::to_string(pts.size()) +
                             " runs have no result yet; run without --fit-only (or wait for the SLURM tasks)");
  report_stationarity(judge_runs(pts, runs));
  std::size_t failed_quality = 0;
  for (const auto& r : runs) failed_quality += r->accepted() ? 0 : 1;
  if (failed_quality > 0)
    std::printf("\n  WARNING: %zu run(s) fail their quality checks and are left out of their points (flags in "
                "calibration.h5 /runs)\n", failed_quality);
  const std::vector<MeasuredPoint> measured = measured_points(pts, runs, errors);
  std::map<double, std::vector<MeasuredPoint>> by_R;
  std::printf("\n  points (mean of the replicas that passed; sigma = max(autocorrelation, pooled replica scale%s)):\n",
              errors == PointErrors::pooled_or_own ? ", own replicas" : "");
  for (const MeasuredPoint& m : measured) {
    by_R[m.size_ratio].push_back(m);
    if (!m.usable()) {
      std::printf("    R = %g  c_l = %g: left out: %s (of %zu runs)\n", m.size_ratio, m.c_target,
                  m.runs >= 2 ? "fewer than two replicas passed their quality checks" : "its run failed its quality checks",
                  m.runs);
      continue;
    }
    auto show = [](const ReplicaStats& st) {
      char b[160];
      if (st.n == 0) std::snprintf(b, sizeof b, "%-36s", "-");
      else if (st.replica_backed())
        std::snprintf(b, sizeof b, "%.4f +- %.4f (autocorr %.4f, pooled %.4f, own replicas %.4f)", st.mean, st.sigma,
                      st.se_autocorr, st.se_pooled, st.se_replica);
      else std::snprintf(b, sizeof b, "%.4f +- %.4f (one run's own estimate)", st.mean, st.sigma);
      return std::string(b);
    };
    std::printf("    R = %g  c_l = %.3f  [%zu/%zu runs]  F_hat_l = %s  F_hat_s = %s\n", m.size_ratio, m.c_l, m.runs_used,
                m.runs, show(m.large).c_str(), show(m.small).c_str());
  }

  std::map<double, std::vector<FitResult>> fits;
  std::map<double, FitCoverage> coverage;
  fs::create_directories(dir);
  bool wrote_closure = false;
  for (const auto& [R, list] : by_R) {
    const auto fp = force_points(list);
    std::printf("\n  R = %g: %zu force points from %zu mixtures\n", R, fp.size(), list.size());
    for (const MeasuredPoint& m : list)
      if (m.usable() && m.scale_l.dof > 0) {
        std::printf("    error scale k = %.2f from the replicas of %zu mixtures (%d dof): a run's autocorrelation error "
                    "understates the bed-to-bed scatter %.2f times; every sigma carries it\n",
                    m.scale_l.k, m.scale_l.mixtures, m.scale_l.dof, m.scale_l.k);
        break;
      }
    std::vector<FitResult> for_file;
    auto attempt = [&](Model m, FitSpecies sp) -> const FitResult* {
      try {
        fits[R].push_back(closures::fit_closure(m, fp, sp));
        return &fits[R].back();
      } catch (const std::invalid_argument& e) {
        std::printf("    %s fit to %s-species data: not possible (%s)\n", closures::model_name(m),
                    closures::fit_species_name(sp), e.what());
        return nullptr;
      }
    };
    for (FitSpecies sp : {FitSpecies::large, FitSpecies::small, FitSpecies::both}) {
      if (const FitResult* f = attempt(Model::tanh, sp)) {
        const closures::IntruderLimits lim{f->values[0], f->values[1]};
        const auto cc = closures::tanh_critical(lim);
        const auto ce = closures::tanh_critical_sigma(lim, f->covariance[0], f->covariance[1], f->covariance[3]);
        std::printf("    tanh (%-5s): F_l0 = %.4f +- %.4f  F_s0 = %.4f +- %.4f  c_l,crit = %.3f +- %.3f  c_s,crit = %.3f +- %.3f  chi2/dof = %.3g (p = %.2g)\n",
                    closures::fit_species_name(sp), f->values[0], f->errors[0], f->values[1], f->errors[1], cc.c_l, ce.c_l,
                    cc.c_s, ce.c_s, f->reduced_chi2, f->p_value);
        warn_fit(*f);
        if (sp == FitSpecies::large) for_file.push_back(*f);
      }
    }
    // The file takes the large-species fits: the virtual spring is internal (N_l F_res,l + N_s F_res,s
    // = 0 every sample), so a run's small-species force is a linear transform of its large-species
    // force, with its error transformed alike. The small-species fit is then the same fit, and a fit
    // to both species counts every run twice (its errors come out sqrt(2) too small).
    for (Model m : {Model::linear, Model::quadratic})
      if (const FitResult* f = attempt(m, FitSpecies::large)) {
        std::printf("    %-9s (large): ", f->closure.name());
        for (std::size_t j = 0; j < f->values.size(); ++j) std::printf("%s = %.4f +- %.4f  ", f->names[j].c_str(), f->values[j], f->errors[j]);
        std::printf("chi2/dof = %.3g (p = %.2g)\n", f->reduced_chi2, f->p_value);
        warn_fit(*f);
        for_file.push_back(*f);
      }
    // The intruder limits measured directly: F_hat_l at the most dilute large species and F_hat_s at
    // the most dilute small species (a handful of intruders; the plateau makes them F_l0, F_s0 when
    // c_i < c_i,crit).
    {
      const MeasuredPoint* lo = nullptr;
      const MeasuredPoint* hi = nullptr;
      for (const MeasuredPoint& m : list) {
        if (!m.usable()) continue;
        if (m.large.n > 0 && (!lo || m.c_l < lo->c_l)) lo = &m;
        if (m.small.n > 0 && (!hi || m.c_l > hi->c_l)) hi = &m;
      }
      if (lo && hi)
        std::printf("    measured at the ends: F_hat_l(c_l = %.3f) = %.4f +- %.4f   F_hat_s(c_l = %.3f) = %.4f +- %.4f   "
                    "(direct estimates of F_l0, F_s0 where c_i < c_i,crit)\n",
                    lo->c_l, lo->large.mean, lo->large.sigma, hi->c_l, hi->small.mean, hi->small.sigma);
    }
    const FitResult* tanh_fit = nullptr;
    for (const FitResult& f : fits[R])
      if (f.closure.model() == Model::tanh && f.species == FitSpecies::large) tanh_fit = &f;
    FitCoverage cov = report_coverage(list, tanh_fit, errors);
    if (!cov.held_out.empty() || cov.split || !cov.seed_groups.empty()) coverage[R] = std::move(cov);
    if (R <= closures::builtin_model_max_R) {
      const auto b = closures::builtin_intruder_limits(R);
      const auto bc = closures::tanh_critical(b);
      std::printf("    built-in intruder model (Jing et al. 2020): F_l0 = %.4f  F_s0 = %.4f  c_l,crit = %.3f  c_s,crit = %.3f\n",
                  b.F_l0, b.F_s0, bc.c_l, bc.c_s);
    }
    const auto pc = closures::paper_critical(R);
    std::printf("    paper's correlation 0.74[1 - exp(-0.54 d_i/d_j)]:       c_l,crit = %.3f  c_s,crit = %.3f\n", pc.c_l, pc.c_s);
    if (!for_file.empty()) {
      const bool has_tanh = for_file.front().closure.model() == Model::tanh;
      char name[64];
      std::snprintf(name, sizeof name, "closure_R%g.toml", R);
      const std::string text = io::closure_file_text(for_file, has_tanh ? Model::tanh : for_file.front().closure.model(),
                                                     (dir / "calibration.h5").string(), R);
      io::write_text_atomic(dir / name, text);
      if (R == by_R.begin()->first) {
        io::write_text_atomic(dir / "closure.toml", text);
        wrote_closure = true;
      }
    }
  }
  write_calibration(dir, scene, pts, runs, measured, fits, coverage);
  std::printf("\nresults: %s\n", (dir / "calibration.h5").string().c_str());
  if (wrote_closure) std::printf("         %s (R = %g)\n", (dir / "closure.toml").string().c_str(), by_R.begin()->first);
  else std::printf("  WARNING: no closure could be fitted, so no closure.toml was written\n");
  return 0;
}


}  // namespace segflow::calibrate
