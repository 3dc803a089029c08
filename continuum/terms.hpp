// Right-hand-side terms of the finite-volume method of lines, one function per term with one
// signature, each with its Jacobian contribution, so they can be summed (BDF) or split (IMEX)
// (architecture.md style example 6).
//
// Each face flux Phi (positive up in z, downstream in x) is conservative: what leaves one cell
// enters its neighbour, so sum_k dc_k/dt = 0 exactly (to round-off) with closed boundaries.
//   segregation  Phi = K_f F_EO(c-, c+)                 Engquist-Osher on reconstructed states
//   diffusion    Phi = -D_f (c_b - c_a) / dz            central, second order
//   advection    Phi = v_f c_upwind                     upwind on reconstructed states
// Reconstruction c-/c+ is MUSCL with a slope limiter (van Leer by default): second order where the
// profile is smooth, monotone everywhere, and cell averages stay in [0, 1]. The Jacobians are those
// of the first-order (unreconstructed) scheme: exact for "upwind", a close approximation otherwise,
// which is what Newton needs (CVODE's modified Newton tolerates an approximate Jacobian).
#pragma once

#include <vector>

#include "continuum/problem.hpp"

namespace segflow::continuum {

class JacobianSink {
 public:
  virtual ~JacobianSink() = default;
  virtual void add(int row, int col, double value) = 0;
};

// The discretised right-hand side of one scene with one closure: dc/dt = L(c), the sum of the
// listed terms, and its Jacobian (a closure's kind is closures::Model; this is the operator).
class Operator {
 public:
  Operator(Physics physics, const closures::Closure& closure, Reconstruction reconstruction);

  const Physics& physics() const { return phys_; }
  const SegregationFlux& flux() const { return flux_; }
  Reconstruction reconstruction() const { return recon_; }
  int size() const { return phys_.grid.cells(); }

  // dc/dt = sum of the terms in `which` (every listed term when which is empty).
  void rhs(const double* c, double* dcdt, const std::vector<Term>& which = {}) const;
  void jacobian(const double* c, JacobianSink& sink, const std::vector<Term>& which = {}) const;

  // Each term is one unit: its right-hand side adds to dcdt, its Jacobian contribution goes to the
  // sink, both with the same signature (the linear terms ignore c in their Jacobian).
  void add_segregation(const double* c, double* dcdt) const;
  void add_diffusion(const double* c, double* dcdt) const;
  void add_advection(const double* c, double* dcdt) const;
  void jac_segregation(const double* c, JacobianSink& sink) const;
  void jac_diffusion(const double* c, JacobianSink& sink) const;
  void jac_advection(const double* c, JacobianSink& sink) const;
  // Whether a term is linear in c (its Jacobian does not depend on the state).
  static bool is_linear(Term t) { return t != Term::segregation; }

  std::vector<Term> listed_terms() const;
  const TermCounters& counters() const { return counters_; }

  double mass(const double* c) const;  // integral of c over the domain [m^2 in 2D, m in 1D]
  // No flux crosses the boundary (segregation and diffusion never do; advection does through any
  // boundary face with a normal velocity): the mass is then conserved exactly, and every column
  // of the Jacobian sums to zero.
  bool closed_domain() const;
  // Net rate at which c_l enters through open boundaries (inflow minus outflow) [per second, same
  // units as mass()/s]; zero for closed domains.
  double boundary_inflow_rate(const double* c) const;

 private:
  void column_slopes(const double* c, int i) const;  // fills slope_ for column i
  void row_slopes(const double* c, int j) const;     // fills slope_ for row j (x direction)
  double limited(double back, double fwd) const;

  Physics phys_;
  SegregationFlux flux_;
  Reconstruction recon_;
  std::vector<Term> listed_;  // the scene's terms, fixed at construction
  mutable std::vector<double> slope_;
  mutable TermCounters counters_;
};

}  // namespace segflow::continuum
