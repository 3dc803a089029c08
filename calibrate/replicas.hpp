// One calibration point measured by independent replicas: the same mixture in new random beds
// (other seeds), each run giving its time-averaged F_hat and that average's autocorrelation
// standard error (dem/measure.hpp).
//
// A single run's autocorrelation error misses what stays frozen for the whole run (the bed's
// packing, its layering at the walls, the slow drift of the concentration profile): in the quick
// box, seed-to-seed scatter was measured at two to four times that error. So a point's error is
// the larger of
//   se_autocorr = sqrt(sum_k se_k^2) / n                the runs' own noise, carried to their mean
//   se_replica  = t_{n-1} s / sqrt(n)                    s: the sample std of the n run means
// where t_{n-1} = the Student-t quantile at erf(1/sqrt 2) = 0.8413 with n - 1 degrees of freedom
// (1.84 for n = 2, 1.32 for n = 3, 1.14 for n = 5), so that mean +- sigma covers the true mean
// in 68.3 % of reruns although s comes from a few replicas. One run has no replica error: its
// sigma is that run's own estimate, and is flagged as such.
#pragma once

#include <cstddef>
#include <vector>

namespace segflow::calibrate {

struct ReplicaStats {
  std::size_t n = 0;            // replicas combined
  double mean = 0.0;            // of the run means
  double scatter = 0.0;         // sample std of the run means (0 for n = 1)
  double se_autocorr = 0.0;     // sqrt(sum se_k^2) / n
  double se_replica = 0.0;      // t_{n-1} scatter / sqrt(n) (0 for n = 1)
  double sigma = 0.0;           // max(se_autocorr, se_replica): the point's 1-sigma error
  bool replica_backed() const { return n >= 2; }
};

// The Student-t factor t_{n-1} above (n >= 2).
double replica_t_factor(std::size_t n);

// Throws std::invalid_argument for no runs, sizes that differ, or non-finite or negative errors.
ReplicaStats combine_replicas(const std::vector<double>& means, const std::vector<double>& autocorr_se);

}  // namespace segflow::calibrate
