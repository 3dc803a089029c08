// The compiled serial vector arithmetic against SUNDIALS' own serial vector, operation by
// operation on the same data: every result bit-identical, sums (dot products, norms) included.
#include <catch2/catch.hpp>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "continuum/serial_vector_ops.hpp"

using segflow::continuum::use_compiled_serial_ops;

namespace {

struct Pair {  // the same values in a stock serial vector and in one with the compiled operations
  N_Vector stock, fast;
  Pair(sundials::Context& ctx, const std::vector<double>& v) {
    stock = N_VNew_Serial(static_cast<sunindextype>(v.size()), ctx);
    fast = N_VNew_Serial(static_cast<sunindextype>(v.size()), ctx);
    use_compiled_serial_ops(fast);
    set(v);
  }
  Pair(const Pair&) = delete;
  ~Pair() {
    N_VDestroy(stock);
    N_VDestroy(fast);
  }
  void set(const std::vector<double>& v) {
    std::copy(v.begin(), v.end(), N_VGetArrayPointer(stock));
    std::copy(v.begin(), v.end(), N_VGetArrayPointer(fast));
  }
  std::vector<double> values(bool compiled) const {
    N_Vector x = compiled ? fast : stock;
    return {N_VGetArrayPointer(x), N_VGetArrayPointer(x) + N_VGetLength(x)};
  }
  void require_identical() const {
    const auto a = values(false), b = values(true);
    for (std::size_t i = 0; i < a.size(); ++i) REQUIRE(std::memcmp(&a[i], &b[i], sizeof(double)) == 0);
  }
};

// values of both signs over several decades, with exact zeros
std::vector<double> random_values(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = i % 11 == 3 ? 0.0 : u(rng) * std::pow(10.0, 3.0 * u(rng));
  return v;
}

}  // namespace

TEST_CASE("compiled serial vector operations equal SUNDIALS' own", "[continuum][vector_ops]") {
  sundials::Context ctx;
  for (const std::size_t n : {std::size_t{1}, std::size_t{3}, std::size_t{8}, std::size_t{1001}}) {
    CAPTURE(n);
    const auto xv = random_values(n, 1), yv = random_values(n, 2);
    Pair x(ctx, xv), y(ctx, yv), z(ctx, std::vector<double>(n, 0.0)), w(ctx, random_values(n, 3));
    std::vector<double> mask(n), constr(n);
    for (std::size_t i = 0; i < n; ++i) {
      mask[i] = i % 3 == 0 ? 0.0 : 1.0;
      constr[i] = std::vector<double>{0.0, 1.0, 2.0, -1.0, -2.0}[i % 5];
    }
    Pair id(ctx, mask), c(ctx, constr);

    // z = a x + b y in each of SUNDIALS' special cases, out of place and in place on x and on y
    for (const auto& [a, b] : std::vector<std::pair<double, double>>{
             {1, 1}, {1, -1}, {-1, 1}, {-1, -1}, {1, 0.3}, {0.3, 1}, {-1, 0.3}, {0.3, -1}, {0.7, 0.7},
             {0.7, -0.7}, {0.0, 0.0}, {2.5, -0.3}}) {
      CAPTURE(a, b);
      N_VLinearSum(a, x.stock, b, y.stock, z.stock);
      N_VLinearSum(a, x.fast, b, y.fast, z.fast);
      z.require_identical();
      N_VLinearSum(a, x.stock, b, y.stock, y.stock);
      N_VLinearSum(a, x.fast, b, y.fast, y.fast);
      y.require_identical();
      N_VLinearSum(a, x.stock, b, y.stock, x.stock);
      N_VLinearSum(a, x.fast, b, y.fast, x.fast);
      x.require_identical();
      x.set(xv);
      y.set(yv);
    }
    const auto both = [&](auto op, Pair& out) {
      op(false);
      op(true);
      out.require_identical();
    };
    const auto pick = [](const Pair& p, bool f) { return f ? p.fast : p.stock; };
    both([&](bool f) { N_VConst(0.25, pick(z, f)); }, z);
    both([&](bool f) { N_VProd(pick(x, f), pick(y, f), pick(z, f)); }, z);
    both([&](bool f) { N_VDiv(pick(x, f), pick(w, f), pick(z, f)); }, z);
    for (const double s : {1.0, -1.0, 0.37})
      both([&](bool f) { N_VScale(s, pick(x, f), pick(z, f)); }, z);
    both([&](bool f) { N_VAbs(pick(x, f), pick(z, f)); }, z);
    both([&](bool f) { N_VInv(pick(w, f), pick(z, f)); }, z);
    both([&](bool f) { N_VAddConst(pick(x, f), -0.5, pick(z, f)); }, z);
    both([&](bool f) { N_VCompare(0.8, pick(x, f), pick(z, f)); }, z);
    both([&](bool f) { N_VConstrMask(pick(c, f), pick(x, f), pick(z, f)); }, z);
    REQUIRE(N_VConstrMask(c.fast, x.fast, z.fast) == N_VConstrMask(c.stock, x.stock, z.stock));
    z.set(std::vector<double>(n, 7.0));
    both([&](bool f) { N_VInvTest(pick(x, f), pick(z, f)); }, z);
    REQUIRE(N_VInvTest(x.fast, z.fast) == N_VInvTest(x.stock, z.stock));
    REQUIRE(N_VInvTest(w.fast, z.fast) == N_VInvTest(w.stock, z.stock));

    // the reductions, sums added in the same order
    const auto same = [](double a, double b) { REQUIRE(std::memcmp(&a, &b, sizeof(double)) == 0); };
    same(N_VMaxNorm(x.fast), N_VMaxNorm(x.stock));
    same(N_VMin(x.fast), N_VMin(x.stock));
    same(N_VMinQuotient(x.fast, y.fast), N_VMinQuotient(x.stock, y.stock));
    same(N_VDotProd(x.fast, y.fast), N_VDotProd(x.stock, y.stock));
    same(N_VL1Norm(x.fast), N_VL1Norm(x.stock));
    same(N_VWrmsNorm(x.fast, w.fast), N_VWrmsNorm(x.stock, w.stock));
    same(N_VWrmsNormMask(x.fast, w.fast, id.fast), N_VWrmsNormMask(x.stock, w.stock, id.stock));
    same(N_VWL2Norm(x.fast, w.fast), N_VWL2Norm(x.stock, w.stock));
    // the local forms, called through the table as a many-vector would call them
    same(x.fast->ops->nvdotprodlocal(x.fast, y.fast), x.stock->ops->nvdotprodlocal(x.stock, y.stock));
    same(x.fast->ops->nvmaxnormlocal(x.fast), x.stock->ops->nvmaxnormlocal(x.stock));
    same(x.fast->ops->nvminlocal(x.fast), x.stock->ops->nvminlocal(x.stock));
    same(x.fast->ops->nvl1normlocal(x.fast), x.stock->ops->nvl1normlocal(x.stock));
    same(x.fast->ops->nvminquotientlocal(x.fast, y.fast), x.stock->ops->nvminquotientlocal(x.stock, y.stock));
    same(x.fast->ops->nvwsqrsumlocal(x.fast, w.fast), x.stock->ops->nvwsqrsumlocal(x.stock, w.stock));
    same(x.fast->ops->nvwsqrsummasklocal(x.fast, w.fast, id.fast),
         x.stock->ops->nvwsqrsummasklocal(x.stock, w.stock, id.stock));
  }
}

