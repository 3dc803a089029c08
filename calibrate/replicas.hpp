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
//
// Two or three beds give s one or two degrees of freedom: a mixture whose beds happen to agree
// gets a sigma several times too small, and a fit through it inherits that. The mixtures of one
// fit share how far their runs' autocorrelation errors understate the bed-to-bed scatter, so
// that factor is measured once from all of them (pooled variance, nu = sum_p (n_p - 1) degrees
// of freedom):
//   k^2 = sum_p (n_p - 1) r_p / nu,   r_p = s_p^2 / (n_p se_autocorr,p^2)
// (E[s_p^2] = k^2 mean_j se_j^2 = k^2 n_p se_autocorr,p^2 when every run's true error is k times
// its own), and every mixture then gets
//   se_pooled = t_nu k se_autocorr,p,     sigma = max(se_autocorr, se_pooled).
// For one mixture se_pooled is its own se_replica exactly; over eight mixtures of two beds it
// rests on eight degrees of freedom instead of one.
//
// The mixtures need not share one k (docs/calibration.md measures where they do not: the
// held-out check, calibrate/coverage.hpp). So by default a mixture's own replicas are a floor:
//   sigma = max(se_autocorr, se_pooled, se_replica)      (calibrate.point_errors = "pooled_or_own")
// instead of max(se_autocorr, se_pooled)                   ("pooled").
// Where a mixture scatters more than the pool says, its own Student-t interval still covers it
// at the nominal 68.3 %; where k is common the floor binds in about half the mixtures (by chance
// its own s exceeds the pooled estimate) and makes sigma conservative: by a third with three beds,
// by a tenth with nine (scripts/point_error_coverage.py). Its own one or two degrees of freedom
// make those weights noisy; what that does to the fit's errors is measured by the split and
// seed-group checks against their nulls, which use the same rule.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace segflow::calibrate {

struct ReplicaStats {
  std::size_t n = 0;            // replicas combined
  double mean = 0.0;            // of the run means
  double scatter = 0.0;         // sample std of the run means (0 for n = 1)
  double se_autocorr = 0.0;     // sqrt(sum se_k^2) / n
  double se_replica = 0.0;      // t_{n-1} scatter / sqrt(n) (0 for n = 1)
  double se_pooled = NAN;       // t_nu k se_autocorr with the fit's pooled k (NaN: not pooled)
  double sigma = 0.0;           // the point's 1-sigma error: max(se_autocorr, se_replica) from
                                // combine_replicas; after apply_pooled_scale max(se_autocorr,
                                // se_pooled, se_replica) ("pooled_or_own") or max(se_autocorr,
                                // se_pooled) ("pooled")
  bool replica_backed() const { return n >= 2; }
};

// The Student-t factor t_{n-1} above (n >= 2).
double replica_t_factor(std::size_t n);

// Throws std::invalid_argument for no runs, sizes that differ, or non-finite or negative errors.
ReplicaStats combine_replicas(const std::vector<double>& means, const std::vector<double>& autocorr_se);

// How a mixture's sigma is formed from the pooled scale (calibrate.point_errors): the floor of its
// own replicas (the default, above), or the pooled scale alone.
enum class PointErrors { pooled_or_own, pooled };
PointErrors point_errors_from_name(const std::string& name);  // "pooled_or_own" | "pooled"; throws otherwise

// k and nu of the mixtures given (those with n >= 2 and se_autocorr > 0 count; nu = 0: none did,
// k = 1). k may come out below 1 (replicas that agree better than their own noise); sigma never
// drops below se_autocorr.
struct PooledScale {
  double k = 1.0;
  int dof = 0;
  std::size_t mixtures = 0;
  PointErrors errors = PointErrors::pooled_or_own;
};
PooledScale pooled_error_scale(const std::vector<const ReplicaStats*>& points, PointErrors errors);
// Sets se_pooled and sigma from the pooled scale (nothing changes when s.dof = 0).
void apply_pooled_scale(ReplicaStats& st, const PooledScale& s);

// sqrt(mean se_j^2): the run error of a typical bed of a mixture (0 for none). The held-out check
// predicts every bed of a mixture from it, as the point's sigma does, rather than from each bed's
// own error (which, measured, barely predicts how far the bed sits from the others:
// docs/calibration.md).
double rms_error(const std::vector<double>& se);

}  // namespace segflow::calibrate
