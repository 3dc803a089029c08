#include "continuum/prediction.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "continuum/flows.hpp"
#include "continuum/sensitivity.hpp"
#include "io/progress.hpp"

namespace segflow::continuum {

double scene_index(const Operator& m, const std::vector<double>& c) {
  const Grid& g = m.physics().grid;
  if (g.nx == 1) return segregation_index(c.data(), g.nz);
  return m.closed_domain() ? domain_segregation_index(m.physics(), c) : outflow_segregation_index(m.physics(), c);
}

namespace {

// Draws p ~ N(p_hat, Sigma), solves each, and returns the ensemble's standard deviations of the final field and index.
// Draws the model refuses (F_l0 < 1, say) are redrawn and counted.
void monte_carlo(Band& band, const UncertainModel& um, const Numerics& num, const RunPlan& plan,
                 const std::vector<double>& c0, int draws, std::uint64_t seed) {
  const ParameterSampler sampler(band.parameters);
  std::mt19937_64 rng(seed);
  RunPlan quiet = plan;
  quiet.sensitivities = nullptr;
  std::vector<double> sum, sum2;
  double s_sum = 0.0, s_sum2 = 0.0;
  io::ProgressLine line("  monte carlo");
  while (band.draws < draws) {
    const std::vector<double> p = sampler.draw(rng);
    std::optional<Operator> op;
    try {
      op.emplace(um.factory(p));
    } catch (const std::invalid_argument&) {
      if (++band.rejected > 10 * draws) throw std::runtime_error("monte carlo: the model refuses most draws of its covariance");
      continue;
    }
    const Trajectory t = integrate(*op, num, c0, quiet);
    const std::vector<double>& c = t.fields.back();
    if (sum.empty()) sum.assign(c.size(), 0.0), sum2.assign(c.size(), 0.0);
    for (std::size_t k = 0; k < c.size(); ++k) sum[k] += c[k], sum2[k] += c[k] * c[k];
    const double S = scene_index(*op, c);
    s_sum += S;
    s_sum2 += S * S;
    ++band.draws;
    line.update(static_cast<double>(band.draws) / draws, std::to_string(band.draws) + " / " + std::to_string(draws) + " draws");
  }
  line.finish(std::to_string(band.draws) + " draws, " + std::to_string(band.rejected) + " redrawn");
  const double n = band.draws;
  for (std::size_t k = 0; k < sum.size(); ++k)
    band.mc_sigma.push_back(std::sqrt(std::max(0.0, (sum2[k] - sum[k] * sum[k] / n) / (n - 1.0))));
  band.mc_index_mean = s_sum / n;
  band.mc_index_sigma = std::sqrt(std::max(0.0, (s_sum2 - s_sum * s_sum / n) / (n - 1.0)));
}

}  // namespace

Prediction predict(const Operator& m, const ContinuumSetup& setup, const closures::Closure& closure,
                   const std::vector<double>& closure_covariance, const MonteCarloPlan& mc, const Progress& progress) {
  Prediction s;
  s.model = closure.name();
  const auto c0 = initial_field(m.physics(), setup.initial, setup.flow.c_mean);
  const UncertainModel um = uncertain_model(setup, closure, closure_covariance);
  std::optional<ParameterPerturbations> perturbed;
  RunPlan plan = setup.plan;
  if (um.parameters.size()) {
    perturbed.emplace(um.factory, um.parameters);
    plan.sensitivities = &*perturbed;
  }
  s.traj = integrate(m, setup.numerics, c0, plan, progress);
  if (perturbed) {
    Band b;
    b.parameters = um.parameters;
    const auto index = [&](const std::vector<double>& c) { return scene_index(m, c); };
    for (std::size_t t = 0; t < s.traj.fields.size(); ++t) {
      b.sigma.push_back(standard_deviation(s.traj.sensitivities[t], b.parameters));
      b.index_gradient = output_gradient(index, s.traj.fields[t], s.traj.sensitivities[t]);
      b.index_sigma.push_back(standard_deviation(b.index_gradient, b.parameters));
    }
    b.index_final = index(s.traj.fields.back());
    if (mc.draws > 0) monte_carlo(b, um, setup.numerics, setup.plan, c0, mc.draws, mc.seed);
    s.band = std::move(b);
  }
  const Grid& g = m.physics().grid;
  if (g.nx == 1)
    for (const auto& f : s.traj.fields) s.index.push_back(segregation_index(f.data(), g.nz));
  else
    s.index = segregation_index_by_column(g, s.traj.fields.back());
  s.outflow_index = g.nx > 1 ? scene_index(m, s.traj.fields.back()) : 0.0;
  return s;
}

}  // namespace segflow::continuum
