// The shear-cell protocol of physics.md 1.3-1.4: generate a loose bed, prepare it mixed (the
// restoring spring on while it settles and the lid compresses it, no shear), shear it at
// gammadot with the lid moving at U = gammadot H, sample the restoring forces every
// sample_interval, and average over [average_start, shear_time] after shear onset.
//
//   P_wall = rho phi g H_w   (H_w = overburden_depth, phi = overburden_solid_fraction)   [Pa]
//   lid mass M = P_wall L W / g: the lid is the overburden layer itself, so its weight is the
//   applied load (M z'' = F_particles - P_wall L W).                                   [kg]
//   I = gammadot d_bar / sqrt(P / rho), d_bar = c_l d_l + c_s d_s, P = mean sigma_zz of the core
//   sigma_zz(z) = [F_lid + sum_{k: z_k > z} (m_k g - F_res,k)] / (L W): vertical momentum
//   balance, time-averaged (the "pressure" profile; the normal stress, not tr(sigma)/3).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/measure.hpp"
#include "dem/particles.hpp"
#include "dem/system.hpp"

namespace segflow::dem {

struct ShearCellSpec {
  BedSpec bed;
  Physics physics;  // P_wall and lid_mass are derived by make_system()
  Numerics numerics;
  Effects effects;
  // K_r sized by the bed's weight: K_r = kappa M g / d_l (M: total particle mass), so the spring's
  // stretch <Delta> / d_l = c_l (F_hat_l - 1) / kappa is the same in every box. NaN: physics.K_r
  // as given.
  double spring_kappa = NAN;               // [-]
  // The spring holds the bed mixed while it settles and is released at shear onset: the bed
  // then segregates freely (no restoring force during shear).
  bool release_spring_at_shear = false;
  double overburden_depth = 0.08;          // H_w [m]
  bool bumpy_walls = false;                // glued spheres on floor and lid (glued_wall.hpp)
  double bumpy_diameter = 0.004;           // their diameter [m]
  double bumpy_coverage = 0.45;            // area fraction each wall's spheres cover [-]
  double overburden_solid_fraction = 0.6;  // phi [-]
  double settle_time = 0.5;                // preparation, spring on, no shear [s]
  double shear_time = 5.0;                 // [s]
  double average_start = 2.0;              // window start after shear onset [s]
  double sample_interval = 0.01;           // [s]
  double block_time = 1.0;                 // paper's block length for the error bar [s]
  double snapshot_interval = 0.5;          // particle snapshots during shear [s] (0: none)
  double profile_bin = 0.002;              // depth-profile bin [m]
  double core_margin = 0.008;              // core excludes this much next to each wall [m]
};

struct Snapshot {
  double time = 0.0;
  std::vector<double> large, small;  // positions by id order, 3 per particle [m]
};

struct Quality {
  double core_slope = 0.0;        // slope of u(z) over the core / gammadot [-]
  double core_r2 = 0.0;
  double delta_at_start = 0.0;    // Delta at the window start [m]
  double lid_fluctuation = 0.0;   // std(H)/mean(H) over the window [-]
  bool slope_ok = false, delta_ok = false, stationary_ok = false, lid_ok = false;
  bool all_ok() const { return slope_ok && delta_ok && stationary_ok && lid_ok; }
  std::vector<std::string> failures() const;
};

// What a shear phase records, on any engine: the series sampled every sample_interval, the
// contacts counted at each sample, and the window's depth profiles as sums per bin of width
// profile_bin from z = 0 (u: sum of v_x, n: particle count, vol, vol_l: solid volume of all and of
// the large species, sigma: sigma_zz at the bin's centre from the vertical momentum balance).
struct ShearRecord {
  std::vector<double> t, F_res_l, F_res_s, delta, lid, kinetic_energy;  // t since shear onset [s]
  std::vector<Snapshot> snapshots;
  std::int64_t touching_sum = 0, touching_samples = 0;
  double delta_at_start = 0.0;  // Delta at the window's start [m]
  bool window_started = false;
  std::vector<double> bin_u, bin_n, bin_vol, bin_vol_l, bin_sigma;
  std::size_t profile_samples = 0;
};

// The bed's facts the analysis needs beside the record.
struct BedFacts {
  std::size_t n_large = 0, n_small = 0;
  double c_l = 0.0;                   // realised large volume concentration
  double mbar_l = 0.0, mbar_s = 0.0;  // mean particle masses [kg]
  double lid_area = 0.0;              // L W [m^2]
  double shear_rate = 0.0, gravity = 0.0;
};

struct ShearCellResult {
  double c_l = 0.0;                 // realised volume concentration
  std::size_t n_large = 0, n_small = 0;
  double F_hat_l = 0.0, F_hat_s = 0.0;
  SeriesStats stats_l, stats_s, stats_delta;  // F_res,l, F_res,s [N], Delta [m]
  double F_hat_l_se = 0.0, F_hat_s_se = 0.0;          // from tau_int
  double F_hat_l_block = 0.0, F_hat_s_block = 0.0;    // std of 1 s block means
  double sum_rule_residual = 0.0;   // max |c_l F_hat_l + c_s F_hat_s - 1| over samples
  double inertial_number = 0.0, core_pressure = 0.0, solid_fraction = 0.0;
  double lid_mean = 0.0, lid_std = 0.0;
  double contacts_per_particle = 0.0;
  Quality quality;
  // Series (time since shear onset) and time-averaged window profiles.
  std::vector<double> t, F_res_l, F_res_s, delta, lid_height, kinetic_energy, F_hat_l_series, F_hat_s_series;
  std::vector<double> z, u, phi, c_l_profile, pressure;
  std::vector<Snapshot> snapshots;
};

// F_hat, its errors, the profiles, the core's I and the quality checks of a recorded shear phase
// (physics.md 1.4): ShearCell::analyze() for this engine, the same for a LAMMPS run's record.
ShearCellResult analyze_shear_record(const ShearCellSpec& spec, const ShearRecord& rec, const BedFacts& bed);

// The protocol's step counts at time step dt, each phase and interval rounded to the nearest
// whole step on its own: ShearCell::prepare() and shear() take these steps, the LAMMPS input
// (lammps_scene.cpp) writes them, run_plan() counts them.
struct ProtocolSteps {
  std::int64_t settle = 0, shear = 0;  // steps of the preparation and of the shear phase
  std::int64_t every = 1;              // shear steps between samples (>= 1)
  std::int64_t start = 0;              // shear steps before the averaging window opens
  std::int64_t snap_every = 0;         // shear steps between snapshots (0: none)
  // The window's first and last sampling steps: samples at k = every, 2 every, ... (never at
  // shear onset, k = 0), the profiles from k >= start.
  std::int64_t first_profile = 0, last_profile = 0;
  std::int64_t profile_samples() const {
    return first_profile > last_profile ? 0 : (last_profile - first_profile) / every + 1;
  }
};
ProtocolSteps protocol_steps(const ShearCellSpec& spec, double dt);

// dt = t_c / n_c, the scene's time step [s].
double time_step(const ShearCellSpec& spec);

// What a run of the scene costs before it is generated: the time step, the steps of preparation
// plus shear, and the particles bed_counts asks for (the drawn bed differs by a few particles).
struct RunPlan {
  double dt = 0.0;         // t_c / steps_per_collision  [s]
  double steps = 0.0;      // the preparation's and the shear's steps (protocol_steps)
  double particles = 0.0;  // N_l + N_s
  double particle_steps() const { return particles * steps; }
};
RunPlan run_plan(const ShearCellSpec& spec);

// P_wall, lid mass and the System of a generated bed.
System make_system(const ShearCellSpec& spec, BedInfo* info = nullptr);

// Where a run stands: the protocol's phase and the steps done in it. prepare() and shear()
// continue from here, so a cell restored from a checkpoint (checkpoint.hpp) resumes mid-phase.
enum class Phase : int { prepare = 0, shear = 1, done = 2 };

class ShearCell {
 public:
  // progress(phase, t, t_end): called about every 1000 steps; "prepare" then "shear".
  using Progress = std::function<void(const char* phase, double t, double t_end)>;
  // Called after every completed step (with its sampling): the one place where the whole state
  // is consistent, hence where checkpoints are taken.
  using StepHook = std::function<void()>;
  explicit ShearCell(ShearCellSpec spec);
  void prepare(const Progress& progress = {}, const StepHook& after_step = {});  // no-op once past it
  void shear(const Progress& progress = {}, const StepHook& after_step = {});
  ShearCellResult analyze() const;
  BedFacts bed_facts() const;
  System& system() { return sys_; }
  const System& system() const { return sys_; }
  const ShearCellSpec& spec() const { return spec_; }
  const BedInfo& bed() const { return info_; }
  Phase phase() const { return phase_; }
  std::int64_t phase_steps() const { return phase_step_; }  // steps done in the current phase
  double phase_time() const { return static_cast<double>(phase_step_) * sys_.dt(); }

