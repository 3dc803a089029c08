#include "dem/particles.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace segflow::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

template <class T>
void permute_one(std::vector<T>& v, const std::vector<std::int32_t>& order, std::vector<T>& tmp) {
  tmp.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[static_cast<std::size_t>(order[k])];
  v.swap(tmp);
}

// Uniform double in [0, 1) from the top 53 bits: the same sequence with every standard library
// (std::uniform_real_distribution is implementation-defined).
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
}  // namespace

namespace {
// The one list of Particles::double_arrays(), for a mutable or a const Particles.
template <class P, class Named>
std::vector<Named> named_arrays(P& p) {
#define SEGFLOW_NAMED(a) Named{#a, &p.a}
  return {SEGFLOW_NAMED(x),      SEGFLOW_NAMED(y),      SEGFLOW_NAMED(z),           SEGFLOW_NAMED(vx),
          SEGFLOW_NAMED(vy),     SEGFLOW_NAMED(vz),     SEGFLOW_NAMED(wx),          SEGFLOW_NAMED(wy),
          SEGFLOW_NAMED(wz),     SEGFLOW_NAMED(fx),     SEGFLOW_NAMED(fy),          SEGFLOW_NAMED(fz),
          SEGFLOW_NAMED(tx),     SEGFLOW_NAMED(ty),     SEGFLOW_NAMED(tz),          SEGFLOW_NAMED(pvx),
          SEGFLOW_NAMED(pvy),    SEGFLOW_NAMED(pvz),    SEGFLOW_NAMED(pwx),         SEGFLOW_NAMED(pwy),
          SEGFLOW_NAMED(pwz),    SEGFLOW_NAMED(radius), SEGFLOW_NAMED(mass),        SEGFLOW_NAMED(inv_mass),
          SEGFLOW_NAMED(inv_inertia), SEGFLOW_NAMED(volume), SEGFLOW_NAMED(xib_x), SEGFLOW_NAMED(xib_y),
          SEGFLOW_NAMED(xit_x),  SEGFLOW_NAMED(xit_y),  SEGFLOW_NAMED(x0),          SEGFLOW_NAMED(y0),
          SEGFLOW_NAMED(z0)};
#undef SEGFLOW_NAMED
}
}  // namespace

std::vector<Particles::NamedArray> Particles::double_arrays() { return named_arrays<Particles, NamedArray>(*this); }
std::vector<Particles::ConstNamedArray> Particles::double_arrays() const {
  return named_arrays<const Particles, ConstNamedArray>(*this);
}

ParticleView Particles::view() const {
  // No allocation and nothing to throw: the view is taken inside the step's parallel regions.
  // Its member order is double_arrays()' (a test compares them).
  Particles& p = const_cast<Particles&>(*this);  // one view type for reading and writing
  ParticleView v;
  v.n = size();
#define SEGFLOW_VIEW(a) v.a = p.a.data()
  SEGFLOW_VIEW(x); SEGFLOW_VIEW(y); SEGFLOW_VIEW(z); SEGFLOW_VIEW(vx); SEGFLOW_VIEW(vy); SEGFLOW_VIEW(vz);
  SEGFLOW_VIEW(wx); SEGFLOW_VIEW(wy); SEGFLOW_VIEW(wz); SEGFLOW_VIEW(fx); SEGFLOW_VIEW(fy); SEGFLOW_VIEW(fz);
  SEGFLOW_VIEW(tx); SEGFLOW_VIEW(ty); SEGFLOW_VIEW(tz); SEGFLOW_VIEW(pvx); SEGFLOW_VIEW(pvy); SEGFLOW_VIEW(pvz);
  SEGFLOW_VIEW(pwx); SEGFLOW_VIEW(pwy); SEGFLOW_VIEW(pwz); SEGFLOW_VIEW(radius); SEGFLOW_VIEW(mass);
  SEGFLOW_VIEW(inv_mass); SEGFLOW_VIEW(inv_inertia); SEGFLOW_VIEW(volume); SEGFLOW_VIEW(xib_x); SEGFLOW_VIEW(xib_y);
  SEGFLOW_VIEW(xit_x); SEGFLOW_VIEW(xit_y); SEGFLOW_VIEW(x0); SEGFLOW_VIEW(y0); SEGFLOW_VIEW(z0);
  SEGFLOW_VIEW(species); SEGFLOW_VIEW(id);
#undef SEGFLOW_VIEW
  return v;
}

void Particles::resize(std::size_t n) {
  for (const NamedArray& a : double_arrays()) a.values->resize(n, 0.0);
  species.resize(n, kLarge);
  id.resize(n, 0);
}

std::size_t Particles::add(double px, double py, double pz, double diameter, double density, Species s) {
  const std::size_t k = size();
  resize(k + 1);
  x[k] = px;
  y[k] = py;
  z[k] = pz;
  radius[k] = 0.5 * diameter;
  volume[k] = kPi * diameter * diameter * diameter / 6.0;
  mass[k] = density * volume[k];
  inv_mass[k] = 1.0 / mass[k];
  inv_inertia[k] = 10.0 / (mass[k] * diameter * diameter);
  species[k] = s;
  id[k] = static_cast<std::int32_t>(k);
  return k;
}

void Particles::permute(const std::vector<std::int32_t>& order) {
  std::vector<double> tmp;
  for (const NamedArray& a : double_arrays()) permute_one(*a.values, order, tmp);
  std::vector<std::uint8_t> t8;
  permute_one(species, order, t8);
  std::vector<std::int32_t> t32;
  permute_one(id, order, t32);
}

std::size_t Particles::bytes() const {
  return size() * (33 * sizeof(double) + sizeof(std::uint8_t) + sizeof(std::int32_t));
}

