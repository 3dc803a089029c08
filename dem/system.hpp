// The DEM system: owns the particles, the neighbour list with its contact history, the walls and
// the effects a scene lists, and advances them one step at a time by the one step of
// step_driver.hpp, on the CPU (CpuBackend in system.cpp) or on an attached accelerator (the CUDA
// engine). The physics is the kernels of contact.hpp, effects.hpp and particle_steps.hpp.
//
// On the CPU every loop is split into one contiguous block of particles per thread (OpenMP); pair
// forces on partners beyond a thread's block go to its spill buffer, added in thread order, and
// sums over particles are combined in thread order, so a fixed thread count reproduces itself and
// one thread is bit-for-bit reproducible. The contact law runs on batches of touching pairs,
// vectorized across pairs (system.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/accelerator.hpp"
#include "dem/contact.hpp"
#include "dem/effects.hpp"
#include "dem/glued_wall.hpp"
#include "dem/neighbor.hpp"
#include "dem/particles.hpp"
#include "dem/step_driver.hpp"
#include "dem/step_rules.hpp"

namespace segflow::dem {

const std::vector<std::string>& effect_names();

// What the world is (SI). Defaults: physics.md 1.2-1.3 and Duan et al. 2022.
struct Physics {
  double collision_time = 1.5e-4;  // t_c                                      [s]
  double restitution = 0.2;        // e                                        [-]
  double friction = 0.5;           // mu (particle-particle and particle-wall) [-]
  bool tangential_spring = true;   // Cundall-Strack spring with history; false: viscous only
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_t / k_n of that spring          [-]
  double tangential_damping_ratio = 0.5;          // eta_t / eta_n (0: no tangential dashpot) [-]
  bool one_stiffness = false;      // one k_n for every pair (t_c is the smallest pair's); false: one t_c
  double gravity = 9.81;           // g, along -z                              [m/s^2]
  double shear_rate = 10.0;        // gammadot while shearing                  [1/s]
  double K_s = 2e-2;               // shear stabilizer gain                    [N s/m]
  double K_s_per_mass = 0.0;       // mass-scaled stabilizer 1/tau_s (gain m_k/tau_s on top of K_s) [1/s]
  double K_r = 200.0;              // restoring spring stiffness               [N/m]
  double drive_alpha = 0.0;        // species drive: y force on a large particle / (mbar_l g) [-]
  double P_wall = 0.0;             // overburden on the lid, rho phi g H_w     [Pa]
  double lid_mass = 0.0;           // lid mass                                 [kg]
};

// How we solve it.
struct Numerics {
  int steps_per_collision = 20;  // n_c: dt = t_c / n_c (>= 10)                [-]
  double skin = 4e-4;            // Verlet skin                                [m]
};

// dt = t_c / n_c, the time step [s].
inline double time_step(const Physics& ph, const Numerics& num) { return ph.collision_time / num.steps_per_collision; }

class System {
 public:
  System(Particles p, Box box, Effects effects, Physics phys, Numerics num);

  void step();
  void run(std::int64_t steps) {
    for (std::int64_t k = 0; k < steps; ++k) step();
  }
  // Shear on: stabilizer target gammadot z and lid velocity gammadot H; off: both zero.
  void set_shearing(bool on) { shearing_ = on; }
  bool shearing() const { return shearing_; }
  double current_shear_rate() const { return shearing_ ? phys_.shear_rate : 0.0; }
  // The restoring spring acts only while it is listed and held on: a free-segregation run holds
  // the bed mixed with it while it settles and releases it at shear onset.
  void set_restoring_spring(bool on) { spring_on_ = on; }
  bool restoring_spring_acts() const { return effects_.restoring_spring && spring_on_; }

  double time() const { return st_.time; }
  double dt() const { return law_.dt; }
  const ContactLaw& law() const { return law_; }
  // An accelerated state's host copy is read as it is: synchronize() or synchronize_state() bring
  // it up to date (below), and a const accessor that finds it stale throws std::logic_error
  // naming the call to make, so no read downloads behind the caller's back.
  const Particles& particles() const { require_state(); return p_; }
  Particles& particles_mutable() { synchronize(); return p_; }  // tests and bed preparation; call refresh() after
  std::size_t size() const { return bed_.n_l + bed_.n_s; }  // particles (no synchronization needed)
  void refresh();  // rebuild the list and re-evaluate forces after outside changes (no history update)
  const NeighborList& neighbors() const { require_list(); return nl_; }
  const Box& box() const { return box_; }
  const Effects& effects() const { return effects_; }
  const Physics& physics() const { return phys_; }
  const Numerics& numerics() const { return num_; }
  // steps is always current; touching and neighbor_builds are as of the last synchronize() when an
  // accelerator runs the system.
  const Counters& counters() const { return st_.counters; }
  const Timers& timers() const { return timers_; }
  int threads() const { return threads_; }
  void set_threads(int t) { threads_ = t > 0 ? t : 1; }  // the step's team; the neighbour build uses the OpenMP setting
  std::size_t buffer_bytes() const {
    std::size_t b = 0;
    for (const auto& s : spills_) b += s.capacity() * sizeof(double);
    return b;
  }

