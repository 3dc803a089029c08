// Statistical checks of the DEM:
//  - wall symmetry: a mixed bed between the flat floor and the flat lid, spring off, no shear,
//    has no geometric offset between the species' mean heights (|Delta| within its noise);
//  - two threads agree statistically with one on a short sheared run.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "dem/measure.hpp"
#include "dem/shear_cell.hpp"

using namespace segflow::dem;

namespace {

// Standard deviation of Delta = Z_l - Z_s for a random assignment of species to the bed's
// particles: sqrt(var_l / N_l,eff + var_s / N_s,eff) with the volume-weighted variance of the
// centre heights and Kish's effective number (sum V)^2 / sum V^2 of each species.
double delta_noise(const Particles& p) {
  double noise2 = 0.0;
  for (std::uint8_t sp : {std::uint8_t{kLarge}, std::uint8_t{kSmall}}) {
    double w = 0.0, w2 = 0.0, wz = 0.0, wzz = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (p.species[k] != sp) continue;
      w += p.volume[k];
      w2 += p.volume[k] * p.volume[k];
      wz += p.volume[k] * p.z[k];
      wzz += p.volume[k] * p.z[k] * p.z[k];
    }
    const double mean = wz / w, var = wzz / w - mean * mean;
    noise2 += var / (w * w / w2);
  }
  return std::sqrt(noise2);
}

}  // namespace

TEST_CASE("wall symmetry: a mixed bed between flat walls, spring off, no shear, has |Delta| within its noise",
          "[dem][effects]") {
  // The bed is mixed by construction (random insertion, species uniform in height) and
  // compressed by the lid under P_wall = rho phi g H_w without gravity, so no particle sifts
  // down: the only thing that can move the species' mean heights apart systematically is the
  // walls (small centres sit closer to a wall than large ones, physics.md 1.3). With the same
  // wall type top and bottom, the floor's offset and the lid's cancel. A thin bed makes the
  // wall layers a large share (3 d_l deep: two of ~4 layers); several seeds shrink the noise.
  // For scale: an offset of only the floor's layer (large centres at r_l, small ones at r_s,
  // in one layer of four) is ~0.25 d_l x 0.25 ~ 0.06 d_l; the test requires a resolution below
  // 0.05 d_l, so it would see one.
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  double sum_delta = 0.0, sum_noise2 = 0.0;
  const int seeds = 5;
  double d_l = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    ShearCellSpec s;
    s.bed.length = 8.0 * s.bed.d_l;
    s.bed.width = 6.0 * s.bed.d_l;
    s.bed.depth = 3.0 * s.bed.d_l;
    s.bed.seed = static_cast<std::uint64_t>(seed);
    s.numerics.skin = 0.1 * s.bed.d_l;
    s.effects = Effects::from_names({"contacts", "walls"});
    d_l = s.bed.d_l;
    System sys = make_system(s);
    // The lid (its weight is the load: acceleration -g until it meets the bed) compresses the
    // loose bed and the contacts' damping relaxes it.
    sys.run(static_cast<std::int64_t>(0.12 / sys.dt()));
    double lid_force = 0.0;  // averaged: the massive lid still rings a little on the bed
    const int avg = 2000;
    for (int k = 0; k < avg; ++k) {
      sys.step();
      lid_force += sys.lid_force() / avg;
    }
    const double noise = delta_noise(sys.particles());
    const double delta = sys.spring().delta;  // Z_l - Z_s, computed with the spring off too
    INFO("seed " << seed << ": Delta = " << delta / d_l << " d_l, noise " << noise / d_l << " d_l, "
                 << sys.particles().size() << " particles, KE " << sys.kinetic_energy() << " J");
    // Compressed: the lid rests on the bed and carries its load (it still rings on the bed's
    // stiffness, measured within ~15 % of P_wall over the last 2 000 steps).
    CHECK(std::fabs(lid_force / sys.lid_area() / sys.physics().P_wall - 1.0) < 0.3);
    CHECK(std::fabs(delta) < 4.0 * noise);
    sum_delta += delta;
    sum_noise2 += noise * noise;
  }
  omp_set_num_threads(saved);
  const double mean = sum_delta / seeds, noise_mean = std::sqrt(sum_noise2) / seeds;
  INFO("mean Delta = " << mean / d_l << " d_l, its noise " << noise_mean / d_l << " d_l");
  CHECK(noise_mean < 0.05 * d_l);  // resolution: the test could see a one-wall offset
  CHECK(std::fabs(mean) < 3.0 * noise_mean);
}