TEST_CASE("compiled minimum quotient with every denominator zero", "[continuum][vector_ops]") {
  sundials::Context ctx;
  Pair x(ctx, random_values(9, 4)), zero(ctx, std::vector<double>(9, 0.0));
  REQUIRE(N_VMinQuotient(x.fast, zero.fast) == SUN_BIG_REAL);
  REQUIRE(N_VMinQuotient(x.stock, zero.stock) == SUN_BIG_REAL);
}

TEST_CASE("a clone keeps the compiled operations", "[continuum][vector_ops]") {
  sundials::Context ctx;
  N_Vector v = N_VNew_Serial(10, ctx), stock = N_VNew_Serial(10, ctx);
  use_compiled_serial_ops(v);
  N_Vector w = N_VClone(v);
  REQUIRE(w->ops->nvdotprod == v->ops->nvdotprod);
  REQUIRE(w->ops->nvlinearsum == v->ops->nvlinearsum);
  // every arithmetic entry is replaced (a missed one would compare SUNDIALS with itself above)
  const N_Vector_Ops a = v->ops, b = stock->ops;
  const std::vector<std::pair<const void*, const void*>> entries = {
      {(const void*)a->nvlinearsum, (const void*)b->nvlinearsum}, {(const void*)a->nvconst, (const void*)b->nvconst},
      {(const void*)a->nvprod, (const void*)b->nvprod}, {(const void*)a->nvdiv, (const void*)b->nvdiv},
      {(const void*)a->nvscale, (const void*)b->nvscale}, {(const void*)a->nvabs, (const void*)b->nvabs},
      {(const void*)a->nvinv, (const void*)b->nvinv}, {(const void*)a->nvaddconst, (const void*)b->nvaddconst},
      {(const void*)a->nvdotprod, (const void*)b->nvdotprod}, {(const void*)a->nvmaxnorm, (const void*)b->nvmaxnorm},
      {(const void*)a->nvwrmsnorm, (const void*)b->nvwrmsnorm},
      {(const void*)a->nvwrmsnormmask, (const void*)b->nvwrmsnormmask}, {(const void*)a->nvmin, (const void*)b->nvmin},
      {(const void*)a->nvwl2norm, (const void*)b->nvwl2norm}, {(const void*)a->nvl1norm, (const void*)b->nvl1norm},
      {(const void*)a->nvcompare, (const void*)b->nvcompare}, {(const void*)a->nvinvtest, (const void*)b->nvinvtest},
      {(const void*)a->nvconstrmask, (const void*)b->nvconstrmask},
      {(const void*)a->nvminquotient, (const void*)b->nvminquotient},
      {(const void*)a->nvdotprodlocal, (const void*)b->nvdotprodlocal},
      {(const void*)a->nvmaxnormlocal, (const void*)b->nvmaxnormlocal},
      {(const void*)a->nvminlocal, (const void*)b->nvminlocal}, {(const void*)a->nvl1normlocal, (const void*)b->nvl1normlocal},
      {(const void*)a->nvinvtestlocal, (const void*)b->nvinvtestlocal},
      {(const void*)a->nvconstrmasklocal, (const void*)b->nvconstrmasklocal},
      {(const void*)a->nvminquotientlocal, (const void*)b->nvminquotientlocal},
      {(const void*)a->nvwsqrsumlocal, (const void*)b->nvwsqrsumlocal},
      {(const void*)a->nvwsqrsummasklocal, (const void*)b->nvwsqrsummasklocal}};
  for (std::size_t k = 0; k < entries.size(); ++k) {
    CAPTURE(k);
    CHECK(entries[k].first != entries[k].second);
  }
  REQUIRE_THROWS_AS(use_compiled_serial_ops(nullptr), std::invalid_argument);
  N_VDestroy(w);
  N_VDestroy(v);
  N_VDestroy(stock);
}
