#include "calibrate/replicas.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "closures/statistics.hpp"

namespace segflow::calibrate {

double replica_t_factor(std::size_t n) {
  if (n < 2) throw std::invalid_argument("replica_t_factor needs at least two replicas");
  const double p = 0.5 * (1.0 + closures::one_sigma_coverage());
  return closures::student_t_quantile(p, static_cast<int>(n - 1));
}

ReplicaStats combine_replicas(const std::vector<double>& means, const std::vector<double>& se) {
  if (means.empty()) throw std::invalid_argument("combine_replicas: no runs");
  if (means.size() != se.size())
    throw std::invalid_argument("combine_replicas: " + std::to_string(means.size()) + " means but " +
                                std::to_string(se.size()) + " errors");
  for (std::size_t k = 0; k < means.size(); ++k)
    if (!std::isfinite(means[k]) || !std::isfinite(se[k]) || se[k] < 0.0)
      throw std::invalid_argument("combine_replicas: run " + std::to_string(k + 1) + " has a non-finite mean or error");
  ReplicaStats r;
  r.n = means.size();
  const double n = static_cast<double>(r.n);
  double sum = 0.0, var = 0.0;
  for (std::size_t k = 0; k < r.n; ++k) {
    sum += means[k];
    var += se[k] * se[k];
  }
  r.mean = sum / n;
  r.se_autocorr = std::sqrt(var) / n;
  if (r.n >= 2) {
    double ss = 0.0;
    for (double m : means) ss += (m - r.mean) * (m - r.mean);
    r.scatter = std::sqrt(ss / (n - 1.0));
    r.se_replica = replica_t_factor(r.n) * r.scatter / std::sqrt(n);
  }
  r.sigma = std::max(r.se_autocorr, r.se_replica);
  return r;
}

PointErrors point_errors_from_name(const std::string& name) {
  if (name == "pooled_or_own") return PointErrors::pooled_or_own;
  if (name == "pooled") return PointErrors::pooled;
  throw std::invalid_argument("point errors '" + name + "': allowed are pooled_or_own, pooled");
}

PooledScale pooled_error_scale(const std::vector<const ReplicaStats*>& points, PointErrors errors) {
  PooledScale s;
  s.errors = errors;
  double sum = 0.0;
  for (const ReplicaStats* p : points) {
    if (!p || p->n < 2 || !(p->se_autocorr > 0.0)) continue;
    const double n = static_cast<double>(p->n);
    const double r = p->scatter * p->scatter / (n * p->se_autocorr * p->se_autocorr);
    sum += (n - 1.0) * r;
    s.dof += static_cast<int>(p->n - 1);
    ++s.mixtures;
  }
  if (s.dof > 0) s.k = std::sqrt(sum / s.dof);
  return s;
}

void apply_pooled_scale(ReplicaStats& st, const PooledScale& s) {
  if (s.dof < 1 || st.n == 0) return;
  const double p = 0.5 * (1.0 + closures::one_sigma_coverage());
  st.se_pooled = closures::student_t_quantile(p, s.dof) * s.k * st.se_autocorr;
  const bool own = s.errors == PointErrors::pooled_or_own && st.replica_backed();
  st.sigma = std::max({st.se_autocorr, st.se_pooled, own ? st.se_replica : 0.0});
}

double rms_error(const std::vector<double>& se) {
  double s = 0.0;
  for (double e : se) s += e * e;
  return se.empty() ? 0.0 : std::sqrt(s / static_cast<double>(se.size()));
}

}  // namespace segflow::calibrate
