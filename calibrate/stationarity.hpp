// Whether a run's averaging window is stationary, judged against the other runs of its sweep.
//
// A run's own test (dem/measure.hpp) compares the means of the window's two halves with
//   z = (mean_2 - mean_1) / sqrt(se_1^2 + se_2^2)
// against |z| <= 3, with the halves' autocorrelation errors. Replicas show those errors to be
// two to four times too small (the bed's slow rearrangements outlast a half window), so a
// stationary run's z is N(0, k^2) with k > 1, and the own test rejects good runs: at R = 3, four of
// sixteen, every one of them agreeing with its replica within the replicas' scatter.
//
// The runs of one fit (one size ratio and shear rate) measure k together. Run r is judged
// against the others (leave one out, so a run that drifts cannot widen its own allowance):
//   k_(-r) = max(1, sqrt(mean_{q != r} z_q^2)),     stationary when |z_r| <= 3 k_(-r),
// a t test on N - 1 degrees of freedom that rejects a stationary run with probability
// P(|t_{N-1}| > 3), 0.9 % for N = 16, whatever k.
// A transient that the settling time did not remove drifts every run the same way; that shows as
// a mean z away from zero:
//   drift = mean_r z_r,  its error sqrt(mean_r z_r^2 / N),
// and the calibration warns when |drift| exceeds three of its errors.
#pragma once

#include <cstddef>
#include <vector>

namespace segflow::calibrate {

// z of one series' window halves, as above (NaN when the window has fewer than four samples or
// the halves carry no error).
double half_window_z(const std::vector<double>& window);

struct StationarityVerdict {
  double z = 0.0;      // this run's
  double scale = 1.0;  // k_(-r)
  bool stationary = true;
};

struct EnsembleStationarity {
  std::vector<StationarityVerdict> runs;  // in the order given
  double drift = 0.0, drift_error = 0.0;  // mean z and its error
  bool common_drift = false;              // |drift| > 3 drift_error
};

// z of every run of one fit (NaN entries: no window; they are stationary and count for nothing).
// With fewer than three finite z the ensemble has no scale and k = 1 (the run's own test).
EnsembleStationarity judge_stationarity(const std::vector<double>& z);

}  // namespace segflow::calibrate
