#include "calibrate/transport.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "closures/statistics.hpp"
#include "dem/transport.hpp"
#include "io/atomic_file.hpp"
#include "io/drag_io.hpp"
#include "io/h5.hpp"
#include "io/scene.hpp"
#include "io/scene_options.hpp"

namespace segflow::calibrate {

namespace {

double mean_of(const std::vector<double>& v) { return closures::sample_mean(v); }
double se_of(const std::vector<double>& v) { return closures::standard_error_of_mean(v); }

}  // namespace

TransportRun reduce_transport_run(const DemRunFile& f) {
  const dem::ShearCellSpec& sp = f.spec;
  if (!sp.effects.species_drive)
    throw io::SceneError(f.path + ": the run did not list \"species_drive\" in dem.effects: no drag to measure");
  if (!(sp.physics.drive_alpha != 0.0)) throw io::SceneError(f.path + ": dem.species_drive.strength is 0");
  if (f.snapshots.time.size() < 3)
    throw io::SceneError(f.path + ": too few particle snapshots (dem.run.snapshot_interval)");
  TransportRun r;
  r.source = f.path;
  r.seed = f.scene.integer("dem.seed");
  r.c_l_nominal = f.scene.real("dem.c_l");
  r.c_l = f.c_l;
  r.alpha = sp.physics.drive_alpha;
  r.shear_rate = sp.physics.shear_rate;
  r.R = sp.bed.size_ratio;
  r.d_l = sp.bed.d_l;
  r.density = sp.bed.density;
  r.gravity = sp.physics.gravity;
  r.pressure = f.core_pressure;
  r.inertial_number = f.inertial_number;
  r.solid_fraction = f.solid_fraction;
  r.height = f.lid_height;
  r.window_start = sp.average_start;
  r.window_end = sp.shear_time;
  r.F_hat_l = f.F_hat_l;
  r.wall_seconds = f.wall_seconds;
  r.quality_ok = f.quality_ok;
  const double W = sp.bed.width, inf = std::numeric_limits<double>::infinity();
  const dem::SnapshotSeries& s = f.snapshots;
  // the drag: the core's relative drift, the whole bed's beside it, and the profile
  const double margin = sp.core_margin;
  if (!(r.height > 2.0 * margin)) throw io::SceneError(f.path + ": the bed is no deeper than its two wall margins");
  const dem::SlabDrift core = dem::slab_drift(s, W, margin, r.height - margin, r.window_start, r.window_end, kDriftBlocks);
  const dem::SlabDrift bed = dem::slab_drift(s, W, -inf, inf, r.window_start, r.window_end, 0);
  // moves too close to half the box to unwrap: fewer than 1 in 10^4 leaves V_i within ~0.1 %
  if (bed.excluded > 1e-4 * (bed.particle_intervals + bed.excluded))
    throw io::SceneError(f.path + ": " + std::to_string(static_cast<long long>(bed.excluded)) + " of " +
                         std::to_string(static_cast<long long>(bed.particle_intervals + bed.excluded)) +
                         " moves between snapshots were too close to half the box to unwrap; take snapshots more often "
                         "(dem.run.snapshot_interval)");
  r.excluded_moves = bed.excluded;
  r.w_l = core.w_l;
  r.K = core.w_l / r.alpha;
  r.K_block_se = core.w_l_block_se / std::fabs(r.alpha);
  r.K_bed = bed.w_l / r.alpha;
  r.V_mixture = bed.c_l * bed.V_large + (1.0 - bed.c_l) * bed.V_small;
  const std::vector<double> edges = dem::profile_bin_edges(r.d_l, r.height);
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    r.z.push_back(0.5 * (edges[b] + edges[b + 1]));
    const dem::SlabDrift d = dem::slab_drift(s, W, b == 0 ? -inf : edges[b], b + 2 == edges.size() ? inf : edges[b + 1],
                                             r.window_start, r.window_end, 0);
    r.K_z.push_back(d.w_l / r.alpha);
  }
  // a drift against the drive (noise over a drive too weak for the window) has no drag to give
  if (!(r.K > 0.0) || !(r.pressure > 0.0))
    throw io::SceneError(f.path + ": the species did not part along the drive (K = " + std::to_string(r.K) +
                         " m/s): a stronger drive or a longer window is needed");
  r.c_d = closures::stokes_drag_c_d(r.K, r.density, r.gravity, r.d_l, r.shear_rate, r.pressure, r.inertial_number);
  // the diffusivity in z, whole bed and per bin of one large diameter
  const double tau_min = kMsdStrainMin / r.shear_rate, tau_max = kMsdStrainMax / r.shear_rate;
  if (s.time[1] - s.time[0] > 0.5 * (tau_max - tau_min))
    throw io::SceneError(f.path + ": snapshots every " + std::to_string(s.time[1] - s.time[0]) +
                         " s are too sparse for the MSD's lags " + std::to_string(tau_min) + "-" + std::to_string(tau_max) +
                         " s (dem.run.snapshot_interval)");
  const dem::Displacement msd = dem::vertical_msd(s, r.window_start, tau_max);
  r.D_large = dem::diffusivity(msd.lag, msd.msd_large, tau_min, tau_max);
  r.D_small = dem::diffusivity(msd.lag, msd.msd_small, tau_min, tau_max);
  double vl = 0.0, vs = 0.0;
  for (double d : s.d_large) vl += d * d * d;
  for (double d : s.d_small) vs += d * d * d;
  r.D_all = (vl * r.D_large + vs * r.D_small) / (vl + vs);
  const dem::DiffusivityProfile prof = dem::vertical_diffusivity_profile(s, edges, r.window_start, tau_min, tau_max);
  r.D_z = prof.D_all;
  r.D_z_large = prof.D_large;
  r.D_z_small = prof.D_small;
  return r;
}