  // Lid state.
  double lid_z() const { require_state(); return st_.lid.z; }
  double lid_vz() const { require_state(); return st_.lid.vz; }
  void set_lid(double z, double vz) { synchronize_state(); st_.lid.z = z; st_.lid.vz = vz; }
  double lid_force() const { require_state(); return st_.lid.fz; }  // z force of the particles on the lid [N]
  double lid_travel() const { require_state(); return st_.lid.x; }  // the lid's x travel, wrapped into [0, L) [m]

  // Bumpy walls (glued_wall.hpp): spheres glued to the floor and the lid; needs the walls
  // effect. Call refresh() after. Not available on an accelerator (attach() refuses).
  void set_glued_walls(GluedWalls g);
  const GluedWalls& glued_walls() const { return glued_; }
  double lid_area() const { return box_.length * box_.width; }
  LidLoad lid_load() const { return LidLoad{phys_.P_wall * lid_area(), phys_.lid_mass}; }

  // Species bookkeeping and the spring at the current positions.
  std::size_t n_large() const { return bed_.n_l; }
  std::size_t n_small() const { return bed_.n_s; }
  double mean_mass(Species s) const { return s == kLarge ? bed_.mbar_l : bed_.mbar_s; }
  double total_mass() const { return bed_.mbar_l * static_cast<double>(bed_.n_l) + bed_.mbar_s * static_cast<double>(bed_.n_s); }  // M [kg]
  const SpringForces& spring() const { require_state(); return st_.spring; }

  double kinetic_energy() const;  // translational + rotational [J]
  Vec3 momentum() const;          // [kg m/s]
  bool finite() const;            // every position and velocity finite

  std::int64_t steps_done() const { return st_.counters.steps; }

  // The accelerator (CUDA backend) that runs step() from now on, taking the current state; the
  // host copy is refreshed on demand. detach() brings the state back and runs on the CPU again.
  void attach(std::unique_ptr<Accelerator> a);
  void detach();
  bool accelerated() const { return static_cast<bool>(accel_.p); }
  const char* device_name() const { return accel_.p ? accel_.p->name() : "cpu"; }
  std::size_t accelerator_bytes() const { return accel_.p ? accel_.p->bytes() : 0; }
  // The whole host copy, neighbour list included (checkpoints); synchronize_state() leaves the list
  // out (sampling: particles and scalars, a fraction of the bytes). No-ops when current.
  void synchronize() {
    if (accel_.stale || accel_.list_stale) pull(true);
  }
  void synchronize_state() {
    if (accel_.stale) pull(false);
  }

  // The step state and the bed's totals, which an accelerator takes over when attached; it hands
  // its state back through take_state() (the particles in its order; with a list, the half list
  // with its springs; without, the host list stays marked stale).
  const StepState& step_state() const { require_state(); return st_; }
  // What this step reads and does not advance (parameters, shear on or off, the spring's hold).
  StepInputs step_inputs() const;
  const BedTotals& bed_totals() const { return bed_; }
  void take_state(Particles p, NeighborList* list, const StepState& st);

  // Every member the future of a run depends on (particles, list with history, lid, clock,
  // species sums, rebuild state, counters, timers), each by name, walked by a checkpoint archive
  // that either records or assigns it (dem/checkpoint.cpp), so a resumed run continues bit for
  // bit. A member added to System and left out here breaks that, and the checkpoint tests fail.
  // The host copy must be current (synchronize()) and, when restoring, no accelerator attached.
  template <class Archive>
  void persist(Archive& ar);

 private:
  void require_state() const;  // throws while the host copy lags the accelerator
  void require_list() const;   // likewise for the neighbour list
  void pull(bool with_list);

