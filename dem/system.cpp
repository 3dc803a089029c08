#include "dem/system.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "io/dem_effect_names.hpp"
#include "dem/integrator.hpp"
#include "dem/particle_steps.hpp"

namespace segflow::dem {

namespace {
using Clock = std::chrono::steady_clock;
// Below this many particles a step is a few microseconds: thread start-up and barriers would
// cost more than they save (and much more on a machine shared with other jobs).
constexpr std::size_t kParallelMin = 1024;
constexpr int kMaxThreads = 256;  // per-thread partial sums live on the stack: teams are capped at this
}  // namespace

namespace {
// The Effects member of each entry of io::kDemEffectNames, in its order.
constexpr bool Effects::*kEffectFlags[] = {&Effects::gravity,          &Effects::contacts,
                                           &Effects::walls,            &Effects::shear_stabilizer,
                                           &Effects::restoring_spring, &Effects::species_drive};
static_assert(std::size(kEffectFlags) == io::kDemEffectNames.size(), "one flag per effect name");
}  // namespace

const std::vector<std::string>& effect_names() {
  static const std::vector<std::string> names(io::kDemEffectNames.begin(), io::kDemEffectNames.end());
  return names;
}

Effects Effects::from_names(const std::vector<std::string>& names) {
  Effects e;
  for (const std::string& n : names) {
    const auto it = std::find(io::kDemEffectNames.begin(), io::kDemEffectNames.end(), n);
    if (it == io::kDemEffectNames.end()) throw std::invalid_argument("unknown DEM effect \"" + n + "\"");
    e.*kEffectFlags[it - io::kDemEffectNames.begin()] = true;
  }
  return e;
}

std::vector<std::string> Effects::names() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < io::kDemEffectNames.size(); ++i)
    if (this->*kEffectFlags[i]) out.emplace_back(io::kDemEffectNames[i]);
  return out;
}

System::System(Particles p, Box box, Effects effects, Physics phys, Numerics num)
    : p_(std::move(p)), box_(box), effects_(effects), phys_(phys), num_(num) {
  if (num_.steps_per_collision < 10)
    throw std::invalid_argument("dt = t_c/" + std::to_string(num_.steps_per_collision) +
                                " is larger than t_c/10: the contact would not be resolved");
  if (effects_.walls && !(phys_.lid_mass > 0.0)) throw std::invalid_argument("walls need a positive lid mass");
  // One stiffness: the reference is the lightest sphere pair, m_ref = m_min / 2, whose collision
  // time is t_c (every other pair's is longer).
  double m_min = std::numeric_limits<double>::infinity();
  for (double m : p_.mass) m_min = std::min(m_min, m);
  const double stiffness_mass = phys_.one_stiffness && !p_.mass.empty() ? 0.5 * m_min : 0.0;
  law_ = contact_law(phys_.collision_time, phys_.restitution, phys_.friction,
                     time_step(phys_, num_), phys_.tangential_spring, stiffness_mass,
                     phys_.tangential_stiffness_ratio, phys_.tangential_damping_ratio);
  nl_.skin = num_.skin;
  threads_ = std::max(1, omp_get_max_threads());
  double mass_l = 0.0, mass_s = 0.0;
  double top = 0.0;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (p_.species[k] == kLarge) {
      ++bed_.n_l;
      bed_.vol_l += p_.volume[k];
      mass_l += p_.mass[k];
    } else {
      ++bed_.n_s;
      bed_.vol_s += p_.volume[k];
      mass_s += p_.mass[k];
    }
    top = std::max(top, p_.z[k] + p_.radius[k]);
  }
  double rmax = 0.0;
  for (double r : p_.radius) rmax = std::max(rmax, r);
  bed_.cut_max = 2.0 * rmax + num_.skin;
  bed_.mbar_l = bed_.n_l ? mass_l / static_cast<double>(bed_.n_l) : 0.0;
  bed_.mbar_s = bed_.n_s ? mass_s / static_cast<double>(bed_.n_s) : 0.0;
  st_.lid.z = top * (1.0 + 1e-9);
  refresh();
}

namespace {

// The vectorized loops (per particle here, per contact in the pair batch below): on x86-64 GCC
// also builds an AVX2+FMA and an AVX-512 version and picks one at load time on a CPU that has
// it, so the default (portable) build uses 4- or 8-wide vectors where it can (the AVX-512 clone
// measured against the AVX2 one in docs/performance.md). (Not under ASan: its instrumentation
// and ifunc resolvers do not mix.)
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__AVX2__) && \
    !defined(__SANITIZE_ADDRESS__)
#define SEGFLOW_VECTOR_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define SEGFLOW_VECTOR_CLONES
#endif

