// Whether one pooled error scale (calibrate/replicas.hpp) predicts what new beds of every mixture
// show, checked on beds held out of the estimate.
//
// Each bed j of each mixture is held out in turn; the pooled scale is estimated from everything
// else (the mixture's other beds and every other mixture of the fit), and the held-out bed is
// compared with what that scale predicts for it:
//   z_j = (x_j - mean_-j) / (k_-j rms_-j(se) sqrt(1 + 1/(n - 1)))
// with k_-j the pooled scale estimated without bed j and rms_-j(se) the other beds' rms run error.
// The prediction is the same for every bed of a mixture, as the point's sigma is: it rests on the
// mixture's mean run variance, not on each bed's own error, and the beds of a mixture were measured
// to scatter alike (calibrate/replicas.hpp, rms_error). Where one scale holds, the mean of z_j^2
// over a mixture's beds is near 1; its central 95 % range is taken by Monte Carlo: `sims`
// synthetic pools with the same mixtures, beds and run errors, every bed of mixture p drawn as
// rms_p(se) N(0, 1) (one scale everywhere; z does not depend on its value), put through the same
// procedure. A mixture above its range scatters more than the pool says: with calibrate.point_errors
// = "pooled_or_own" its own replicas set its sigma there (their Student-t interval covers it); with
// "pooled" its sigma is too small. (Summed over every mixture the check would restate the pooling
// itself: it is made mixture by mixture.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "calibrate/replicas.hpp"
#include "closures/fit.hpp"