  // The System's state and every member of the run's protocol and measurements, each by name,
  // for a checkpoint archive (System::persist says what an archive is; dem/checkpoint.cpp).
  template <class Archive>
  void persist(Archive& ar);

 private:
  void sample();
  void accumulate_profiles();
  ShearCellSpec spec_;
  BedInfo info_;
  System sys_;
  Phase phase_ = Phase::prepare;
  std::int64_t phase_step_ = 0;
  ShearRecord rec_;  // recorded during shear
};

template <class Archive>
void ShearCell::persist(Archive& ar) {
  sys_.persist(ar);
  ar.values("/cell/t", rec_.t, "SI");
  ar.values("/cell/F_res_l", rec_.F_res_l, "SI");
  ar.values("/cell/F_res_s", rec_.F_res_s, "SI");
  ar.values("/cell/delta", rec_.delta, "SI");
  ar.values("/cell/lid", rec_.lid, "SI");
  ar.values("/cell/kinetic_energy", rec_.kinetic_energy, "SI");
  ar.values("/cell/bin_u", rec_.bin_u, "SI");
  ar.values("/cell/bin_n", rec_.bin_n, "SI");
  ar.values("/cell/bin_vol", rec_.bin_vol, "SI");
  ar.values("/cell/bin_vol_l", rec_.bin_vol_l, "SI");
  ar.values("/cell/bin_sigma", rec_.bin_sigma, "SI");
  const char* g = "/cell";
  ar.scalar(g, "phase", phase_);
  ar.require(phase_ == Phase::prepare || phase_ == Phase::shear || phase_ == Phase::done, "unknown phase");
  ar.scalar(g, "phase_step", phase_step_);
  ar.scalar(g, "touching_sum", rec_.touching_sum);
  ar.scalar(g, "touching_samples", rec_.touching_samples);
  ar.scalar(g, "delta_at_start", rec_.delta_at_start);
  ar.scalar(g, "window_started", rec_.window_started);
  ar.scalar(g, "profile_samples", rec_.profile_samples);
  // The snapshots, flattened: one time each, then 3 n_l and 3 n_s coordinates each.
  const std::size_t nl3 = 3 * sys_.n_large(), ns3 = 3 * sys_.n_small();
  std::vector<double> times, large, small;
  for (const Snapshot& sn : rec_.snapshots) {
    times.push_back(sn.time);
    large.insert(large.end(), sn.large.begin(), sn.large.end());
    small.insert(small.end(), sn.small.begin(), sn.small.end());
  }
  ar.values("/cell/snapshots/time", times, "s");
  ar.values("/cell/snapshots/large", large, "m");
  ar.values("/cell/snapshots/small", small, "m");
  if constexpr (Archive::reading) {
    ar.require(large.size() == times.size() * nl3 && small.size() == times.size() * ns3,
               "inconsistent snapshot arrays");
    rec_.snapshots.clear();
    for (std::size_t k = 0; k < times.size(); ++k) {
      Snapshot sn;
      sn.time = times[k];
      sn.large.assign(large.begin() + static_cast<std::ptrdiff_t>(k * nl3),
                      large.begin() + static_cast<std::ptrdiff_t>((k + 1) * nl3));
      sn.small.assign(small.begin() + static_cast<std::ptrdiff_t>(k * ns3),
                      small.begin() + static_cast<std::ptrdiff_t>((k + 1) * ns3));
      rec_.snapshots.push_back(std::move(sn));
    }
  }
}

}  // namespace segflow::dem
