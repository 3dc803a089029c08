// Velocity Verlet for translation and rotation of spheres (physics.md 1.2):
//   v(n+1/2) = v(n) + dt/2 F(n)/m,   x(n+1) = x(n) + dt v(n+1/2),
//   F(n+1)   = F(x(n+1), v(n+1/2)),  v(n+1) = v(n+1/2) + dt/2 F(n+1)/m,
// and the same for omega with the torque and I = m d^2/10 (solid sphere). Orientation is not
// tracked (spheres). The tangential-history synchronisation lives in contact.hpp.
#pragma once

#include "dem/hd.hpp"

namespace segflow::dem {

SEGFLOW_HD void kick(double& v, double f, double inv_m, double half_dt) { v += half_dt * f * inv_m; }
// One sphere's half kick: v += dt/2 F/m and omega += dt/2 T/I.
SEGFLOW_HD void kick_sphere(double& vx, double& vy, double& vz, double& wx, double& wy, double& wz, double fx, double fy,
                            double fz, double tx, double ty, double tz, double inv_m, double inv_I, double half_dt) {
  kick(vx, fx, inv_m, half_dt);
  kick(vy, fy, inv_m, half_dt);
  kick(vz, fz, inv_m, half_dt);
  kick(wx, tx, inv_I, half_dt);
  kick(wy, ty, inv_I, half_dt);
  kick(wz, tz, inv_I, half_dt);
}
SEGFLOW_HD void drift(double& x, double v, double dt) { x += dt * v; }
// Wraps a periodic coordinate into [0, L); positions move far less than L per step.
SEGFLOW_HD double wrap(double x, double L) {
  if (x >= L) return x - L;
  if (x < 0.0) return x + L;
  return x;
}
// Minimum-image separation for |dx| < 3L/2 (positions wrapped into [0, L)).
SEGFLOW_HD double min_image(double dx, double L, double half_L) {
  if (dx > half_L) return dx - L;
  if (dx < -half_L) return dx + L;
  return dx;
}

}  // namespace segflow::dem