// Step 1 (particle_steps.hpp) for particles [k0, k1); then clear the force accumulators, whose
// F(t) this pass was the last to read (a separate clearing pass would stream them through memory
// once more). Branch-free (selects), so the main loop vectorizes; ivdep: the arrays are distinct.
SEGFLOW_VECTOR_CLONES DriftTotals kick_drift_block(const ParticleView& V, const KickDriftStep S, std::size_t k0,
                                                 std::size_t k1) {
  const ParticleView P = V;
  double zl = 0.0, zs = 0.0;
  int far = 0;  // an integer flag: a floating max would not vectorize without -ffinite-math-only
#pragma GCC ivdep
  for (std::size_t k = k0; k < k1; ++k) {
    const double moved2 = kick_drift_particle(P, k, S);
    P.fx[k] = 0.0; P.fy[k] = 0.0; P.fz[k] = 0.0; P.tx[k] = 0.0; P.ty[k] = 0.0; P.tz[k] = 0.0;
    far |= moved2 > S.limit2 ? 1 : 0;  // the rebuild criterion (step_rules.hpp)
  }
  // The species' volume-weighted heights in a loop of their own: a floating-point sum may not
  // be reordered into vector lanes, which would keep the loop above scalar.
  for (std::size_t k = k0; k < k1; ++k) {
    const double zv = height_volume(P, k);
    if (is_large(P, k)) zl += zv;
    else zs += zv;
  }
  DriftTotals d;
  d.zv_large = zl;
  d.zv_small = zs;
  d.moved_beyond_limit = far != 0;
  return d;
}

SEGFLOW_VECTOR_CLONES void final_kick_block(const ParticleView& V, double h, std::size_t k0, std::size_t k1) {
  const ParticleView P = V;
#pragma GCC ivdep
  for (std::size_t k = k0; k < k1; ++k) final_kick_particle(P, k, h);
}

// The body effects, one loop each over particles [k0, k1), adding to cleared accumulators. Each
// counts the particles it visits inside its own loop, so a counter reads what ran, not what the
// scene asked for.
struct ForceArrays {
  double *fx, *fy, *fz, *tx, *ty, *tz;
};
SEGFLOW_VECTOR_CLONES void clear_forces_block(const ForceArrays& A, std::size_t k0, std::size_t k1) {
  const ForceArrays P = A;
#pragma GCC ivdep
  for (std::size_t k = k0; k < k1; ++k) {
    P.fx[k] = 0.0; P.fy[k] = 0.0; P.fz[k] = 0.0;
    P.tx[k] = 0.0; P.ty[k] = 0.0; P.tz[k] = 0.0;
  }
}
SEGFLOW_VECTOR_CLONES std::int64_t gravity_block(double* __restrict fz, const double* __restrict mass, double g,
                                                 std::size_t k0, std::size_t k1) {
  std::int64_t visits = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    fz[k] += gravity_force_z(mass[k], g);
    ++visits;
  }
  return visits;
}
SEGFLOW_VECTOR_CLONES std::int64_t shear_stabilizer_block(double* __restrict fx, const double* __restrict mass,
                                                          const double* __restrict z, const double* __restrict pvx,
                                                          double K_s, double K_s_per_mass, double shear_rate,
                                                          std::size_t k0, std::size_t k1) {
  std::int64_t visits = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    fx[k] += shear_stabilizer_force_x(stabilizer_gain(K_s, K_s_per_mass, mass[k]), shear_rate, pvx[k], z[k]);
    ++visits;
  }
  return visits;
}
// A constant force per species along one axis (the restoring spring along z, the species drive
// along y): f[k] += large or small.
SEGFLOW_VECTOR_CLONES std::int64_t species_force_block(double* __restrict f, const std::uint8_t* __restrict species,
                                                       double large, double small, std::size_t k0, std::size_t k1) {
  std::int64_t visits = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    f[k] += species_force(species[k] == kLarge, large, small);
    ++visits;
  }
  return visits;
}

}  // namespace

