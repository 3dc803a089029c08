#include "dem/shear_cell.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace segflow::dem {

std::vector<std::string> Quality::failures() const {
  std::vector<std::string> f;
  if (!slope_ok) f.push_back("core slope of u(z) is not within 5% of gammadot (or R^2 <= 0.98)");
  if (!delta_ok) f.push_back("|Delta| at the window start exceeds 0.1 d_l: the bed was not mixed");
  if (!stationary_ok) f.push_back("the window is not stationary (the halves' means of F_res or Delta differ)");
  if (!lid_ok) f.push_back("the lid height fluctuates by more than 2%");
  return f;
}

double time_step(const ShearCellSpec& spec) { return time_step(spec.physics, spec.numerics); }

ProtocolSteps protocol_steps(const ShearCellSpec& spec, double dt) {
  const auto whole = [dt](double t) { return static_cast<std::int64_t>(std::llround(t / dt)); };
  ProtocolSteps s;
  s.settle = whole(spec.settle_time);
  s.shear = whole(spec.shear_time);
  s.every = std::max<std::int64_t>(1, whole(spec.sample_interval));
  s.start = whole(spec.average_start);
  s.snap_every = spec.snapshot_interval > 0.0 ? std::max<std::int64_t>(1, whole(spec.snapshot_interval)) : 0;
  s.first_profile = std::max(s.every, (s.start + s.every - 1) / s.every * s.every);
  s.last_profile = s.shear / s.every * s.every;
  return s;
}

RunPlan run_plan(const ShearCellSpec& spec) {
  const BedCounts n = bed_counts(spec.bed);
  RunPlan plan;
  plan.dt = time_step(spec);
  const ProtocolSteps st = protocol_steps(spec, plan.dt);
  plan.steps = static_cast<double>(st.settle + st.shear);
  plan.particles = static_cast<double>(n.n_large + n.n_small);
  return plan;
}

System make_system(const ShearCellSpec& spec, BedInfo* info_out) {
  Particles p;
  const BedInfo info = generate_bed(spec.bed, p);
  if (info_out) *info_out = info;
  Physics ph = spec.physics;
  if (std::isfinite(spec.spring_kappa)) {
    double M = 0.0;
    for (double m : p.mass) M += m;
    ph.K_r = spec.spring_kappa * M * ph.gravity / spec.bed.d_l;
  }
  ph.P_wall = spec.bed.density * spec.overburden_solid_fraction * ph.gravity * spec.overburden_depth;
  const double area = spec.bed.length * spec.bed.width;
  // The lid is the overburden layer: its weight is the load. Without gravity, the mass of
  // that layer at g = 9.81 keeps the lid massive.
  ph.lid_mass = ph.P_wall * area / (ph.gravity > 0.0 ? ph.gravity : 9.81);
  if (!(ph.lid_mass > 0.0)) ph.lid_mass = spec.bed.density * area * spec.bed.d_l;
  // Bumpy walls: the loose bed is lifted by one glued diameter and the lid starts a glued radius
  // above it, so no particle starts inside a glued sphere.
  const double lift = spec.effects.walls && spec.bumpy_walls ? spec.bumpy_diameter : 0.0;
  for (double& z : p.z) z += lift;
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const std::size_t n = p.size();
  System s(std::move(p), Box{spec.bed.length, spec.bed.width}, spec.effects, ph, spec.numerics);
  if (spec.effects.walls) {
    if (spec.bumpy_walls)
      s.set_glued_walls(random_glued_walls(spec.bed.length, spec.bed.width, spec.bumpy_diameter, spec.bumpy_coverage,
                                           spec.bed.seed ^ 0x9E3779B97F4A7C15ULL, n, r_max));
    s.set_lid(info.insert_height + 1.5 * lift, 0.0);
    s.refresh();
  }
  return s;
}

ShearCell::ShearCell(ShearCellSpec spec) : spec_(std::move(spec)), sys_(make_system(spec_, &info_)) {}

void ShearCell::prepare(const Progress& progress, const StepHook& after_step) {
  if (phase_ != Phase::prepare) return;
  sys_.set_shearing(false);
  sys_.set_restoring_spring(true);
  const std::int64_t steps = protocol_steps(spec_, sys_.dt()).settle;
  while (phase_step_ < steps) {
    sys_.step();
    ++phase_step_;
    if (progress && (phase_step_ - 1) % 1000 == 0) progress("prepare", phase_time(), spec_.settle_time);
    if (after_step) after_step();
  }
  sys_.synchronize_state();  // the prepared state, read by the caller and the shear phase
  phase_ = Phase::shear;
  phase_step_ = 0;
  if (progress) progress("prepare", spec_.settle_time, spec_.settle_time);
}

