#include "closures/fit.hpp"

#include "closures/statistics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

namespace segflow::closures {

const char* species_name(Species s) { return s == Species::large ? "large" : "small"; }

const char* fit_species_name(FitSpecies s) {
  switch (s) {
    case FitSpecies::large: return "large";
    case FitSpecies::small: return "small";
    case FitSpecies::both: return "both";
  }
  return "?";
}

namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

int parameter_count(Model m) {
  switch (m) {
    case Model::tanh:
    case Model::quadratic: return 2;
    case Model::linear: return 1;
    default: return 0;
  }
}

// Closure for parameter vector p; false when p is outside the model's domain.
bool make_closure(Model m, const Vec& p, Closure& out) {
  try {
    switch (m) {
      case Model::tanh:
        // Interior only: on the boundary F_l0 = 1 the model degenerates (and the sum rule then
        // forces F_s0 = 1), which the fit should not land on by accident.
        if (!(p[0] > 1.0) || !(p[1] < 1.0)) return false;
        out = Closure::tanh(p[0], p[1]);
        return true;
      case Model::linear: out = Closure::linear(p[0]); return true;
      case Model::quadratic: out = Closure::quadratic(p[0], p[1]); return true;
      default: return false;
    }
  } catch (const std::invalid_argument&) {
    return false;
  }
}

double model_value(const Closure& cl, const ForcePoint& pt) {
  return pt.species == Species::large ? cl.F_l(pt.c_l) : cl.F_s(pt.c_l);
}

// Weighted residuals r_k = (F_hat_k - model_k) / sigma_k; false outside the domain.
bool residuals(Model m, const Vec& p, const std::vector<ForcePoint>& pts, Vec& r) {
  Closure cl = Closure::monodisperse();
  if (!make_closure(m, p, cl)) return false;
  r.resize(static_cast<Eigen::Index>(pts.size()));
  for (std::size_t k = 0; k < pts.size(); ++k)
    r[static_cast<Eigen::Index>(k)] = (pts[k].F_hat - model_value(cl, pts[k])) / pts[k].sigma;
  return r.allFinite();
}

// Central differences, one-sided where a step would leave the domain.
bool jacobian(Model m, const Vec& p, const std::vector<ForcePoint>& pts, const Vec& r0, Mat& J) {
  const Eigen::Index n = r0.size(), np = p.size();
  J.resize(n, np);
  Vec rp, rm;
  for (Eigen::Index j = 0; j < np; ++j) {
    const double h = 1e-7 * std::max(1.0, std::fabs(p[j]));
    Vec pp = p, pm = p;
    pp[j] += h;
    pm[j] -= h;
    const bool okp = residuals(m, pp, pts, rp), okm = residuals(m, pm, pts, rm);
    if (okp && okm) J.col(j) = (rp - rm) / (2.0 * h);
    else if (okp) J.col(j) = (rp - r0) / h;
    else if (okm) J.col(j) = (r0 - rm) / h;
    else return false;
  }
  return true;
}

struct LmOutcome {
  Vec p;
  double chi2 = std::numeric_limits<double>::infinity();
  int iterations = 0;
};

LmOutcome levenberg_marquardt(Model m, Vec p, const std::vector<ForcePoint>& pts,
                              const FitOptions& opt) {
  LmOutcome out;
  Vec r;
  if (!residuals(m, p, pts, r)) return out;
  double chi2 = r.squaredNorm();
  double lambda = 1e-3;
  Mat J;
  int it = 0;
  for (; it < opt.max_iterations; ++it) {
    if (!jacobian(m, p, pts, r, J)) break;
    const Mat JtJ = J.transpose() * J;
    // Gauss-Newton on |r + J step|^2 with Marquardt's diagonal damping.
    const Vec g = J.transpose() * r;
    bool improved = false;
    double new_chi2 = chi2;
    Vec p_new, r_new;
    for (int tries = 0; tries < 40; ++tries) {
      Mat A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Vec step = -A.ldlt().solve(g);
      p_new = p + step;
      if (residuals(m, p_new, pts, r_new) && (new_chi2 = r_new.squaredNorm()) <= chi2) {
        improved = true;
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;
    const double change = chi2 - new_chi2;
    p = p_new;
    r = r_new;
    chi2 = new_chi2;
    lambda = std::max(lambda / 10.0, 1e-15);
    if (change <= opt.tolerance * std::max(chi2, 1e-300) || chi2 == 0.0) {
      ++it;
      break;
    }
  }
  out.p = p;
  out.chi2 = chi2;
  out.iterations = it;
  return out;
}

std::vector<Vec> starting_points(Model m) {
  std::vector<Vec> starts;
  if (m == Model::tanh) {
    for (double Fl0 : {1.1, 1.3, 1.6, 2.2, 3.5})
      for (double Fs0 : {0.2, 0.5, 0.8, 0.95}) starts.push_back((Vec(2) << Fl0, Fs0).finished());
  } else if (m == Model::linear) {
    starts.push_back((Vec(1) << 0.5).finished());
  } else {
    starts.push_back((Vec(2) << 0.5, 0.0).finished());
  }
  return starts;
}

void validate_points(const std::vector<ForcePoint>& pts) {
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const ForcePoint& p = pts[k];
    const std::string where = "fit data point " + std::to_string(k + 1) + ": ";
    if (!std::isfinite(p.c_l) || p.c_l < 0.0 || p.c_l > 1.0)
      throw std::invalid_argument(where + "c_l = " + std::to_string(p.c_l) + " is outside [0, 1]");
    if (!std::isfinite(p.F_hat))
      throw std::invalid_argument(where + "F_hat is not a finite number");
    if (!std::isfinite(p.sigma) || !(p.sigma > 0.0))
      throw std::invalid_argument(where + "sigma = " + std::to_string(p.sigma) +
                                  " must be a finite number > 0");
  }
}

}  // namespace

FitResult fit_closure(Model model, const std::vector<ForcePoint>& all_points, FitSpecies species,
                      const FitOptions& options) {
  const int np = parameter_count(model);
  if (np == 0)
    throw std::invalid_argument(std::string("closure model '") + model_name(model) +
                                "' has no free parameters to fit");
  validate_points(all_points);

  std::vector<ForcePoint> pts;
  for (const ForcePoint& p : all_points)
    if (species == FitSpecies::both || (species == FitSpecies::large) == (p.species == Species::large))
      pts.push_back(p);

  const std::string what = std::string("fit of '") + model_name(model) + "' to " +
                           fit_species_name(species) + "-species data: ";
  if (static_cast<int>(pts.size()) <= np)
    throw std::invalid_argument(what + "needs more than " + std::to_string(np) +
                                " points, got " + std::to_string(pts.size()));
  std::set<double> distinct;
  for (const ForcePoint& p : pts) distinct.insert(p.c_l);
  if (static_cast<int>(distinct.size()) < np)
    throw std::invalid_argument(what + "all points are at " + std::to_string(distinct.size()) +
                                " concentration(s); " + std::to_string(np) +
                                " distinct concentrations are needed");

  LmOutcome best;
  for (const Vec& start : starting_points(model)) {
    LmOutcome o = levenberg_marquardt(model, start, pts, options);
    if (o.chi2 < best.chi2) best = o;
  }
  if (!std::isfinite(best.chi2))
    throw std::invalid_argument(what + "no parameter set inside the model's domain fits the data");

  Vec r;
  Mat J;
  residuals(model, best.p, pts, r);
  if (!jacobian(model, best.p, pts, r, J))
    throw std::invalid_argument(what + "the Jacobian cannot be evaluated at the best fit");
  const Mat JtJ = J.transpose() * J;
  Eigen::ColPivHouseholderQR<Mat> qr(J);
  qr.setThreshold(1e-10);
  if (qr.rank() < np)
    throw std::invalid_argument(what + "the data do not determine all parameters (singular fit)");
  const int dof = static_cast<int>(pts.size()) - np;
  const double reduced = best.chi2 / dof;
  const double scale = std::sqrt(std::max(1.0, reduced));
  const Mat cov = JtJ.inverse() * (scale * scale);

  FitResult res;
  make_closure(model, best.p, res.closure);
  res.species = species;
  for (const auto& kv : res.closure.parameters()) res.names.push_back(kv.first);
  for (int j = 0; j < np; ++j) {
    res.values.push_back(best.p[j]);
    res.errors.push_back(std::sqrt(std::max(cov(j, j), 0.0)));
    for (int k = 0; k < np; ++k) res.covariance.push_back(cov(j, k));
  }
  res.points = pts;
  res.residuals.assign(r.data(), r.data() + r.size());
  res.chi2 = best.chi2;
  res.dof = dof;
  res.reduced_chi2 = reduced;
  res.p_value = chi2_upper_tail(best.chi2, dof);
  res.error_scale = scale;
  res.iterations = best.iterations;
  return res;
}

}  // namespace segflow::closures