namespace {

// The pair loop runs in three passes over batches of touching contacts:
//   1. gather (scalar): walk a's list entries, skip the open ones, and copy each touching
//      pair's separation, relative velocities and spring into the batch's arrays;
//   2. evaluate (SIMD across contacts): contact_force on the whole batch at once;
//   3. scatter (scalar, list order): add the forces and torques to a and b, store the springs.
// Interleaving gather and scatter with the arithmetic, as a plain loop does, leaves the
// contact law in scalar code; the batch lets the compiler use every lane of the vector unit
// (measured by the DEM benchmark, docs/performance.md). One thread still adds in list order, so it
// reproduces itself bit for bit.
struct PairBatch {
  static constexpr int kCapacity = 128;  // ~20 KB: the batch stays in L1 between the passes
  int size = 0;
  std::int32_t entry[kCapacity], a[kCapacity], b[kCapacity];
  double rx[kCapacity], ry[kCapacity], rz[kCapacity], d2[kCapacity];
  double meff[kCapacity];
  double sx[kCapacity], sy[kCapacity], sz[kCapacity];
  double Fx[kCapacity], Fy[kCapacity], Fz[kCapacity];
  double Tax[kCapacity], Tay[kCapacity], Taz[kCapacity], Tbx[kCapacity], Tby[kCapacity], Tbz[kCapacity];
};

// One batch per thread, for the life of the thread (OpenMP keeps its threads).
thread_local PairBatch tls_batch;

// Pass 2, for both settings of update_history (two loops without a branch inside).
template <bool update_history>
SEGFLOW_HD void evaluate_batch(PairBatch& B, const ParticleView& V, const ContactLaw& law_in) {
  const ParticleView P = V;
  const ContactLaw law = law_in;  // constants in registers: a load through the reference under a mask does not vectorize
  const int n = B.size;
  // ivdep, not omp simd: GCC 12 turns omp simd's private structs into per-lane arrays and then
  // gives up on this loop; with ivdep it vectorizes (-fopt-info-vec).
#pragma GCC ivdep
  for (int c = 0; c < n; ++c) {
    Vec3 s{B.sx[c], B.sy[c], B.sz[c]};
    const ContactResult r = pair_contact(law, P, static_cast<std::size_t>(B.a[c]), static_cast<std::size_t>(B.b[c]),
                                         Vec3{B.rx[c], B.ry[c], B.rz[c]}, B.d2[c], B.meff[c], s, update_history);
    B.sx[c] = s.x; B.sy[c] = s.y; B.sz[c] = s.z;
    B.Fx[c] = r.force.x; B.Fy[c] = r.force.y; B.Fz[c] = r.force.z;
    B.Tax[c] = r.torque_a.x; B.Tay[c] = r.torque_a.y; B.Taz[c] = r.torque_a.z;
    B.Tbx[c] = r.torque_b.x; B.Tby[c] = r.torque_b.y; B.Tbz[c] = r.torque_b.z;
  }
}

SEGFLOW_VECTOR_CLONES void evaluate_batch_with_history(PairBatch& B, const ParticleView& M, const ContactLaw& law) {
  evaluate_batch<true>(B, M, law);
}
SEGFLOW_VECTOR_CLONES void evaluate_batch_frozen_history(PairBatch& B, const ParticleView& M, const ContactLaw& law) {
  evaluate_batch<false>(B, M, law);
}

// The flat walls' contacts run in the pair loop's three passes too: find (the particles of a
// block touching the floor, |z| < r, or the lid, |z - H| < r; the bed is sorted by cell with z
// slowest, so they are the block's first and last few percent and the branch is predictable),
// evaluate (touching_wall_contact across a batch of contacts at once, SIMD), add (particle
// order, the floor's contact before the lid's, as wall_forces adds them).
struct WallBatch {
  static constexpr int kCapacity = 128;
  std::int32_t k[kCapacity];
  double lid[kCapacity];  // 1: the lid's contact, 0: the floor's
  double gap[kCapacity];  // z - z_wall
  double xi_x[kCapacity], xi_y[kCapacity];
  double Fx[kCapacity], Fy[kCapacity], Fz[kCapacity], Tx[kCapacity], Ty[kCapacity], Tz[kCapacity];
  double lid_fz[kCapacity];  // the particle's z force on the lid (lid contacts)
};
thread_local WallBatch tls_walls;

// The particles and the lid's velocity now and predicted.
struct WallMotion {
  ParticleView p;
  Vec3 lid_v, lid_pv;
};

template <bool update_history>
SEGFLOW_HD void evaluate_walls(WallBatch& B, int n, const WallMotion& W_in, const ContactLaw& law_in) {
  const ParticleView P = W_in.p;
  const Vec3 lid_v = W_in.lid_v, lid_pv = W_in.lid_pv;
  const ContactLaw law = law_in;
#pragma GCC ivdep
  for (int c = 0; c < n; ++c) {
    Vec3 xi{B.xi_x[c], B.xi_y[c], 0.0};
    const ContactResult r = flat_wall_contact(law, P, static_cast<std::size_t>(B.k[c]), B.gap[c], B.lid[c] != 0.0,
                                              lid_v, lid_pv, xi, update_history);
    B.xi_x[c] = xi.x; B.xi_y[c] = xi.y;
    B.Fx[c] = r.force.x; B.Fy[c] = r.force.y; B.Fz[c] = r.force.z;
    B.Tx[c] = r.torque_a.x; B.Ty[c] = r.torque_a.y; B.Tz[c] = r.torque_a.z;
    B.lid_fz[c] = lid_reaction_z(r);
  }
}
SEGFLOW_VECTOR_CLONES void evaluate_walls_with_history(WallBatch& B, int n, const WallMotion& M, const ContactLaw& law) {
  evaluate_walls<true>(B, n, M, law);
}
SEGFLOW_VECTOR_CLONES void evaluate_walls_frozen_history(WallBatch& B, int n, const WallMotion& M,
                                                         const ContactLaw& law) {
  evaluate_walls<false>(B, n, M, law);
}

// The CPU backend of the step (step_driver.hpp): OpenMP loops over the System's own arrays.
class CpuBackend {
 public:
  CpuBackend(Particles& p, NeighborList& nl, const Box& box, const ContactLaw& law, const Effects& effects,
             GluedWalls& glued, std::vector<std::vector<double>>& spills, int threads)
      : p_(p), nl_(nl), box_(box), law_(law), effects_(effects), glued_(glued), spills_(spills), threads_(threads) {}