void ShearCell::sample() {
  sys_.synchronize_state();  // the counters read below are current only after it (accelerated runs)
  const double t = rec_.t.size() ? rec_.t.back() + spec_.sample_interval : spec_.sample_interval;
  rec_.t.push_back(t);
  rec_.F_res_l.push_back(sys_.spring().large);
  rec_.F_res_s.push_back(sys_.spring().small);
  rec_.delta.push_back(sys_.spring().delta);
  rec_.lid.push_back(sys_.lid_z());
  rec_.kinetic_energy.push_back(sys_.kinetic_energy());
  rec_.touching_sum += sys_.counters().touching;
  ++rec_.touching_samples;
}

void ShearCell::accumulate_profiles() {
  const Particles& p = sys_.particles();
  const double bw = spec_.profile_bin;
  if (rec_.bin_n.empty()) {
    const auto nb = static_cast<std::size_t>(std::ceil(1.2 * std::max(sys_.lid_z(), bw) / bw));
    for (auto* v : {&rec_.bin_u, &rec_.bin_n, &rec_.bin_vol, &rec_.bin_vol_l, &rec_.bin_sigma}) v->assign(nb, 0.0);
  }
  const std::size_t nb = rec_.bin_n.size();
  const double g = sys_.effects().gravity ? sys_.physics().gravity : 0.0;
  const double area = sys_.lid_area();
  std::vector<double> weight(nb, 0.0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!(p.z[k] >= 0.0)) continue;
    const auto b = static_cast<std::size_t>(p.z[k] / bw);
    if (b >= nb) continue;
    rec_.bin_u[b] += p.vx[k];
    rec_.bin_n[b] += 1.0;
    rec_.bin_vol[b] += p.volume[k];
    if (p.species[k] == kLarge) rec_.bin_vol_l[b] += p.volume[k];
    weight[b] += p.mass[k] * g - (p.species[k] == kLarge ? sys_.spring().large : sys_.spring().small);
  }
  double sigma = sys_.effects().walls ? sys_.lid_force() / area : 0.0;  // at the top of the top bin
  for (std::size_t b = nb; b-- > 0;) {
    rec_.bin_sigma[b] += sigma + 0.5 * weight[b] / area;
    sigma += weight[b] / area;
  }
  ++rec_.profile_samples;
}

void ShearCell::shear(const Progress& progress, const StepHook& after_step) {
  if (phase_ != Phase::shear) return;
  sys_.set_shearing(true);
  sys_.set_restoring_spring(!spec_.release_spring_at_shear);
  const double dt = sys_.dt();
  const ProtocolSteps st = protocol_steps(spec_, dt);
  const std::int64_t steps = st.shear, every = st.every, snap_every = st.snap_every, start_step = st.start;
  if (start_step == 0 && phase_step_ == 0) {  // the window opens at shear onset
    sys_.synchronize_state();
    rec_.delta_at_start = sys_.spring().delta;
    rec_.window_started = true;
  }
  while (phase_step_ < steps) {
    sys_.step();
    const std::int64_t k = ++phase_step_;
    if (k == start_step) {
      sys_.synchronize_state();
      rec_.delta_at_start = sys_.spring().delta;
      rec_.window_started = true;
    }
    if (k % every == 0) {
      sample();
      if (k >= start_step) accumulate_profiles();
    }
    if (snap_every && k % snap_every == 0) {
      sys_.synchronize_state();
      const Particles& p = sys_.particles();
      Snapshot s;
      s.time = static_cast<double>(k) * dt;
      std::vector<std::size_t> idx(p.size());
      for (std::size_t q = 0; q < p.size(); ++q) idx[static_cast<std::size_t>(p.id[q])] = q;
      for (std::size_t q : idx) {
        auto& dst = p.species[q] == kLarge ? s.large : s.small;
        dst.insert(dst.end(), {p.x[q], p.y[q], p.z[q]});
      }
      rec_.snapshots.push_back(std::move(s));
    }
    if (progress && k % 1000 == 0) progress("shear", static_cast<double>(k) * dt, spec_.shear_time);
    if (after_step) after_step();
  }
  sys_.synchronize_state();  // analyze() and the caller read the final state
  phase_ = Phase::done;
  if (progress) progress("shear", spec_.shear_time, spec_.shear_time);
}

BedFacts ShearCell::bed_facts() const {
  BedFacts b;
  b.n_large = sys_.n_large();
  b.n_small = sys_.n_small();
  b.c_l = large_volume_fraction(sys_.particles());
  b.mbar_l = sys_.mean_mass(kLarge);
  b.mbar_s = sys_.mean_mass(kSmall);
  b.lid_area = sys_.lid_area();
  b.shear_rate = sys_.physics().shear_rate;
  b.gravity = sys_.physics().gravity;
  return b;
}

ShearCellResult ShearCell::analyze() const { return analyze_shear_record(spec_, rec_, bed_facts()); }

