// A point's error from its replicas: on synthetic runs with a known true mean, the frozen
// per-bed offset that one run's autocorrelation error cannot see, and the run's own correlated
// noise, the combined sigma covers the truth in about 68 % of many synthetic points; the
// autocorrelation error alone does not.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "calibrate/replicas.hpp"
#include "dem/measure.hpp"

using namespace segflow;

namespace {

// One synthetic run: the true mean, a bed offset (constant for the run, N(0, offset_sd)), and
// AR(1) noise with correlation time tau samples, analysed as the DEM analyses its series.
dem::SeriesStats synthetic_run(std::mt19937_64& rng, double truth, double offset_sd, double noise_sd, double tau,
                               std::size_t samples) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const double a = std::exp(-1.0 / tau), offset = offset_sd * n01(rng);
  std::vector<double> x(samples);
  double e = noise_sd * n01(rng);
  for (double& v : x) {
    e = a * e + noise_sd * std::sqrt(1.0 - a * a) * n01(rng);
    v = truth + offset + e;
  }
  return dem::analyze_series(x, 0.01, 0.5);
}

struct Coverage {
  double combined = 0.0, autocorr_only = 0.0;
};

Coverage coverage(std::size_t replicas, double offset_sd, int trials, unsigned seed, std::size_t samples = 150) {
  std::mt19937_64 rng(seed);
  const double truth = 1.6;
  int in_combined = 0, in_autocorr = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> m, se;
    for (std::size_t k = 0; k < replicas; ++k) {
      const dem::SeriesStats s = synthetic_run(rng, truth, offset_sd, 0.3, 8.0, samples);
      m.push_back(s.mean);
      se.push_back(s.se);
    }
    const calibrate::ReplicaStats st = calibrate::combine_replicas(m, se);
    in_combined += std::fabs(st.mean - truth) <= st.sigma;
    in_autocorr += std::fabs(st.mean - truth) <= st.se_autocorr;
  }
  return {in_combined / double(trials), in_autocorr / double(trials)};
}

}  // namespace

TEST_CASE("replica sigma: mean, the larger of the two errors, the t factor", "[replicas]") {
  const auto st = calibrate::combine_replicas({1.5, 1.7, 1.6}, {0.01, 0.02, 0.02});
  CHECK(st.n == 3);
  CHECK(st.mean == Approx(1.6));
  CHECK(st.scatter == Approx(0.1));
  CHECK(st.se_autocorr == Approx(0.03 / 3.0));
  CHECK(st.se_replica == Approx(calibrate::replica_t_factor(3) * 0.1 / std::sqrt(3.0)));
  CHECK(calibrate::replica_t_factor(3) == Approx(1.3213).epsilon(1e-3));
  CHECK(st.sigma == Approx(st.se_replica));
  // replicas that agree better than their own noise: the autocorrelation error stands
  const auto quiet = calibrate::combine_replicas({1.6, 1.6001}, {0.05, 0.05});
  CHECK(quiet.sigma == Approx(std::sqrt(2.0) * 0.05 / 2.0));
  // one run: its own estimate, not replica-backed
  const auto one = calibrate::combine_replicas({1.6}, {0.04});
  CHECK_FALSE(one.replica_backed());
  CHECK(one.sigma == Approx(0.04));
  CHECK_THROWS_AS(calibrate::combine_replicas({}, {}), std::invalid_argument);
  CHECK_THROWS_AS(calibrate::combine_replicas({1.0, NAN}, {0.1, 0.1}), std::invalid_argument);
  CHECK_THROWS_AS(calibrate::combine_replicas({1.0}, {0.1, 0.1}), std::invalid_argument);
}

TEST_CASE("replica sigma covers the true mean ~68 % of the time, one run's autocorrelation error does not",
          "[replicas]") {
  // bed offsets of 0.1 against a run's own error of ~0.06 (the quick box as measured: seed
  // scatter two to four times a run's autocorrelation error)
  for (std::size_t n : {2u, 3u, 5u}) {
    const Coverage c = coverage(n, 0.1, 3000, 100 + static_cast<unsigned>(n));
    INFO("replicas " << n << ": combined " << c.combined << ", autocorrelation only " << c.autocorr_only);
    CHECK(c.combined >= 0.65);
    CHECK(c.combined <= 0.78);
    CHECK(c.autocorr_only < 0.55);
  }
  // no bed offset: only the runs' own noise. A window of 150 samples holds only ~9 correlation
  // times, and the windowed autocorrelation estimate is biased low there, so even then a run's
  // own error under-covers; the replicas make up for it.
  const Coverage none = coverage(3, 0.0, 3000, 7, 150);
  INFO("no offset, 150 samples: combined " << none.combined << ", autocorrelation only " << none.autocorr_only);
  CHECK(none.combined >= 0.66);
  CHECK(none.autocorr_only < 0.62);
  // with a long series (~190 correlation times) the autocorrelation error is right by itself
  const Coverage long_run = coverage(1, 0.0, 1500, 9, 3000);
  INFO("no offset, 3000 samples, one run: " << long_run.autocorr_only);
  CHECK(long_run.autocorr_only == Approx(0.683).margin(0.05));
}