  using Mark = Clock::time_point;
  Mark mark() const { return Clock::now(); }
  double seconds_since(Mark m) const { return std::chrono::duration<double>(Clock::now() - m).count(); }

  DriftTotals kick_drift(const KickDriftStep& S) {
    const ParticleView V = p_.view();
    DriftTotals part[kMaxThreads];
    const int T = team();
#pragma omp parallel num_threads(T)
    {
      const auto nt = static_cast<std::size_t>(omp_get_num_threads());
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      part[t] = kick_drift_block(V, S, block_start(t, nt), block_start(t + 1, nt));
    }
    // Per-thread sums combined in thread order (OpenMP's reduction order is unspecified): a fixed
    // thread count reproduces itself.
    DriftTotals d;
    for (int t = 0; t < T; ++t) {
      d.zv_large += part[t].zv_large;
      d.zv_small += part[t].zv_small;
      d.moved_beyond_limit = d.moved_beyond_limit || part[t].moved_beyond_limit;
    }
    return d;
  }

  void build_list() { build_neighbor_list(p_, box_, nl_); }

  void predict_current() {
    const ParticleView V = p_.view();
    for (std::size_t k = 0; k < V.n; ++k) predict_current_particle(V, k);
  }

  DriftTotals species_sums() const {
    const ParticleView V = p_.view();
    DriftTotals d;
    for (std::size_t k = 0; k < V.n; ++k) (is_large(V, k) ? d.zv_large : d.zv_small) += height_volume(V, k);
    return d;
  }

  void clear_forces() {
    const ForceArrays F{p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data()};
#pragma omp parallel num_threads(team())
    {
      const auto nt = static_cast<std::size_t>(omp_get_num_threads());
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      clear_forces_block(F, block_start(t, nt), block_start(t + 1, nt));
    }
  }

  // The listed effects at the current state, added to cleared accumulators, and with final_kick
  // the closing half kick, in ONE parallel region (a region costs as much as a barrier twice on
  // a small bed): thread t takes its block [k0, k1) of particles through
  //   1. the body effects and the walls of its own particles (none when none is listed),
  //   2. the pair contacts of its particles a (the batched loop below); forces on partners
  //      b >= k1 go to its spill buffer,
  //   3. after one barrier (every pair loop done: no one still reads the velocities), the spills
  //      of the lower threads that reach into its block, in thread order, and
  //   4. the final kick of its block.
  // Each thread writes only its own block's accumulators, so a fixed thread count reproduces
  // itself. The phases are timed on thread 0 (its barrier wait counts as contacts).
  ForceTotals forces(const BodyForces& B, const Lid& lid_state, bool update_history, double kick_half_dt,
                     Timers& tm) {
    const int T = team();
    if (spills_.size() < static_cast<std::size_t>(T)) spills_.resize(static_cast<std::size_t>(T));
    const bool body = effects_.any_body_effect() || effects_.walls, pairs = effects_.contacts;
    const bool kick = kick_half_dt != 0.0;
    Part part[kMaxThreads];
    double seconds[3] = {0.0, 0.0, 0.0};  // effects, contacts, final kick (thread 0)
    const ParticleView V = p_.view();
    const Mark m0 = mark();
#pragma omp parallel num_threads(T)
    {
      const auto nt = static_cast<std::size_t>(omp_get_num_threads());
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t k0 = block_start(t, nt), k1 = block_start(t + 1, nt);
      Part& my = part[t];
      my = Part{};
      if (body) body_and_walls(B, lid_state, update_history, k0, k1, my);
      const Mark m1 = mark();
      if (pairs) pair_contacts(update_history, k0, k1, my);
      if (pairs && nt > 1) {
#pragma omp barrier
        add_spills(part, t, k0, k1);
      }
      const Mark m2 = mark();
      if (kick) final_kick(V, kick_half_dt, k0, k1);
      if (t == 0) {
        seconds[0] = body ? std::chrono::duration<double>(m1 - m0).count() : 0.0;
        seconds[1] = std::chrono::duration<double>(m2 - m1).count();
        seconds[2] = seconds_since(m2);
      }
    }
    tm.effects += seconds[0];
    tm.contacts += seconds[1];
    tm.integrate += seconds[2];
    ForceTotals out;
    for (int t = 0; t < T; ++t) {
      if (part[t].error) std::rethrow_exception(part[t].error);
      out.lid_fz += part[t].lid_f;
      out.gravity += part[t].gravity;
      out.shear_stabilizer += part[t].shear_stabilizer;
      out.restoring_spring += part[t].restoring_spring;
      out.species_drive += part[t].species_drive;
      out.walls += part[t].walls;
      out.bumpy_walls += part[t].bumpy_walls;
      out.entries += part[t].entries;
      out.touching += part[t].touching;
    }
    return out;
  }

