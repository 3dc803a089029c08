#include "dem/transport.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace segflow::dem {

namespace {

struct DriftSums {
  double dy_l = 0.0, v_l = 0.0, dy_s = 0.0, v_s = 0.0, n = 0.0, dt = 0.0;  // volume-weighted sums
  double excluded = 0.0;
  SlabDrift result() const {
    SlabDrift d;
    d.V_large = v_l > 0.0 ? dy_l / v_l / dt : 0.0;
    d.V_small = v_s > 0.0 ? dy_s / v_s / dt : 0.0;
    d.c_l = v_l + v_s > 0.0 ? v_l / (v_l + v_s) : 0.0;
    d.w_l = (1.0 - d.c_l) * (d.V_large - d.V_small);
    d.particle_intervals = n;
    d.excluded = excluded;
    return d;
  }
};

// Adds the species' volume-weighted y displacements over interval t -> t + 1 in the slab: a sum
// over several intervals, divided by its volume and one span, is their mean velocity.
void add_interval(const SnapshotSeries& s, std::size_t t, double width, double z_lo, double z_hi, DriftSums& S) {
  const std::vector<double>* p0[2] = {&s.large[t], &s.small[t]};
  const std::vector<double>* p1[2] = {&s.large[t + 1], &s.small[t + 1]};
  const std::vector<double>* dia[2] = {&s.d_large, &s.d_small};
  const double span = s.time[t + 1] - s.time[t];
  double dy_sum[2] = {0.0, 0.0}, v_sum[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i)
    for (std::size_t k = 0; k < dia[i]->size(); ++k) {
      const double z0 = (*p0[i])[3 * k + 2];
      if (z0 < z_lo || z0 >= z_hi) continue;
      double dy = (*p1[i])[3 * k + 1] - (*p0[i])[3 * k + 1];
      dy -= width * std::round(dy / width);
      // near half the box the minimum image is ambiguous: such a move is left out and counted
      if (std::fabs(dy) > 0.45 * width) {
        S.excluded += 1.0;
        continue;
      }
      const double d = (*dia[i])[k], vk = d * d * d;
      dy_sum[i] += vk * dy;
      v_sum[i] += vk;
      S.n += 1.0;
    }
  S.dy_l += dy_sum[0];
  S.v_l += v_sum[0];
  S.dy_s += dy_sum[1];
  S.v_s += v_sum[1];
  S.dt = span;  // snapshots are evenly spaced (dem.run.snapshot_interval): one span for all
}

}  // namespace

SlabDrift slab_drift(const SnapshotSeries& s, double width, double z_lo, double z_hi, double t0, double t1,
                     int blocks) {
  if (!(width > 0.0)) throw std::invalid_argument("slab_drift: width must be > 0");
  std::vector<std::size_t> intervals;
  for (std::size_t t = 0; t + 1 < s.time.size(); ++t)
    if (s.time[t] >= t0 - 1e-9 && s.time[t + 1] <= t1 + 1e-9) intervals.push_back(t);
  if (intervals.empty()) throw std::invalid_argument("slab_drift: no snapshot interval in the window");
  DriftSums all;
  for (std::size_t t : intervals) add_interval(s, t, width, z_lo, z_hi, all);
  SlabDrift d = all.result();
  if (blocks >= 2 && intervals.size() >= static_cast<std::size_t>(blocks)) {
    std::vector<double> w;
    for (int b = 0; b < blocks; ++b) {
      DriftSums part;
      const std::size_t i0 = intervals.size() * static_cast<std::size_t>(b) / static_cast<std::size_t>(blocks);
      const std::size_t i1 = intervals.size() * static_cast<std::size_t>(b + 1) / static_cast<std::size_t>(blocks);
      for (std::size_t i = i0; i < i1; ++i) add_interval(s, intervals[i], width, z_lo, z_hi, part);
      w.push_back(part.result().w_l);
    }
    double m = 0.0, v = 0.0;
    for (double x : w) m += x / blocks;
    for (double x : w) v += (x - m) * (x - m);
    d.w_l_block_se = std::sqrt(v / (blocks - 1.0) / blocks);
    d.blocks = blocks;
  }
  return d;
}