ShearCellResult analyze_shear_record(const ShearCellSpec& spec, const ShearRecord& rec, const BedFacts& bed) {
  ShearCellResult r;
  const double g = bed.gravity;
  r.n_large = bed.n_large;
  r.n_small = bed.n_small;
  r.c_l = bed.c_l;
  r.t = rec.t;
  r.F_res_l = rec.F_res_l;
  r.F_res_s = rec.F_res_s;
  r.delta = rec.delta;
  r.lid_height = rec.lid;
  r.kinetic_energy = rec.kinetic_energy;
  r.snapshots = rec.snapshots;
  const double ml = bed.mbar_l, ms = bed.mbar_s;
  std::vector<double> wl, ws, wd, wh;
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    const double fl = ml > 0 ? 1.0 - rec.F_res_l[k] / (ml * g) : 1.0;
    const double fs = ms > 0 ? 1.0 - rec.F_res_s[k] / (ms * g) : 1.0;
    r.F_hat_l_series.push_back(fl);
    r.F_hat_s_series.push_back(fs);
    r.sum_rule_residual = std::max(r.sum_rule_residual, std::fabs(r.c_l * fl + (1.0 - r.c_l) * fs - 1.0));
    if (rec.t[k] >= spec.average_start - 1e-12) {
      wl.push_back(rec.F_res_l[k]);
      ws.push_back(rec.F_res_s[k]);
      wd.push_back(rec.delta[k]);
      wh.push_back(rec.lid[k]);
    }
  }
  r.stats_l = analyze_series(wl, spec.sample_interval, spec.block_time);
  r.stats_s = analyze_series(ws, spec.sample_interval, spec.block_time);
  r.stats_delta = analyze_series(wd, spec.sample_interval, spec.block_time);
  const SeriesStats sh = analyze_series(wh, spec.sample_interval, spec.block_time);
  r.lid_mean = sh.mean;
  r.lid_std = sh.std;
  if (ml > 0) {
    r.F_hat_l = 1.0 - r.stats_l.mean / (ml * g);
    r.F_hat_l_se = r.stats_l.se / (ml * g);
    r.F_hat_l_block = r.stats_l.block_std / (ml * g);
  }
  if (ms > 0) {
    r.F_hat_s = 1.0 - r.stats_s.mean / (ms * g);
    r.F_hat_s_se = r.stats_s.se / (ms * g);
    r.F_hat_s_block = r.stats_s.block_std / (ms * g);
  }
  r.contacts_per_particle = rec.touching_samples && bed.n_large + bed.n_small
                                ? 2.0 * static_cast<double>(rec.touching_sum) /
                                      (static_cast<double>(rec.touching_samples) * static_cast<double>(bed.n_large + bed.n_small))
                                : 0.0;

  // Window profiles and the core.
  const double bw = spec.profile_bin, area = bed.lid_area;
  const double ns = static_cast<double>(rec.profile_samples);
  std::vector<double> zc, uc;
  double p_sum = 0.0, phi_sum = 0.0;
  std::size_t core_bins = 0;
  for (std::size_t b = 0; b < rec.bin_n.size() && rec.profile_samples; ++b) {
    const double z = (static_cast<double>(b) + 0.5) * bw;
    r.z.push_back(z);
    r.u.push_back(rec.bin_n[b] > 0 ? rec.bin_u[b] / rec.bin_n[b] : 0.0);
    r.phi.push_back(rec.bin_vol[b] / (ns * area * bw));
    r.c_l_profile.push_back(rec.bin_vol[b] > 0 ? rec.bin_vol_l[b] / rec.bin_vol[b] : 0.0);
    r.pressure.push_back(rec.bin_sigma[b] / ns);
    if (rec.bin_n[b] > 0 && z > spec.core_margin && z < r.lid_mean - spec.core_margin) {
      zc.push_back(z);
      uc.push_back(r.u.back());
      p_sum += r.pressure.back();
      phi_sum += r.phi.back();
      ++core_bins;
    }
  }
  const double gd = bed.shear_rate;
  const LineFit fit = fit_line(zc, uc);
  r.quality.core_slope = gd > 0 ? fit.slope / gd : 0.0;
  r.quality.core_r2 = fit.r2;
  if (core_bins) {
    r.core_pressure = p_sum / static_cast<double>(core_bins);
    r.solid_fraction = phi_sum / static_cast<double>(core_bins);
  }
  const double d_l = spec.bed.d_l, d_s = d_l / spec.bed.size_ratio;
  const double d_bar = r.c_l * d_l + (1.0 - r.c_l) * d_s;
  if (r.core_pressure > 0) r.inertial_number = gd * d_bar / std::sqrt(r.core_pressure / spec.bed.density);
  r.quality.delta_at_start = rec.delta_at_start;
  r.quality.lid_fluctuation = r.lid_mean > 0 ? r.lid_std / r.lid_mean : 0.0;
  r.quality.slope_ok = std::fabs(r.quality.core_slope - 1.0) <= 0.05 && fit.r2 > 0.98;
  r.quality.delta_ok = rec.window_started && std::fabs(rec.delta_at_start) <= 0.1 * d_l;
  r.quality.stationary_ok = r.stats_l.stationary && r.stats_s.stationary && r.stats_delta.stationary;
  r.quality.lid_ok = r.quality.lid_fluctuation <= 0.02;
  return r;
}

}  // namespace segflow::dem
