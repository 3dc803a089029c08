// The CUDA backend's step, written once over an execution policy Exec (exec_cuda.cuh: the GPU;
// exec_host.hpp: serial loops on the CPU, so the CPU test suite checks this logic without a GPU).
//
// Data: device-resident structure of arrays, the same 33 double arrays as Particles (one buffer,
// in Particles::double_arrays() order) plus species and id. The step is step_driver.hpp's, the
// same as the CPU's; this engine is its backend:
//   kick_drift: one kernel (integrator.hpp), then one reduction for the species heights and the
//      largest non-affine displacement (a few doubles copied back for the driver's rules);
//   build_list: on the device: cell keys (cell_grid.hpp), stable sort by key (CUB's radix sort),
//      particles permuted into cell order, cell starts by binary search, a FULL list (both
//      directions of every pair, counted, scanned, filled), so that
//   forces: one kernel gives each particle its own thread and needs no atomics: body effects,
//      walls and every pair of its row (particle_steps.hpp); the lid force is a reduction of
//      per-particle contributions; final_kick is its own kernel.
// Phases are timed by the policy's clock (CUDA events on the device).
// Contact history: each direction of a pair holds its own spring (xi_ba = -xi_ab; the kernels are
// exactly antisymmetric under a <-> b in IEEE arithmetic, so the two copies stay exact negatives).
// A rebuild carries it by particle-pair key: the old list is kept with partner ids, and each new
// entry (a, b) looks its spring up in the old row of id(a). Upload converts the CPU's half list
// into that form, download converts back, so a state moves between CPU and GPU with its history.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dem/accelerator.hpp"
#include "dem/cell_grid.hpp"
#include "dem/contact.hpp"
#include "dem/effects.hpp"
#include "dem/integrator.hpp"
#include "dem/particle_steps.hpp"
#include "dem/particle_view.hpp"
#include "dem/step_driver.hpp"
#include "dem/step_rules.hpp"
#include "dem/system.hpp"

namespace segflow::dem {

// Raw pointers to the device arrays (the particles' view, particle_view.hpp, and the full list),
// passed by value into the kernels.
struct DeviceView : ParticleView {
  const std::int32_t *start, *j;  // full list
  const double* m_eff;
  double* xi;  // 3 per entry: the spring of the row's particle relative to the partner
};

// The order of the 33 arrays in DeviceView and in Particles::double_arrays() (checked at upload).
inline const char* const* device_array_names() {
  static const char* const names[] = {"x",   "y",   "z",      "vx",   "vy",       "vz",          "wx",
                                      "wy",  "wz",  "fx",     "fy",   "fz",       "tx",          "ty",
                                      "tz",  "pvx", "pvy",    "pvz",  "pwx",      "pwy",         "pwz",
                                      "radius", "mass", "inv_mass", "inv_inertia", "volume", "xib_x",
                                      "xib_y", "xit_x", "xit_y", "x0", "y0",   "z0"};
  return names;
}
constexpr int kDeviceArrays = 33;

struct Sum3 {
  double a, b, c;
};

template <class Exec>
class DeviceEngine final : public Accelerator {
 public:
  explicit DeviceEngine(const System& host) { upload(host); }
  ~DeviceEngine() override { free_all(); }
  DeviceEngine(const DeviceEngine&) = delete;
  DeviceEngine& operator=(const DeviceEngine&) = delete;

  const char* name() const override { return Exec::name(); }

