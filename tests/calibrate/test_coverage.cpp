// The error model against beds it has not seen: on synthetic sweeps drawn from a known scatter,
// the held-out check stays inside its 95 % range as often as it promises, and flags a mixture
// that scatters more than the pooled scale says.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "calibrate/coverage.hpp"
#include "calibrate/replicas.hpp"

using namespace segflow;
using calibrate::PointErrors;

namespace {

// A sweep of mixtures at c = 0.03 ... 0.97, `beds` runs each, run j with its own error se_p (the
// mixture's, from 0.005 to 0.5 as the sweep's large-rich and dilute ends differ) and true scatter
// k_p se_p about the truth 1.5.
std::vector<calibrate::MixtureBeds> synthetic_sweep(std::mt19937_64& rng, const std::vector<double>& k, std::size_t beds) {
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<calibrate::MixtureBeds> out;
  for (std::size_t p = 0; p < k.size(); ++p) {
    calibrate::MixtureBeds m;
    m.c_l = 0.03 + 0.94 * static_cast<double>(p) / static_cast<double>(k.size() - 1);
    const double se = 0.5 * std::pow(0.01, static_cast<double>(p) / static_cast<double>(k.size() - 1));
    for (std::size_t j = 0; j < beds; ++j) {
      m.se.push_back(se * (j % 2 == 0 ? 0.9 : 1.1));
      m.F.push_back(1.5 + k[p] * m.se.back() * n01(rng));
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace

TEST_CASE("held-out scatter: mean z^2 ~ 1 and inside its 95 % range ~95 % of the time when one scale holds",
          "[coverage]") {
  std::mt19937_64 rng(2027);
  const std::vector<double> k(8, 1.4);
  double z2 = 0.0;
  int inside = 0, rows = 0;
  const int sweeps = 400;
  for (int t = 0; t < sweeps; ++t) {
    const auto held = calibrate::held_out_scatter(synthetic_sweep(rng, k, 4), 400, rng());
    REQUIRE(held.size() == 8);
    for (const auto& h : held) {
      z2 += h.mean_z2;
      inside += h.within();
      ++rows;
      CHECK(h.lo < 1.0);
      CHECK(h.hi > 1.0);
    }
  }
  INFO("mean z^2 " << z2 / rows << ", rows inside " << double(inside) / rows);
  // k is estimated without the held-out bed from ~23 dof: E z^2 ~ nu/(nu - 2) = 1.1
  CHECK(z2 / rows == Approx(1.08).margin(0.06));
  CHECK(double(inside) / rows == Approx(0.95).margin(0.02));
}

TEST_CASE("held-out scatter: a mixture that scatters 3x the rest is flagged", "[coverage]") {
  std::mt19937_64 rng(7);
  std::vector<double> k(8, 1.0);
  k[2] = 3.0;
  int above = 0;
  const int sweeps = 200;
  for (int t = 0; t < sweeps; ++t) {
    const auto held = calibrate::held_out_scatter(synthetic_sweep(rng, k, 6), 400, rng());
    above += held[2].mean_z2 > held[2].hi;
  }
  INFO("share of sweeps with c_l = " << 0.03 + 0.94 * 2 / 7 << " flagged: " << double(above) / sweeps);
  CHECK(double(above) / sweeps > 0.5);
}

TEST_CASE("held-out scatter needs a second mixture to hold a bed against", "[coverage]") {
  std::mt19937_64 rng(11);
  const auto sweep = synthetic_sweep(rng, std::vector<double>(3, 1.0), 5);
  CHECK(calibrate::held_out_scatter({sweep[0]}).empty());
  CHECK(calibrate::held_out_scatter({sweep[0], sweep[1]}).size() == 2);
}

TEST_CASE("held-out scatter refuses mismatched input and too few Monte Carlo pools, skips beds without errors",
          "[coverage]") {
  calibrate::MixtureBeds bad;
  bad.F = {1.0, 2.0};
  bad.se = {0.1};
  CHECK_THROWS_AS(calibrate::held_out_scatter({bad}), std::invalid_argument);
  std::mt19937_64 rng(13);
  auto sweep = synthetic_sweep(rng, std::vector<double>(4, 1.0), 4);
  CHECK_THROWS_AS(calibrate::held_out_scatter(sweep, 39, 1), std::invalid_argument);
  // a mixture whose runs claim no error predicts nothing: no row for it, the others unchanged
  for (double& e : sweep[1].se) e = 0.0;
  const auto held = calibrate::held_out_scatter(sweep, 200, 1);
  REQUIRE(held.size() == 3);
  for (const auto& h : held) {
    CHECK(h.mixture != 1);
    CHECK(std::isfinite(h.mean_z2));
  }
}

TEST_CASE("split-half fit coverage: disjoint halves of synthetic tanh sweeps differ by their stated errors",
          "[coverage]") {
  // the truth: a tanh closure (F_l0 = 1.9, F_s0 = 0.09), eight mixtures of six beds, each bed
  // scattering k = 2 times its own error about the truth; the pooled scale must learn the 2
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto truth = closures::Closure::tanh(1.9, 0.09);
  std::vector<calibrate::MixtureBeds> mix;
  for (double c : {0.03, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 0.97}) {
    calibrate::MixtureBeds m;
    m.c_l = c;
    const double se = 0.004 / c;  // dilute mixtures: few large spheres, large own errors
    for (int j = 0; j < 6; ++j) {
      m.se.push_back(se);
      m.F.push_back(truth.F_l(c) + 2.0 * se * n01(rng));
    }
    mix.push_back(m);
  }
  const auto cov = calibrate::split_fit_coverage(mix, closures::Model::tanh, 300, 5, PointErrors::pooled_or_own);
  REQUIRE(cov.splits > 250);
  REQUIRE(cov.names.size() == 2);
  INFO("rms z: " << cov.names[0] << " " << cov.rms_z[0] << ", " << cov.names[1] << " " << cov.rms_z[1]);
  for (double z : cov.rms_z) {
    CHECK(z > 0.6);
    CHECK(z < 1.45);  // own errors alone (k not learned) would give ~2
  }
  // one given split: the z are what the two fits say
  std::vector<std::vector<bool>> half(mix.size(), std::vector<bool>{true, true, true, false, false, false});
  const auto h = calibrate::fit_halves(mix, half, closures::Model::tanh, PointErrors::pooled_or_own);
  CHECK(h.z[0] == Approx((h.a.values[0] - h.b.values[0]) / std::hypot(h.a.errors[0], h.b.errors[0])));
  mix[3].F.resize(3);
  mix[3].se.resize(3);
  CHECK_THROWS_AS(calibrate::split_fit_coverage(mix, closures::Model::tanh, 10, 1, PointErrors::pooled_or_own), std::invalid_argument);
}

namespace {

// A tanh sweep (F_l0 = 1.9, F_s0 = 0.09) of `seeds` beds per mixture, bed j with seed j + 1 and
// own error 0.004 / c; each bed scatters k times its own error about the truth, and the beds of
// odd seeds about a truth whose F_l0 is `high` more (seeds that read high at every mixture, in a
// way the tanh form follows).
std::vector<calibrate::MixtureBeds> tanh_pool(std::mt19937_64& rng, int seeds, double k, double high) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto truth = closures::Closure::tanh(1.9, 0.09);
  const auto truth_high = closures::Closure::tanh(1.9 + high, 0.09);
  std::vector<calibrate::MixtureBeds> mix;
  for (double c : {0.03, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 0.97}) {
    calibrate::MixtureBeds m;
    m.c_l = c;
    const double se = 0.004 / c;
    for (int j = 0; j < seeds; ++j) {
      m.se.push_back(se);
      m.seed.push_back(j + 1);
      m.F.push_back(((j + 1) % 2 == 1 ? truth_high : truth).F_l(c) + k * se * n01(rng));
    }
    mix.push_back(m);
  }
  return mix;
}

// The partitions of {0, ..., n-1} into groups of g (the rest left over), counted independently
// of the library: every ordering of the items read as consecutive groups, then canonicalised.
std::set<std::vector<std::vector<int>>> brute_force_partitions(int n, int g) {
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::set<std::vector<std::vector<int>>> seen;
  do {
    std::vector<std::vector<int>> groups;
    for (int i = 0; i + g <= n; i += g) {
      std::vector<int> grp(order.begin() + i, order.begin() + i + g);
      std::sort(grp.begin(), grp.end());
      groups.push_back(grp);
    }
    std::sort(groups.begin(), groups.end());
    seen.insert(groups);
  } while (std::next_permutation(order.begin(), order.end()));
  return seen;
}

}  // namespace

TEST_CASE("seed groups: the partitions are every way of splitting the seeds, once each, as brute force finds them",
          "[coverage]") {
  std::mt19937_64 rng(5);
  for (auto [n, g] : std::vector<std::pair<int, int>>{{4, 2}, {5, 2}, {6, 2}, {6, 3}, {7, 3}, {8, 4}, {9, 3}}) {
    INFO(n << " seeds in groups of " << g);
    // the library's partitions of seeds 1..n, in the brute force's form (0-based, groups sorted)
    std::vector<std::int64_t> seeds(static_cast<std::size_t>(n));
    std::iota(seeds.begin(), seeds.end(), 1);
    std::set<std::vector<std::vector<int>>> library;
    std::size_t listed = 0;
    for (const auto& part : calibrate::seed_partitions(seeds, static_cast<std::size_t>(g))) {
      std::vector<std::vector<int>> groups;
      for (const auto& grp : part) {
        CHECK(grp.size() == static_cast<std::size_t>(g));
        std::vector<int> q;
        for (std::int64_t v : grp) q.push_back(static_cast<int>(v - 1));
        groups.push_back(q);
      }
      std::sort(groups.begin(), groups.end());
      library.insert(groups);
      ++listed;
    }
    const auto brute = brute_force_partitions(n, g);
    CHECK(listed == brute.size());  // none twice
    CHECK(library == brute);        // the same partitions
    CHECK(calibrate::seed_partition_count(static_cast<std::size_t>(n), static_cast<std::size_t>(g)) ==
          static_cast<double>(brute.size()));
    // the coverage check compares every pair of groups of every partition
    const auto pool = tanh_pool(rng, n, 1.0, 0.0);
    const auto cov = calibrate::seed_group_coverage(pool, closures::Model::tanh, static_cast<std::size_t>(g), 10, 1, PointErrors::pooled_or_own);
    const int groups = n / g;
    CHECK(cov.all_partitions);
    CHECK(cov.partitions == static_cast<int>(brute.size()));
    CHECK(cov.pairs.splits == static_cast<int>(brute.size()) * groups * (groups - 1) / 2);
  }
}

TEST_CASE("seed groups: a pool with too many partitions is sampled", "[coverage]") {
  std::mt19937_64 rng(8);
  const auto pool = tanh_pool(rng, 16, 1.0, 0.0);  // 16 seeds in fours: 2 627 625 partitions
  CHECK(calibrate::seed_partition_count(16, 4) > calibrate::kAllPartitions);
  CHECK_THROWS_AS(calibrate::seed_partitions(calibrate::pool_seeds(pool), 4), std::invalid_argument);
  const auto cov = calibrate::seed_group_coverage(pool, closures::Model::tanh, 4, 40, 2, PointErrors::pooled_or_own);
  CHECK_FALSE(cov.all_partitions);
  CHECK(cov.partitions == 40);
  CHECK(cov.pairs.splits == 40 * 6);
}

TEST_CASE("seed groups: right errors give the null's rms z, and seeds that read high everywhere are caught",
          "[coverage]") {
  std::mt19937_64 rng(17);
  const auto truth = closures::Closure::tanh(1.9, 0.09);
  // right errors: every bed scatters k = 1.5 times its own error, independently
  {
    const auto pool = tanh_pool(rng, 9, 1.5, 0.0);
    const auto cov = calibrate::seed_group_coverage(pool, closures::Model::tanh, 3, 10, 2, PointErrors::pooled_or_own);
    const auto null = calibrate::seed_group_null(pool, closures::Model::tanh, truth, 1.5, 3, 30, 10, 3, PointErrors::pooled_or_own);
    REQUIRE(cov.pairs.splits == 840);
    CHECK(cov.groups_not_fitted == 0);
    for (std::size_t q = 0; q < 2; ++q) {
      INFO(cov.pairs.names[q] << ": rms z " << cov.pairs.rms_z[q] << ", if right " << null.rms_z[q] << " +- "
                              << null.rms_z_spread[q]);
      CHECK(std::fabs(cov.pairs.rms_z[q] - null.rms_z[q]) < 3.0 * null.rms_z_spread[q]);
      CHECK(null.rms_z[q] > 0.7);
      CHECK(null.rms_z[q] < 1.2);
    }
  }
  // the odd seeds read F_l0 0.08 high (five own errors at c_l = 0.25): per mixture that is
  // scatter the pooled scale absorbs (the split-half check shuffles each mixture on its own), but
  // groups that keep their seeds together, odd against even, differ by far more than their errors
  {
    const auto pool = tanh_pool(rng, 8, 1.0, 0.08);
    const auto groups = calibrate::seed_group_coverage(pool, closures::Model::tanh, 4, 10, 4, PointErrors::pooled_or_own);
    const auto halves = calibrate::split_fit_coverage(pool, closures::Model::tanh, 200, 9, PointErrors::pooled_or_own);
    const auto null = calibrate::seed_group_null(pool, closures::Model::tanh, truth, 1.0, 4, 30, 10, 5, PointErrors::pooled_or_own);
    INFO("rms z of F_l0: seed groups " << groups.pairs.rms_z[0] << ", per-mixture halves " << halves.rms_z[0]
                                       << ", seed groups if right " << null.rms_z[0] << " +- " << null.rms_z_spread[0]);
    CHECK(groups.pairs.rms_z[0] > null.rms_z[0] + 3.0 * null.rms_z_spread[0]);
    CHECK(groups.pairs.rms_z[0] > halves.rms_z[0] + 0.5);
    // the consecutive blocks 1-4 | 5-8 mix odd and even seeds alike: they agree
    REQUIRE(groups.z_seed_blocks.size() == 2);
    CHECK(std::fabs(groups.z_seed_blocks[0]) < 3.0);
  }
}

TEST_CASE("seed groups refuse beds without seeds, groups of one seed and pools too small to split", "[coverage]") {
  std::mt19937_64 rng(3);
  auto pool = tanh_pool(rng, 6, 1.0, 0.0);
  CHECK_THROWS_WITH(calibrate::seed_group_coverage(pool, closures::Model::tanh, 4, 10, 1, PointErrors::pooled_or_own),
                    Catch::Contains("fewer than two groups"));
  CHECK_THROWS_WITH(calibrate::seed_group_coverage(pool, closures::Model::tanh, 1, 10, 1, PointErrors::pooled_or_own),
                    Catch::Contains("at least 2 seeds"));
  pool[2].seed.pop_back();
  CHECK_THROWS_WITH(calibrate::seed_group_coverage(pool, closures::Model::tanh, 3, 10, 1, PointErrors::pooled_or_own), Catch::Contains("beds but"));
}
