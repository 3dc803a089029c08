// One DEM step, written once for every backend (the CPU System and the CUDA engine), in the
// spirit of HOOMD-blue's one evaluator for both: this file owns the order of a step, the Verlet
// list's lifetime, the lid's equation of motion, the restoring spring, the counters and the
// phase timers; a backend owns only its loops over its own data layout.
//
// One step (t -> t + dt), velocity Verlet (integrator.hpp):
//   1. kick v, omega by dt/2 with F(t); drift x by dt; wrap x, y; species heights Z_l, Z_s; the
//      largest non-affine displacement since the last build; the lid likewise (step_rules.hpp)
//   2. rebuild the neighbour list if it expired (step_rules.hpp: the affine shear taken out)
//   3. F(t+dt): the spring from Z_l - Z_s, then every listed effect (the backend's forces())
//   4. kick v, omega by dt/2 with F(t+dt); the lid likewise with its net force
//
// A backend B provides (CpuBackend in system.cpp, DeviceEngine in cuda/engine.hpp):
//   B::Mark mark(); double seconds_since(B::Mark)   a clock for the phases (CUDA events on a GPU)
//   DriftTotals kick_drift(const KickDriftStep&)     step 1 for the particles; leaves the force
//                                                    accumulators ready for forces()
//   void build_list()                                sort by cell and rebuild (history carried)
//   void predict_current()                           predicted velocities = current ones
//   DriftTotals species_sums()                       sum z V per species at the current positions
//   void clear_forces()                              accumulators ready for forces() (refresh)
//   ForceTotals forces(const BodyForces&, const Lid&, bool update_history, double kick_half_dt,
//                      Timers&)                      every listed effect, each counting the
//                                                    particles or list entries its loop visited;
//                                                    then, when kick_half_dt != 0, step 4 for the
//                                                    particles (one parallel region on the CPU)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact.hpp"
#include "dem/effects.hpp"
#include "dem/particle_steps.hpp"
#include "dem/step_rules.hpp"

