// The faces on the domain's boundary that advection crosses, enumerated once: the bottom and top
// faces of every column (w_z) and, with streamwise flux, the first and last faces of every row
// (u_x). Every question about what crosses the boundary walks them here: the advection term and
// its Jacobian (terms.cpp), whether the domain is closed, the net inflow rate, and the outflow's
// segregation index (flows.cpp).
//
// Upwind at the boundary: an outflow face (inward velocity < 0) carries the cell's own value out;
// the x = 0 face feeds the imposed inflow state c_in; an inflow through any other face is in
// none of the flows built here and carries nothing (such a face still makes the domain open).
#pragma once

#include <cstddef>

#include "continuum/problem.hpp"

namespace segflow::continuum {

struct BoundaryFace {
  int cell;            // the cell inside
  double inward;       // velocity into the domain across the face [m/s]
  double area;         // the face's extent in the plane: dx for a z face in 2D (1 in 1D), dz for an x face [m]
  double inv_spacing;  // 1 / the cell size normal to the face (1/dz or 1/dx) [1/m]
  bool feeds;          // the inflow face with the imposed state (x = 0)
};

// Calls f(face) for every boundary face with a nonzero velocity across it, column faces first
// (bottom, top of each column), then row faces (x = 0, x = L of each row).
template <class F>
void for_each_boundary_face(const Physics& p, F&& f) {
  if (!p.has(Term::advection)) return;
  const Grid& g = p.grid;
  // the grid's constants once: the advection term calls this at every right-hand side
  const double column_width = g.nx > 1 ? g.dx() : 1.0, dz = g.dz(), inv_dz = 1.0 / dz, inv_dx = 1.0 / g.dx();
  if (!p.w_z.empty())
    for (int i = 0; i < g.nx; ++i) {
      const double* w = p.w_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
      if (w[0] != 0.0) f(BoundaryFace{g.index(i, 0), w[0], column_width, inv_dz, false});
      if (w[g.nz] != 0.0) f(BoundaryFace{g.index(i, g.nz - 1), -w[g.nz], column_width, inv_dz, false});
    }
  if (p.has_x_flux && !p.u_x.empty())
    for (int j = 0; j < g.nz; ++j) {
      const double u0 = p.u_x[static_cast<std::size_t>(g.index(0, j))];
      const double un = p.u_x[static_cast<std::size_t>(g.index(g.nx, j))];
      if (u0 != 0.0) f(BoundaryFace{g.index(0, j), u0, dz, inv_dx, true});
      if (un != 0.0) f(BoundaryFace{g.index(g.nx - 1, j), -un, dz, inv_dx, false});
    }
}

// The flux into the domain across a face per unit area: inward velocity x the upwind state [m/s].
inline double inward_flux(const BoundaryFace& b, double c_cell, double c_in) {
  if (b.inward < 0.0) return b.inward * c_cell;
  return b.feeds ? b.inward * c_in : 0.0;
}
// Its derivative with respect to the cell's value.
inline double inward_flux_derivative(const BoundaryFace& b) { return b.inward < 0.0 ? b.inward : 0.0; }

}  // namespace segflow::continuum