 private:
  int team() const { return p_.size() >= kParallelMin ? std::min(threads_, kMaxThreads) : 1; }

  // Thread t of nt takes the particles [block_start(t), block_start(t + 1)) in every pass of a
  // step (kick-drift, effects, pairs, final kick), so its particles stay in its own core's cache
  // from pass to pass. With contacts the blocks share the list's entries equally (the pair loop
  // is most of the work, and the top of the bed, under the lid, has fewer partners per particle
  // than the core).
  std::size_t block_start(std::size_t t, std::size_t nt) const {
    const std::size_t n = p_.size();
    if (t >= nt) return n;
    if (!effects_.contacts || nl_.start.size() != n + 1) return thread_block(n, t, nt).first;
    const std::int32_t* start = nl_.start.data();
    const auto target = static_cast<std::int32_t>(static_cast<std::int64_t>(start[n]) * static_cast<std::int64_t>(t) /
                                                  static_cast<std::int64_t>(nt));
    return static_cast<std::size_t>(std::lower_bound(start, start + n, target) - start);
  }

  // One thread's share of a force evaluation. Written once at the end of each phase (neighbouring
  // threads' entries share a cache line).
  struct Part {
    double lid_f = 0.0;
    std::int64_t gravity = 0, shear_stabilizer = 0, restoring_spring = 0, species_drive = 0, walls = 0, bumpy_walls = 0;
    std::int64_t entries = 0, touching = 0;
    std::size_t spill_begin = 0, spill_size = 0;  // the partners [begin, begin + size) in the spill
    std::exception_ptr error;                     // an exception must not leave an OpenMP region
  };

  void final_kick(const ParticleView& V, double h, std::size_t k0, std::size_t k1) { final_kick_block(V, h, k0, k1); }

  // The spills of threads u < t into t's block [k0, k1), in thread order.
  void add_spills(const Part* part, std::size_t t, std::size_t k0, std::size_t k1) {
    double* Fx = p_.fx.data(); double* Fy = p_.fy.data(); double* Fz = p_.fz.data();
    double* Tx = p_.tx.data(); double* Ty = p_.ty.data(); double* Tz = p_.tz.data();
    for (std::size_t u = 0; u < t; ++u) {
      const std::size_t b0 = std::max(k0, part[u].spill_begin);
      const std::size_t b1 = std::min(k1, part[u].spill_begin + part[u].spill_size);
      const double* o = spills_[u].data();
      for (std::size_t k = b0; k < b1; ++k) {
        const double* q = o + 6 * (k - part[u].spill_begin);
        Fx[k] += q[0]; Fy[k] += q[1]; Fz[k] += q[2];
        Tx[k] += q[3]; Ty[k] += q[4]; Tz[k] += q[5];
      }
    }
  }

  // The body effects, one loop each, and the walls, over particles [k0, k1).
  void body_and_walls(const BodyForces& B, const Lid& lid_state, bool update_history, std::size_t k0, std::size_t k1,
                      Part& my) {
    const bool grav = B.gravity, stab = B.shear_stabilizer, spring = B.restoring_spring, walls = B.walls;
    Particles& P = p_;
    const ForceArrays F{P.fx.data(), P.fy.data(), P.fz.data(), P.tx.data(), P.ty.data(), P.tz.data()};
    if (grav) my.gravity = gravity_block(F.fz, P.mass.data(), B.g, k0, k1);
    if (stab)
      my.shear_stabilizer = shear_stabilizer_block(F.fx, P.mass.data(), P.z.data(), P.pvx.data(), B.K_s,
                                                   B.K_s_per_mass, B.shear_rate, k0, k1);
    if (spring) my.restoring_spring = species_force_block(F.fz, P.species.data(), B.F_l, B.F_s, k0, k1);
    if (B.species_drive) my.species_drive = species_force_block(F.fy, P.species.data(), B.Dy_l, B.Dy_s, k0, k1);
    if (!walls) return;
    my.walls = flat_walls(B, update_history, k0, k1, my.lid_f);
    if (!glued_.empty())
      my.bumpy_walls = bumpy_walls(LidFrame{lid_state.z, lid_state.x, B.lid_v, B.lid_pv}, update_history, k0, k1, my);
  }