namespace segflow::dem {

// The effects a scene may list (architecture.md, "Scenes declare their effects"); their names
// are io/dem_effect_names.hpp's.
struct Effects {
  bool gravity = false, contacts = false, walls = false, shear_stabilizer = false, restoring_spring = false;
  bool species_drive = false;
  static Effects from_names(const std::vector<std::string>& names);  // throws on an unknown name
  std::vector<std::string> names() const;
  bool any_body_effect() const { return gravity || shear_stabilizer || restoring_spring || species_drive; }
};

// What each effect's own loop visited, counted inside that loop: particles for the body effects
// and the walls, neighbour-list entries for the contacts, and for bumpy walls (the walls of a
// scene with glued spheres) the particles whose glued spheres were looked up. An absent effect's
// loop never runs, so its count stays zero. (The CUDA engine evaluates every listed effect in one
// fused kernel over all particles and books n per listed effect and its full list's entries:
// cuda/engine.hpp.)
struct Counters {
  std::int64_t gravity = 0, contacts = 0, walls = 0, shear_stabilizer = 0, restoring_spring = 0;
  std::int64_t species_drive = 0, bumpy_walls = 0;
  std::int64_t steps = 0;
  std::int64_t neighbor_builds = 0;
  std::int64_t touching = 0;  // pair contacts at the last force evaluation
};
// Wall time of each phase of a step, by the backend's clock [s]. A backend that evaluates the
// effects and the contacts in one kernel (CUDA) books that kernel under contacts.
struct Timers {
  double integrate = 0.0, neighbor = 0.0, contacts = 0.0, effects = 0.0;
};

// What a step advances besides the particles and the neighbour list. The CPU System and the CUDA
// engine each hold one, and an accelerator hands its copy back whole (System::take_state).
struct StepState {
  double time = 0.0;                           // [s]
  Lid lid;                                     // step_rules.hpp
  double Z_l = 0.0, Z_s = 0.0;                 // species' volume-weighted mean heights [m]
  SpringForces spring{0.0, 0.0, 0.0};          // the restoring spring at the last evaluation
  Counters counters;
  double build_time = 0.0, build_shear = 0.0;  // time and shear rate of the last neighbour build
  bool rebuild_due = false;                    // the drift found the list expired
};
// The bed's species totals and largest cut-off, fixed when the System is made.
struct BedTotals {
  std::size_t n_l = 0, n_s = 0;
  double vol_l = 0.0, vol_s = 0.0;    // [m^3]
  double mbar_l = 0.0, mbar_s = 0.0;  // mean masses [kg]
  double cut_max = 0.0;               // 2 r_max + skin: the widest pair cut-off [m]
};

// Everything a step reads and does not advance: the System's parameters at this step.
struct StepInputs {
  ContactLaw law;
  Effects effects;
  BedTotals bed;
  double L = 0.0, W = 0.0;      // periodic box [m]
  double skin = 0.0;            // Verlet skin [m]
  double shear_rate = 0.0;      // gammadot now (0 while not shearing) [1/s]
  bool spring_acts = false;     // the restoring spring is listed and held on
  double K_r = 0.0;             // [N/m]
  double g = 0.0;               // [m/s^2]
  double K_s = 0.0, K_s_per_mass = 0.0;  // stabilizer gain [N s/m] and 1/tau_s [1/s]
  double drive_alpha = 0.0;     // the species drive's force on a large particle / (mbar_l g) [-]
  LidLoad lid_load{0.0, 1.0};
};

// Sums over the particles of a drift (or of species_sums()).
struct DriftTotals {
  double zv_large = 0.0, zv_small = 0.0;  // sum z_k V_k per species [m^4]
  bool moved_beyond_limit = false;
};
// What one force evaluation visited and produced.
struct ForceTotals {
  double lid_fz = 0.0;  // z force of the particles on the lid [N]
  std::int64_t gravity = 0, shear_stabilizer = 0, restoring_spring = 0, species_drive = 0, walls = 0,
               bumpy_walls = 0;  // particles visited
  std::int64_t entries = 0, touching = 0;  // list entries examined, pairs touching
};

inline void set_species_heights(StepState& st, const BedTotals& bed, const DriftTotals& d) {
  st.Z_l = bed.vol_l > 0.0 ? d.zv_large / bed.vol_l : 0.0;
  st.Z_s = bed.vol_s > 0.0 ? d.zv_small / bed.vol_s : 0.0;
}

template <class Backend>
void rebuild_list(Backend& b, StepState& st, Timers& tm, const StepInputs& in, double build_time) {
  const auto m = b.mark();
  b.build_list();
  ++st.counters.neighbor_builds;
  st.build_time = build_time;
  st.build_shear = in.shear_rate;
  tm.neighbor += b.seconds_since(m);
}

// F at the current state: the spring from the current heights, then the backend's effects.
// With kick_half_dt != 0 the particles then take the closing half kick with these forces.
template <class Backend>
void evaluate_forces(Backend& b, StepState& st, Timers& tm, const StepInputs& in, bool update_history,
                     double kick_half_dt) {
  st.spring = in.spring_acts ? restoring_spring(in.K_r, st.Z_l, st.Z_s, static_cast<double>(in.bed.n_l),
                                                static_cast<double>(in.bed.n_s))
                             : SpringForces{0.0, 0.0, st.Z_l - st.Z_s};
  const Effects& e = in.effects;
  const DriveForces drive = e.species_drive ? species_drive(in.drive_alpha, in.g, in.bed.mbar_l,
                                                            static_cast<double>(in.bed.n_l), static_cast<double>(in.bed.n_s))
                                            : DriveForces{0.0, 0.0};
  const BodyForces B = make_body_forces(e.gravity, e.shear_stabilizer, in.spring_acts, e.species_drive, e.walls, in.g,
                                        in.K_s, in.K_s_per_mass, in.shear_rate, st.spring, drive, st.lid.z, st.lid.vz,
                                        st.lid.pvz);
  const ForceTotals f = b.forces(B, st.lid, update_history, kick_half_dt, tm);
  st.lid.fz = e.walls ? f.lid_fz : 0.0;
  Counters& c = st.counters;
  c.gravity += f.gravity;
  c.shear_stabilizer += f.shear_stabilizer;
  c.restoring_spring += f.restoring_spring;
  c.species_drive += f.species_drive;
  c.walls += f.walls;
  c.bumpy_walls += f.bumpy_walls;
  c.contacts += f.entries;
  if (e.contacts) c.touching = f.touching;
}

template <class Backend>
void advance_step(Backend& b, StepState& st, Timers& tm, const StepInputs& in) {
  const double h = in.law.half_dt, dt = in.law.dt;
  auto m = b.mark();
  // The list's lifetime (step_rules.hpp): the non-affine displacement is measured with the
  // imposed shear's own displacement gammadot z0 (t - t_build) taken out. In a stabilised shear
  // this rebuilds several times less often than the plain skin/2 rule (top particles move 0.5 m/s).
  const double t_since = st.time + dt - st.build_time;
  const double a_max = verlet_displacement_limit(in.skin, in.bed.cut_max, st.build_shear, t_since);
  const DriftTotals d =
      b.kick_drift(KickDriftStep{h, dt, in.L, in.W, st.build_shear * t_since, a_max > 0.0 ? a_max * a_max : -1.0});
  set_species_heights(st, in.bed, d);
  if (in.effects.walls) lid_kick_drift(st.lid, in.lid_load, h, dt, in.shear_rate, in.L);
  st.rebuild_due =
      in.effects.contacts && verlet_list_expired(a_max, d.moved_beyond_limit, in.shear_rate, st.build_shear);
  tm.integrate += b.seconds_since(m);
  if (st.rebuild_due) rebuild_list(b, st, tm, in, st.time + dt);
  evaluate_forces(b, st, tm, in, true, h);
  if (in.effects.walls) lid_final_kick(st.lid, in.lid_load, h);
  st.time += dt;
  ++st.counters.steps;
}

// After outside changes to the state: predicted velocities = current ones, the heights, a fresh
// list, and the forces without a history update.
template <class Backend>
void refresh_state(Backend& b, StepState& st, Timers& tm, const StepInputs& in) {
  b.predict_current();
  st.lid.pvz = st.lid.vz;
  set_species_heights(st, in.bed, b.species_sums());
  if (in.effects.contacts) rebuild_list(b, st, tm, in, st.time);
  b.clear_forces();
  evaluate_forces(b, st, tm, in, false, 0.0);
}

}  // namespace segflow::dem
