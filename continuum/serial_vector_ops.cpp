#include "continuum/serial_vector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace segflow::continuum {

namespace {

std::size_t length(N_Vector v) { return static_cast<std::size_t>(NV_LENGTH_S(v)); }
double* data(N_Vector v) { return NV_DATA_S(v); }

// sum_i term(i), added in index order as SUNDIALS adds, so that the sums are bit-identical too
template <class Term>
double ordered_sum(std::size_t n, Term term) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += term(i);
  return s;
}

// z = a x + b y. Where a or b is +-1 SUNDIALS adds or subtracts the other term, which a x + b y
// reproduces exactly (the sign of a zero included); otherwise it forms a (x + y) when a == b and
// a (x - y) when a == -b, and so does this, so that the result is bit-identical.
void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const std::size_t n = length(z);
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  const bool unit = a == 1.0 || a == -1.0 || b == 1.0 || b == -1.0;
  if (unit)
    for (std::size_t i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  else if (a == b)
    for (std::size_t i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  else if (a == -b)
    for (std::size_t i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  else
    for (std::size_t i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void constant(double c, N_Vector z) { std::fill(data(z), data(z) + length(z), c); }

void product(N_Vector x, N_Vector y, N_Vector z) {
  const std::size_t n = length(z);
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (std::size_t i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void quotient(N_Vector x, N_Vector y, N_Vector z) {
  const std::size_t n = length(z);
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (std::size_t i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(double c, N_Vector x, N_Vector z) {
  const std::size_t n = length(z);
  const double* xd = data(x);
  double* zd = data(z);
  for (std::size_t i = 0; i < n; ++i) zd[i] = c * xd[i];
}

void absolute(N_Vector x, N_Vector z) {
  const std::size_t n = length(z);
  const double* xd = data(x);
  double* zd = data(z);
  for (std::size_t i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inverse(N_Vector x, N_Vector z) {
  const std::size_t n = length(z);
  const double* xd = data(x);
  double* zd = data(z);
  for (std::size_t i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_constant(N_Vector x, double b, N_Vector z) {
  const std::size_t n = length(z);
  const double* xd = data(x);
  double* zd = data(z);
  for (std::size_t i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

double dot(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  return ordered_sum(length(x), [&](std::size_t i) { return xd[i] * yd[i]; });
}

double max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0.0;
  for (std::size_t i = 0, n = length(x); i < n; ++i) m = std::max(m, std::fabs(xd[i]));
  return m;
}

double weighted_square_sum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  return ordered_sum(length(x), [&](std::size_t i) {
    const double p = xd[i] * wd[i];
    return p * p;
  });
}

double weighted_square_sum_masked(N_Vector x, N_Vector w, N_Vector id) {
  const double *xd = data(x), *wd = data(w), *md = data(id);
  return ordered_sum(length(x), [&](std::size_t i) {
    const double p = md[i] > 0.0 ? xd[i] * wd[i] : 0.0;
    return p * p;
  });
}

// sqrt(sum (x_i w_i)^2 / N): the mean over all N elements, masked or not, as SUNDIALS defines it
double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<double>(length(x)));
}

double wrms_norm_masked(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_masked(x, w, id) / static_cast<double>(length(x)));
}

double minimum(N_Vector x) {
  const double* xd = data(x);
  double m = xd[0];
  for (std::size_t i = 1, n = length(x); i < n; ++i) m = std::min(m, xd[i]);
  return m;
}

double weighted_l2_norm(N_Vector x, N_Vector w) { return std::sqrt(weighted_square_sum(x, w)); }

double l1_norm(N_Vector x) {
  const double* xd = data(x);
  return ordered_sum(length(x), [&](std::size_t i) { return std::fabs(xd[i]); });
}

// z_i = 1 where |x_i| >= c, else 0
void compare(double c, N_Vector x, N_Vector z) {
  const std::size_t n = length(z);
  const double* xd = data(x);
  double* zd = data(z);
  for (std::size_t i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}

// z_i = 1 / x_i where x_i != 0; false if some x_i is zero (its z_i is left as it was)
sunbooleantype inverse_test(N_Vector x, N_Vector z) {
  const std::size_t n = length(z);
  const double* xd = data(x);
  double* zd = data(z);
  bool all_nonzero = true;
  for (std::size_t i = 0; i < n; ++i) {
    if (xd[i] == 0.0) all_nonzero = false;
    else zd[i] = 1.0 / xd[i];
  }
  return all_nonzero ? SUNTRUE : SUNFALSE;
}

// The constraint codes of SUNDIALS: c_i = 2 means x_i > 0, 1 means x_i >= 0, -1 means x_i <= 0,
// -2 means x_i < 0, 0 no constraint. m_i = 1 where x_i violates its constraint; false if any does.
sunbooleantype constraint_mask(N_Vector c, N_Vector x, N_Vector m) {
  const std::size_t n = length(x);
  const double *cd = data(c), *xd = data(x);
  double* md = data(m);
  bool satisfied = true;
  for (std::size_t i = 0; i < n; ++i) {
    md[i] = 0.0;
    if (cd[i] == 0.0) continue;
    const double s = xd[i] * cd[i];
    const bool violated = (std::fabs(cd[i]) > 1.5 && s <= 0.0) || (std::fabs(cd[i]) > 0.5 && s < 0.0);
    if (violated) {
      md[i] = 1.0;
      satisfied = false;
    }
  }
  return satisfied ? SUNTRUE : SUNFALSE;
}

// min over denom_i != 0 of num_i / denom_i; SUN_BIG_REAL when every denominator is zero
double min_quotient(N_Vector num, N_Vector denom) {
  const std::size_t n = length(num);
  const double *nd = data(num), *dd = data(denom);
  double m = SUN_BIG_REAL;
  bool found = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (dd[i] == 0.0) continue;
    const double q = nd[i] / dd[i];
    m = found && m < q ? m : q;  // SUNMIN's order: a NaN quotient propagates as it does there
    found = true;
  }
  return m;
}

}  // namespace

void use_compiled_serial_ops(N_Vector v) {
  if (!v || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL)
    throw std::invalid_argument("continuum: compiled vector operations need a serial N_Vector");
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvdotprod = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwrmsnormmask = wrms_norm_masked;
  ops->nvmin = minimum;
  ops->nvwl2norm = weighted_l2_norm;
  ops->nvl1norm = l1_norm;
  ops->nvcompare = compare;
  ops->nvinvtest = inverse_test;
  ops->nvconstrmask = constraint_mask;
  ops->nvminquotient = min_quotient;
  // the reductions' local forms are the same for a serial vector
  ops->nvdotprodlocal = dot;
  ops->nvmaxnormlocal = max_norm;
  ops->nvminlocal = minimum;
  ops->nvl1normlocal = l1_norm;
  ops->nvinvtestlocal = inverse_test;
  ops->nvconstrmasklocal = constraint_mask;
  ops->nvminquotientlocal = min_quotient;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvwsqrsummasklocal = weighted_square_sum_masked;
}

}  // namespace segflow::continuum