  // The flat walls on particles [k0, k1) in batches (WallBatch above); returns the particles
  // visited and adds the particles' z force on the lid to lid_f.
  std::int64_t flat_walls(const BodyForces& B, bool update_history, std::size_t k0, std::size_t k1, double& lid_f) {
    Particles& P = p_;
    const WallMotion M{P.view(), B.lid_v, B.lid_pv};
    const ContactLaw law = law_;
    const double H = B.lid_z;
    double* xib_x = P.xib_x.data(); double* xib_y = P.xib_y.data();
    double* xit_x = P.xit_x.data(); double* xit_y = P.xit_y.data();
    double* Fx = P.fx.data(); double* Fy = P.fy.data(); double* Fz = P.fz.data();
    double* Tx = P.tx.data(); double* Ty = P.ty.data(); double* Tz = P.tz.data();
    WallBatch& W = tls_walls;
    int kept = 0;
    double lid_sum = 0.0;
    auto flush = [&] {
      if (update_history) evaluate_walls_with_history(W, kept, M, law);
      else evaluate_walls_frozen_history(W, kept, M, law);
      for (int c = 0; c < kept; ++c) {
        const auto k = static_cast<std::size_t>(W.k[c]);
        Fx[k] += W.Fx[c]; Fy[k] += W.Fy[c]; Fz[k] += W.Fz[c];
        Tx[k] += W.Tx[c]; Ty[k] += W.Ty[c]; Tz[k] += W.Tz[c];
        if (W.lid[c] != 0.0) {
          lid_sum += W.lid_fz[c];
          xit_x[k] = W.xi_x[c]; xit_y[k] = W.xi_y[c];
        } else {
          xib_x[k] = W.xi_x[c]; xib_y[k] = W.xi_y[c];
        }
      }
      kept = 0;
    };
    // A contact that is open forgets its spring; a touching one gets its new spring in the flush.
    auto add = [&](std::size_t k, double top, double gap, double sx, double sy) {
      W.k[kept] = static_cast<std::int32_t>(k);
      W.lid[kept] = top;
      W.gap[kept] = gap;
      W.xi_x[kept] = sx; W.xi_y[kept] = sy;
      if (++kept == WallBatch::kCapacity) flush();
    };
    std::int64_t visits = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      ++visits;
      const double r = P.radius[k], z = P.z[k];
      const bool floor = touches_wall(z, 0.0, r), top = touches_wall(z, H, r);
      if (floor) add(k, 0.0, z, xib_x[k], xib_y[k]);
      else xib_x[k] = xib_y[k] = 0.0;
      if (top) add(k, 1.0, z - H, xit_x[k], xit_y[k]);
      else xit_x[k] = xit_y[k] = 0.0;
    }
    flush();
    lid_f += lid_sum;
    return visits;
  }

  // The glued spheres of the bumpy walls, after the flat walls, on the particles of [k0, k1)
  // within their reach; returns the particles whose glued spheres were looked up.
  std::int64_t bumpy_walls(const LidFrame& lid, bool update_history, std::size_t k0, std::size_t k1, Part& my) {
    Particles& P = p_;
    GluedWalls& glued = glued_;
    const ContactLaw law = law_;
    std::int64_t visits = 0;
    double lid_f = 0.0;
    try {
      for (std::size_t k = k0; k < k1; ++k) {
        if (!near_glued(glued, P.radius[k], P.z[k], lid.z)) {
          if (update_history) forget_glued(glued, P.id[k]);
          continue;
        }
        ++visits;
        Vec3 f{P.fx[k], P.fy[k], P.fz[k]}, tq{P.tx[k], P.ty[k], P.tz[k]};
        const SphereMotion m{Vec3{P.vx[k], P.vy[k], P.vz[k]}, Vec3{P.wx[k], P.wy[k], P.wz[k]},
                             Vec3{P.pvx[k], P.pvy[k], P.pvz[k]}, Vec3{P.pwx[k], P.pwy[k], P.pwz[k]}};
        lid_f += glued_forces(glued, law, P.id[k], Vec3{P.x[k], P.y[k], P.z[k]}, P.radius[k], P.mass[k], m, lid,
                              update_history, f, tq);
        P.fx[k] = f.x; P.fy[k] = f.y; P.fz[k] = f.z;
        P.tx[k] = tq.x; P.ty[k] = tq.y; P.tz[k] = tq.z;
      }
    } catch (...) {
      my.error = std::current_exception();
    }
    my.lid_f += lid_f;
    return visits;
  }

