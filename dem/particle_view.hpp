// The particle arrays as raw pointers (structure of arrays), the one layout both backends' loops
// read: the CPU's views its Particles (Particles::view()), the CUDA engine's its device buffer.
// Passed by value into kernels; the members are in Particles::double_arrays() order.
#pragma once

#include <cstddef>
#include <cstdint>

namespace segflow::dem {

struct ParticleView {
  std::size_t n = 0;
  double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *fx, *fy, *fz, *tx, *ty, *tz;
  double *pvx, *pvy, *pvz, *pwx, *pwy, *pwz, *radius, *mass, *inv_mass, *inv_inertia, *volume;
  double *xib_x, *xib_y, *xit_x, *xit_y, *x0, *y0, *z0;
  std::uint8_t* species;
  std::int32_t* id;
};

}  // namespace segflow::dem
