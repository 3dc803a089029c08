#include "continuum/flows.hpp"

#include "continuum/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace segflow::continuum {

const char* kinematics_name(Kinematics k) {
  switch (k) {
    case Kinematics::shear_layer: return "shear_layer";
    case Kinematics::chute_periodic: return "chute_periodic";
    case Kinematics::chute_2d: return "chute_2d";
    case Kinematics::heap_2d: return "heap_2d";
    case Kinematics::tumbler_2d: return "tumbler_2d";
  }
  return "?";
}

Kinematics kinematics_from_name(const std::string& s) {
  for (Kinematics k : {Kinematics::shear_layer, Kinematics::chute_periodic, Kinematics::chute_2d, Kinematics::heap_2d,
                       Kinematics::tumbler_2d})
    if (s == kinematics_name(k)) return k;
  throw std::invalid_argument("unknown kinematics '" + s + "'");
}

bool is_two_dimensional(Kinematics k) {
  return k == Kinematics::chute_2d || k == Kinematics::heap_2d || k == Kinematics::tumbler_2d;
}

double tumbler_surface_height(double R, double f) {
  if (!(f > 0.0 && f < 1.0)) throw std::invalid_argument("tumbler fill must lie in (0, 1)");
  // area below the chord z = h: R^2 (pi - acos(h / R)) + h sqrt(R^2 - h^2), increasing in h
  auto area = [&](double h) { return R * R * (M_PI - std::acos(h / R)) + h * std::sqrt(R * R - h * h); };
  double lo = -R, hi = R;
  for (int k = 0; k < 200 && hi - lo > 1e-15 * R; ++k) {
    const double mid = 0.5 * (lo + hi);
    (area(mid) < f * M_PI * R * R ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double TumblerLayer::thickness(double x) const {
  const double q = half_length * half_length - x * x;
  if (q <= 0.0) return 0.0;
  // the positive root of (gammadot + omega) delta^2 - 2 omega h_s delta - omega (L^2 - x^2) = 0
  const double a = shear_rate + omega, b = omega * surface;
  return (b + std::sqrt(b * b + a * omega * q)) / a;
}

TumblerLayer tumbler_layer(const FlowSpec& s) {
  TumblerLayer t;
  t.radius = s.drum_radius;
  t.omega = s.rotation_rate;
  t.surface = tumbler_surface_height(s.drum_radius, s.drum_fill);
  t.half_length = std::sqrt(std::max(0.0, t.radius * t.radius - t.surface * t.surface));
  // delta_0 at x = 0 fixes gammadot: gammadot = omega (L^2 + 2 h_s delta_0) / delta_0^2 - omega
  const double d0 = s.layer_thickness;
  t.shear_rate = t.omega * (t.half_length * t.half_length + 2.0 * t.surface * d0) / (d0 * d0) - t.omega;
  return t;
}

Drag drag_from_name(const std::string& s) {
  if (s == "constant") return Drag::constant;
  if (s == "shear_rate") return Drag::shear_rate;
  if (s == "lueptow") return Drag::lueptow;
  if (s == "mu_I") return Drag::mu_I;
  if (s == "measured") return Drag::measured;
  throw std::invalid_argument("unknown drag '" + s + "'");
}

InitialState initial_from_name(const std::string& s) {
  if (s == "uniform") return InitialState::uniform;
  if (s == "large_bottom") return InitialState::large_bottom;
  if (s == "large_top") return InitialState::large_top;
  throw std::invalid_argument("unknown initial state '" + s + "'");
}

namespace {

struct Velocity {
  double u, gammadot;
};

// Velocity and shear rate at (x, z) for the kinematics (w is derived on the grid).
Velocity velocity(const FlowSpec& s, double x, double z) {
  const double h = s.depth;
  switch (s.kinematics) {
    case Kinematics::shear_layer: return {s.shear_rate * z, s.shear_rate};
    case Kinematics::chute_periodic:
    case Kinematics::chute_2d: {
      const double us = s.shear_rate * h, r = std::max(0.0, 1.0 - z / h);
      return {us * (1.0 - r * std::sqrt(r)), 1.5 * (us / h) * std::sqrt(r)};
    }
    case Kinematics::heap_2d: {
      const double k = s.heap_k, q = s.heap_q0 * std::max(0.0, 1.0 - x / s.length);
      const double u = (q / h) * (k / (1.0 - std::exp(-k))) * std::exp(k * z / h);
      return {u, (k / h) * u};
    }
    case Kinematics::tumbler_2d: break;  // from its streamfunction (tumbler_physics)
  }
  return {0.0, 0.0};
}

// The drag K and the diffusivity D of physics.md section 4 at a shear rate and height.
struct Transport {
  const FlowSpec& s;
  double top;  // [m] height of the free surface (the pressure's zero)
  double d_s, d_bar, excess_l0;
  Transport(const FlowSpec& spec, const closures::Closure& closure, double surface)
      : s(spec), top(surface), d_s(spec.d_l / spec.size_ratio),
        d_bar(mean_diameter(spec)),
        excess_l0(closure.limits().F_l0 - 1.0) {}
  double pressure(double z) const { return s.top_pressure + s.density * s.solid_fraction * s.gravity * (top - z); }
  double K(double gammadot, double z) const {
    switch (s.drag) {
      case Drag::mu_I:
      case Drag::measured: return mu_I_drag(s, gammadot, pressure(z));
      case Drag::constant: return s.K;
      case Drag::shear_rate: return s.kappa * gammadot;
      case Drag::lueptow: {
        // S = a d_s ln R, a = 0.26: the segregation length fitted to DEM of bidisperse heap flows
        // (w_l = S gammadot c_s), Schlick et al., AIChE J. 61, 1524 (2015).
        const double S = s.lueptow_coefficient * d_s * std::log(s.size_ratio);
        return excess_l0 > 0.0 ? S * gammadot / excess_l0 : 0.0;
      }
    }
    return 0.0;
  }
  // D = b gammadot d_bar^2, b = 0.042: the shear-induced diffusivity fitted to DEM of bidisperse
  // heap flows by Fan et al., JFM 749, 252 (2014), used by the same group's continuum models.
  // Or the measured D(z), piecewise linear between its points and constant beyond them.
  double D(double gammadot, double z) const {
    if (!s.D_z.empty()) {
      const auto& zs = s.D_z_at;
      if (z <= zs.front()) return s.D_z.front();
      if (z >= zs.back()) return s.D_z.back();
      const auto k = static_cast<std::size_t>(std::upper_bound(zs.begin(), zs.end(), z) - zs.begin());
      const double w = (z - zs[k - 1]) / (zs[k] - zs[k - 1]);
      return (1.0 - w) * s.D_z[k - 1] + w * s.D_z[k];
    }
    return s.diffusion_from_shear ? s.diffusion_coefficient * gammadot * d_bar * d_bar : s.D;
  }
};

}  // namespace

double mean_diameter(const FlowSpec& s) { return s.c_mean * s.d_l + (1.0 - s.c_mean) * s.d_l / s.size_ratio; }

double mu_I_drag(const FlowSpec& s, double gammadot, double p) {
  const double d_bar = mean_diameter(s);
  const double p_floor = s.density * s.solid_fraction * s.gravity * s.d_l;
  const double pp = std::max(p, p_floor);
  if (gammadot <= 0.0) return 0.0;
  const double I = gammadot * d_bar / std::sqrt(pp / s.density);
  const double c_d = s.drag == Drag::measured ? s.measured_drag.c_d(s.c_mean, I)
                                              : 2.0 - 7.0 * std::exp(-2.6 * s.size_ratio) + 0.57 * I * s.size_ratio;
  return closures::stokes_drag_K(c_d, s.density, s.gravity, s.d_l, gammadot, pp, I);
}

namespace {
Physics tumbler_physics(const FlowSpec& s, const closures::Closure& closure);
}

// The measured drag's dependence on the local concentration, as the flux weight m(c) of
// continuum/segregation_flux.hpp: K(z) is evaluated at the mean concentration, and
//   m(c) = c_d(c_mean, I_mid) / c_d(c, I_mid)
// at the layer's mid-depth inertial number (at the scene's shear rate under the overburden). Exact
// for a c_d whose I and c_l terms factor; the I term's share changes by a few per cent across a
// shear cell's depth.
std::vector<double> measured_drag_weight(const FlowSpec& s) {
  const double p_mid = s.top_pressure + s.density * s.solid_fraction * s.gravity * 0.5 * s.depth;
  const double p_floor = s.density * s.solid_fraction * s.gravity * s.d_l;
  const double I_mid = s.shear_rate * mean_diameter(s) / std::sqrt(std::max(p_mid, p_floor) / s.density);
  const closures::DragClosure& d = s.measured_drag;
  const double ref = d.c_d(s.c_mean, I_mid);
  std::vector<double> q(3, 0.0);
  for (std::size_t k = 0; k < d.terms.size(); ++k) {
    const double a = d.coefficients[k] / ref;
    switch (d.terms[k]) {
      case closures::DragTerm::one: q[0] += a; break;
      case closures::DragTerm::I: q[0] += a * I_mid; break;
      case closures::DragTerm::c_l: q[1] += a; break;
      case closures::DragTerm::c_l_I: q[1] += a * I_mid; break;
      case closures::DragTerm::c_l2: q[2] += a; break;
    }
  }
  return q;
}

Physics build_physics(const FlowSpec& s, const closures::Closure& closure) {
  if (s.kinematics == Kinematics::tumbler_2d) {
    Physics p = tumbler_physics(s, closure);
    if (s.drag == Drag::measured) p.drag_weight = measured_drag_weight(s);
    return p;
  }
  if (!(s.depth > 0.0) || s.nz < 2 || s.nx < 1) throw std::invalid_argument("continuum: bad grid");
  const bool two_d = is_two_dimensional(s.kinematics);
  Physics p;
  Grid& g = p.grid;
  g.nx = two_d ? s.nx : 1;
  g.nz = s.nz;
  g.depth = s.depth;
  g.length = two_d ? s.length : 1.0;
  g.z0 = s.kinematics == Kinematics::heap_2d ? -s.depth : 0.0;
  for (Term t : s.terms) p.terms[static_cast<int>(t)] = true;
  p.inflow_c = s.c_mean;
  p.has_x_flux = two_d;

  const Transport tr(s, closure, g.z0 + g.depth);
  const std::size_t nzf = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.nz + 1);
  p.K_z.assign(nzf, 0.0);
  p.D_z.assign(nzf, 0.0);
  if (s.drag == Drag::measured) p.drag_weight = measured_drag_weight(s);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j <= g.nz; ++j) {
      const Velocity v = velocity(s, g.xc(i), g.zf(j));
      const std::size_t k = static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1) + static_cast<std::size_t>(j);
      p.K_z[k] = tr.K(v.gammadot, g.zf(j));
      p.D_z[k] = tr.D(v.gammadot, g.zf(j));
    }
  p.shear_rate.resize(static_cast<std::size_t>(g.cells()));
  p.u_cell.resize(static_cast<std::size_t>(g.cells()));
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      const Velocity v = velocity(s, g.xc(i), g.zc(j));
      p.shear_rate[static_cast<std::size_t>(g.index(i, j))] = v.gammadot;
      p.u_cell[static_cast<std::size_t>(g.index(i, j))] = v.u;
    }
  if (two_d) {
    const std::size_t nxf = static_cast<std::size_t>(g.nx + 1) * static_cast<std::size_t>(g.nz);
    p.u_x.assign(nxf, 0.0);
    p.D_x.assign(nxf, 0.0);
    for (int i = 0; i <= g.nx; ++i)
      for (int j = 0; j < g.nz; ++j) {
        // The x faces sample u at the face height (cell centre in z); D_x from the local shear rate.
        const Velocity v = velocity(s, g.xf(i), g.zc(j));
        p.u_x[static_cast<std::size_t>(g.index(i, j))] = v.u;
        p.D_x[static_cast<std::size_t>(g.index(i, j))] = tr.D(v.gammadot, g.zc(j));
      }
    // Discrete continuity, integrated down from w = 0 at the top face: every cell is divergence
    // free, so a uniform field stays uniform under advection alone.
    p.w_z.assign(nzf, 0.0);
    for (int i = 0; i < g.nx; ++i) {
      double* w = p.w_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
      w[g.nz] = 0.0;
      for (int j = g.nz - 1; j >= 0; --j) {
        const double du = p.u_x[static_cast<std::size_t>(g.index(i + 1, j))] - p.u_x[static_cast<std::size_t>(g.index(i, j))];
        w[j] = w[j + 1] + g.dz() * du / g.dx();
      }
    }
  }
  return p;
}

