#include "dem/free_segregation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace segflow::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double slab_volume(double z, double r, double a, double b) {
  const double u = std::min(b, z + r), v = std::max(a, z - r);
  if (!(u > v)) return 0.0;
  const double pu = u - z, pv = v - z;
  return kPi * (r * r * (u - v) - (pu * pu * pu - pv * pv * pv) / 3.0);
}

std::vector<double> profile_bin_edges(double bin, double height) {
  if (!(bin > 0.0) || !(height >= bin)) throw std::invalid_argument("profile bins: need 0 < bin <= height");
  const auto nb = static_cast<std::size_t>(std::floor(height / bin));
  std::vector<double> edges;
  for (std::size_t b = 0; b <= nb; ++b) edges.push_back(static_cast<double>(b) * bin);
  if (height - edges.back() >= 0.5 * bin) edges.push_back(height);
  else edges.back() = height;
  return edges;
}

ConcentrationHistory concentration_history(const SnapshotSeries& s, double bin, double height, double area) {
  if (!(area > 0.0)) throw std::invalid_argument("concentration_history: area must be > 0");
  const std::vector<double> edges = profile_bin_edges(bin, height);
  const std::size_t nb = edges.size() - 1;
  ConcentrationHistory h;
  for (std::size_t b = 0; b < nb; ++b) h.z.push_back(0.5 * (edges[b] + edges[b + 1]));
  h.time = s.time;
  for (std::size_t t = 0; t < s.time.size(); ++t) {
    std::vector<double> vl(nb, 0.0), v(nb, 0.0);
    auto deposit = [&](const std::vector<double>& pos, const std::vector<double>& d, bool large) {
      for (std::size_t k = 0; k < d.size(); ++k) {
        const double z = pos[3 * k + 2], r = 0.5 * d[k];
        // the slabs the sphere can reach
        const auto lo = static_cast<std::size_t>(std::clamp((z - r) / bin, 0.0, static_cast<double>(nb - 1)));
        for (std::size_t b = lo; b < nb && edges[b] < z + r; ++b) {
          const double dv = slab_volume(z, r, edges[b], edges[b + 1]);
          v[b] += dv;
          if (large) vl[b] += dv;
        }
      }
    };
    deposit(s.large[t], s.d_large, true);
    deposit(s.small[t], s.d_small, false);
    std::vector<double> c(nb), phi(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      c[b] = v[b] > 0.0 ? vl[b] / v[b] : 0.0;
      phi[b] = v[b] / (area * (edges[b + 1] - edges[b]));
    }
    h.c_l.push_back(std::move(c));
    h.phi.push_back(std::move(phi));
  }
  return h;
}

Displacement vertical_msd(const SnapshotSeries& s, double t_start, double max_lag_time) {
  Displacement out;
  const std::size_t T = s.time.size();
  if (T < 2) return out;
  const double dt = s.time[1] - s.time[0];
  const auto max_lag = static_cast<std::size_t>(std::llround(max_lag_time / dt));
  std::size_t first = 0;
  while (first < T && s.time[first] < t_start - 1e-9) ++first;
  for (std::size_t L = 1; L <= max_lag && first + L < T; ++L) {
    double sums[2] = {0.0, 0.0};
    std::size_t count[2] = {0, 0};
    for (std::size_t t0 = first; t0 + L < T; ++t0) {
      const std::vector<double>* sp[2] = {&s.large[t0], &s.small[t0]};
      const std::vector<double>* sq[2] = {&s.large[t0 + L], &s.small[t0 + L]};
      for (int i = 0; i < 2; ++i) {
        const std::size_t n = sp[i]->size() / 3;
        if (n == 0) continue;
        double mean = 0.0, mean2 = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
          const double dz = (*sq[i])[3 * k + 2] - (*sp[i])[3 * k + 2];
          mean += dz;
          mean2 += dz * dz;
        }
        mean /= static_cast<double>(n);
        sums[i] += mean2 / static_cast<double>(n) - mean * mean;
        ++count[i];
      }
    }
    out.lag.push_back(static_cast<double>(L) * dt);
    out.msd_large.push_back(count[0] ? sums[0] / static_cast<double>(count[0]) : 0.0);
    out.msd_small.push_back(count[1] ? sums[1] / static_cast<double>(count[1]) : 0.0);
    if (L == 1) out.origins = count[0] ? count[0] : count[1];
  }
  return out;
}

double diffusivity(const std::vector<double>& lag, const std::vector<double>& msd, double tau_min, double tau_max) {
  double n = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < lag.size() && k < msd.size(); ++k) {
    if (lag[k] < tau_min - 1e-12 || lag[k] > tau_max + 1e-12) continue;
    n += 1.0;
    sx += lag[k];
    sy += msd[k];
    sxx += lag[k] * lag[k];
    sxy += lag[k] * msd[k];
  }
  if (n < 2.0) throw std::invalid_argument("diffusivity: fewer than two lags in the fit range");
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  return 0.5 * slope;
}

}  // namespace segflow::dem
