// The stationarity test against the sweep's ensemble: on synthetic z of stationary runs whose
// autocorrelation errors are k times too small, the own test (|z| <= 3) rejects good runs at a
// rate set by k, the ensemble test at about 1 % whatever k (with 16 runs it is a t test on 15
// degrees of freedom: P(|t_15| > 3) = 0.009); a run that drifts is still rejected, and
// a drift that every run shares is reported.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "calibrate/stationarity.hpp"

using namespace segflow;

namespace {
std::vector<double> stationary_z(std::mt19937_64& rng, std::size_t n, double k, double shift = 0.0) {
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> z(n);
  for (double& v : z) v = shift + k * n01(rng);
  return z;
}
}  // namespace

TEST_CASE("ensemble stationarity: false rejections near 1 % for any k, the own test's grow with k",
          "[stationarity]") {
  std::mt19937_64 rng(5);
  for (double k : {1.0, 2.0}) {
    int rejected = 0, own_rejected = 0, runs = 0, drift_alarms = 0;
    for (int sweep = 0; sweep < 3000; ++sweep) {
      const auto z = stationary_z(rng, 16, k);
      const calibrate::EnsembleStationarity e = calibrate::judge_stationarity(z);
      for (const auto& r : e.runs) {
        rejected += r.stationary ? 0 : 1;
        own_rejected += std::fabs(r.z) <= 3.0 ? 0 : 1;
        ++runs;
      }
      drift_alarms += e.common_drift ? 1 : 0;
    }
    const double rate = static_cast<double>(rejected) / runs, own = static_cast<double>(own_rejected) / runs;
    INFO("k = " << k << ": ensemble rejects " << rate << ", own test " << own << ", drift alarms "
                << drift_alarms / 3000.0);
    CHECK(rate < 0.013);
    CHECK(drift_alarms / 3000.0 < 0.01);
    if (k > 1.0) CHECK(own > 0.10);  // P(|N(0, 4)| > 3) = 0.134
  }
}

TEST_CASE("ensemble stationarity: a drifting run is rejected, a shared drift is reported", "[stationarity]") {
  std::mt19937_64 rng(9);
  auto z = stationary_z(rng, 15, 2.0);
  z.push_back(15.0);  // one run whose halves differ by 7.5 of the ensemble's scale
  z.push_back(NAN);   // a run with no window counts for nothing
  const calibrate::EnsembleStationarity e = calibrate::judge_stationarity(z);
  CHECK_FALSE(e.runs[15].stationary);
  CHECK(e.runs[15].scale < 3.0);  // judged by the others: its own z does not widen its allowance
  CHECK(e.runs[16].stationary);
  std::size_t rejected = 0;
  for (std::size_t r = 0; r < 15; ++r) rejected += e.runs[r].stationary ? 0 : 1;
  CHECK(rejected == 0);
  // every run drifting the same way (a transient the settling time left in)
  const calibrate::EnsembleStationarity shared = calibrate::judge_stationarity(stationary_z(rng, 16, 1.5, 4.0));
  CHECK(shared.common_drift);
  CHECK(shared.drift == Approx(4.0).margin(1.5));
  // too few runs for an ensemble: the own test
  const calibrate::EnsembleStationarity two = calibrate::judge_stationarity({2.5, 3.5});
  CHECK(two.runs[0].stationary);
  CHECK_FALSE(two.runs[1].stationary);
  CHECK(two.runs[1].scale == 1.0);
}

TEST_CASE("half-window z: a step between the halves shows, steady noise does not", "[stationarity]") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> steady(400), step(400);
  for (std::size_t k = 0; k < 400; ++k) {
    steady[k] = 2.0 + 0.1 * n01(rng);
    step[k] = steady[k] + (k >= 200 ? 0.05 : 0.0);  // half a noise std between the halves
  }
  CHECK(std::fabs(calibrate::half_window_z(steady)) < 4.0);
  CHECK(calibrate::half_window_z(step) > 4.0 + calibrate::half_window_z(steady));
  CHECK(std::isnan(calibrate::half_window_z({1.0, 2.0, 3.0})));
  CHECK(std::isnan(calibrate::half_window_z(std::vector<double>(10, 1.0))));  // no noise: no error to judge by
}
