// Transport measurements: the species drive pushes the species apart with the force it names and
// keeps the bed's momentum; the drift estimator recovers known species velocities through the
// periodic boundary; the depth-resolved MSD recovers a diffusivity that changes with height.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "dem/system.hpp"
#include "dem/transport.hpp"
#include "tests/dem/helpers.hpp"

using namespace segflow::dem;
using namespace segflow::dem::testing;

TEST_CASE("species drive in the non-interacting limit: each particle accelerates along y as alpha mbar_l g / m_k says",
          "[dem][transport]") {
  // Fails if the drive's force has the wrong size or sign for either species, if it leaks into x or
  // z, if it acts before shear onset, or if its counter misses the particles its loop visits.
  BedSpec b;
  b.length = b.width = 0.016;
  b.depth = 0.012;
  Particles p;
  generate_bed(b, p);
  Effects fx;
  fx.species_drive = true;  // nothing else: no contacts, no gravity
  Physics ph = default_physics();
  ph.drive_alpha = 0.7;
  ph.shear_rate = 0.0;
  System s(std::move(p), Box{b.length, b.width}, fx, ph, default_numerics());
  s.run(10);
  for (double v : s.particles().vy) REQUIRE(v == 0.0);  // not shearing: the drive is off
  s.set_shearing(true);
  s.refresh();
  const int steps = 200;
  s.run(steps);
  const Particles& q = s.particles();
  double n_l = 0.0, n_s = 0.0, m_l = 0.0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (q.species[k] == kLarge) { n_l += 1.0; m_l += q.mass[k]; }
    else n_s += 1.0;
  }
  REQUIRE(n_l > 0.0);
  REQUIRE(n_s > 0.0);
  const double f_l = 0.7 * (m_l / n_l) * ph.gravity, f_s = -f_l * n_l / n_s, t = steps * s.dt();
  double worst = 0.0, p_y = 0.0, p_scale = 0.0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    const double want = (q.species[k] == kLarge ? f_l : f_s) * t / q.mass[k];
    worst = std::max(worst, std::fabs(q.vy[k] - want) / std::fabs(want));
    CHECK(q.vx[k] == 0.0);
    CHECK(q.vz[k] == 0.0);
    p_y += q.mass[k] * q.vy[k];
    p_scale += q.mass[k] * std::fabs(q.vy[k]);
  }
  CHECK(worst < 1e-10);
  CHECK(std::fabs(p_y) < 1e-12 * p_scale);  // opposing forces whose sum is zero
  // one evaluation when the System is made, 10 steps, the refresh, then the steps
  CHECK(s.counters().species_drive == static_cast<std::int64_t>((1 + 10 + 1 + steps) * q.size()));
}

namespace {
// Snapshots of particles moving along y at their species' velocity plus a random walk, in a box
// `width` wide (positions wrapped), every dt.
SnapshotSeries drifting_walkers(double V_l, double V_s, double D, double width, double dt, int T, std::mt19937_64& rng) {
  const int n_l = 300, n_s = 900;
  std::normal_distribution<double> g(0.0, std::sqrt(2.0 * D * dt));
  std::uniform_real_distribution<double> u(0.0, width);
  SnapshotSeries s;
  s.d_large.assign(n_l, 0.004);
  s.d_small.assign(n_s, 0.002);
  std::vector<double> yl(n_l), ys(n_s), zl(n_l), zs(n_s);
  for (auto& y : yl) y = u(rng);
  for (auto& y : ys) y = u(rng);
  for (auto& z : zl) z = 0.01 + 0.5 * u(rng);
  for (auto& z : zs) z = 0.01 + 0.5 * u(rng);
  for (int t = 0; t < T; ++t) {
    s.time.push_back(t * dt);
    std::vector<double> L, S;
    for (int k = 0; k < n_l; ++k) {
      if (t) yl[k] += V_l * dt + g(rng);
      L.insert(L.end(), {0.0, yl[k] - width * std::floor(yl[k] / width), zl[k]});
    }
    for (int k = 0; k < n_s; ++k) {
      if (t) ys[k] += V_s * dt + g(rng);
      S.insert(S.end(), {0.0, ys[k] - width * std::floor(ys[k] / width), zs[k]});
    }
    s.large.push_back(std::move(L));
    s.small.push_back(std::move(S));
  }
  return s;
}
}  // namespace