namespace segflow::calibrate {

// The beds of one mixture that passed their checks: each run's mean, its own error, its bed's
// seed (the same seed at every mixture is one calibration's replica k) and its bed's own c_l
// (beds of one mixture differ by their integer particle counts). c_l: the mean over the beds.
// seed, bed_c_l: empty where not known (a subset's c_l is then the mixture's).
struct MixtureBeds {
  double c_l = 0.0;
  std::vector<double> F, se;
  std::vector<std::int64_t> seed;
  std::vector<double> bed_c_l;
};

struct HeldOutScatter {
  std::size_t mixture = 0;  // its index in the mixtures given
  double c_l = 0.0;
  std::size_t beds = 0;
  double mean_z2 = 0.0;     // held-out mean square z over the mixture's beds
  double lo = 0.0, hi = 0.0;  // central 95 % range where the model is right (Monte Carlo)
  bool within() const { return mean_z2 >= lo && mean_z2 <= hi; }
};

inline constexpr int kHeldOutSims = 2000;
// One row per mixture with two or more beds while another mixture has replicas too (a mixture
// alone has no independent scale to be held against; others are left out). Throws std::invalid_argument
// for a mixture whose F and se differ in length or hold non-finite values, or for sims < 40.
std::vector<HeldOutScatter> held_out_scatter(const std::vector<MixtureBeds>& mixtures, int sims = kHeldOutSims,
                                             std::uint64_t seed = 1);


// The fit's stated errors against disjoint halves of the same beds. Every mixture's beds are
// split at random into two halves (sizes floor(n/2) and the rest); each half is calibrated on its
// own (its own pooled error scale, its own fit), and the two fits' difference over their combined
// stated error,
//   z = (p_A - p_B) / sqrt(sigma_A^2 + sigma_B^2),
// is N(0, 1) for every parameter where the stated errors are right. The splits share beds, so
// they are not independent draws: rms z is a measure of coverage (~1 when right, above 1 when the
// stated errors are too small), not a test with a known spread. A split whose fit fails is skipped.
struct SplitFitCoverage {
  std::vector<std::string> names;       // the model's parameters
  std::vector<double> rms_z;            // per parameter, over the splits
  std::vector<double> share_beyond_2;   // share of splits with |z| > 2 (0.046 when right)
  int splits = 0;                       // splits whose two fits succeeded
  std::vector<double> rms_z_spread;     // the nulls: the std of rms z between synthetic pools
  std::vector<double> max_abs_z;        // per parameter, the largest |z| of any split (not in the nulls)
};
// Needs every mixture to have at least four beds (two per half). Throws std::invalid_argument
// otherwise, or for fewer than one split.
SplitFitCoverage split_fit_coverage(const std::vector<MixtureBeds>& mixtures, closures::Model model, int splits,
                                    std::uint64_t seed, PointErrors errors);

// What split_fit_coverage gives where the error model is right, for these mixtures: `sims`
// synthetic pools with the same concentrations, beds and own errors, each bed of a mixture drawn
// as truth.F_l(c) + k rms(se) N(0, 1) (k: the pooled scale the measured pool found; rms(se) the
// mixture's rms run error, calibrate/replicas.hpp), each split as above. The procedure's own rms
// z is not exactly 1 (the Birge factor, the Student-t factors and the own-replica floor inflate
// the stated errors, a few-bed k is noisy): the measured rms z is read against this.
SplitFitCoverage split_fit_null(const std::vector<MixtureBeds>& mixtures, closures::Model model,
                                const closures::Closure& truth, double k, int sims, int splits, std::uint64_t seed,
                                PointErrors errors);

// The fit's stated errors against disjoint calibrations of `group` seeds each, as a user makes
// them with `--set dem.seed=1`, `=4`, `=7`. The pool's seeds (every seed with a bed at some
// mixture) are partitioned into floor(S / group) groups of `group` seeds, the S mod group left
// over unused. Every group is calibrated on its own (its beds at every mixture, its own pooled
// scale, its own fit), and each pair of groups of one partition is compared:
//   z = (p_A - p_B) / sqrt(sigma_A^2 + sigma_B^2).
// Every partition is taken when there are at most kAllPartitions of them (each group fitted once
// however many partitions hold it), else `random_partitions` drawn at random. Unlike
// split_fit_coverage a seed stays in one group at every mixture, so seeds that read high (or low)
// at every concentration would show here. A group without a bed at some mixture, or one the
// model cannot fit, is not compared; SeedGroupCoverage counts them.
inline constexpr double kAllPartitions = 20000.0;
struct SeedGroupCoverage {
  SplitFitCoverage pairs;        // `splits`: the pairs compared
  int partitions = 0;            // partitions taken
  bool all_partitions = false;   // every partition (else a random sample)
  int groups_not_fitted = 0;     // distinct groups left out (no bed at a mixture, or no fit)
  std::vector<double> z_seed_blocks;  // per parameter, the partition into consecutive blocks of
                                      // sorted seeds (1-3 | 4-6 | 7-9): the largest |z| of its pairs,
                                      // signed; empty if a block could not be fitted
};
// Throws std::invalid_argument for a group below 2 seeds (one bed per mixture has no replica
// scale), seeds that do not match the beds, or fewer than 2 groups' worth of seeds.
SeedGroupCoverage seed_group_coverage(const std::vector<MixtureBeds>& mixtures, closures::Model model,
                                      std::size_t group, int random_partitions, std::uint64_t seed,
                                      PointErrors errors);

// Every seed that has a bed at some mixture, sorted.
std::vector<std::int64_t> pool_seeds(const std::vector<MixtureBeds>& mixtures);

// The number of ways to partition `seeds` seeds into floor(seeds / group) unordered groups of
// `group` (the rest left over): seeds! / (rest! (group!)^m m!), m = floor(seeds / group).
double seed_partition_count(std::size_t seeds, std::size_t group);
// All of them, each as its groups (sorted within, groups in order of their first seed). Throws
// std::invalid_argument when there are more than kAllPartitions.
std::vector<std::vector<std::vector<std::int64_t>>> seed_partitions(const std::vector<std::int64_t>& seeds,
                                                                    std::size_t group);

// What seed_group_coverage gives where the error model is right (synthetic pools as in
// split_fit_null, the same seeds and beds, the same partitions).
SplitFitCoverage seed_group_null(const std::vector<MixtureBeds>& mixtures, closures::Model model,
                                 const closures::Closure& truth, double k, std::size_t group, int sims,
                                 int random_partitions, std::uint64_t seed, PointErrors errors);

// The two halves' fit of one given split (half_a[p][j]: bed j of mixture p is in half A).
struct HalfFits {
  closures::FitResult a, b;
  std::vector<double> z;  // per parameter
};
HalfFits fit_halves(const std::vector<MixtureBeds>& mixtures, const std::vector<std::vector<bool>>& half_a,
                    closures::Model model, PointErrors errors);

}  // namespace segflow::calibrate
