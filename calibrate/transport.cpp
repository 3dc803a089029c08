#include "calibrate/transport.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "dem/transport.hpp"
#include "io/scene.hpp"

namespace segflow::calibrate {

namespace {

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double se_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
}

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
  if (r.K > 0.0 && r.pressure > 0.0)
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
      std::vector<double> zb, db, kb;
      for (const TransportRun* r : rs) {
        zb.push_back(r->z[b]);
        db.push_back(r->D_z[b]);
        kb.push_back(r->K_z[b]);
      }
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
