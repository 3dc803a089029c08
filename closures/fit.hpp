// Weighted least-squares fits of a closure to measured segregation forces (physics.md section 3).
//
// Minimises chi^2 = sum_k [(F_hat_k - F_model(c_k; p)) / sigma_k]^2 over the closure parameters p
// by Levenberg-Marquardt, for large-species points, small-species points, or both at once (the sum
// rule makes one parameter set describe both species). The covariance is (J^T J)^-1 of the
// sigma-weighted residuals, scaled by max(1, chi^2/dof) (the Birge ratio squared): when the
// points scatter more than their sigmas say, either the model or the sigmas are wrong, and the
// parameters are then no better known than the scatter allows. p_value = P(chi^2_dof >= chi^2)
// says which: a small one (< 0.01) means the model does not describe the points within their
// errors, and the command line says so.
#pragma once

#include <string>
#include <vector>

#include "closures/closure.hpp"

namespace segflow::closures {

enum class Species { large, small };
const char* species_name(Species s);  // "large", "small"

struct ForcePoint {
  Species species = Species::large;
  double c_l = 0.5;    // large-species volume concentration of the mixture
  double F_hat = 1.0;  // measured F_hat of `species`
  double sigma = 0.0;  // its standard error (> 0)
};

enum class FitSpecies { large, small, both };
const char* fit_species_name(FitSpecies s);  // "large", "small", "both"

struct FitOptions {
  int max_iterations = 500;
  double tolerance = 1e-15;  // relative change of chi^2 that ends the iteration
};

struct FitResult {
  Closure closure = Closure::monodisperse();
  FitSpecies species = FitSpecies::both;
  std::vector<std::string> names;   // parameter names, as Closure::parameters()
  std::vector<double> values;       // best-fit parameters
  std::vector<double> errors;       // standard errors, sqrt(diag(covariance))
  std::vector<double> covariance;   // row-major p x p
  std::vector<ForcePoint> points;   // the points used
  std::vector<double> residuals;    // (F_hat - model) / sigma per point
  double chi2 = 0.0;
  int dof = 0;                      // points - parameters
  double reduced_chi2 = 0.0;        // chi2 / dof
  double p_value = 1.0;             // P(chi^2_dof >= chi2): goodness of fit
  double error_scale = 1.0;         // sqrt(max(1, reduced_chi2)), already in errors and covariance
  int iterations = 0;
};

// Models with free parameters: tanh (F_l0, F_s0), linear (B), quadratic (a, b). Throws
// std::invalid_argument for a parameter-free model, invalid points, or data that cannot determine
// the parameters (too few points, too few distinct concentrations, singular normal matrix).
FitResult fit_closure(Model model, const std::vector<ForcePoint>& points, FitSpecies species,
                      const FitOptions& options = {});

}  // namespace segflow::closures
