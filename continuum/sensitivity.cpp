#include "continuum/sensitivity.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <sundials/sundials_context.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "continuum/jacobian_assembly.hpp"

namespace segflow::continuum {

double ParameterSet::sigma(std::size_t i) const {
  return std::sqrt(std::max(covariance[i * size() + i], 0.0));
}

void ParameterSet::add_independent(const std::string& name, double value, double sigma) {
  add_correlated({name}, {value}, {sigma * sigma});
}

void ParameterSet::add_correlated(const std::vector<std::string>& block_names, const std::vector<double>& block_values,
                                  const std::vector<double>& block_covariance) {
  const std::size_t m = size(), k = block_values.size(), n = m + k;
  if (block_names.size() != k || !(block_covariance.empty() || block_covariance.size() == k * k))
    throw std::invalid_argument("parameter block: " + std::to_string(k) + " values need as many names and a k x k covariance");
  // [ Sigma  0 ]
  // [ 0      C ]   (an empty Sigma or C: known exactly)
  std::vector<double> cov(n * n, 0.0);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j) cov[i * n + j] = covariance.empty() ? 0.0 : covariance[i * m + j];
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j) cov[(m + i) * n + m + j] = block_covariance.empty() ? 0.0 : block_covariance[i * k + j];
  covariance = std::move(cov);
  names.insert(names.end(), block_names.begin(), block_names.end());
  values.insert(values.end(), block_values.begin(), block_values.end());
}

void ParameterSet::validate() const {
  const std::size_t m = size();
  if (names.size() != m || covariance.size() != m * m)
    throw std::invalid_argument("parameter set: " + std::to_string(m) + " values need as many names and an m x m covariance");
  Eigen::MatrixXd C(m, m);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      const double a = covariance[i * m + j], b = covariance[j * m + i];
      if (!std::isfinite(a)) throw std::invalid_argument("parameter set: covariance of " + names[i] + " is not finite");
      if (std::fabs(a - b) > 1e-12 * (std::fabs(a) + std::fabs(b)))
        throw std::invalid_argument("parameter set: covariance is not symmetric (" + names[i] + ", " + names[j] + ")");
      C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = a;
    }
  if (m == 0) return;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
  if (es.eigenvalues().minCoeff() < -1e-12 * std::max(es.eigenvalues().maxCoeff(), 0.0))
    throw std::invalid_argument("parameter set: covariance is not positive semi-definite (|correlation| > 1)");
}

ParameterSampler::ParameterSampler(const ParameterSet& params) : mean_(params.values) {
  params.validate();
  const auto m = static_cast<Eigen::Index>(params.size());
  Eigen::MatrixXd C(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) C(i, j) = params.covariance[static_cast<std::size_t>(i * m + j)];
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
  const Eigen::MatrixXd L = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) root_.push_back(L(i, j));
}

std::vector<double> ParameterSampler::draw(std::mt19937_64& rng) const {
  const std::size_t m = mean_.size();
  std::normal_distribution<double> normal;
  std::vector<double> z(m), p = mean_;
  for (double& v : z) v = normal(rng);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j) p[i] += root_[i * m + j] * z[j];
  return p;
}

ParameterPerturbations::ParameterPerturbations(const OperatorFactory& factory, const ParameterSet& params)
    : params_(params) {
  params_.validate();
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const double s = params_.sigma(i);
    h_.push_back(s > 0.0 ? 1e-4 * s : 1e-6 * std::max(std::fabs(params_.values[i]), 1e-3));
    std::vector<double> p = params_.values;
    p[i] += h_[i];
    plus_.push_back(factory(p));
    p[i] = params_.values[i] - h_[i];
    minus_.push_back(factory(p));
  }
}

void ParameterPerturbations::tangent(std::size_t i, const double* c, const double* s, double* out) const {
  const int n = plus_[i].size();
  const double h = h_[i];
  y_.resize(static_cast<std::size_t>(n));
  f_.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) y_[static_cast<std::size_t>(k)] = s ? c[k] + h * s[k] : c[k];
  plus_[i].rhs(y_.data(), out);
  for (int k = 0; k < n; ++k) y_[static_cast<std::size_t>(k)] = s ? c[k] - h * s[k] : c[k];
  minus_[i].rhs(y_.data(), f_.data());
  for (int k = 0; k < n; ++k) out[k] = (out[k] - f_[static_cast<std::size_t>(k)]) / (2.0 * h);
}

