// Distribution functions that turn a fit's chi^2 and a handful of replicas into honest error bars.
//
//   chi2_upper_tail(x, k) = Q(k/2, x/2)             P(chi^2_k >= x), the fit's goodness-of-fit p-value
//   student_t_cdf(t, v)   = 1 - I_{v/(v+t^2)}(v/2, 1/2) / 2   (t >= 0; symmetric for t < 0)
//   student_t_quantile(p, v): the t with student_t_cdf(t, v) = p
//   chi2_quantile(p, k): the x with P(chi^2_k <= x) = p; f_cdf, f_quantile: Fisher's F (A&S 26.6.2)
// Q(a, x) is the regularized upper incomplete gamma function and I_x(a, b) the regularized
// incomplete beta function, evaluated by their power series and continued fractions (modified
// Lentz), accurate to ~1e-13 relative (Abramowitz & Stegun 6.5.29, 6.5.31, 26.5.8).
#pragma once

#include <vector>

namespace segflow::closures {

// The mean of independent replicas and its standard error sqrt(s^2 / n) (s^2 with n - 1); the
// error is 0 for fewer than two.
double sample_mean(const std::vector<double>& v);
double standard_error_of_mean(const std::vector<double>& v);

double regularized_gamma_q(double a, double x);          // Q(a, x), a > 0, x >= 0
double regularized_beta(double x, double a, double b);   // I_x(a, b), 0 <= x <= 1, a, b > 0
double chi2_upper_tail(double chi2, double dof);         // dof > 0
double chi2_quantile(double p, double dof);              // the x with P(chi^2_dof <= x) = p, 0 < p < 1
double f_cdf(double x, double d1, double d2);            // P(F_{d1,d2} <= x) = I_{d1 x/(d1 x + d2)}(d1/2, d2/2)
double f_quantile(double p, double d1, double d2);       // 0 < p < 1
double student_t_cdf(double t, double dof);             // dof > 0 (not only whole numbers)
double student_t_quantile(double p, double dof);         // 0 < p < 1; dof = infinity: the normal quantile

// The probability that a Gaussian variable lies within one standard deviation of its mean,
// erf(1/sqrt(2)) = 0.682689...: the coverage a "1 sigma" error bar promises.
double one_sigma_coverage();

}  // namespace segflow::closures