  // Pair contacts of the particles a in [k0, k1) over the half list (the batch passes above).
  // Forces on partners b >= k1 go to this thread's spill buffer: a partner b > a lies in the
  // block or above it, within about two cell layers (the list is sorted by cell, z slowest), so
  // the spill is short and no thread writes another's block while the loops run.
  void pair_contacts(bool update_history, std::size_t k0, std::size_t k1, Part& my) {
    const std::size_t n = p_.size();
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const double L = box_.length, W = box_.width;
    const ContactLaw law = law_;
    const std::int32_t* start = nl_.start.data();
    const std::int32_t* nj = nl_.j.data();
    const double* meff = nl_.m_eff.data();
    double* xi = nl_.xi.data();
    double* Fx = p_.fx.data(); double* Fy = p_.fy.data(); double* Fz = p_.fz.data();
    double* Tx = p_.tx.data(); double* Ty = p_.ty.data(); double* Tz = p_.tz.data();
    const ParticleView M = p_.view();
    std::int64_t touching = 0, examined = 0;
    // The spill covers [k1, highest partner of the block] (nothing for the last block).
    std::int32_t top = -1;
    if (k1 < n)
      for (std::int32_t e = start[k0]; e < start[k1]; ++e) top = std::max(top, nj[e]);
    const std::size_t m = top >= static_cast<std::int32_t>(k1) ? static_cast<std::size_t>(top) + 1 - k1 : 0;
    std::vector<double>& spill = spills_[t];
    if (spill.size() < 6 * m) spill.resize(6 * m);
    std::fill(spill.begin(), spill.begin() + static_cast<std::ptrdiff_t>(6 * m), 0.0);
    my.spill_begin = k1;
    my.spill_size = m;
    double* sp = spill.data();
    PairBatch& B = tls_batch;
    int kept = 0;  // slots in use (a local, not B.size: the batch's int stores could alias it)
    auto flush = [&] {
      B.size = kept;
      if (update_history) evaluate_batch_with_history(B, M, law);
      else evaluate_batch_frozen_history(B, M, law);
      for (int c = 0; c < B.size; ++c) {
        const auto a = static_cast<std::size_t>(B.a[c]), b = static_cast<std::size_t>(B.b[c]);
        Fx[a] += B.Fx[c]; Fy[a] += B.Fy[c]; Fz[a] += B.Fz[c];
        Tx[a] += B.Tax[c]; Ty[a] += B.Tay[c]; Tz[a] += B.Taz[c];
        if (b < k1) {
          Fx[b] -= B.Fx[c]; Fy[b] -= B.Fy[c]; Fz[b] -= B.Fz[c];
          Tx[b] += B.Tbx[c]; Ty[b] += B.Tby[c]; Tz[b] += B.Tbz[c];
        } else {
          double* o = sp + 6 * (b - k1);
          o[0] -= B.Fx[c]; o[1] -= B.Fy[c]; o[2] -= B.Fz[c];
          o[3] += B.Tbx[c]; o[4] += B.Tby[c]; o[5] += B.Tbz[c];
        }
        double* s = xi + 3 * static_cast<std::size_t>(B.entry[c]);
        s[0] = B.sx[c]; s[1] = B.sy[c]; s[2] = B.sz[c];
      }
      touching += B.size;
      kept = 0;
    };
    for (std::size_t a = k0; a < k1; ++a) {
      // Particle a's state in registers (the batch stores could alias it otherwise).
      const Vec3 xa = position_of(M, a);
      const double ra = M.radius[a];
      const std::int32_t e1 = start[a + 1];
      examined += e1 - start[a];
      for (std::int32_t e = start[a]; e < e1; ++e) {
        const auto b = static_cast<std::size_t>(nj[e]);
        const PairGeometry g = pair_geometry(xa, ra, M, b, L, W);
        // Every entry is written to the next slot, and the slot is kept only when the pair
        // touches: no branch on touching, which is a coin flip in a dense bed.
        double* s = xi + 3 * static_cast<std::size_t>(e);
        const int c = kept;
        B.entry[c] = e; B.a[c] = static_cast<std::int32_t>(a); B.b[c] = static_cast<std::int32_t>(b);
        B.rx[c] = g.r.x; B.ry[c] = g.r.y; B.rz[c] = g.r.z; B.d2[c] = g.d2;
        B.meff[c] = meff[e];
        B.sx[c] = s[0]; B.sy[c] = s[1]; B.sz[c] = s[2];
        // An open contact forgets its spring; a touching one gets its new spring in pass 3.
        if (update_history) s[0] = s[1] = s[2] = 0.0;
        kept += g.touching() ? 1 : 0;
        if (kept == PairBatch::kCapacity) flush();
      }
    }
    flush();
    my.touching = touching;
    my.entries = examined;
  }