  // ---- upload: the host System's whole state, its half list turned into the old full list ----
  void upload(const System& s) {
    const Particles& p = s.particles();
    n_ = p.size();
    box_ = s.box();
    effects_ = s.effects();
    law_ = s.law();
    skin_ = s.neighbors().skin;
    bed_ = s.bed_totals();
    st_ = s.step_state();
    nl_builds_ = s.neighbors().builds;

    const std::vector<Particles::ConstNamedArray> arrays = p.double_arrays();
    if (arrays.size() != static_cast<std::size_t>(kDeviceArrays))
      throw std::logic_error("DeviceEngine: Particles has " + std::to_string(arrays.size()) + " arrays, the engine 33");
    for (int a = 0; a < kDeviceArrays; ++a)
      if (std::string(arrays[static_cast<std::size_t>(a)].name) != device_array_names()[a])
        throw std::logic_error(std::string("DeviceEngine: array order differs at ") + arrays[static_cast<std::size_t>(a)].name);
    ensure(data_, kDeviceArrays * n_);
    ensure(data2_, kDeviceArrays * n_);
    for (int a = 0; a < kDeviceArrays; ++a)
      ex_.to_device(data_.p + static_cast<std::size_t>(a) * n_, arrays[static_cast<std::size_t>(a)].values->data(), n_);
    ensure(species_, n_);
    ensure(species2_, n_);
    ensure(id_, n_);
    ensure(id2_, n_);
    ex_.to_device(species_.p, p.species.data(), n_);
    ex_.to_device(id_.p, p.id.data(), n_);
    for (auto* b : {&red0_, &red1_, &red2_}) ensure(*b, n_);
    ensure(keys_, n_);
    ensure(order_, n_);
    ensure(count_, n_ + 1);
    ensure(row_of_id_, n_);

    // The CPU's half list (row a: partners b > a with the spring of a relative to b) as the
    // "old" full list the first device build carries history from.
    const NeighborList& nl = s.neighbors();
    std::vector<std::int32_t> ostart(n_ + 1, 0), opartner, rows(n_);
    std::vector<double> oxi;
    if (effects_.contacts && nl.start.size() == n_ + 1) {
      for (std::size_t a = 0; a < n_; ++a)
        for (std::int32_t e = nl.start[a]; e < nl.start[a + 1]; ++e) {
          ++ostart[a + 1];
          ++ostart[static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)]) + 1];
        }
      for (std::size_t a = 0; a < n_; ++a) ostart[a + 1] += ostart[a];
      opartner.resize(static_cast<std::size_t>(ostart[n_]));
      oxi.resize(3 * opartner.size());
      std::vector<std::int32_t> fill(ostart.begin(), ostart.end() - 1);
      for (std::size_t a = 0; a < n_; ++a)
        for (std::int32_t e = nl.start[a]; e < nl.start[a + 1]; ++e) {
          const auto b = static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)]);
          const double* x = &nl.xi[3 * static_cast<std::size_t>(e)];
          const auto sa = static_cast<std::size_t>(fill[a]++), sb = static_cast<std::size_t>(fill[b]++);
          opartner[sa] = p.id[b];
          opartner[sb] = p.id[a];
          for (std::size_t c = 0; c < 3; ++c) {
            oxi[3 * sa + c] = x[c];
            oxi[3 * sb + c] = -x[c];
          }
        }
    }
    for (std::size_t a = 0; a < n_; ++a) rows[static_cast<std::size_t>(p.id[a])] = static_cast<std::int32_t>(a);
    ensure(old_start_, n_ + 1);
    ex_.to_device(old_start_.p, ostart.data(), n_ + 1);
    ensure(old_partner_, opartner.size());
    ex_.to_device(old_partner_.p, opartner.data(), opartner.size());
    ensure(old_xi_, oxi.size());
    ex_.to_device(old_xi_.p, oxi.data(), oxi.size());
    ex_.to_device(row_of_id_.p, rows.data(), n_);
    have_old_ = !opartner.empty();
    set_view();
    if (effects_.contacts) build(/*history_from_list=*/false);
    st_.build_time = st_.time;
    st_.build_shear = s.current_shear_rate();
  }

  // ---- download: the state back into the host System; with_list the half list too (in the
  // device's particle order; without it the host's list is stale, and System knows it) ----
  void download(System& s, bool with_list) override {
    Particles p;
    p.resize(n_);
    std::vector<Particles::NamedArray> arrays = p.double_arrays();
    for (int a = 0; a < kDeviceArrays; ++a)
      ex_.to_host(arrays[static_cast<std::size_t>(a)].values->data(), data_.p + static_cast<std::size_t>(a) * n_, n_);
    ex_.to_host(p.species.data(), species_.p, n_);
    ex_.to_host(p.id.data(), id_.p, n_);
    NeighborList nl;
    nl.skin = skin_;
    nl.builds = nl_builds_;
    nl.start.assign(n_ + 1, 0);
    if (with_list && effects_.contacts) {
      std::vector<std::int32_t> st(n_ + 1), jj(entries_);
      std::vector<double> me(entries_), xx(3 * entries_);
      ex_.to_host(st.data(), start_.p, n_ + 1);
      ex_.to_host(jj.data(), j_.p, entries_);
      ex_.to_host(me.data(), m_eff_.p, entries_);
      ex_.to_host(xx.data(), xi_.p, 3 * entries_);
      for (std::size_t a = 0; a < n_; ++a) {
        for (std::int32_t e = st[a]; e < st[a + 1]; ++e) {
          const auto ue = static_cast<std::size_t>(e);
          if (static_cast<std::size_t>(jj[ue]) <= a) continue;
          nl.j.push_back(jj[ue]);
          nl.m_eff.push_back(me[ue]);
          nl.xi.insert(nl.xi.end(), {xx[3 * ue], xx[3 * ue + 1], xx[3 * ue + 2]});
        }
        nl.start[a + 1] = static_cast<std::int32_t>(nl.j.size());
      }
    }
    StepState out = st_;
    out.counters.touching = effects_.contacts ? touching() : 0;
    out.rebuild_due = false;
    s.take_state(std::move(p), with_list ? &nl : nullptr, out);
  }

  double kinetic_energy() override {
    const DeviceView v = view_;
    return ex_.transform_reduce(
        n_, [=] SEGFLOW_LAMBDA(std::size_t k) { return kinetic_energy_of(v, k); }, 0.0,
        [] SEGFLOW_LAMBDA(double a, double b) { return a + b; });
  }

  // Pair contacts (each once) at the current positions.
  std::int64_t touching() {
    const DeviceView v = view_;
    const double L = box_.length, W = box_.width;
    return ex_.transform_reduce(
        n_,
        [=] SEGFLOW_LAMBDA(std::size_t a) {
          std::int64_t c = 0;
          for (std::int32_t e = v.start[a]; e < v.start[a + 1]; ++e) {
            const auto b = static_cast<std::size_t>(v.j[e]);
            if (b <= a) continue;
            c += pair_geometry(position_of(v, a), v.radius[a], v, b, L, W).touching() ? 1 : 0;
          }
          return c;
        },
        std::int64_t{0}, [] SEGFLOW_LAMBDA(std::int64_t a, std::int64_t b) { return a + b; });
  }

  // ---- the step (step_driver.hpp) with this engine as its backend ----
  void step(const StepInputs& in, Timers& timers) override { advance_step(*this, st_, timers, in); }
  const StepState& state() const override { return st_; }
  void refresh(const StepInputs& in, Timers& timers) override { refresh_state(*this, st_, timers, in); }

  // The backend's operations (step_driver.hpp); public because CUDA's extended lambdas may not
  // live in private member functions.
  using Mark = typename Exec::Mark;
  Mark mark() { return ex_.mark(); }
  double seconds_since(Mark m) { return ex_.seconds_since(m); }
  void build_list() { build(true); }
  void clear_forces() {}  // the force kernel writes each particle's force and torque whole

  void predict_current() {
    const DeviceView v = view_;
    ex_.for_each(n_, [=] SEGFLOW_LAMBDA(std::size_t k) { predict_current_particle(v, k); });
  }

  DriftTotals species_sums() {
    const DeviceView v = view_;
    const Sum3 zs = ex_.transform_reduce(
        n_, [=] SEGFLOW_LAMBDA(std::size_t k) {
          const double zv = height_volume(v, k);
          return is_large(v, k) ? Sum3{zv, 0.0, 0.0} : Sum3{0.0, zv, 0.0};
        },
        Sum3{0.0, 0.0, 0.0}, [] SEGFLOW_LAMBDA(Sum3 a, Sum3 b) { return Sum3{a.a + b.a, a.b + b.b, 0.0}; });
    DriftTotals d;
    d.zv_large = zs.a;
    d.zv_small = zs.b;
    return d;
  }

  DriftTotals kick_drift(const KickDriftStep& S) {
    const DeviceView v = view_;
    double* r0 = red0_.p;
    double* r1 = red1_.p;
    double* r2 = red2_.p;
    ex_.for_each(n_, [=] SEGFLOW_LAMBDA(std::size_t k) {
      r2[k] = kick_drift_particle(v, k, S);
      const double zv = height_volume(v, k);
      const bool large = is_large(v, k);
      r0[k] = large ? zv : 0.0;
      r1[k] = large ? 0.0 : zv;
    });
    const Sum3 red = ex_.transform_reduce(
        n_, [=] SEGFLOW_LAMBDA(std::size_t k) { return Sum3{r0[k], r1[k], r2[k]}; }, Sum3{0.0, 0.0, 0.0},
        [] SEGFLOW_LAMBDA(Sum3 a, Sum3 b) { return Sum3{a.a + b.a, a.b + b.b, a.c > b.c ? a.c : b.c}; });
    DriftTotals d;
    d.zv_large = red.a;
    d.zv_small = red.b;
    d.moved_beyond_limit = red.c > S.limit2;
    return d;
  }

  // Body effects, walls and pairs in one kernel (booked under contacts). The fused kernel visits
  // every particle once for all listed effects, so each listed body effect and the walls count n
  // visits per evaluation and the contacts the list's entries; touching pairs are counted when
  // the state is downloaded (a reduction per step would cost more than it tells).
  ForceTotals forces(const BodyForces& B, const Lid&, bool update_history, double kick_half_dt, Timers& tm) {
    const Mark m = mark();
    const bool walls = B.walls, pairs = effects_.contacts;
    ForceTotals out;
    const auto visits = static_cast<std::int64_t>(n_);
    out.gravity = B.gravity ? visits : 0;
    out.shear_stabilizer = B.shear_stabilizer ? visits : 0;
    out.restoring_spring = B.restoring_spring ? visits : 0;
    out.species_drive = B.species_drive ? visits : 0;
    out.walls = walls ? visits : 0;  // (no bumpy walls here: System::attach refuses them)
    out.entries = pairs ? static_cast<std::int64_t>(entries_) : 0;
    const DeviceView v = view_;
    const ContactLaw law = law_;
    const double L = box_.length, W = box_.width;
    double* lidf = red0_.p;
    ex_.for_each(n_, [=] SEGFLOW_LAMBDA(std::size_t k) {
      Vec3 f = body_forces(B, is_large(v, k), v.mass[k], v.z[k], v.pvx[k]), t{0.0, 0.0, 0.0};
      lidf[k] = walls ? flat_walls_on_particle(law, v, k, B.lid_z, B.lid_v, B.lid_pv, update_history, f, t) : 0.0;
      if (pairs) {
        const Vec3 xa = position_of(v, k);
        const double ra = v.radius[k];
        const std::int32_t e1 = v.start[k + 1];
        for (std::int32_t e = v.start[k]; e < e1; ++e) {
          const auto b = static_cast<std::size_t>(v.j[e]);
          const PairGeometry g = pair_geometry(xa, ra, v, b, L, W);
          double* s = v.xi + 3 * static_cast<std::size_t>(e);
          if (!g.touching()) {
            if (update_history) s[0] = s[1] = s[2] = 0.0;  // an open contact forgets its spring
            continue;
          }
          Vec3 hs{s[0], s[1], s[2]};
          const ContactResult c = pair_contact(law, v, k, b, g.r, g.d2, v.m_eff[e], hs, update_history);
          s[0] = hs.x; s[1] = hs.y; s[2] = hs.z;
          f = f + c.force;
          t = t + c.torque_a;
        }
      }
      v.fx[k] = f.x; v.fy[k] = f.y; v.fz[k] = f.z;
      v.tx[k] = t.x; v.ty[k] = t.y; v.tz[k] = t.z;
    });
    if (walls)
      out.lid_fz = ex_.transform_reduce(
          n_, [=] SEGFLOW_LAMBDA(std::size_t k) { return lidf[k]; }, 0.0,
          [] SEGFLOW_LAMBDA(double a, double b) { return a + b; });
    tm.contacts += seconds_since(m);
    if (kick_half_dt != 0.0) {
      const Mark mk = mark();
      final_kick(kick_half_dt);
      tm.integrate += seconds_since(mk);
    }
    return out;
  }

  // A kernel of its own: the force kernel reads the partners' velocities.
  void final_kick(double h) {
    const DeviceView v = view_;
    ex_.for_each(n_, [=] SEGFLOW_LAMBDA(std::size_t k) { final_kick_particle(v, k, h); });
  }

  // The neighbour build. history_from_list: carry the springs of the current device list
  // (false right after upload, where the old list came from the host).
  void build(bool history_from_list) {
    DeviceView v = view_;
    const std::size_t n = n_;
    // 1. Old list with partner ids, and each id's old row.
    if (history_from_list && entries_ > 0) {
      std::swap(old_start_, start_);
      std::swap(old_xi_, xi_);
      ensure(old_partner_, entries_);
      const std::int32_t* jj = j_.p;
      const std::int32_t* ids = id_.p;
      std::int32_t* op = old_partner_.p;
      ex_.for_each(entries_, [=] SEGFLOW_LAMBDA(std::size_t e) { op[e] = ids[jj[e]]; });
      std::int32_t* rows = row_of_id_.p;
      ex_.for_each(n, [=] SEGFLOW_LAMBDA(std::size_t a) { rows[ids[a]] = static_cast<std::int32_t>(a); });
      have_old_ = true;
    } else if (history_from_list) {
      have_old_ = false;
    }
    // 2. The grid (as neighbor.cpp): z range by reduction.
    const Sum3 zr = ex_.transform_reduce(
        n, [=] SEGFLOW_LAMBDA(std::size_t k) { return Sum3{v.z[k], v.z[k], 0.0}; }, Sum3{1e300, -1e300, 0.0},
        [] SEGFLOW_LAMBDA(Sum3 a, Sum3 b) { return Sum3{a.a < b.a ? a.a : b.a, a.b > b.b ? a.b : b.b, 0.0}; });
    const CellGrid g = make_cell_grid(box_.length, box_.width, zr.a, zr.b, bed_.cut_max);
    const std::size_t ncell = g.cells();
    // 3. Cell keys, stable sort, permutation of every array into cell order.
    std::int32_t* keys = keys_.p;
    std::int32_t* order = order_.p;
    ex_.for_each(n, [=] SEGFLOW_LAMBDA(std::size_t k) {
      keys[k] = g.cell(v.x[k], v.y[k], v.z[k]);
      order[k] = static_cast<std::int32_t>(k);
    });
    ex_.sort_pairs(keys, order, n);
    const double* src = data_.p;
    double* dst = data2_.p;
    ex_.for_each(static_cast<std::size_t>(kDeviceArrays) * n, [=] SEGFLOW_LAMBDA(std::size_t q) {
      const std::size_t a = q / n, k = q % n;
      dst[q] = src[a * n + static_cast<std::size_t>(order[k])];
    });
    std::swap(data_, data2_);
    {
      const std::uint8_t* s8 = species_.p;
      std::uint8_t* d8 = species2_.p;
      const std::int32_t* si = id_.p;
      std::int32_t* di = id2_.p;
      ex_.for_each(n, [=] SEGFLOW_LAMBDA(std::size_t k) {
        d8[k] = s8[order[k]];
        di[k] = si[order[k]];
      });
      std::swap(species_, species2_);
      std::swap(id_, id2_);
    }
    set_view();
    v = view_;
    ex_.for_each(n, [=] SEGFLOW_LAMBDA(std::size_t k) {
      v.x0[k] = v.x[k];
      v.y0[k] = v.y[k];
      v.z0[k] = v.z[k];
    });
    // 4. Cell starts: the first sorted index with key >= c (binary search over sorted keys).
    ensure(cell_start_, ncell + 1);
    std::int32_t* cs = cell_start_.p;
    const std::int32_t ni = static_cast<std::int32_t>(n);
    ex_.for_each(ncell + 1, [=] SEGFLOW_LAMBDA(std::size_t c) {
      std::int32_t lo = 0, hi = ni;
      const auto key = static_cast<std::int32_t>(c);
      while (lo < hi) {
        const std::int32_t mid = lo + (hi - lo) / 2;
        if (keys[mid] < key) lo = mid + 1;
        else hi = mid;
      }
      cs[c] = lo;
    });
    // 5. Full list: count, scan, fill (with the springs looked up by pair key).
    const double L = box_.length, W = box_.width, hL = 0.5 * L, hW = 0.5 * W, skin = skin_;
    std::int32_t* cnt = count_.p;
    auto visit = [=] SEGFLOW_LAMBDA(std::size_t a, std::int32_t* out_j, double* out_m, double* out_xi,
                                    const std::int32_t* ostart, const std::int32_t* opartner, const double* oxi,
                                    const std::int32_t* rows, bool have_old) -> std::int32_t {
      std::int32_t count = 0;
      const std::int32_t ida = v.id[a];
      const std::int32_t row = have_old ? rows[ida] : 0;
      for_each_stencil_cell(g, g.cell(v.x[a], v.y[a], v.z[a]), [&](int jc) {
        for (std::int32_t b = cs[jc]; b < cs[jc + 1]; ++b) {
          const auto bb = static_cast<std::size_t>(b);
          if (bb == a) continue;
          const double ddx = min_image(v.x[a] - v.x[bb], L, hL);
          const double ddy = min_image(v.y[a] - v.y[bb], W, hW);
          const double ddz = v.z[a] - v.z[bb];
          const double rc = v.radius[a] + v.radius[bb] + skin;
          if (ddx * ddx + ddy * ddy + ddz * ddz >= rc * rc) continue;
          if (out_j) {
            out_j[count] = b;
            out_m[count] = reduced_mass(v.mass[a], v.mass[bb]);
            double* s = out_xi + 3 * count;
            s[0] = s[1] = s[2] = 0.0;
            if (have_old) carried_spring(ostart, opartner, oxi, row, v.id[bb], 1.0, s);
          }
          ++count;
        }
      });
      return count;
    };
    ex_.for_each(n, [=] SEGFLOW_LAMBDA(std::size_t a) {
      cnt[a] = visit(a, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, false);
    });
    std::int32_t zero = 0;
    ex_.to_device(cnt + n, &zero, 1);
    ensure(start_, n + 1);
    ex_.exclusive_scan(cnt, start_.p, n + 1);
    std::int32_t total = 0;
    ex_.to_host(&total, start_.p + n, 1);
    entries_ = static_cast<std::size_t>(total);
    ensure(j_, entries_);
    ensure(m_eff_, entries_);
    ensure(xi_, 3 * entries_);
    std::int32_t* st = start_.p;
    std::int32_t* jj = j_.p;
    double* mm = m_eff_.p;
    double* xx = xi_.p;
    const std::int32_t* ostart = old_start_.p;
    const std::int32_t* opartner = old_partner_.p;
    const double* oxi = old_xi_.p;
    const std::int32_t* rows = row_of_id_.p;
    const bool have_old = have_old_;
    ex_.for_each(n, [=] SEGFLOW_LAMBDA(std::size_t a) {
      const std::int32_t s0 = st[a];
      visit(a, jj + s0, mm + s0, xx + 3 * static_cast<std::size_t>(s0), ostart, opartner, oxi, rows, have_old);
    });
    ++nl_builds_;
    set_view();
  }

  std::size_t bytes() const override {
    std::size_t b = 0;
    b += data_.cap * sizeof(double) * 2 + (species_.cap + species2_.cap) + (id_.cap + id2_.cap) * 4;
    b += (red0_.cap + red1_.cap + red2_.cap) * sizeof(double) + (keys_.cap + order_.cap + count_.cap + row_of_id_.cap) * 4;
    b += (start_.cap + j_.cap + old_start_.cap + old_partner_.cap + cell_start_.cap) * 4;
    b += (m_eff_.cap + xi_.cap + old_xi_.cap) * sizeof(double);
    return b;
  }

 private:
  template <class T>
  struct Buf {
    T* p = nullptr;
    std::size_t cap = 0;
  };
  template <class T>
  void ensure(Buf<T>& b, std::size_t n) {
    if (n <= b.cap && b.p) return;
    if (b.p) ex_.release(b.p);
    const std::size_t c = n + n / 4 + 16;  // headroom: lists grow and shrink a little between builds
    b.p = ex_.template alloc<T>(c);
    b.cap = c;
  }
  template <class T>
  void drop(Buf<T>& b) {
    if (b.p) ex_.release(b.p);
    b.p = nullptr;
    b.cap = 0;
  }
  void free_all() {
    drop(data_); drop(data2_); drop(species_); drop(species2_); drop(id_); drop(id2_);
    drop(red0_); drop(red1_); drop(red2_); drop(keys_); drop(order_); drop(count_); drop(row_of_id_);
    drop(start_); drop(j_); drop(m_eff_); drop(xi_); drop(old_start_); drop(old_partner_); drop(old_xi_);
    drop(cell_start_);
  }
  void set_view() {
    double* const base = data_.p;
    double** members[kDeviceArrays] = {&view_.x,   &view_.y,   &view_.z,   &view_.vx,  &view_.vy,  &view_.vz,
                                       &view_.wx,  &view_.wy,  &view_.wz,  &view_.fx,  &view_.fy,  &view_.fz,
                                       &view_.tx,  &view_.ty,  &view_.tz,  &view_.pvx, &view_.pvy, &view_.pvz,
                                       &view_.pwx, &view_.pwy, &view_.pwz, &view_.radius, &view_.mass,
                                       &view_.inv_mass, &view_.inv_inertia, &view_.volume, &view_.xib_x,
                                       &view_.xib_y, &view_.xit_x, &view_.xit_y, &view_.x0, &view_.y0, &view_.z0};
    for (int a = 0; a < kDeviceArrays; ++a) *members[a] = base + static_cast<std::size_t>(a) * n_;
    view_.n = n_;
    view_.species = species_.p;
    view_.id = id_.p;
    view_.start = start_.p;
    view_.j = j_.p;
    view_.m_eff = m_eff_.p;
    view_.xi = xi_.p;
  }

  Exec ex_;
  std::size_t n_ = 0, entries_ = 0;
  Box box_;
  Effects effects_;
  ContactLaw law_;
  double skin_ = 0.0;
  BedTotals bed_;
  StepState st_;
  std::int64_t nl_builds_ = 0;
  bool have_old_ = false;
  DeviceView view_{};
  Buf<double> data_, data2_, red0_, red1_, red2_, m_eff_, xi_, old_xi_;
  Buf<std::uint8_t> species_, species2_;
  Buf<std::int32_t> id_, id2_, keys_, order_, count_, row_of_id_, start_, j_, old_start_, old_partner_, cell_start_;
};

}  // namespace segflow::dem