namespace {

Physics tumbler_physics(const FlowSpec& s, const closures::Closure& closure) {
  if (!(s.drum_radius > 0.0) || s.nz < 2 || s.nx < 2) throw std::invalid_argument("continuum: bad tumbler grid");
  const bool full = s.drum_fill >= 1.0;
  if (!full && !(s.drum_fill >= 0.1 && s.drum_fill <= 0.5))
    throw std::invalid_argument("tumbler fill must lie in [0.1, 0.5], or be 1 (a full drum)");
  const double R = s.drum_radius, omega = s.rotation_rate;
  TumblerLayer layer{};
  if (!full) layer = tumbler_layer(s);
  const double h_s = full ? R : layer.surface;
  if (!full && !(layer.shear_rate > 0.0))
    throw std::invalid_argument("tumbler layer thickness too large for the drum: no shear rate > 0 carries the flux");
  Physics p;
  Grid& g = p.grid;
  g.nx = s.nx;
  g.nz = s.nz;
  g.length = 2.0 * R;
  g.z0 = -R;
  g.depth = h_s + R;
  for (Term t : s.terms) p.terms[static_cast<int>(t)] = true;
  p.has_x_flux = true;
  p.inflow_c = s.c_mean;
  auto X = [&](double x_grid) { return x_grid - R; };  // grid x in [0, 2R] -> drum x in [-R, R]
  // active cells: centre inside the drum (and below the surface, which is the grid's top)
  p.active.assign(static_cast<std::size_t>(g.cells()), 0);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      const double x = X(g.xc(i)), z = g.zc(j);
      p.active[static_cast<std::size_t>(g.index(i, j))] = x * x + z * z < R * R ? 1 : 0;
    }
  auto active = [&](int i, int j) { return i >= 0 && i < g.nx && j >= 0 && j < g.nz && p.is_active(g.index(i, j)); };
  const double psi_s = -0.5 * omega * R * R;
  auto in_layer = [&](double x, double z) { return !full && z > h_s - layer.thickness(x); };
  auto psi = [&](double x, double z) {
    if (x * x + z * z >= R * R) return psi_s;
    if (!in_layer(x, z)) return -0.5 * omega * (x * x + z * z);
    const double d = layer.thickness(x), zb = h_s - d, sd = (h_s - z) / d;
    const double psi_b = -0.5 * omega * (x * x + zb * zb);
    return psi_s + (psi_b - psi_s) * (2.0 * sd - sd * sd);
  };
  // psi on corners; a corner touching an inactive cell lies on the domain's boundary streamline
  const std::size_t ncx = static_cast<std::size_t>(g.nx + 1), ncz = static_cast<std::size_t>(g.nz + 1);
  std::vector<double> corner(ncx * ncz);
  for (int i = 0; i <= g.nx; ++i)
    for (int j = 0; j <= g.nz; ++j) {
      const bool inside = active(i - 1, j - 1) && active(i, j - 1) && active(i - 1, j) && active(i, j);
      corner[static_cast<std::size_t>(i) * ncz + static_cast<std::size_t>(j)] = inside ? psi(X(g.xf(i)), g.zf(j)) : psi_s;
    }
  auto C = [&](int i, int j) { return corner[static_cast<std::size_t>(i) * ncz + static_cast<std::size_t>(j)]; };
  // u = d psi / dz on x faces, w = -d psi / dx on z faces
  const std::size_t nxf = static_cast<std::size_t>(g.nx + 1) * static_cast<std::size_t>(g.nz);
  const std::size_t nzf = static_cast<std::size_t>(g.nx) * ncz;
  p.u_x.assign(nxf, 0.0);
  p.D_x.assign(nxf, 0.0);
  p.w_z.assign(nzf, 0.0);
  p.K_z.assign(nzf, 0.0);
  p.D_z.assign(nzf, 0.0);
  for (int i = 0; i <= g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) p.u_x[static_cast<std::size_t>(g.index(i, j))] = (C(i, j + 1) - C(i, j)) / g.dz();
  const Transport tr(s, closure, h_s);
  const double gd = full ? 0.0 : layer.shear_rate;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j <= g.nz; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * ncz + static_cast<std::size_t>(j);
      p.w_z[k] = -(C(i + 1, j) - C(i, j)) / g.dx();
      // segregation and diffusion across the interior faces of the sheared layer
      if (active(i, j - 1) && active(i, j) && in_layer(X(g.xc(i)), g.zf(j))) {
        p.K_z[k] = tr.K(gd, g.zf(j));
        p.D_z[k] = tr.D(gd, g.zf(j));
      }
    }
  p.shear_rate.assign(static_cast<std::size_t>(g.cells()), 0.0);
  p.u_cell.assign(static_cast<std::size_t>(g.cells()), 0.0);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      const std::size_t k = static_cast<std::size_t>(g.index(i, j));
      if (!p.active[k]) continue;
      p.shear_rate[k] = in_layer(X(g.xc(i)), g.zc(j)) ? gd : 0.0;
      p.u_cell[k] = 0.5 * (p.u_x[static_cast<std::size_t>(g.index(i, j))] + p.u_x[static_cast<std::size_t>(g.index(i + 1, j))]);
    }
  return p;
}

}  // namespace

