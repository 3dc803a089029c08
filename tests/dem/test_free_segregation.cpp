// Free segregation: the spring released at shear onset stops acting (its loop never runs again)
// and a small mixed bed un-mixes the right way (large grains rise); the coarse graining conserves
// volume and matches quadrature; the MSD recovers a known diffusivity through a common drift.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "dem/free_segregation.hpp"
#include "dem/shear_cell.hpp"
#include "tests/dem/helpers.hpp"

using namespace segflow::dem;
using namespace segflow::dem::testing;

TEST_CASE("slab volumes: exact against quadrature, and the slabs of a sphere add up to it", "[dem][free_segregation]") {
  const double r = 0.002, z = 0.0031;
  for (const auto& [a, b] : std::vector<std::pair<double, double>>{{0.0, 0.002}, {0.002, 0.004}, {0.0025, 0.0033}, {0.004, 0.006}, {0.006, 0.008}}) {
    // midpoint rule on 20 000 slices of pi (r^2 - (z' - z)^2)
    double q = 0.0;
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
      const double zz = a + (k + 0.5) * (b - a) / n, h2 = r * r - (zz - z) * (zz - z);
      if (h2 > 0) q += kPi * h2 * (b - a) / n;
    }
    INFO("slab [" << a << ", " << b << "]");
    CHECK(slab_volume(z, r, a, b) == Approx(q).epsilon(1e-6).margin(1e-15));
  }
  double total = 0.0;
  for (int k = 0; k < 10; ++k) total += slab_volume(z, r, 0.001 * k, 0.001 * (k + 1));
  CHECK(total == Approx(4.0 / 3.0 * kPi * r * r * r).epsilon(1e-12));
}

TEST_CASE("concentration history: a bed segregated by hand reads c_l = 0 below and 1 above", "[dem][free_segregation]") {
  // two layers of spheres, large centres at 6 mm and small at 1.5 mm, in a 1 cm^2 box
  SnapshotSeries s;
  s.time = {0.0};
  s.large.emplace_back();
  s.small.emplace_back();
  for (int k = 0; k < 4; ++k) {
    s.large[0].insert(s.large[0].end(), {0.0025 * k, 0.0, 0.006});
    s.d_large.push_back(0.004);
    s.small[0].insert(s.small[0].end(), {0.0025 * k, 0.0, 0.0015});
    s.d_small.push_back(0.002);
  }
  const double area = 1e-4;
  const ConcentrationHistory h = concentration_history(s, 0.001, 0.009, area);
  REQUIRE(h.z.size() == 9);
  for (std::size_t b = 0; b < 9; ++b) {
    const double z = h.z[b];
    INFO("bin at " << z);
    if (z < 0.0025) CHECK(h.c_l[0][b] == 0.0);  // small spheres span 0.5-2.5 mm
    if (z > 0.004 && z < 0.008) CHECK(h.c_l[0][b] == 1.0);  // large ones 4-8 mm
    if (z > 0.008) CHECK(h.phi[0][b] == 0.0);
  }
  // the solid volume in the bins is every sphere's volume (all lie inside [0, 9 mm])
  double v = 0.0;
  for (std::size_t b = 0; b < 9; ++b) v += h.phi[0][b] * area * 0.001;
  CHECK(v == Approx(4 * 4.0 / 3.0 * kPi * (8e-9 + 1e-9)).epsilon(1e-12));
}

TEST_CASE("vertical MSD: a random walk with a common drift gives back its diffusivity", "[dem][free_segregation]") {
  // z(t + dt) = z + v dt + sqrt(2 D dt) N(0, 1): the drift v (a species' segregation velocity) is
  // removed by measuring about the species' mean displacement; Monte Carlo with 2 000 walkers.
  const double D_l = 3e-6, D_s = 1.5e-6, dt = 0.1, v = 1e-3;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N;
  SnapshotSeries s;
  const int n = 2000, T = 60;
  s.d_large.assign(n, 0.004);
  s.d_small.assign(n, 0.002);
  std::vector<double> zl(n, 0.0), zs(n, 0.0);
  for (int t = 0; t < T; ++t) {
    s.time.push_back(t * dt);
    std::vector<double> L, S;
    for (int k = 0; k < n; ++k) {
      L.insert(L.end(), {0.0, 0.0, zl[k]});
      S.insert(S.end(), {0.0, 0.0, zs[k]});
      zl[k] += v * dt + std::sqrt(2 * D_l * dt) * N(rng);
      zs[k] += -v * dt + std::sqrt(2 * D_s * dt) * N(rng);
    }
    s.large.push_back(L);
    s.small.push_back(S);
  }
  const Displacement m = vertical_msd(s, 1.0, 1.0);
  REQUIRE(m.lag.size() == 10);
  CHECK(diffusivity(m.lag, m.msd_large, 0.3, 1.0) == Approx(D_l).epsilon(0.03));
  CHECK(diffusivity(m.lag, m.msd_small, 0.3, 1.0) == Approx(D_s).epsilon(0.03));
  CHECK_THROWS_AS(diffusivity(m.lag, m.msd_large, 5.0, 6.0), std::invalid_argument);
}

TEST_CASE("free segregation: the released spring stops acting and the large grains rise", "[dem][free_segregation]") {
  const ShearCellSpec spec = small_released_bed(true);
  ShearCell cell(spec);
  cell.prepare();
  const std::int64_t prepared = cell.system().counters().restoring_spring;
  const double d0 = cell.system().spring().delta;
  CHECK(prepared > 0);                                 // it held the bed while it settled
  CHECK(std::fabs(d0) < 0.1 * spec.bed.d_l);           // mixed at shear onset
  cell.shear();
  CHECK(cell.system().counters().restoring_spring == prepared);  // its loop never ran during shear
  CHECK(cell.system().spring().large == 0.0);
  const double d1 = cell.system().spring().delta;
  INFO("Delta: " << d0 / spec.bed.d_l << " -> " << d1 / spec.bed.d_l << " d_l");
  CHECK(d1 - d0 > 0.05 * spec.bed.d_l);  // measured +0.2 d_l in 1 s on the quick box
}