TEST_CASE("slab drift: known species velocities come back through the periodic boundary, w_l = c_s (V_l - V_s)",
          "[dem][transport]") {
  // Fails if the unwrapping loses a box width at the boundary (the walkers cross it many times),
  // if the velocities are not volume-weighted, or if w_l is taken against the wrong mixture mean.
  std::mt19937_64 rng(7);
  const double width = 0.02, dt = 0.1, V_l = 4e-3, V_s = -1e-3, D = 3e-6;
  const SnapshotSeries s = drifting_walkers(V_l, V_s, D, width, dt, 60, rng);
  const double inf = std::numeric_limits<double>::infinity();
  const SlabDrift d = slab_drift(s, width, -inf, inf, 1.0, 5.9, 4);
  // volume shares: 300 x 8 against 900 x 1
  const double c_l = 2400.0 / 3300.0;
  CHECK(d.c_l == Approx(c_l).epsilon(1e-12));
  // the walk's own noise on the mean velocity over 4.9 s: sqrt(2 D / 4.9 s / n) ~ 6e-5 m/s (large)
  CHECK(d.V_large == Approx(V_l).margin(2.5e-4));
  CHECK(d.V_small == Approx(V_s).margin(1.5e-4));
  CHECK(d.w_l == Approx((1.0 - c_l) * (V_l - V_s)).margin(1e-4));
  CHECK(d.w_l_block_se > 0.0);
  CHECK(d.w_l_block_se < 1e-4);
  // a slab holding none of the particles (they all lie in 10-20 mm) reads nothing
  const SlabDrift none = slab_drift(s, width, 0.0, 0.005, 1.0, 5.9, 0);
  CHECK(none.particle_intervals == 0.0);
  CHECK(d.excluded == 0.0);
  // moves too close to half the box to unwrap are left out and counted, not misread
  std::mt19937_64 rng2(8);
  const SnapshotSeries fast = drifting_walkers(0.1, 0.0, D, width, 0.1, 10, rng2);  // 10 mm per snapshot
  const SlabDrift f = slab_drift(fast, width, -inf, inf, 0.0, 0.9, 0);
  CHECK(f.excluded > 0.5 * 9 * 300);  // about every large walker's move is ambiguous
}

TEST_CASE("diffusivity profile: a random walk whose D changes with height gives back D below and above",
          "[dem][transport]") {
  // Fails if particles are binned by where they end rather than where they start (the bins near
  // the step in D would then mix more), or if the drift is not removed per species.
  std::mt19937_64 rng(11);
  const double D_lo = 2e-6, D_hi = 6e-6, dt = 0.1, h = 0.04;
  const int n = 4000, T = 40;
  std::uniform_real_distribution<double> u(0.0, h);
  std::normal_distribution<double> g(0.0, 1.0);
  SnapshotSeries s;
  s.d_large.assign(n / 2, 0.004);
  s.d_small.assign(n / 2, 0.002);
  std::vector<double> z(n);
  for (auto& v : z) v = u(rng);
  for (int t = 0; t < T; ++t) {
    s.time.push_back(t * dt);
    std::vector<double> L, S;
    for (int k = 0; k < n; ++k) {
      if (t) {
        const double D = z[k] < 0.5 * h ? D_lo : D_hi;
        z[k] += (k < n / 2 ? 1e-4 : -1e-4) * dt + std::sqrt(2.0 * D * dt) * g(rng);  // a drift per species
        if (z[k] < 0.0) z[k] = -z[k];
        if (z[k] > h) z[k] = 2.0 * h - z[k];
      }
      (k < n / 2 ? L : S).insert((k < n / 2 ? L : S).end(), {0.0, 0.0, z[k]});
    }
    s.large.push_back(std::move(L));
    s.small.push_back(std::move(S));
  }
  const std::vector<double> edges = {0.0, 0.005, 0.01, 0.015, 0.025, 0.03, 0.035, h};
  const DiffusivityProfile p = vertical_diffusivity_profile(s, edges, 0.0, 0.3, 0.6);
  // bins 1 (5-10 mm) and 5 (30-35 mm) are several sqrt(2 D tau) from the walls and from the step
  CHECK(p.D_large[1] == Approx(D_lo).epsilon(0.08));
  CHECK(p.D_small[1] == Approx(D_lo).epsilon(0.08));
  CHECK(p.D_all[5] == Approx(D_hi).epsilon(0.08));
  CHECK(p.D_large[5] == Approx(D_hi).epsilon(0.08));
  CHECK(p.samples_large[1] > 0.0);
}