std::vector<double> initial_field(const Grid& g, InitialState s, double c_mean) {
  std::vector<double> c(static_cast<std::size_t>(g.cells()), c_mean);
  if (s == InitialState::uniform) return c;
  // Pure layers: the large layer holds c_mean of the depth; the interface cell takes the fraction.
  const double large_depth = c_mean * g.nz;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      const int jj = s == InitialState::large_bottom ? j : g.nz - 1 - j;
      const double fill = std::min(1.0, std::max(0.0, large_depth - jj));
      c[static_cast<std::size_t>(g.index(i, j))] = fill;
    }
  return c;
}

std::vector<double> initial_field(const Physics& p, InitialState s, double c_mean) {
  std::vector<double> c = initial_field(p.grid, s, c_mean);
  for (int k = 0; k < p.grid.cells(); ++k)
    if (!p.is_active(k)) c[static_cast<std::size_t>(k)] = 0.0;
  return c;
}

double weighted_segregation_index(const std::vector<double>& weight, const std::vector<double>& c) {
  double sw = 0.0, swc = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    sw += weight[k];
    swc += weight[k] * c[k];
  }
  if (!(sw > 0.0)) return 0.0;
  const double mean = swc / sw;
  if (mean <= 0.0 || mean >= 1.0) return 0.0;
  double ss = 0.0;  // a second pass: a uniform field gives 0 to the rounding of its mean (not a difference of large sums)
  for (std::size_t k = 0; k < c.size(); ++k) ss += weight[k] * (c[k] - mean) * (c[k] - mean);
  return std::sqrt(ss / sw / (mean * (1.0 - mean)));
}

