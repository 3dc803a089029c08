// The cell grid of a neighbour build and its 27-cell stencil, one definition for the CPU list
// (neighbor.cpp) and the CUDA engine's device build (cuda/engine.hpp).
//
// Cells are at least `cut` (the widest pair cut-off) on a side, so every partner within the
// cut-off of a particle lies in its cell or one of the 26 around it: periodic in x and y, the z
// range [z_min, z_max] of the particles split into cells (bounded: no image in z).
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>

#include "dem/hd.hpp"

namespace segflow::dem {

struct CellGrid {
  int nx = 1, ny = 1, nz = 1;
  double cx = 1.0, cy = 1.0, cz = 1.0, z0 = 0.0;  // cell sides and the grid's bottom [m]
  SEGFLOW_HD int cell(double x, double y, double z) const {
    int ix = static_cast<int>(x / cx), iy = static_cast<int>(y / cy), iz = static_cast<int>((z - z0) / cz);
    ix = ix < 0 ? 0 : (ix > nx - 1 ? nx - 1 : ix);
    iy = iy < 0 ? 0 : (iy > ny - 1 ? ny - 1 : iy);
    iz = iz < 0 ? 0 : (iz > nz - 1 ? nz - 1 : iz);
    return (iz * ny + iy) * nx + ix;
  }
  std::size_t cells() const {
    return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  }
};

// The grid over a periodic L x W box and the particles' heights [z_min, z_max]. Throws
// std::invalid_argument when L or W is below twice the cut-off (a pair would see two images).
inline CellGrid make_cell_grid(double L, double W, double z_min, double z_max, double cut) {
  if (L < 2.0 * cut || W < 2.0 * cut)
    throw std::invalid_argument("periodic box " + std::to_string(L) + " x " + std::to_string(W) +
                                " m is narrower than twice the neighbour cutoff " + std::to_string(cut) + " m");
  CellGrid g;
  g.nx = std::max(1, static_cast<int>(L / cut));
  g.ny = std::max(1, static_cast<int>(W / cut));
  g.cx = L / g.nx;
  g.cy = W / g.ny;
  g.z0 = z_min;
  const double span = z_max - z_min;
  g.nz = std::max(1, std::min(1 << 16, static_cast<int>(span / cut)));
  g.cz = std::max(cut, span / g.nz);
  return g;
}

// Calls f(jc) for each distinct cell of the 27-cell stencil around cell c, in one fixed order
// (z, then y, then x, each from -1 to +1). A box one or two cells wide would list a periodic
// neighbour twice, so there the cells are deduplicated; from three cells wide on (every shipped
// bed) the 27 are distinct, and the check, which cost more than the pair tests it guards, is
// skipped.
template <class F>
SEGFLOW_HD void for_each_stencil_cell(const CellGrid& g, int c, F&& f) {
  const int ix = c % g.nx, iy = (c / g.nx) % g.ny, iz = c / (g.nx * g.ny);
  const bool distinct = g.nx >= 3 && g.ny >= 3;
  int seen[27];
  int nseen = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    const int jz = iz + dz;
    if (jz < 0 || jz >= g.nz) continue;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int jc = (jz * g.ny + (iy + dy + g.ny) % g.ny) * g.nx + (ix + dx + g.nx) % g.nx;
        if (!distinct) {
          bool dup = false;
          for (int q = 0; q < nseen; ++q) dup |= seen[q] == jc;
          if (dup) continue;
          seen[nseen++] = jc;
        }
        f(jc);
      }
  }
}

}  // namespace segflow::dem