  Particles& p_;
  NeighborList& nl_;
  const Box& box_;
  const ContactLaw& law_;
  const Effects& effects_;
  GluedWalls& glued_;
  std::vector<std::vector<double>>& spills_;
  int threads_;
};

}  // namespace

StepInputs System::step_inputs() const {
  StepInputs in;
  in.law = law_;
  in.effects = effects_;
  in.bed = bed_;
  in.L = box_.length;
  in.W = box_.width;
  in.skin = num_.skin;
  in.shear_rate = current_shear_rate();
  in.spring_acts = restoring_spring_acts();
  in.K_r = phys_.K_r;
  in.g = phys_.gravity;
  in.K_s = phys_.K_s;
  in.K_s_per_mass = phys_.K_s_per_mass;
  in.drive_alpha = shearing_ ? phys_.drive_alpha : 0.0;  // the drag is measured in the sheared flow
  in.lid_load = effects_.walls ? lid_load() : LidLoad{0.0, 1.0};
  return in;
}

void System::refresh() {
  if (accel_.p) {
    accel_.p->refresh(step_inputs(), timers_);
    accel_.stale = accel_.list_stale = true;
    return;
  }
  CpuBackend b(p_, nl_, box_, law_, effects_, glued_, spills_, threads_);
  refresh_state(b, st_, timers_, step_inputs());
}

void System::set_glued_walls(GluedWalls g) {
  if (!effects_.walls) throw std::invalid_argument("bumpy walls need the \"walls\" effect");
  if (accel_.p) throw std::logic_error("set_glued_walls: detach the accelerator first");
  if (g.slot_j.size() != p_.size() * GluedWalls::kSlots || g.L != box_.length || g.W != box_.width)
    throw std::invalid_argument("glued walls made for another bed or box");
  glued_ = std::move(g);
}

void System::attach(std::unique_ptr<Accelerator> a) {
  if (!glued_.empty())
    throw std::invalid_argument("the GPU backend has no bumpy walls yet: use dem.walls.type = \"flat\" or the CPU");
  synchronize();
  accel_.p = std::move(a);
  accel_.stale = accel_.list_stale = false;
}

void System::detach() {
  synchronize();
  accel_.p.reset();
}

void System::take_state(Particles p, NeighborList* list, const StepState& st) {
  p_ = std::move(p);
  if (list) nl_ = std::move(*list);
  st_ = st;
}

void System::require_state() const {
  if (accel_.stale)
    throw std::logic_error("the host copy of the DEM state lags the accelerator: call synchronize_state() first");
}

void System::require_list() const {
  if (accel_.stale || accel_.list_stale)
    throw std::logic_error("the host copy of the neighbour list lags the accelerator: call synchronize() first");
}

void System::pull(bool with_list) {
  accel_.stale = false;
  if (with_list) accel_.list_stale = false;
  accel_.p->download(*this, with_list);
}

void System::step() {
  if (accel_.p) {
    accel_.p->step(step_inputs(), timers_);
    accel_.stale = accel_.list_stale = true;
    const StepState& a = accel_.p->state();  // the clock as the step driver advanced it there
    st_.time = a.time;
    st_.counters.steps = a.counters.steps;
    return;
  }
  CpuBackend b(p_, nl_, box_, law_, effects_, glued_, spills_, threads_);
  advance_step(b, st_, timers_, step_inputs());
}

double System::kinetic_energy() const {
  if (accel_.p) return accel_.p->kinetic_energy();
  const ParticleView V = p_.view();
  double e = 0.0;
  for (std::size_t k = 0; k < V.n; ++k) e += kinetic_energy_of(V, k);
  return e;
}

Vec3 System::momentum() const {
  require_state();
  Vec3 m{0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < p_.size(); ++k) m = m + p_.mass[k] * Vec3{p_.vx[k], p_.vy[k], p_.vz[k]};
  return m;
}

bool System::finite() const {
  require_state();
  for (std::size_t k = 0; k < p_.size(); ++k)
    if (!std::isfinite(p_.x[k] + p_.y[k] + p_.z[k] + p_.vx[k] + p_.vy[k] + p_.vz[k])) return false;
  return true;
}

}  // namespace segflow::dem
