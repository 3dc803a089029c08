#include "calibrate/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "calibrate/replicas.hpp"
#include "closures/statistics.hpp"

namespace segflow::calibrate {

namespace {

void check_beds(const std::vector<MixtureBeds>& mixtures) {
  for (const MixtureBeds& m : mixtures)
    if (m.F.size() != m.se.size())
      throw std::invalid_argument("held_out_scatter: a mixture at c_l = " + std::to_string(m.c_l) + " has " +
                                  std::to_string(m.F.size()) + " means but " + std::to_string(m.se.size()) + " errors");
}

// The held-out mean z^2 of every mixture that has a row (NaN for the others), as the header defines it.
std::vector<double> held_out_mean_z2(const std::vector<MixtureBeds>& mixtures) {
  std::vector<ReplicaStats> full;
  for (const MixtureBeds& m : mixtures) full.push_back(combine_replicas(m.F, m.se));
  std::vector<double> out(mixtures.size(), NAN);
  for (std::size_t p = 0; p < mixtures.size(); ++p) {
    const MixtureBeds& m = mixtures[p];
    const std::size_t n = m.F.size();
    if (n < 2) continue;
    bool other = false;  // another mixture with replicas and errors of its own, to scale against
    for (std::size_t q = 0; q < mixtures.size(); ++q)
      other = other || (q != p && mixtures[q].F.size() >= 2 && rms_error(mixtures[q].se) > 0.0);
    // with no other mixture the scale comes from this mixture's own other beds: there is nothing
    // independent to hold the bed against
    if (!other) continue;
    double z2 = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      std::vector<double> F, se;
      for (std::size_t i = 0; i < n; ++i)
        if (i != j) {
          F.push_back(m.F[i]);
          se.push_back(m.se[i]);
        }
      ReplicaStats rest = combine_replicas(F, se);
      std::vector<const ReplicaStats*> all;
      for (std::size_t q = 0; q < mixtures.size(); ++q) all.push_back(q == p ? &rest : &full[q]);
      const double sigma_bed = pooled_error_scale(all, PointErrors::pooled).k * rms_error(se);
      if (!(sigma_bed > 0.0)) {  // runs without an error of their own predict nothing
        z2 = NAN;
        break;
      }
      const double d = m.F[j] - rest.mean;
      z2 += d * d / (sigma_bed * sigma_bed * (1.0 + 1.0 / static_cast<double>(n - 1))) / static_cast<double>(n);
    }
    out[p] = z2;
  }
  return out;
}

// The p-quantile of sorted values (linear between order statistics).
double quantile_sorted(const std::vector<double>& v, double p) {
  const double at = p * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(at);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

}  // namespace

std::vector<HeldOutScatter> held_out_scatter(const std::vector<MixtureBeds>& mixtures, int sims, std::uint64_t seed) {
  check_beds(mixtures);
  if (sims < 40) throw std::invalid_argument("held_out_scatter: at least 40 Monte Carlo pools for a 95 % range");
  const std::vector<double> measured = held_out_mean_z2(mixtures);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<std::vector<double>> null(mixtures.size());
  std::vector<MixtureBeds> synthetic = mixtures;
  for (int t = 0; t < sims; ++t) {
    for (MixtureBeds& m : synthetic) {
      const double sigma = rms_error(m.se);  // one scale for every mixture (z does not depend on its value)
      for (double& x : m.F) x = sigma * n01(rng);
    }
    const std::vector<double> z2 = held_out_mean_z2(synthetic);
    for (std::size_t p = 0; p < z2.size(); ++p)
      if (std::isfinite(z2[p])) null[p].push_back(z2[p]);
  }
  std::vector<HeldOutScatter> rows;
  for (std::size_t p = 0; p < mixtures.size(); ++p) {
    if (!std::isfinite(measured[p])) continue;
    std::vector<double>& v = null[p];
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    HeldOutScatter row;
    row.mixture = p;
    row.c_l = mixtures[p].c_l;
    row.beds = mixtures[p].F.size();
    row.mean_z2 = measured[p];
    row.lo = quantile_sorted(v, 0.025);
    row.hi = quantile_sorted(v, 0.975);
    rows.push_back(row);
  }
  return rows;
}

namespace {

// One calibration of the beds that `member` marks (member[p][j]: bed j of mixture p), made as the
// sweep makes it (replicas -> pooled scale -> fit).
closures::FitResult fit_subset(const std::vector<MixtureBeds>& mixtures, const std::vector<std::vector<bool>>& member,
                               closures::Model model, PointErrors errors) {
  std::vector<ReplicaStats> st;
  std::vector<double> c;
  for (std::size_t p = 0; p < mixtures.size(); ++p) {
    const MixtureBeds& m = mixtures[p];
    const bool own_c = m.bed_c_l.size() == m.F.size();
    std::vector<double> F, se;
    double c_sum = 0.0;
    for (std::size_t j = 0; j < m.F.size(); ++j)
      if (member[p][j]) {
        F.push_back(m.F[j]);
        se.push_back(m.se[j]);
        c_sum += own_c ? m.bed_c_l[j] : m.c_l;
      }
    if (F.empty()) throw std::invalid_argument("coverage: a calibration holds no bed of the mixture at c_l = " +
                                               std::to_string(m.c_l));
    st.push_back(combine_replicas(F, se));
    c.push_back(c_sum / static_cast<double>(F.size()));  // the mixture's c_l as this calibration measures it
  }
  std::vector<const ReplicaStats*> ptr;
  for (const ReplicaStats& r : st) ptr.push_back(&r);
  const PooledScale scale = pooled_error_scale(ptr, errors);
  std::vector<closures::ForcePoint> pts;
  for (std::size_t p = 0; p < st.size(); ++p) {
    apply_pooled_scale(st[p], scale);
    pts.push_back({closures::Species::large, c[p], st[p].mean, st[p].sigma});
  }
  return closures::fit_closure(model, pts, closures::FitSpecies::large);
}

std::vector<double> pair_z(const closures::FitResult& a, const closures::FitResult& b) {
  std::vector<double> z;
  for (std::size_t k = 0; k < a.values.size(); ++k)
    z.push_back((a.values[k] - b.values[k]) / std::hypot(a.errors[k], b.errors[k]));
  return z;
}

// rms z, the share beyond 2 and the largest |z| over the comparisons added.
class ZTally {
 public:
  void add(const std::vector<std::string>& names, const std::vector<double>& z) {
    if (names_.empty()) {
      names_ = names;
      sum_z2_.assign(z.size(), 0.0);
      beyond_.assign(z.size(), 0);
      max_.assign(z.size(), 0.0);
    }
    for (std::size_t k = 0; k < z.size(); ++k) {
      sum_z2_[k] += z[k] * z[k];
      beyond_[k] += std::fabs(z[k]) > 2.0;
      max_[k] = std::max(max_[k], std::fabs(z[k]));
    }
    ++n_;
  }
  SplitFitCoverage result() const {
    SplitFitCoverage out;
    out.names = names_;
    out.splits = n_;
    for (std::size_t k = 0; k < sum_z2_.size(); ++k) {
      out.rms_z.push_back(std::sqrt(sum_z2_[k] / n_));
      out.share_beyond_2.push_back(static_cast<double>(beyond_[k]) / n_);
      out.max_abs_z.push_back(max_[k]);
    }
    return out;
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> sum_z2_, max_;
  std::vector<int> beyond_;
  int n_ = 0;
};

// What a coverage procedure gives on `sims` synthetic pools drawn from `truth` with every bed of a
// mixture scattering k times the mixture's rms run error: its rms z pooled over all comparisons,
// and its spread between pools.
template <class Procedure>
SplitFitCoverage coverage_null(const std::vector<MixtureBeds>& mixtures, const closures::Closure& truth, double k,
                               int sims, std::uint64_t seed, Procedure procedure) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  SplitFitCoverage out;
  std::vector<double> sum_z2, beyond, sum_r, sum_r2;
  int pools = 0;
  for (int t = 0; t < sims; ++t) {
    std::vector<MixtureBeds> synthetic = mixtures;
    for (MixtureBeds& m : synthetic) {
      const double sigma = k * rms_error(m.se);  // the beds of a mixture scatter alike (calibrate/replicas.hpp)
      for (double& x : m.F) x = truth.F_l(m.c_l) + sigma * n01(rng);
    }
    const SplitFitCoverage c = procedure(synthetic, rng());
    if (c.splits == 0) continue;
    if (out.names.empty()) {
      out.names = c.names;
      sum_z2.assign(c.rms_z.size(), 0.0);
      beyond.assign(c.rms_z.size(), 0.0);
      sum_r.assign(c.rms_z.size(), 0.0);
      sum_r2.assign(c.rms_z.size(), 0.0);
    }
    for (std::size_t q = 0; q < c.rms_z.size(); ++q) {
      sum_z2[q] += c.rms_z[q] * c.rms_z[q] * c.splits;
      beyond[q] += c.share_beyond_2[q] * c.splits;
      sum_r[q] += c.rms_z[q];
      sum_r2[q] += c.rms_z[q] * c.rms_z[q];
    }
    out.splits += c.splits;
    ++pools;
  }
  for (std::size_t q = 0; q < sum_z2.size(); ++q) {
    out.rms_z.push_back(std::sqrt(sum_z2[q] / out.splits));
    out.share_beyond_2.push_back(beyond[q] / out.splits);
    const double m = sum_r[q] / pools;
    out.rms_z_spread.push_back(pools > 1 ? std::sqrt(std::max(0.0, (sum_r2[q] - pools * m * m) / (pools - 1))) : NAN);
  }
  return out;
}

// Every partition of `items` into groups of `group` with `rest` items left over, each as its
// groups (sorted within); calls `visit` on each until it returns false.
// (items.size() - rest stays a multiple of group on the way down, so every branch ends in a
// complete partition.)
template <class Visit>
bool for_each_partition(std::vector<std::int64_t> items, std::size_t group, std::size_t rest,
                        std::vector<std::vector<std::int64_t>>& groups, Visit& visit) {
  if (items.size() == rest) return visit(groups);
  // the first item either is left over (while rest remain to leave) or opens the next group
  const std::int64_t first = items.front();
  std::vector<std::int64_t> others(items.begin() + 1, items.end());
  if (rest > 0 && !for_each_partition(others, group, rest - 1, groups, visit)) return false;
  // choose group - 1 companions of `first` among `others` (combinations in index order)
  std::vector<std::size_t> pick(group - 1);
  std::iota(pick.begin(), pick.end(), 0);
  if (group - 1 > others.size()) return true;
  while (true) {
    std::vector<std::int64_t> g{first}, remaining;
    std::size_t q = 0;
    for (std::size_t i = 0; i < others.size(); ++i) {
      if (q < pick.size() && pick[q] == i) {
        g.push_back(others[i]);
        ++q;
      } else {
        remaining.push_back(others[i]);
      }
    }
    groups.push_back(g);
    const bool go_on = for_each_partition(remaining, group, rest, groups, visit);
    groups.pop_back();
    if (!go_on) return false;
    // next combination
    std::size_t i = pick.size();
    while (i > 0 && pick[i - 1] == others.size() - pick.size() + i - 1) --i;
    if (i == 0) break;
    ++pick[i - 1];
    for (std::size_t j = i; j < pick.size(); ++j) pick[j] = pick[j - 1] + 1;
  }
  return true;
}

// `order` cut into consecutive groups of `group` (each sorted; the rest left over).
std::vector<std::vector<std::int64_t>> consecutive_groups(const std::vector<std::int64_t>& order, std::size_t group) {
  std::vector<std::vector<std::int64_t>> groups;
  for (std::size_t i = 0; i + group <= order.size(); i += group) {
    std::vector<std::int64_t> g(order.begin() + static_cast<std::ptrdiff_t>(i),
                                order.begin() + static_cast<std::ptrdiff_t>(i + group));
    std::sort(g.begin(), g.end());
    groups.push_back(g);
  }
  return groups;
}

}  // namespace

HalfFits fit_halves(const std::vector<MixtureBeds>& mixtures, const std::vector<std::vector<bool>>& half_a,
                    closures::Model model, PointErrors errors) {
  if (half_a.size() != mixtures.size()) throw std::invalid_argument("fit_halves: one split per mixture needed");
  std::vector<std::vector<bool>> half_b = half_a;
  for (std::size_t p = 0; p < mixtures.size(); ++p) {
    if (half_a[p].size() != mixtures[p].F.size())
      throw std::invalid_argument("fit_halves: the split of the mixture at c_l = " + std::to_string(mixtures[p].c_l) +
                                  " does not cover its beds");
    half_b[p].flip();
  }
  HalfFits h;
  h.a = fit_subset(mixtures, half_a, model, errors);
  h.b = fit_subset(mixtures, half_b, model, errors);
  h.z = pair_z(h.a, h.b);
  return h;
}

SplitFitCoverage split_fit_coverage(const std::vector<MixtureBeds>& mixtures, closures::Model model, int splits,
                                    std::uint64_t seed, PointErrors errors) {
  if (splits < 1) throw std::invalid_argument("split_fit_coverage needs at least one split");
  for (const MixtureBeds& m : mixtures)
    if (m.F.size() < 4)
      throw std::invalid_argument("split_fit_coverage: the mixture at c_l = " + std::to_string(m.c_l) + " has " +
                                  std::to_string(m.F.size()) + " beds; two halves of two or more need four");
  std::mt19937_64 rng(seed);
  ZTally tally;
  for (int s = 0; s < splits; ++s) {
    std::vector<std::vector<bool>> half_a;
    for (const MixtureBeds& m : mixtures) {
      std::vector<std::size_t> idx(m.F.size());
      std::iota(idx.begin(), idx.end(), 0);
      std::shuffle(idx.begin(), idx.end(), rng);
      std::vector<bool> a(m.F.size(), false);
      for (std::size_t j = 0; j < m.F.size() / 2; ++j) a[idx[j]] = true;
      half_a.push_back(a);
    }
    try {
      const HalfFits h = fit_halves(mixtures, half_a, model, errors);
      tally.add(h.a.names, h.z);
    } catch (const std::invalid_argument&) {
      continue;  // a half the model cannot fit
    }
  }
  return tally.result();
}

SplitFitCoverage split_fit_null(const std::vector<MixtureBeds>& mixtures, closures::Model model,
                                const closures::Closure& truth, double k, int sims, int splits, std::uint64_t seed,
                                PointErrors errors) {
  return coverage_null(mixtures, truth, k, sims, seed, [&](const std::vector<MixtureBeds>& pool, std::uint64_t s) {
    return split_fit_coverage(pool, model, splits, s, errors);
  });
}

double seed_partition_count(std::size_t seeds, std::size_t group) {
  if (group < 1 || seeds < group) return 0.0;
  const std::size_t m = seeds / group, rest = seeds % group;
  // seeds! / (rest! (group!)^m m!), in logs so that large pools do not overflow
  const double lg = std::lgamma(static_cast<double>(seeds) + 1.0) - std::lgamma(static_cast<double>(rest) + 1.0) -
                    static_cast<double>(m) * std::lgamma(static_cast<double>(group) + 1.0) -
                    std::lgamma(static_cast<double>(m) + 1.0);
  return std::round(std::exp(lg));
}

std::vector<std::vector<std::vector<std::int64_t>>> seed_partitions(const std::vector<std::int64_t>& seeds,
                                                                    std::size_t group) {
  if (group < 1) throw std::invalid_argument("seed_partitions: a group needs at least one seed");
  if (seed_partition_count(seeds.size(), group) > kAllPartitions)
    throw std::invalid_argument("seed_partitions: " + std::to_string(seeds.size()) + " seeds in groups of " +
                                std::to_string(group) + " have more than " + std::to_string(kAllPartitions) +
                                " partitions");
  std::vector<std::int64_t> sorted = seeds;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::vector<std::vector<std::int64_t>>> all;
  if (sorted.size() < group) return all;
  std::vector<std::vector<std::int64_t>> groups;
  auto collect = [&](const std::vector<std::vector<std::int64_t>>& g) {
    all.push_back(g);
    return true;
  };
  for_each_partition(sorted, group, sorted.size() % group, groups, collect);
  return all;
}

std::vector<std::int64_t> pool_seeds(const std::vector<MixtureBeds>& mixtures) {
  std::vector<std::int64_t> seeds;
  for (const MixtureBeds& m : mixtures) seeds.insert(seeds.end(), m.seed.begin(), m.seed.end());
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  return seeds;
}

SeedGroupCoverage seed_group_coverage(const std::vector<MixtureBeds>& mixtures, closures::Model model, std::size_t group,
                                      int random_partitions, std::uint64_t seed, PointErrors errors) {
  if (group < 2)
    throw std::invalid_argument("seed_group_coverage: a calibration needs at least 2 seeds (one bed per mixture has "
                                "no replica scale)");
  for (const MixtureBeds& m : mixtures)
    if (m.seed.size() != m.F.size())
      throw std::invalid_argument("seed_group_coverage: the mixture at c_l = " + std::to_string(m.c_l) + " has " +
                                  std::to_string(m.F.size()) + " beds but " + std::to_string(m.seed.size()) + " seeds");
  const std::vector<std::int64_t> seeds = pool_seeds(mixtures);
  if (seeds.size() < 2 * group)
    throw std::invalid_argument("seed_group_coverage: " + std::to_string(seeds.size()) +
                                " seeds make fewer than two groups of " + std::to_string(group));
  // each distinct group is calibrated once, however many partitions hold it
  std::map<std::vector<std::int64_t>, std::optional<closures::FitResult>> fitted;
  auto fit_group = [&](const std::vector<std::int64_t>& g) -> const std::optional<closures::FitResult>& {
    auto it = fitted.find(g);
    if (it != fitted.end()) return it->second;
    std::vector<std::vector<bool>> member;
    for (const MixtureBeds& m : mixtures) {
      std::vector<bool> in(m.F.size());
      for (std::size_t j = 0; j < m.F.size(); ++j) in[j] = std::binary_search(g.begin(), g.end(), m.seed[j]);
      member.push_back(in);
    }
    std::optional<closures::FitResult> f;
    try {
      f = fit_subset(mixtures, member, model, errors);
    } catch (const std::invalid_argument&) {
      // a group without a bed at some mixture, or one the model cannot fit
    }
    return fitted.emplace(g, std::move(f)).first->second;
  };
  SeedGroupCoverage out;
  ZTally tally;
  auto compare = [&](const std::vector<std::vector<std::int64_t>>& groups) {
    std::vector<const closures::FitResult*> fits;
    for (const auto& g : groups)
      if (const auto& f = fit_group(g)) fits.push_back(&*f);
    for (std::size_t a = 0; a < fits.size(); ++a)
      for (std::size_t b = a + 1; b < fits.size(); ++b) tally.add(fits[a]->names, pair_z(*fits[a], *fits[b]));
    ++out.partitions;
    return true;
  };
  const std::size_t rest = seeds.size() % group;
  out.all_partitions = seed_partition_count(seeds.size(), group) <= kAllPartitions;
  if (out.all_partitions) {
    std::vector<std::vector<std::int64_t>> groups;
    for_each_partition(seeds, group, rest, groups, compare);
  } else {
    std::mt19937_64 rng(seed);
    for (int t = 0; t < random_partitions; ++t) {
      std::vector<std::int64_t> order = seeds;
      std::shuffle(order.begin(), order.end(), rng);
      compare(consecutive_groups(order, group));
    }
  }
  out.pairs = tally.result();
  for (const auto& [g, f] : fitted) out.groups_not_fitted += f ? 0 : 1;
  // the partition a user makes with dem.seed = 1, 4, 7, ...: consecutive blocks of the sorted seeds
  std::vector<const closures::FitResult*> blocks;
  for (const auto& g : consecutive_groups(seeds, group)) {
    const auto& f = fit_group(g);
    if (!f) {
      blocks.clear();
      break;
    }
    blocks.push_back(&*f);
  }
  if (!blocks.empty()) {
    out.z_seed_blocks.assign(blocks.front()->values.size(), 0.0);
    for (std::size_t a = 0; a < blocks.size(); ++a)
      for (std::size_t b = a + 1; b < blocks.size(); ++b) {
        const std::vector<double> z = pair_z(*blocks[a], *blocks[b]);
        for (std::size_t q = 0; q < z.size(); ++q)
          if (std::fabs(z[q]) > std::fabs(out.z_seed_blocks[q])) out.z_seed_blocks[q] = z[q];
      }
  }
  return out;
}

SplitFitCoverage seed_group_null(const std::vector<MixtureBeds>& mixtures, closures::Model model,
                                 const closures::Closure& truth, double k, std::size_t group, int sims,
                                 int random_partitions, std::uint64_t seed, PointErrors errors) {
  return coverage_null(mixtures, truth, k, sims, seed, [&](const std::vector<MixtureBeds>& pool, std::uint64_t s) {
    return seed_group_coverage(pool, model, group, random_partitions, s, errors).pairs;
  });
}

}  // namespace segflow::calibrate