DiffusivityProfile vertical_diffusivity_profile(const SnapshotSeries& s, const std::vector<double>& edges,
                                                double t_start, double tau_min, double tau_max) {
  if (edges.size() < 2 || !std::is_sorted(edges.begin(), edges.end()))
    throw std::invalid_argument("vertical_diffusivity_profile: need ascending bin edges");
  const std::size_t T = s.time.size(), nb = edges.size() - 1;
  DiffusivityProfile out;
  out.edges = edges;
  out.D_large.assign(nb, 0.0);
  out.D_small.assign(nb, 0.0);
  out.D_all.assign(nb, 0.0);
  out.samples_large.assign(nb, 0.0);
  out.samples_small.assign(nb, 0.0);
  if (T < 3) return out;
  const double dt = s.time[1] - s.time[0];
  const auto L0 = static_cast<std::size_t>(std::max<long long>(1, std::llround(tau_min / dt)));
  const auto L1 = static_cast<std::size_t>(std::llround(tau_max / dt));
  std::size_t first = 0;
  while (first < T && s.time[first] < t_start - 1e-9) ++first;
  const auto bin_of = [&](double z) -> std::ptrdiff_t {
    if (z < edges.front() || z >= edges.back()) return z >= edges.back() ? static_cast<std::ptrdiff_t>(nb) - 1 : 0;
    return std::upper_bound(edges.begin(), edges.end(), z) - edges.begin() - 1;
  };
  // msd[species][bin][lag], the volume-weighted mixture in msd_all
  std::vector<double> lags;
  std::vector<std::vector<double>> msd[2], msd_all;
  for (int i = 0; i < 2; ++i) msd[i].assign(nb, {});
  msd_all.assign(nb, {});
  for (std::size_t L = L0; L <= L1 && first + L < T; ++L) {
    std::vector<double> sum[2] = {std::vector<double>(nb, 0.0), std::vector<double>(nb, 0.0)};
    std::vector<double> cnt[2] = {std::vector<double>(nb, 0.0), std::vector<double>(nb, 0.0)};
    std::vector<double> vsum(nb, 0.0), vcnt(nb, 0.0);
    for (std::size_t t0 = first; t0 + L < T; ++t0) {
      const std::vector<double>* p0[2] = {&s.large[t0], &s.small[t0]};
      const std::vector<double>* p1[2] = {&s.large[t0 + L], &s.small[t0 + L]};
      const std::vector<double>* dia[2] = {&s.d_large, &s.d_small};
      for (int i = 0; i < 2; ++i) {
        const std::size_t n = dia[i]->size();
        if (n == 0) continue;
        double mean = 0.0;
        for (std::size_t k = 0; k < n; ++k) mean += (*p1[i])[3 * k + 2] - (*p0[i])[3 * k + 2];
        mean /= static_cast<double>(n);
        for (std::size_t k = 0; k < n; ++k) {
          const double z0 = (*p0[i])[3 * k + 2];
          const double dz = (*p1[i])[3 * k + 2] - z0 - mean;
          const auto b = static_cast<std::size_t>(bin_of(z0));
          const double dk = (*dia[i])[k], vk = dk * dk * dk;
          sum[i][b] += dz * dz;
          cnt[i][b] += 1.0;
          vsum[b] += vk * dz * dz;
          vcnt[b] += vk;
        }
      }
    }
    lags.push_back(static_cast<double>(L) * dt);
    for (std::size_t b = 0; b < nb; ++b) {
      for (int i = 0; i < 2; ++i) msd[i][b].push_back(cnt[i][b] > 0.0 ? sum[i][b] / cnt[i][b] : 0.0);
      msd_all[b].push_back(vcnt[b] > 0.0 ? vsum[b] / vcnt[b] : 0.0);
      if (L == L0) {
        out.samples_large[b] = cnt[0][b];
        out.samples_small[b] = cnt[1][b];
      }
    }
  }
  if (lags.size() < 2) throw std::invalid_argument("vertical_diffusivity_profile: fewer than two lags in the fit range");
  for (std::size_t b = 0; b < nb; ++b) {
    out.D_large[b] = out.samples_large[b] > 0.0 ? diffusivity(lags, msd[0][b], tau_min, tau_max) : 0.0;
    out.D_small[b] = out.samples_small[b] > 0.0 ? diffusivity(lags, msd[1][b], tau_min, tau_max) : 0.0;
    out.D_all[b] = out.samples_large[b] + out.samples_small[b] > 0.0 ? diffusivity(lags, msd_all[b], tau_min, tau_max)
                                                                     : 0.0;
  }
  return out;
}

}  // namespace segflow::dem