namespace {

// A synthetic sweep of `mixtures` mixtures, `beds` runs each: run j of mixture p has its own
// autocorrelation error se (drawn between 0.005 and 0.1, as the sweep's large-rich and dilute
// mixtures differ) and a true error k se about the true mean. Returns, over many sweeps, the
// fraction of mixtures whose pooled sigma covers the truth, and the mean of k_hat^2.
struct PooledCoverage {
  double covered = 0.0, own_covered = 0.0, mean_k2 = 0.0;
};
PooledCoverage pooled_coverage(std::size_t mixtures, std::size_t beds, double k, int sweeps, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> log_se(std::log(0.005), std::log(0.1));
  int in = 0, in_own = 0, total = 0;
  double k2 = 0.0;
  for (int t = 0; t < sweeps; ++t) {
    std::vector<calibrate::ReplicaStats> pts;
    for (std::size_t p = 0; p < mixtures; ++p) {
      std::vector<double> m, se;
      const double s = std::exp(log_se(rng));
      for (std::size_t j = 0; j < beds; ++j) {
        se.push_back(s * (j % 2 == 0 ? 0.8 : 1.2));  // the beds' own errors differ a little
        m.push_back(1.5 + k * se.back() * n01(rng));
      }
      pts.push_back(calibrate::combine_replicas(m, se));
    }
    std::vector<const calibrate::ReplicaStats*> ptr;
    for (const auto& p : pts) ptr.push_back(&p);
    const calibrate::PooledScale sc = calibrate::pooled_error_scale(ptr, calibrate::PointErrors::pooled);
    k2 += sc.k * sc.k;
    for (auto& p : pts) {
      in_own += std::fabs(p.mean - 1.5) <= p.sigma;
      calibrate::apply_pooled_scale(p, sc);
      in += std::fabs(p.mean - 1.5) <= p.sigma;
      ++total;
    }
  }
  const double n = static_cast<double>(total);
  return {static_cast<double>(in) / n, static_cast<double>(in_own) / n, k2 / sweeps};
}

}  // namespace

TEST_CASE("pooled error scale: k from the replicas of every mixture, one mixture gives its own replica error",
          "[replicas]") {
  // two mixtures by hand: r_1 = s_1^2 / (n se_1^2)
  const auto a = calibrate::combine_replicas({1.0, 1.2}, {0.05, 0.05});  // s = 0.1414, se = 0.0354: r = 8
  const auto b = calibrate::combine_replicas({2.0, 2.0, 2.3}, {0.1, 0.1, 0.1});  // s = 0.1732, se = 0.0577: r = 3
  const calibrate::PooledScale sc = calibrate::pooled_error_scale({&a, &b}, calibrate::PointErrors::pooled);
  CHECK(sc.dof == 3);
  CHECK(sc.mixtures == 2);
  CHECK(sc.k == Approx(std::sqrt((1.0 * 8.0 + 2.0 * 3.0) / 3.0)));
  // a single mixture: the pooled error is its own replica error
  auto c = calibrate::combine_replicas({1.5, 1.7, 1.6}, {0.01, 0.02, 0.02});
  const calibrate::PooledScale own = calibrate::pooled_error_scale({&c}, calibrate::PointErrors::pooled);
  calibrate::apply_pooled_scale(c, own);
  CHECK(c.se_pooled == Approx(c.se_replica));
  // no replicas: nothing pooled, sigma stays the run's own
  auto one = calibrate::combine_replicas({1.6}, {0.04});
  const calibrate::PooledScale none = calibrate::pooled_error_scale({&one}, calibrate::PointErrors::pooled_or_own);
  CHECK(none.dof == 0);
  calibrate::apply_pooled_scale(one, none);
  CHECK(one.sigma == Approx(0.04));
  CHECK(std::isnan(one.se_pooled));
}

TEST_CASE("pooled sigma covers the true mean ~68 % of the time with two beds, k_hat^2 is unbiased",
          "[replicas]") {
  for (double k : {1.0, 2.5}) {
    const PooledCoverage c = pooled_coverage(8, 2, k, 3000, 11 + static_cast<unsigned>(k));
    INFO("k = " << k << ": pooled " << c.covered << ", the mixture's own replicas " << c.own_covered
                << ", mean k_hat^2 " << c.mean_k2);
    CHECK(c.mean_k2 == Approx(k * k).epsilon(0.05));
    if (k > 1.0) CHECK(c.covered == Approx(0.683).margin(0.02));  // the floor at se_autocorr never binds
    else CHECK(c.covered >= 0.68);                                   // the floor adds coverage where k_hat < 1
    CHECK(c.covered <= 0.80);
  }
}