  Particles p_;
  Box box_;
  Effects effects_;
  Physics phys_;
  Numerics num_;
  ContactLaw law_;
  NeighborList nl_;
  StepState st_;
  BedTotals bed_;
  Timers timers_;
  int threads_ = 1;
  std::vector<std::vector<double>> spills_;  // per-thread pair forces on the next blocks' particles
  bool shearing_ = false;
  bool spring_on_ = true;
  GluedWalls glued_;
  AcceleratorSlot accel_;
};

// Archive: static constexpr bool reading; values(path, vector&, unit = "1"); scalar(group, name,
// member&) for arithmetic, bool and enum members; require(ok, what) refuses an inconsistent file.
template <class Archive>
void System::persist(Archive& ar) {
  const std::size_t n = p_.size();
  for (const Particles::NamedArray& a : p_.double_arrays()) {
    ar.values(std::string("/particles/") + a.name, *a.values, "SI");
    ar.require(a.values->size() == n, std::string("/particles/") + a.name + " has the wrong length");
  }
  ar.values("/particles/species", p_.species);
  ar.values("/particles/id", p_.id);
  ar.values("/neighbors/start", nl_.start);
  ar.values("/neighbors/j", nl_.j);
  ar.values("/neighbors/m_eff", nl_.m_eff, "kg");
  ar.values("/neighbors/xi", nl_.xi, "m");
  ar.require(p_.species.size() == n && p_.id.size() == n && nl_.start.size() == n + 1 &&
                 nl_.m_eff.size() == nl_.j.size() && nl_.xi.size() == 3 * nl_.j.size() &&
                 static_cast<std::size_t>(nl_.start.back()) == nl_.j.size(),
             "inconsistent particle or neighbour arrays");
  if (!glued_.empty()) {  // the glued spheres themselves follow from the scene; their springs do not
    const std::size_t slots = glued_.slot_j.size();
    ar.values("/glued/slot_j", glued_.slot_j);
    ar.values("/glued/slot_xi", glued_.slot_xi, "m");
    ar.require(glued_.slot_j.size() == slots && glued_.slot_xi.size() == 3 * slots, "inconsistent bumpy-wall springs");
  }
  const char* g = "/system";
  ar.scalar(g, "time", st_.time);
  ar.scalar(g, "lid_z", st_.lid.z);
  ar.scalar(g, "lid_vz", st_.lid.vz);
  ar.scalar(g, "lid_pvz", st_.lid.pvz);
  ar.scalar(g, "lid_fz", st_.lid.fz);
  ar.scalar(g, "lid_x", st_.lid.x);
  ar.scalar(g, "vol_l", bed_.vol_l);
  ar.scalar(g, "vol_s", bed_.vol_s);
  ar.scalar(g, "mbar_l", bed_.mbar_l);
  ar.scalar(g, "mbar_s", bed_.mbar_s);
  ar.scalar(g, "Z_l", st_.Z_l);
  ar.scalar(g, "Z_s", st_.Z_s);
  ar.scalar(g, "spring_large", st_.spring.large);
  ar.scalar(g, "spring_small", st_.spring.small);
  ar.scalar(g, "spring_delta", st_.spring.delta);
  ar.scalar(g, "build_time", st_.build_time);
  ar.scalar(g, "build_shear", st_.build_shear);
  ar.scalar(g, "cut_max", bed_.cut_max);
  ar.scalar(g, "skin", nl_.skin);
  ar.scalar(g, "timer_integrate", timers_.integrate);
  ar.scalar(g, "timer_neighbor", timers_.neighbor);
  ar.scalar(g, "timer_contacts", timers_.contacts);
  ar.scalar(g, "timer_effects", timers_.effects);
  ar.scalar(g, "gravity_visits", st_.counters.gravity);
  ar.scalar(g, "contacts_visits", st_.counters.contacts);
  ar.scalar(g, "walls_visits", st_.counters.walls);
  ar.scalar(g, "shear_stabilizer_visits", st_.counters.shear_stabilizer);
  ar.scalar(g, "restoring_spring_visits", st_.counters.restoring_spring);
  ar.scalar(g, "species_drive_visits", st_.counters.species_drive);
  ar.scalar(g, "bumpy_walls_visits", st_.counters.bumpy_walls);
  ar.scalar(g, "steps", st_.counters.steps);
  ar.scalar(g, "neighbor_builds", st_.counters.neighbor_builds);
  ar.scalar(g, "touching", st_.counters.touching);
  ar.scalar(g, "list_builds", nl_.builds);
  ar.scalar(g, "shearing", shearing_);
  ar.scalar(g, "rebuild_due", st_.rebuild_due);
  ar.scalar(g, "n_l", bed_.n_l);
  ar.scalar(g, "n_s", bed_.n_s);
  ar.require(bed_.n_l + bed_.n_s == n, "n_l + n_s differs from the particles held");
}

}  // namespace segflow::dem