TEST_CASE("two threads agree statistically with one on a sheared bed", "[physics]") {
  // The two runs start from the same bed but round their pair-force sums differently (per-thread
  // blocks), so they separate chaotically and become independent samples of the same flow: their
  // time averages must agree within the combined errors. One run's own error (tau_int, or the
  // scatter of its block means) understates what a rerun shows for the restoring force, which
  // relaxes on a time scale longer than this short window; so the error of each mean is also
  // never below the scatter of three one-thread replicas, made independent by moving every
  // particle by one or two ulps before preparation.
  auto run = [](int threads, int nudge) {
    omp_set_num_threads(threads);
    ShearCellSpec s;
    s.bed.length = 8.0 * s.bed.d_l;
    s.bed.width = 5.0 * s.bed.d_l;
    s.bed.depth = 8.0 * s.bed.d_l;  // ~1 600 particles: above the OpenMP threshold of 1 024
    s.numerics.skin = 0.1 * s.bed.d_l;
    s.effects = Effects::from_names(effect_names());
    s.settle_time = 0.15;
    s.shear_time = 0.5;
    s.average_start = 0.2;
    s.sample_interval = 0.005;
    s.block_time = 0.05;
    s.snapshot_interval = 0.0;
    ShearCell c(s);
    if (nudge > 0) {
      for (double& x : c.system().particles_mutable().x)
        for (int k = 0; k < nudge; ++k) x = std::nextafter(x, 1.0);
      c.system().refresh();
    }
    c.prepare();
    c.shear();
    return std::make_pair(c.system().threads(), c.analyze());
  };
  const int saved = omp_get_max_threads();
  const auto [t1, a] = run(1, 0);
  const auto [t2, b] = run(2, 0);
  const ShearCellResult r1 = run(1, 1).second, r2 = run(1, 2).second;
  omp_set_num_threads(saved);
  REQUIRE(t1 == 1);
  REQUIRE(t2 == 2);
  // Different rounding: the runs must really differ (else this compares a run with itself).
  CHECK(a.kinetic_energy != b.kinetic_energy);
  CHECK(a.kinetic_energy != r1.kinetic_energy);
  auto window = [](const ShearCellResult& r, const std::vector<double>& x) {
    std::vector<double> w;
    for (std::size_t k = 0; k < r.t.size(); ++k)
      if (r.t[k] >= 0.2 - 1e-12) w.push_back(x[k]);
    return analyze_series(w, 0.005, 0.05);
  };
  // The error of a mean: from tau_int, or from the scatter of the block means when that is larger.
  auto error = [](const SeriesStats& x) {
    const double block = x.blocks > 1 ? x.block_std / std::sqrt(static_cast<double>(x.blocks)) : 0.0;
    return std::max(x.se, block);
  };
  // Sample standard deviation of the three one-thread replicas' means.
  auto replica_std = [](double u, double v, double w) {
    const double m = (u + v + w) / 3.0;
    return std::sqrt(((u - m) * (u - m) + (v - m) * (v - m) + (w - m) * (w - m)) / 2.0);
  };
  struct Q {
    const char* name;
    SeriesStats x, y;
    double replicas;
  };
  const Q qs[] = {
      {"kinetic energy", window(a, a.kinetic_energy), window(b, b.kinetic_energy),
       replica_std(window(a, a.kinetic_energy).mean, window(r1, r1.kinetic_energy).mean,
                   window(r2, r2.kinetic_energy).mean)},
      {"lid height", window(a, a.lid_height), window(b, b.lid_height),
       replica_std(window(a, a.lid_height).mean, window(r1, r1.lid_height).mean, window(r2, r2.lid_height).mean)},
      {"F_res_l", a.stats_l, b.stats_l, replica_std(a.stats_l.mean, r1.stats_l.mean, r2.stats_l.mean)}};
  for (const Q& q : qs) {
    const double ex = std::max(error(q.x), q.replicas), ey = std::max(error(q.y), q.replicas);
    const double se = std::hypot(ex, ey);
    INFO(q.name << ": 1 thread " << q.x.mean << " +- " << error(q.x) << ", 2 threads " << q.y.mean << " +- "
                << error(q.y) << ", scatter of the 1-thread replicas " << q.replicas);
    CHECK(std::fabs(q.x.mean - q.y.mean) < 4.0 * se);
    // The error bars are not so wide that anything agrees: the comparison above can at least tell
    // the mean from zero. (The replicas' scatter of F_res_l is 10-14 % of its mean in this small
    // bed, in three replica sets measured, one of them over twice this window: so this test
    // catches only gross errors there; the threaded path itself is checked to rounding in
    // test_integrator.cpp.)
    CHECK(4.0 * se < std::fabs(q.x.mean));
  }
  CHECK(std::fabs(a.core_pressure - b.core_pressure) < 0.1 * a.core_pressure);
}