double large_volume_fraction(const Particles& p) {
  double vl = 0.0, v = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    v += p.volume[k];
    if (p.species[k] == kLarge) vl += p.volume[k];
  }
  return v > 0.0 ? vl / v : 0.0;
}

namespace {
// Each species' mean sphere volume, its diameters uniform within the spread:
// E[u^3] for u uniform in [1-a, 1+a] is ((1+a)^4 - (1-a)^4) / (8a) = 1 + a^2.
struct MeanVolumes {
  double large = 0.0, small = 0.0;
};
MeanVolumes mean_volumes(const BedSpec& s) {
  const double d_s = s.d_l / s.size_ratio, mean_cube = 1.0 + s.spread * s.spread;
  return {kPi / 6.0 * s.d_l * s.d_l * s.d_l * mean_cube, kPi / 6.0 * d_s * d_s * d_s * mean_cube};
}
}  // namespace

BedCounts bed_counts(const BedSpec& s) {
  const double v_solid = 0.6 * s.length * s.width * s.depth;
  const auto [v_l, v_s] = mean_volumes(s);
  // counted in double first: a huge box must give a huge count, not an overflowed one
  const double nl = std::round(s.c_l * v_solid / v_l), ns = std::round((1.0 - s.c_l) * v_solid / v_s);
  const double cap = 1e18;
  BedCounts n;
  n.n_large = static_cast<std::size_t>(std::isfinite(nl) ? std::min(nl, cap) : cap);
  n.n_small = static_cast<std::size_t>(std::isfinite(ns) ? std::min(ns, cap) : cap);
  return n;
}

double expected_mean_mass(const BedSpec& s) {
  const BedCounts n = bed_counts(s);
  const double count = static_cast<double>(n.n_large) + static_cast<double>(n.n_small);
  if (count == 0.0) return 0.0;
  const auto [v_l, v_s] = mean_volumes(s);
  return s.density * (static_cast<double>(n.n_large) * v_l + static_cast<double>(n.n_small) * v_s) / count;
}

BedInfo generate_bed(const BedSpec& s, Particles& p) {
  if (s.size_ratio < 1.0) throw std::invalid_argument("size ratio must be >= 1");
  if (s.c_l < 0.0 || s.c_l > 1.0) throw std::invalid_argument("c_l must be in [0, 1]");
  const double d_s = s.d_l / s.size_ratio;
  const BedCounts counts = bed_counts(s);
  const std::size_t n_l = counts.n_large, n_s = counts.n_small;
  const double v_solid = 0.6 * s.length * s.width * s.depth;
  const double h = v_solid / (s.insert_fraction * s.length * s.width);

  std::mt19937_64 rng(s.seed);
  std::vector<double> diam;
  diam.reserve(n_l + n_s);
  for (std::size_t k = 0; k < n_l + n_s; ++k) {
    const double nominal = k < n_l ? s.d_l : d_s;
    diam.push_back(nominal * (1.0 - s.spread + 2.0 * s.spread * unit(rng)));
  }
  // Insertion grid: cells at least one maximal diameter wide, periodic in x and y.
  const double dmax = s.d_l * (1.0 + s.spread);
  const int nx = std::max(1, static_cast<int>(s.length / dmax));
  const int ny = std::max(1, static_cast<int>(s.width / dmax));
  const int nz = std::max(1, static_cast<int>(h / dmax));
  const double cx = s.length / nx, cy = s.width / ny, cz = h / nz;
  std::vector<std::vector<std::size_t>> cells(static_cast<std::size_t>(nx * ny * nz));
  auto cell_of = [&](double px, double py, double pz, int& ix, int& iy, int& iz) {
    ix = std::min(nx - 1, static_cast<int>(px / cx));
    iy = std::min(ny - 1, static_cast<int>(py / cy));
    iz = std::min(nz - 1, std::max(0, static_cast<int>(pz / cz)));
  };
  p.resize(0);
  for (std::size_t k = 0; k < diam.size(); ++k) {
    const double r = 0.5 * diam[k];
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double px = s.length * unit(rng), py = s.width * unit(rng);
      const double pz = r + (h - 2.0 * r) * unit(rng);
      int ix, iy, iz;
      cell_of(px, py, pz, ix, iy, iz);
      bool overlap = false;
      for (int dz = -1; dz <= 1 && !overlap; ++dz) {
        const int jz = iz + dz;
        if (jz < 0 || jz >= nz) continue;
        for (int dy = -1; dy <= 1 && !overlap; ++dy)
          for (int dx = -1; dx <= 1 && !overlap; ++dx) {
            const int jx = (ix + dx + nx) % nx, jy = (iy + dy + ny) % ny;
            for (std::size_t q : cells[static_cast<std::size_t>((jz * ny + jy) * nx + jx)]) {
              double ddx = px - p.x[q], ddy = py - p.y[q];
              ddx -= s.length * std::round(ddx / s.length);
              ddy -= s.width * std::round(ddy / s.width);
              const double ddz = pz - p.z[q];
              const double rs = r + p.radius[q];
              if (ddx * ddx + ddy * ddy + ddz * ddz < rs * rs) {
                overlap = true;
                break;
              }
            }
          }
      }
      if (overlap) continue;
      const std::size_t q = p.add(px, py, pz, diam[k], s.density, k < n_l ? kLarge : kSmall);
      cells[static_cast<std::size_t>((iz * ny + iy) * nx + ix)].push_back(q);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("bed generation: could not insert particle " + std::to_string(k) +
                               " without overlap; lower dem insert fraction");
  }
  BedInfo info;
  info.n_large = n_l;
  info.n_small = n_s;
  info.c_l = large_volume_fraction(p);
  info.insert_height = h;
  return info;
}

}  // namespace segflow::dem
