#include "calibrate/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "calibrate/replicas.hpp"
#include "closures/statistics.hpp"

namespace segflow::calibrate {

namespace {

// The central 95 % range of F(d1, d2) (d2 = 0: the scale is not estimated, chi^2_d1 / d1).
void f_range(double d1, double d2, double& lo, double& hi) {
  if (d2 > 0.0) {
    lo = closures::f_quantile(0.025, d1, d2);
    hi = closures::f_quantile(0.975, d1, d2);
  } else {
    lo = closures::chi2_quantile(0.025, d1) / d1;
    hi = closures::chi2_quantile(0.975, d1) / d1;
  }
}

}  // namespace

std::vector<HeldOutScatter> held_out_scatter(const std::vector<MixtureBeds>& mixtures) {
  for (const MixtureBeds& m : mixtures) {
    if (m.F.size() != m.se.size())
      throw std::invalid_argument("held_out_scatter: a mixture at c_l = " + std::to_string(m.c_l) + " has " +
                                  std::to_string(m.F.size()) + " means but " + std::to_string(m.se.size()) + " errors");
  }
  std::vector<ReplicaStats> full;
  for (const MixtureBeds& m : mixtures) full.push_back(combine_replicas(m.F, m.se));
  std::vector<HeldOutScatter> rows;
  for (std::size_t p = 0; p < mixtures.size(); ++p) {
    const MixtureBeds& m = mixtures[p];
    const std::size_t n = m.F.size();
    if (n < 2) continue;
    HeldOutScatter row;
    row.c_l = m.c_l;
    row.beds = n;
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
      const double k = pooled_error_scale(all).k;
      const double var = k * k * (m.se[j] * m.se[j] + rest.se_autocorr * rest.se_autocorr);
      const double d = m.F[j] - rest.mean;
      row.mean_z2 += d * d / var / static_cast<double>(n);
    }
    double nu_other = 0.0;
    for (std::size_t q = 0; q < mixtures.size(); ++q)
      if (q != p && mixtures[q].F.size() >= 2) nu_other += static_cast<double>(mixtures[q].F.size() - 1);
    f_range(static_cast<double>(n - 1), nu_other, row.lo, row.hi);
    rows.push_back(row);
  }
  return rows;
}

namespace {

// One half of a split calibrated as the sweep calibrates (replicas -> pooled scale -> fit).
closures::FitResult fit_half(const std::vector<MixtureBeds>& mixtures, const std::vector<std::vector<bool>>& half_a,
                             bool take_a, closures::Model model) {
  std::vector<ReplicaStats> st;
  std::vector<double> c;
  for (std::size_t p = 0; p < mixtures.size(); ++p) {
    std::vector<double> F, se;
    for (std::size_t j = 0; j < mixtures[p].F.size(); ++j)
      if (half_a[p][j] == take_a) {
        F.push_back(mixtures[p].F[j]);
        se.push_back(mixtures[p].se[j]);
      }
    if (F.empty()) throw std::invalid_argument("fit_halves: a half holds no bed of the mixture at c_l = " +
                                               std::to_string(mixtures[p].c_l));
    st.push_back(combine_replicas(F, se));
    c.push_back(mixtures[p].c_l);
  }
  std::vector<const ReplicaStats*> ptr;
  for (const ReplicaStats& r : st) ptr.push_back(&r);
  const PooledScale scale = pooled_error_scale(ptr);
  std::vector<closures::ForcePoint> pts;
  for (std::size_t p = 0; p < st.size(); ++p) {
    apply_pooled_scale(st[p], scale);
    pts.push_back({closures::Species::large, c[p], st[p].mean, st[p].sigma});
  }
  return closures::fit_closure(model, pts, closures::FitSpecies::large);
}

}  // namespace

HalfFits fit_halves(const std::vector<MixtureBeds>& mixtures, const std::vector<std::vector<bool>>& half_a,
                    closures::Model model) {
  if (half_a.size() != mixtures.size()) throw std::invalid_argument("fit_halves: one split per mixture needed");
  HalfFits h;
  h.a = fit_half(mixtures, half_a, true, model);
  h.b = fit_half(mixtures, half_a, false, model);
  for (std::size_t k = 0; k < h.a.values.size(); ++k)
    h.z.push_back((h.a.values[k] - h.b.values[k]) / std::hypot(h.a.errors[k], h.b.errors[k]));
  return h;
}

SplitFitCoverage split_fit_coverage(const std::vector<MixtureBeds>& mixtures, closures::Model model, int splits,
                                    std::uint64_t seed) {
  if (splits < 1) throw std::invalid_argument("split_fit_coverage needs at least one split");
  for (const MixtureBeds& m : mixtures)
    if (m.F.size() < 4)
      throw std::invalid_argument("split_fit_coverage: the mixture at c_l = " + std::to_string(m.c_l) + " has " +
                                  std::to_string(m.F.size()) + " beds; two halves of two or more need four");
  std::mt19937_64 rng(seed);
  SplitFitCoverage out;
  std::vector<double> sum_z2;
  std::vector<int> beyond;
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
    HalfFits h;
    try {
      h = fit_halves(mixtures, half_a, model);
    } catch (const std::invalid_argument&) {
      continue;  // a half the model cannot fit
    }
    if (out.names.empty()) {
      out.names = h.a.names;
      sum_z2.assign(h.z.size(), 0.0);
      beyond.assign(h.z.size(), 0);
    }
    for (std::size_t k = 0; k < h.z.size(); ++k) {
      sum_z2[k] += h.z[k] * h.z[k];
      beyond[k] += std::fabs(h.z[k]) > 2.0;
    }
    ++out.splits;
  }
  for (std::size_t k = 0; k < sum_z2.size(); ++k) {
    out.rms_z.push_back(std::sqrt(sum_z2[k] / out.splits));
    out.share_beyond_2.push_back(static_cast<double>(beyond[k]) / out.splits);
  }
  return out;
}

SplitFitCoverage split_fit_null(const std::vector<MixtureBeds>& mixtures, closures::Model model,
                                const closures::Closure& truth, double k, int sims, int splits, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  SplitFitCoverage out;
  std::vector<double> sum_z2, beyond, sum_r, sum_r2;
  int pools = 0;
  for (int t = 0; t < sims; ++t) {
    std::vector<MixtureBeds> synthetic = mixtures;
    for (MixtureBeds& m : synthetic)
      for (std::size_t j = 0; j < m.F.size(); ++j) m.F[j] = truth.F_l(m.c_l) + k * m.se[j] * n01(rng);
    const SplitFitCoverage c = split_fit_coverage(synthetic, model, splits, rng());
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

}  // namespace segflow::calibrate
