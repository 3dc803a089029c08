// The continuum problem (what the world is) and the numerical options (how we solve it), kept in
// separate structs as in the SUNDIALS examples.
//
//     dc/dt + div(u c) + d/dz [ K G(c) ] = div( D grad c ),     G(c) = c (F_hat_l(c) - 1)
//
// on a structured grid of nx x nz cells (x streamwise, z up; nx = 1 for 1D depth problems), with
// every coefficient sampled once at the cell faces where the fluxes are evaluated. Cell (i, j) is
// stored at index i * nz + j (z fastest), so a 1D column is contiguous and banded.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "continuum/segregation_flux.hpp"

namespace segflow::continuum {

// Terms a scene may list; only listed terms are evaluated (architecture.md).
enum class Term { advection, segregation, diffusion };
const char* term_name(Term t);

struct Grid {
  int nx = 1, nz = 100;
  double length = 1.0;  // [m] streamwise extent (2D)
  double depth = 0.05;  // [m] layer thickness h
  double z0 = 0.0;      // [m] height of the lowest face (the heap's layer sits at z in [-delta, 0])
  double dx() const { return length / nx; }
  double dz() const { return depth / nz; }
  int cells() const { return nx * nz; }
  int index(int i, int j) const { return i * nz + j; }
  double zc(int j) const { return z0 + (j + 0.5) * dz(); }
  double zf(int j) const { return z0 + j * dz(); }  // face j, j = 0..nz
  double xc(int i) const { return (i + 0.5) * dx(); }
  double xf(int i) const { return i * dx(); }
};

// What the world is. Face arrays: zface_* has nx * (nz + 1) entries (column i, face j at
// i * (nz + 1) + j); xface_* has (nx + 1) * nz entries (face i, row j at i * nz + j).
struct Physics {
  Grid grid;
  std::vector<double> K_z;   // [m/s]  segregation coefficient on z faces (J_seg = K G)
  std::vector<double> drag_weight;  // q0, q1, q2: J_seg = K m(c) G, m = 1/(q0 + q1 c + q2 c^2) (empty: m = 1)
  std::vector<double> D_z;   // [m^2/s] diffusivity on z faces
  std::vector<double> D_x;   // [m^2/s] diffusivity on x faces
  std::vector<double> w_z;   // [m/s]  vertical velocity on z faces (bottom face < 0: outflow)
  std::vector<double> u_x;   // [m/s]  streamwise velocity on x faces (face 0: inflow)
  std::vector<double> shear_rate;  // [1/s] cell-centred, for output
  std::vector<double> u_cell;      // [m/s] cell-centred streamwise velocity, for output
  std::vector<std::uint8_t> active;  // per cell: 1 inside the domain (empty: every cell); an inactive
                                     // cell exchanges nothing with its neighbours (its faces carry
                                     // no velocity, K or D) and keeps c = 0
  bool is_active(int cell) const { return active.empty() || active[static_cast<std::size_t>(cell)] != 0; }
  double inflow_c = 0.5;     // c_l of the material entering at x = 0
  bool has_x_flux = false;   // 2D: streamwise advection/diffusion present
  bool terms[3] = {false, false, false};  // indexed by Term
  bool has(Term t) const { return terms[static_cast<int>(t)]; }
};

enum class Reconstruction { upwind, minmod, vanleer, mc };
const char* reconstruction_name(Reconstruction r);
Reconstruction reconstruction_from_name(const std::string& s);

enum class Integrator { bdf, imex, erk };
const char* integrator_name(Integrator i);
Integrator integrator_from_name(const std::string& s);

// How a steady state is found: directly (pseudo-transient Newton-Krylov, continuum/steady_solver.hpp)
// or by marching the transient until it stops changing.
enum class SteadyMethod { newton, march };
const char* steady_method_name(SteadyMethod m);
SteadyMethod steady_method_from_name(const std::string& s);

// How we solve it.
struct Numerics {
  Integrator integrator = Integrator::bdf;
  Reconstruction reconstruction = Reconstruction::vanleer;  // segregation and advection fluxes
  double rtol = 1e-6;
  double atol = 1e-10;
  long max_steps = 200000;   // per output interval
  // false: difference quotients of the full reconstructed scheme (exact Newton; coloured in 2D);
  // true: the first-order Jacobian assembled from dG/dc (exact only for upwind reconstruction).
  bool analytic_jacobian = false;
  bool krylov = true;  // 2D BDF: GMRES with a line preconditioner (false: sparse direct KLU)
  // Exact c >= 0 through the integrators' inequality constraints. Off by default: CVODE meets a
  // small violation by shifting the offending components to the bound, which adds mass (measured
  // ~1e-10 relative on stiff cases), whereas without it mass is conserved to round-off and the
  // bounds hold to the integration tolerance (the semi-discrete scheme is bounded).
  bool positivity_constraints = false;
  // Steady when every cell is within steady_tol of its steady value, estimated as |dc/dt| / |J_kk|.
  double steady_tol = 1e-8;
  SteadyMethod steady_method = SteadyMethod::march;
  // imex: the terms integrated implicitly (the others explicitly, held to their stability limit)
  std::vector<Term> implicit_terms = {Term::diffusion};
  int max_pseudo_steps = 300;  // newton: pseudo steps before it gives up and marches
};

// Evaluation counters: proof that absent terms cost nothing.
struct TermCounters {
  std::array<std::int64_t, 3> rhs{};  // indexed by Term
  std::array<std::int64_t, 3> jac{};
};

}  // namespace segflow::continuum
