#include "dem/glued_wall.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "dem/integrator.hpp"

namespace segflow::dem {

namespace {

double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Periodic coordinate into [0, L) for any offset (the lid travels many box lengths).
double wrap_any(double x, double L) {
  const double w = x - L * std::floor(x / L);
  return w >= L ? 0.0 : w;
}

int grid_cells(double extent, double reach) {
  const int n = static_cast<int>(extent / reach);
  return n >= 3 ? n : 1;  // fewer than 3 cells would visit a cell twice: use one
}

}  // namespace

double GluedWalls::coverage(std::size_t wall) const {
  const std::size_t n = wall == 0 ? n_floor : count() - n_floor;
  return static_cast<double>(n) * 3.14159265358979323846 * radius * radius / (L * W);
}

GluedWalls glued_walls_at(double L, double W, double radius, const std::vector<double>& floor_xy,
                          const std::vector<double>& lid_xy, std::size_t particles, double r_max) {
  if (!(radius > 0.0)) throw std::invalid_argument("glued spheres need a positive radius");
  GluedWalls G;
  G.radius = radius;
  G.L = L;
  G.W = W;
  G.n_floor = floor_xy.size() / 2;
  const double reach = r_max + radius;  // a contact is within this distance in the plane
  G.nx = grid_cells(L, reach);
  G.ny = grid_cells(W, reach);
  G.cx = L / G.nx;
  G.cy = W / G.ny;
  const auto ncell = static_cast<std::size_t>(G.nx) * static_cast<std::size_t>(G.ny);
  struct Sphere {
    double x, y;
    std::size_t key;
  };
  std::vector<Sphere> all;
  for (std::size_t wall = 0; wall < 2; ++wall) {
    const std::vector<double>& xy = wall == 0 ? floor_xy : lid_xy;
    const std::size_t first = all.size();
    for (std::size_t k = 0; k + 1 < xy.size(); k += 2) {
      const double px = xy[k], py = xy[k + 1];
      if (!(px >= 0.0 && px < L && py >= 0.0 && py < W))
        throw std::invalid_argument("a glued sphere lies outside the wall plane [0, L) x [0, W)");
      for (std::size_t q = first; q < all.size(); ++q) {
        const double dx = min_image(px - all[q].x, L, 0.5 * L), dy = min_image(py - all[q].y, W, 0.5 * W);
        if (dx * dx + dy * dy < 4.0 * radius * radius * (1.0 - 1e-12))
          throw std::invalid_argument("two glued spheres on one wall overlap");
      }
      const auto ix = std::min(G.nx - 1, static_cast<int>(px / G.cx));
      const auto iy = std::min(G.ny - 1, static_cast<int>(py / G.cy));
      all.push_back({px, py, wall * ncell + static_cast<std::size_t>(iy * G.nx + ix)});
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const Sphere& a, const Sphere& b) { return a.key < b.key; });
  G.cell_start.assign(2 * ncell + 1, 0);
  for (const Sphere& s : all) {
    G.x.push_back(s.x);
    G.y.push_back(s.y);
    ++G.cell_start[s.key + 1];
  }
  for (std::size_t c = 1; c < G.cell_start.size(); ++c) G.cell_start[c] += G.cell_start[c - 1];
  G.slot_j.assign(particles * GluedWalls::kSlots, -1);
  G.slot_xi.assign(3 * particles * GluedWalls::kSlots, 0.0);
  return G;
}

GluedWalls random_glued_walls(double L, double W, double diameter, double coverage, std::uint64_t seed,
                              std::size_t particles, double r_max) {
  if (!(coverage > 0.0 && coverage <= 0.5))
    throw std::invalid_argument("bumpy-wall coverage " + std::to_string(coverage) +
                                " is outside (0, 0.5] (random sequential addition jams near 0.547)");
  const double R = 0.5 * diameter;
  const auto target = static_cast<std::size_t>(std::ceil(coverage * L * W / (3.14159265358979323846 * R * R)));
  std::mt19937_64 rng(seed);
  std::vector<double> walls[2];
  for (std::vector<double>& xy : walls) {
    // Random sequential addition: uniform candidates, kept when they overlap no earlier sphere.
    const std::size_t max_tries = 20000 * (target + 1);
    for (std::size_t tries = 0; xy.size() < 2 * target && tries < max_tries; ++tries) {
      const double px = L * unit(rng), py = W * unit(rng);
      bool free = true;
      for (std::size_t q = 0; free && q < xy.size(); q += 2) {
        const double dx = min_image(px - xy[q], L, 0.5 * L), dy = min_image(py - xy[q + 1], W, 0.5 * W);
        free = dx * dx + dy * dy >= 4.0 * R * R;
      }
      if (free) {
        xy.push_back(px);
        xy.push_back(py);
      }
    }
    if (xy.size() < 2 * target)
      throw std::invalid_argument("bumpy walls: random addition reached a coverage of " +
                                  std::to_string(static_cast<double>(xy.size() / 2) * 3.14159265358979323846 * R * R /
                                                 (L * W)) +
                                  ", below the requested " + std::to_string(coverage));
  }
  return glued_walls_at(L, W, R, walls[0], walls[1], particles, r_max);
}

double glued_forces(GluedWalls& G, const ContactLaw& law, std::int32_t id, Vec3 x, double r, double mass,
                    const SphereMotion& m, const LidFrame& lid, bool update_history, Vec3& f, Vec3& t) {
  const std::size_t base = static_cast<std::size_t>(id) * GluedWalls::kSlots;
  std::int32_t* old_j = G.slot_j.data() + base;
  double* old_xi = G.slot_xi.data() + 3 * base;
  std::int32_t new_j[GluedWalls::kSlots];
  double new_xi[3 * GluedWalls::kSlots];
  int touching = 0;
  double lid_fz = 0.0;
  const double reach = r + G.radius;
  const auto ncell = static_cast<std::size_t>(G.nx) * static_cast<std::size_t>(G.ny);
  for (std::size_t wall = 0; wall < 2; ++wall) {
    const bool top = wall == 1;
    const double z_w = top ? lid.z : 0.0;
    if (std::fabs(x.z - z_w) >= reach) continue;
    const double off = top ? lid.x : 0.0;  // the lid's spheres travel with it
    const Vec3 vw = top ? lid.v : Vec3{0.0, 0.0, 0.0}, pvw = top ? lid.pv : Vec3{0.0, 0.0, 0.0};
    const ContactVelocity half{m.v - vw, r * m.w}, full{m.pv - pvw, r * m.pw};
    const double xl = wrap_any(x.x - off, G.L);
    const int ix = std::min(G.nx - 1, static_cast<int>(xl / G.cx)), iy = std::min(G.ny - 1, static_cast<int>(x.y / G.cy));
    const int sx = G.nx >= 3 ? 1 : 0, sy = G.ny >= 3 ? 1 : 0;
    for (int dy = -sy; dy <= sy; ++dy)
      for (int dx = -sx; dx <= sx; ++dx) {
        const auto c = wall * ncell + static_cast<std::size_t>(((iy + dy + G.ny) % G.ny) * G.nx + (ix + dx + G.nx) % G.nx);
        for (std::int32_t j = G.cell_start[c]; j < G.cell_start[c + 1]; ++j) {
          const auto jj = static_cast<std::size_t>(j);
          const Vec3 rv{min_image(xl - G.x[jj], G.L, 0.5 * G.L), min_image(x.y - G.y[jj], G.W, 0.5 * G.W), x.z - z_w};
          const double d2 = norm2(rv);
          if (d2 >= reach * reach) continue;
          if (touching == GluedWalls::kSlots)
            throw std::runtime_error("a particle touches more than " + std::to_string(GluedWalls::kSlots) +
                                     " glued wall spheres at once: the bed overlaps the bumpy wall");
          Vec3 xi{0.0, 0.0, 0.0};
          for (int s = 0; s < GluedWalls::kSlots; ++s)
            if (old_j[s] == j) {
              xi = Vec3{old_xi[3 * s], old_xi[3 * s + 1], old_xi[3 * s + 2]};
              break;
            }
          const ContactResult res =
              contact_force(law, rv, std::sqrt(d2), r, G.radius, half, full, half.v_ab, mass, xi, update_history);
          f = f + res.force;
          t = t + res.torque_a;
          if (top) lid_fz -= res.force.z;
          new_j[touching] = j;
          new_xi[3 * touching] = xi.x;
          new_xi[3 * touching + 1] = xi.y;
          new_xi[3 * touching + 2] = xi.z;
          ++touching;
        }
      }
  }
  if (update_history) {
    for (int s = 0; s < GluedWalls::kSlots; ++s) {
      const bool used = s < touching;
      old_j[s] = used ? new_j[s] : -1;
      for (int c = 0; c < 3; ++c) old_xi[3 * s + c] = used ? new_xi[3 * s + c] : 0.0;
    }
  }
  return lid_fz;
}

}  // namespace segflow::dem
