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

TEST_CASE("replica sigma covers the true mean ~68 % of the time; one run's autocorrelation error does not",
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