TEST_CASE("own-replica floor: a mixture that scatters more than the pool keeps its own error", "[replicas]") {
  // three mixtures of one scale and a fourth whose beds scatter far more
  const auto quiet1 = calibrate::combine_replicas({1.00, 1.02, 0.98}, {0.02, 0.02, 0.02});
  const auto quiet2 = calibrate::combine_replicas({2.00, 2.03, 1.97}, {0.03, 0.03, 0.03});
  const auto quiet3 = calibrate::combine_replicas({3.00, 2.99, 3.01}, {0.01, 0.01, 0.01});
  const auto loud = calibrate::combine_replicas({1.5, 1.8, 1.2}, {0.02, 0.02, 0.02});
  const std::vector<const calibrate::ReplicaStats*> all{&quiet1, &quiet2, &quiet3, &loud};
  for (calibrate::PointErrors e : {calibrate::PointErrors::pooled, calibrate::PointErrors::pooled_or_own}) {
    const calibrate::PooledScale sc = calibrate::pooled_error_scale(all, e);
    auto l = loud, q = quiet3;
    calibrate::apply_pooled_scale(l, sc);
    calibrate::apply_pooled_scale(q, sc);
    REQUIRE(l.se_replica > l.se_pooled);  // the loud mixture's own replicas exceed the pool
    REQUIRE(q.se_replica < q.se_pooled);
    CHECK(q.sigma == Approx(q.se_pooled));  // the floor does not bind where the pool is larger
    if (e == calibrate::PointErrors::pooled) CHECK(l.sigma == Approx(l.se_pooled));
    else CHECK(l.sigma == Approx(l.se_replica));
  }
  CHECK(calibrate::point_errors_from_name("pooled") == calibrate::PointErrors::pooled);
  CHECK_THROWS_WITH(calibrate::point_errors_from_name("own"), Catch::Contains("allowed are pooled_or_own, pooled"));
}

TEST_CASE("point errors on sweeps whose scatter depends on concentration: the own floor covers at every mixture",
          "[replicas]") {
  // eight mixtures whose true bed scatter is k_p times their run error: one scale at most
  // mixtures, twice it at one mixture (the nine-bed pools measured about 1.6 times the rest at c_l = 0.25), half
  // of it at the large-rich end; three and nine beds as the main job and its pools
  const std::vector<double> k{1.4, 1.4, 2.8, 1.4, 1.4, 1.4, 0.7, 0.7};
  std::mt19937_64 rng(41);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (std::size_t beds : {3u, 9u}) {
    std::vector<int> in_pooled(k.size(), 0), in_own(k.size(), 0);
    const int sweeps = 4000;
    for (int t = 0; t < sweeps; ++t) {
      std::vector<calibrate::ReplicaStats> pts;
      for (std::size_t p = 0; p < k.size(); ++p) {
        const double se = 0.05 * std::pow(0.1, static_cast<double>(p) / 7.0);
        std::vector<double> m, s(beds, se);
        for (std::size_t j = 0; j < beds; ++j) m.push_back(1.5 + k[p] * se * n01(rng));
        pts.push_back(calibrate::combine_replicas(m, s));
      }
      std::vector<const calibrate::ReplicaStats*> ptr;
      for (const auto& p : pts) ptr.push_back(&p);
      for (calibrate::PointErrors e : {calibrate::PointErrors::pooled, calibrate::PointErrors::pooled_or_own}) {
        const calibrate::PooledScale sc = calibrate::pooled_error_scale(ptr, e);
        for (std::size_t p = 0; p < pts.size(); ++p) {
          auto st = pts[p];
          calibrate::apply_pooled_scale(st, sc);
          (e == calibrate::PointErrors::pooled ? in_pooled : in_own)[p] += std::fabs(st.mean - 1.5) <= st.sigma;
        }
      }
    }
    for (std::size_t p = 0; p < k.size(); ++p) {
      const double pooled = double(in_pooled[p]) / sweeps, own = double(in_own[p]) / sweeps;
      INFO(beds << " beds, mixture " << p << " (k = " << k[p] << "): coverage pooled " << pooled << ", pooled_or_own "
                << own);
      // 0.683 nominal; 3 binomial errors of 4000 draws are 0.022
      CHECK(own >= 0.683 - 0.022);
      if (k[p] == 1.4) CHECK(own <= 0.85);         // where the pool is right: conservative, not unbounded
      if (k[p] > 2.0) CHECK(pooled < 0.60);        // the pooled scale alone under-covers the loud mixture
    }
  }
}