std::vector<TransportPoint> group_replicas(const std::vector<TransportRun>& runs) {
  // settings compared to 1e-9 (they are scene values, not measurements)
  const auto key = [](const TransportRun& r) {
    return std::make_tuple(std::llround(r.c_l_nominal * 1e9), std::llround(r.alpha * 1e9), std::llround(r.shear_rate * 1e9));
  };
  std::map<std::tuple<long long, long long, long long>, std::vector<const TransportRun*>> groups;
  for (const TransportRun& r : runs) groups[key(r)].push_back(&r);
  std::vector<TransportPoint> out;
  for (const auto& [k, rs] : groups) {
    const TransportRun& first = *rs.front();
    if (rs.size() < 2)
      throw io::SceneError(first.source + ": the only bed at c_l = " + std::to_string(first.c_l_nominal) + ", alpha = " +
                           std::to_string(first.alpha) + ", gammadot = " + std::to_string(first.shear_rate) +
                           ": the replicas' scatter needs at least two");
    TransportPoint p;
    p.c_l_nominal = first.c_l_nominal;
    p.alpha = first.alpha;
    p.shear_rate = first.shear_rate;
    p.beds = static_cast<int>(rs.size());
    std::vector<double> c, P, I, K, Kb, cd, D, Dl, Ds, Dsc, bse, F;
    for (const TransportRun* r : rs) {
      c.push_back(r->c_l);
      P.push_back(r->pressure);
      I.push_back(r->inertial_number);
      K.push_back(r->K);
      Kb.push_back(r->K_bed);
      cd.push_back(r->c_d);
      D.push_back(r->D_all);
      Dl.push_back(r->D_large);
      Ds.push_back(r->D_small);
      const double d_bar = r->c_l * r->d_l + (1.0 - r->c_l) * r->d_l / r->R;
      Dsc.push_back(r->D_all / (r->shear_rate * d_bar * d_bar));
      bse.push_back(r->K_block_se);
      F.push_back(r->F_hat_l);
    }
    p.c_l = mean_of(c);
    p.pressure = mean_of(P);
    p.inertial_number = mean_of(I);
    p.K = mean_of(K);
    p.K_se = se_of(K);
    p.K_bed = mean_of(Kb);
    p.K_bed_se = se_of(Kb);
    p.c_d = mean_of(cd);
    p.c_d_se = se_of(cd);
    p.D_all = mean_of(D);
    p.D_all_se = se_of(D);
    p.D_large = mean_of(Dl);
    p.D_large_se = se_of(Dl);
    p.D_small = mean_of(Ds);
    p.D_small_se = se_of(Ds);
    p.D_scaled = mean_of(Dsc);
    p.D_scaled_se = se_of(Dsc);
    // a bed's own error against the replicas' scatter of single beds (se * sqrt(n))
    p.block_se_over_replica_se = p.K_se > 0.0 ? mean_of(bse) / (p.K_se * std::sqrt(static_cast<double>(rs.size()))) : 0.0;
    p.F_hat_l = mean_of(F);
    p.F_hat_l_se = se_of(F);
    // per depth bin, over the bins every bed has (their heights agree to a fraction of a bin)
    std::size_t nb = first.z.size();
    for (const TransportRun* r : rs) nb = std::min(nb, r->z.size());
    for (std::size_t b = 0; b < nb; ++b) {
      std::vector<double> zb, db, kb, dl, ds;
      for (const TransportRun* r : rs) {
        zb.push_back(r->z[b]);
        db.push_back(r->D_z[b]);
        kb.push_back(r->K_z[b]);
        dl.push_back(r->D_z_large[b]);
        ds.push_back(r->D_z_small[b]);
      }
      p.D_z_large.push_back(mean_of(dl));
      p.D_z_large_se.push_back(se_of(dl));
      p.D_z_small.push_back(mean_of(ds));
      p.D_z_small_se.push_back(se_of(ds));
      p.z.push_back(mean_of(zb));
      p.D_z.push_back(mean_of(db));
      p.D_z_se.push_back(se_of(db));
      p.K_z.push_back(mean_of(kb));
      p.K_z_se.push_back(se_of(kb));
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<closures::DragPoint> drag_points(const std::vector<TransportPoint>& points) {
  std::vector<closures::DragPoint> out;
  for (const TransportPoint& p : points)
    if (p.c_d_se > 0.0) out.push_back(closures::DragPoint{p.c_l, p.inertial_number, p.c_d, p.c_d_se});
  return out;
}

}  // namespace segflow::calibrate

namespace segflow::calibrate {

namespace {

void write_transport_h5(const std::filesystem::path& file, const std::vector<TransportRun>& runs,
                        const std::vector<TransportPoint>& pts, const std::string& scene,
                        const std::vector<std::string>& left_out) {
  io::H5Writer w(file);
  io::write_provenance(w, scene, io::command_line());
  if (!left_out.empty()) w.write("/left_out", left_out);
  auto col = [&](const std::string& name, auto get, const char* unit) {
    std::vector<double> v;
    for (const TransportRun& r : runs) v.push_back(get(r));
    w.write("/runs/" + name, v, unit);
  };
  col("c_l_nominal", [](const TransportRun& r) { return r.c_l_nominal; }, "1");
  col("c_l", [](const TransportRun& r) { return r.c_l; }, "1");
  col("alpha", [](const TransportRun& r) { return r.alpha; }, "1");
  col("shear_rate", [](const TransportRun& r) { return r.shear_rate; }, "1/s");
  col("seed", [](const TransportRun& r) { return static_cast<double>(r.seed); }, "1");
  col("pressure", [](const TransportRun& r) { return r.pressure; }, "Pa");
  col("inertial_number", [](const TransportRun& r) { return r.inertial_number; }, "1");
  col("K", [](const TransportRun& r) { return r.K; }, "m/s");
  col("K_block_se", [](const TransportRun& r) { return r.K_block_se; }, "m/s");
  col("K_bed", [](const TransportRun& r) { return r.K_bed; }, "m/s");
  col("V_mixture", [](const TransportRun& r) { return r.V_mixture; }, "m/s");
  col("c_d", [](const TransportRun& r) { return r.c_d; }, "1");
  col("D_all", [](const TransportRun& r) { return r.D_all; }, "m^2/s");
  col("D_large", [](const TransportRun& r) { return r.D_large; }, "m^2/s");
  col("D_small", [](const TransportRun& r) { return r.D_small; }, "m^2/s");
  col("F_hat_l", [](const TransportRun& r) { return r.F_hat_l; }, "1");
  col("excluded_moves", [](const TransportRun& r) { return r.excluded_moves; }, "1");
  col("wall_seconds", [](const TransportRun& r) { return r.wall_seconds; }, "s");
  std::vector<std::string> src;
  for (const TransportRun& r : runs) src.push_back(r.source);
  w.write("/runs/source", src);
  auto pcol = [&](const std::string& name, auto get, const char* unit) {
    std::vector<double> v;
    for (const TransportPoint& p : pts) v.push_back(get(p));
    w.write("/points/" + name, v, unit);
  };
  pcol("c_l_nominal", [](const TransportPoint& p) { return p.c_l_nominal; }, "1");
  pcol("alpha", [](const TransportPoint& p) { return p.alpha; }, "1");
  pcol("shear_rate", [](const TransportPoint& p) { return p.shear_rate; }, "1/s");
  pcol("beds", [](const TransportPoint& p) { return static_cast<double>(p.beds); }, "1");
  pcol("c_l", [](const TransportPoint& p) { return p.c_l; }, "1");
  pcol("pressure", [](const TransportPoint& p) { return p.pressure; }, "Pa");
  pcol("inertial_number", [](const TransportPoint& p) { return p.inertial_number; }, "1");
  pcol("K", [](const TransportPoint& p) { return p.K; }, "m/s");
  pcol("K_se", [](const TransportPoint& p) { return p.K_se; }, "m/s");
  pcol("K_bed", [](const TransportPoint& p) { return p.K_bed; }, "m/s");
  pcol("K_bed_se", [](const TransportPoint& p) { return p.K_bed_se; }, "m/s");
  pcol("c_d", [](const TransportPoint& p) { return p.c_d; }, "1");
  pcol("c_d_se", [](const TransportPoint& p) { return p.c_d_se; }, "1");
  pcol("D_all", [](const TransportPoint& p) { return p.D_all; }, "m^2/s");
  pcol("D_all_se", [](const TransportPoint& p) { return p.D_all_se; }, "m^2/s");
  pcol("D_large", [](const TransportPoint& p) { return p.D_large; }, "m^2/s");
  pcol("D_large_se", [](const TransportPoint& p) { return p.D_large_se; }, "m^2/s");
  pcol("D_small", [](const TransportPoint& p) { return p.D_small; }, "m^2/s");
  pcol("D_small_se", [](const TransportPoint& p) { return p.D_small_se; }, "m^2/s");
  pcol("D_scaled", [](const TransportPoint& p) { return p.D_scaled; }, "1");
  pcol("D_scaled_se", [](const TransportPoint& p) { return p.D_scaled_se; }, "1");
  pcol("F_hat_l", [](const TransportPoint& p) { return p.F_hat_l; }, "1");
  pcol("F_hat_l_se", [](const TransportPoint& p) { return p.F_hat_l_se; }, "1");
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const std::string g = "/points/profile_" + std::to_string(k);
    w.write(g + "/z", pts[k].z, "m");
    w.write(g + "/D", pts[k].D_z, "m^2/s");
    w.write(g + "/D_se", pts[k].D_z_se, "m^2/s");
    w.write(g + "/K", pts[k].K_z, "m/s");
    w.write(g + "/K_se", pts[k].K_z_se, "m/s");
    w.write(g + "/D_large", pts[k].D_z_large, "m^2/s");
    w.write(g + "/D_large_se", pts[k].D_z_large_se, "m^2/s");
    w.write(g + "/D_small", pts[k].D_z_small, "m^2/s");
    w.write(g + "/D_small_se", pts[k].D_z_small_se, "m^2/s");
  }
  w.attribute("/points", "error_definition",
              std::string("standard error of the mean over the independent beds (replicas) of each setting"));
  w.attribute("/points", "K_definition",
              std::string("K = c_s (V_l - V_s) / alpha over the core (more than dem.run.core_margin from floor and lid)"));
  w.commit();
}

}  // namespace

int run_transport(const TransportRequest& q) {
  if (q.runs.empty()) throw io::SceneError("segflow transport: give the species-drive runs (dem_run.h5)");
  std::vector<closures::DragTerm> terms;
  for (const std::string& t : q.terms) {
    try {
      terms.push_back(closures::drag_term_from_name(t));
    } catch (const std::invalid_argument& e) {
      throw io::SceneError(std::string("segflow transport --terms: ") + e.what());
    }
  }
  std::vector<TransportRun> runs;
  std::string scene;
  std::vector<std::string> left_out;
  for (const std::string& path : q.runs) {
    const DemRunFile f = read_dem_run(path, true);
    if (scene.empty()) scene = f.scene.resolved_toml();
    // a run whose measurement cannot be made (e.g. snapshots too sparse to unwrap) is left out
    // and said so, and the others go on; a file that is not a drive run at all is bad input
    if (!f.spec.effects.species_drive) {
      runs.push_back(reduce_transport_run(f));  // throws, naming the effect
      continue;
    }
    try {
      runs.push_back(reduce_transport_run(f));
    } catch (const io::SceneError& e) {
      left_out.push_back(e.what());
      std::printf("  LEFT OUT: %s\n", e.what());
      continue;
    }
    std::printf("  %s: c_l = %.3f, alpha = %g, gammadot = %g: K = %.3e +- %.1e m/s (core; bed %.3e), D = %.3e m^2/s\n",
                path.c_str(), runs.back().c_l, runs.back().alpha, runs.back().shear_rate, runs.back().K,
                runs.back().K_block_se, runs.back().K_bed, runs.back().D_all);
    std::fflush(stdout);
  }
  if (runs.empty()) throw io::SceneError("segflow transport: every run was left out");
  const double R = runs.front().R;
  for (const TransportRun& r : runs)
    if (std::fabs(r.R - R) > 1e-12) throw io::SceneError(r.source + ": another size ratio than the first run's");
  const std::vector<TransportPoint> pts = group_replicas(runs);
  std::printf("\nsegflow transport: %zu runs (%zu left out), %zu settings, R = %g (errors: standard errors over the beds)\n",
              runs.size(), left_out.size(), pts.size(), R);
  std::printf("  %-6s %-6s %-8s %-4s %-7s %-20s %-17s %-8s %-20s %-16s %s\n", "c_l", "alpha", "gammadot", "beds", "I",
              "K [m/s] (core)", "c_d", "mu(I) c_d", "D [m^2/s]", "D/(gd d_bar^2)", "bed/replica err");
  for (const TransportPoint& p : pts)
    std::printf("  %-6.3f %-6g %-8g %-4d %-7.4f %.3e +- %-9.1e %.3f +- %-8.3f %-8.3f %.3e +- %-9.1e %.4f+-%.4f %.2f\n", p.c_l,
                p.alpha, p.shear_rate, p.beds, p.inertial_number, p.K, p.K_se, p.c_d, p.c_d_se,
                // the borrowed form (continuum/flows.hpp, mu_I) at the same I, for comparison point by point
                2.0 - 7.0 * std::exp(-2.6 * R) + 0.57 * p.inertial_number * R, p.D_all, p.D_all_se, p.D_scaled,
                p.D_scaled_se, p.block_se_over_replica_se);
  const std::vector<closures::DragPoint> dp = drag_points(pts);
  double I_min = 1e300, I_max = 0.0;
  for (const closures::DragPoint& p : dp) {
    I_min = std::min(I_min, p.I);
    I_max = std::max(I_max, p.I);
  }
  if (dp.size() < terms.size())
    throw io::SceneError("segflow transport: " + std::to_string(dp.size()) + " settings with replica errors cannot fit the " +
                         std::to_string(terms.size()) + " terms of c_d (--terms); run more settings or fit fewer terms");
  closures::DragFit fit;
  try {
    fit = closures::fit_drag(dp, terms);
  } catch (const std::invalid_argument& e) {
    throw io::SceneError(std::string("segflow transport: ") + e.what() + " (--terms)");
  }
  std::printf("\n  drag closure c_d(c_l, I) =");
  for (std::size_t k = 0; k < terms.size(); ++k)
    std::printf(" %s(%.4f +- %.4f) %s", k ? "+ " : "", fit.closure.coefficients[k], fit.errors[k],
                closures::drag_term_name(terms[k]));
  std::printf("\n  residuals (c_d - fit) / sigma:");
  for (std::size_t k = 0; k < dp.size(); ++k) std::printf(" c_l %.2f I %.3f: %+.1f;", dp[k].c_l, dp[k].I, fit.residuals[k]);
  if (fit.dof > 0)
    std::printf("\n  chi^2/dof = %.2f (p = %.3f) on %zu points, I in [%.4f, %.4f]%s\n", fit.reduced_chi2, fit.p_value,
                dp.size(), I_min, I_max, fit.p_value < 0.01 ? "  (the form does not describe the points within their errors)" : "");
  else
    std::printf("\n  as many points as terms (%zu): no degree of freedom to test the form; I in [%.4f, %.4f]\n", dp.size(),
                I_min, I_max);
  const std::filesystem::path dir(q.out_dir);
  std::filesystem::create_directories(dir);
  write_transport_h5(dir / "transport.h5", runs, pts, scene, left_out);
  std::ostringstream csv;
  csv.precision(8);
  csv << "c_l_nominal,alpha,shear_rate,beds,c_l,pressure,inertial_number,K,K_se,K_bed,K_bed_se,c_d,c_d_se,D_all,D_all_se,"
         "D_large,D_large_se,D_small,D_small_se,D_scaled,D_scaled_se,F_hat_l,F_hat_l_se\n";
  for (const TransportPoint& p : pts)
    csv << p.c_l_nominal << "," << p.alpha << "," << p.shear_rate << "," << p.beds << "," << p.c_l << "," << p.pressure
        << "," << p.inertial_number << "," << p.K << "," << p.K_se << "," << p.K_bed << "," << p.K_bed_se << ","
        << p.c_d << "," << p.c_d_se << "," << p.D_all << "," << p.D_all_se << "," << p.D_large << "," << p.D_large_se
        << "," << p.D_small << "," << p.D_small_se << "," << p.D_scaled << "," << p.D_scaled_se << "," << p.F_hat_l
        << "," << p.F_hat_l_se << "\n";
  io::write_text_atomic(dir / "transport.csv", csv.str());
  io::write_text_atomic(dir / "drag.toml",
                        io::drag_file_text(fit, R, I_min, I_max, static_cast<int>(dp.size()), (dir / "transport.h5").string()));
  std::printf("\nresults: %s (transport.h5, transport.csv, drag.toml)\n", dir.string().c_str());
  return 0;
}

}  // namespace segflow::calibrate

namespace segflow::calibrate {

DiffusivityAt measured_diffusivity(const std::string& path, double c_l, double shear_rate) {
  const io::H5Reader r(path);
  if (!r.exists("/points/c_l")) throw io::SceneError(path + ": not a transport.h5 (no /points)");
  const std::vector<double> c = r.doubles("/points/c_l"), g = r.doubles("/points/shear_rate"), a = r.doubles("/points/alpha");
  // the points at this shear rate, one per concentration (the largest drive if several)
  std::map<double, std::size_t> at;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (std::fabs(g[k] - shear_rate) > 1e-9 * shear_rate) continue;
    auto it = at.find(c[k]);
    if (it == at.end() || a[k] > a[it->second]) at[c[k]] = k;
  }
  if (at.empty()) throw io::SceneError(path + ": no point at gammadot = " + std::to_string(shear_rate) + " 1/s");
  if (c_l < at.begin()->first - 0.05 || c_l > at.rbegin()->first + 0.05)
    throw io::SceneError(path + ": c_l = " + std::to_string(c_l) + " lies outside the measured " +
                         std::to_string(at.begin()->first) + "-" + std::to_string(at.rbegin()->first));
  auto hi = at.lower_bound(c_l);
  if (hi == at.end()) --hi;
  auto lo = hi;
  if (lo != at.begin() && (hi->first > c_l || std::next(hi) == at.end())) --lo;
  if (lo == hi && std::next(hi) != at.end()) ++hi;
  const auto profile = [&](std::size_t k, const char* what) {
    return r.doubles("/points/profile_" + std::to_string(k) + "/" + what);
  };
  const double w = hi->first > lo->first ? std::clamp((c_l - lo->first) / (hi->first - lo->first), 0.0, 1.0) : 0.0;
  const auto zl = profile(lo->second, "z"), Dl = profile(lo->second, "D"), sl = profile(lo->second, "D_se");
  const auto Dh = profile(hi->second, "D"), sh = profile(hi->second, "D_se");
  DiffusivityAt out;
  const std::size_t n = std::min(zl.size(), Dh.size());
  for (std::size_t b = 0; b < n; ++b) {
    out.z.push_back(zl[b]);
    out.D.push_back((1.0 - w) * Dl[b] + w * Dh[b]);
    out.D_se.push_back((1.0 - w) * sl[b] + w * sh[b]);
  }
  out.description = "D(z) of " + path + " at c_l = " + std::to_string(lo->first) +
                    (hi != lo ? " and " + std::to_string(hi->first) : std::string()) + " (linear in c_l)";
  return out;
}

}  // namespace segflow::calibrate