std::vector<std::vector<double>> steady_sensitivities(const Operator& model, const ParameterPerturbations& perturbed,
                                                      const std::vector<double>& c) {
  const Grid& g = model.physics().grid;
  const int n = g.cells();
  const bool one_d = g.nx == 1, closed = model.closed_domain();
  sundials::Context ctx;
  // The Jacobian of the full reconstructed scheme, as the steady solver's Newton sees it.
  std::unique_ptr<SparsePattern> pattern;
  SUNMatrix J = nullptr;
  if (one_d) {
    J = SUNBandMatrix(n, 2, 2, ctx);
  } else {
    pattern = std::make_unique<SparsePattern>(g, 2);
    J = SUNSparseMatrix(n, n, static_cast<sunindextype>(pattern->nnz()), CSR_MAT, ctx);
  }
  if (!J) throw std::runtime_error("continuum: cannot allocate the sensitivity Jacobian");
  DqScratch scratch;
  coloured_dq_jacobian(model, model.listed_terms(), c.data(), J, pattern.get(), closed, scratch);

  // The bordered row of a closed domain: the last active cell's equation becomes sum_k s_k = 0
  // (the rows of J are linearly dependent there: sum_k f_k = 0 for every c).
  int mass_row = -1;
  if (closed)
    for (int k = n - 1; k >= 0 && mass_row < 0; --k)
      if (model.physics().is_active(k)) mass_row = k;
  std::vector<Eigen::Triplet<double>> t;
  auto put = [&](int row, int col, double v) {
    if (row == mass_row || !model.physics().is_active(row)) return;
    if (v != 0.0) t.emplace_back(row, col, v);
  };
  if (one_d) {
    for (int row = 0; row < n; ++row)
      for (int col = std::max(0, row - 2); col <= std::min(n - 1, row + 2); ++col) put(row, col, SM_ELEMENT_B(J, row, col));
  } else {
    const sunindextype* ptr = SUNSparseMatrix_IndexPointers(J);
    const sunindextype* idx = SUNSparseMatrix_IndexValues(J);
    const double* val = SUNSparseMatrix_Data(J);
    for (int row = 0; row < n; ++row)
      for (sunindextype k = ptr[row]; k < ptr[row + 1]; ++k) put(row, static_cast<int>(idx[k]), val[k]);
  }
  SUNMatDestroy(J);
  for (int k = 0; k < n; ++k) {
    if (!model.physics().is_active(k)) t.emplace_back(k, k, 1.0);  // s = 0 outside the domain
    else if (k == mass_row)
      for (int q = 0; q < n; ++q)
        if (model.physics().is_active(q)) t.emplace_back(mass_row, q, 1.0);
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success)
    throw std::runtime_error("continuum: the steady state's Jacobian is singular; its sensitivities are undefined");

  std::vector<std::vector<double>> sens;
  std::vector<double> fp(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < perturbed.size(); ++i) {
    perturbed.tangent(i, c.data(), nullptr, fp.data());
    Eigen::VectorXd b(n);
    for (int k = 0; k < n; ++k)
      b[k] = (k == mass_row || !model.physics().is_active(k)) ? 0.0 : -fp[static_cast<std::size_t>(k)];
    const Eigen::VectorXd s = lu.solve(b);
    sens.emplace_back(s.data(), s.data() + n);
  }
  return sens;
}

std::vector<double> standard_deviation(const std::vector<std::vector<double>>& sens, const ParameterSet& params) {
  const std::size_t m = params.size();
  if (sens.size() != m) throw std::invalid_argument("standard_deviation: one sensitivity field per parameter");
  const std::size_t n = m ? sens[0].size() : 0;
  std::vector<double> sd(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    double v = 0.0;
    for (std::size_t i = 0; i < m; ++i)
      for (std::size_t j = 0; j < m; ++j) v += sens[i][k] * params.covariance[i * m + j] * sens[j][k];
    sd[k] = std::sqrt(std::max(v, 0.0));
  }
  return sd;
}

std::vector<double> output_gradient(const std::function<double(const std::vector<double>&)>& y,
                                    const std::vector<double>& c, const std::vector<std::vector<double>>& sens) {
  std::vector<double> g;
  std::vector<double> cp(c.size()), cm(c.size());
  for (const auto& s : sens) {
    double smax = 0.0;
    for (double v : s) smax = std::max(smax, std::fabs(v));
    if (smax == 0.0) {
      g.push_back(0.0);
      continue;
    }
    const double h = 1e-6 / smax;
    for (std::size_t k = 0; k < c.size(); ++k) {
      cp[k] = c[k] + h * s[k];
      cm[k] = c[k] - h * s[k];
    }
    g.push_back((y(cp) - y(cm)) / (2.0 * h));
  }
  return g;
}

double standard_deviation(const std::vector<double>& g, const ParameterSet& params) {
  const std::size_t m = params.size();
  double v = 0.0;
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j) v += g[i] * params.covariance[i * m + j] * g[j];
  return std::sqrt(std::max(v, 0.0));
}

}  // namespace segflow::continuum