double segregation_index(const double* c, int n) {
  return weighted_segregation_index(std::vector<double>(static_cast<std::size_t>(n), 1.0), std::vector<double>(c, c + n));
}

std::vector<double> segregation_index_by_column(const Grid& g, const std::vector<double>& c) {
  std::vector<double> s(static_cast<std::size_t>(g.nx));
  for (int i = 0; i < g.nx; ++i) s[static_cast<std::size_t>(i)] = segregation_index(c.data() + g.index(i, 0), g.nz);
  return s;
}

}  // namespace segflow::continuum

namespace segflow::continuum {

double outflow_segregation_index(const Physics& p, const std::vector<double>& c) {
  std::vector<double> weight, value;
  for_each_boundary_face(p, [&](const BoundaryFace& b) {
    if (b.inward >= 0.0) return;
    weight.push_back(-b.inward * b.area);  // the face's outgoing volume flux
    value.push_back(c[static_cast<std::size_t>(b.cell)]);
  });
  return weighted_segregation_index(weight, value);
}

double domain_segregation_index(const Physics& p, const std::vector<double>& c) {
  std::vector<double> weight(c.size(), 0.0);
  for (int k = 0; k < p.grid.cells(); ++k) weight[static_cast<std::size_t>(k)] = p.is_active(k) ? 1.0 : 0.0;
  return weighted_segregation_index(weight, c);
}

}  // namespace segflow::continuum
