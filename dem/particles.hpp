// Particles as structure of arrays (architecture.md, style 3), and the seeded generation of a
// loose bidisperse bed (physics.md 1.1).
//
//   m_k = rho pi d_k^3 / 6 [kg],  I_k = m_k d_k^2 / 10 [kg m^2],  d_k uniform in
//   [1 - spread, 1 + spread] x nominal,  c_i = sum_{k in i} V_k / sum_all V_k.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/particle_view.hpp"

namespace segflow::dem {

// Thread t's contiguous block [k0, k1) of n items split over T threads, as schedule(static)
// does: the split every threaded DEM loop uses, so blocks agree between loops.
inline std::pair<std::size_t, std::size_t> thread_block(std::size_t n, std::size_t t, std::size_t T) {
  const std::size_t q = n / T, rem = n % T;
  const std::size_t k0 = t * q + std::min(t, rem);
  return {k0, k0 + q + (t < rem ? 1 : 0)};
}

enum Species : std::uint8_t { kLarge = 0, kSmall = 1 };

struct Particles {
  // State: position [m] (x, y wrapped into the periodic box), velocity [m/s], angular
  // velocity [1/s], force [N], torque [N m].
  std::vector<double> x, y, z, vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz;
  // Predicted full-step velocities v(n+1/2) + dt/2 F(n)/m for the dashpots (contact.hpp).
  std::vector<double> pvx, pvy, pvz, pwx, pwy, pwz;
  // Properties: radius [m], mass [kg], 1/mass, 1/I, volume [m^3].
  std::vector<double> radius, mass, inv_mass, inv_inertia, volume;
  std::vector<std::uint8_t> species;
  std::vector<std::int32_t> id;  // stable identity across re-sorting (contact history key)
  // Tangential springs with the floor and the lid (flat walls: in-plane, x and y only) [m].
  std::vector<double> xib_x, xib_y, xit_x, xit_y;
  // Positions at the last neighbour-list build (displacement criterion) [m].
  std::vector<double> x0, y0, z0;

  std::size_t size() const { return x.size(); }
  // Raw pointers to every array, for the loops both backends share (dem/particle_steps.hpp);
  // valid until the arrays are resized. The view of a const Particles is for reading only.
  ParticleView view() const;
  // Every per-particle double array, named as the member: resize, permute and checkpoints walk
  // this one list, so a new array cannot be forgotten by one of them.
  template <class Vector>
  struct NamedArrayOf {
    const char* name;
    Vector* values;
  };
  using NamedArray = NamedArrayOf<std::vector<double>>;
  using ConstNamedArray = NamedArrayOf<const std::vector<double>>;
  std::vector<NamedArray> double_arrays();
  std::vector<ConstNamedArray> double_arrays() const;
  void resize(std::size_t n);
  // Adds one particle at rest; returns its index.
  std::size_t add(double px, double py, double pz, double diameter, double density, Species s);
  // Reorders every array: new index k holds old particle order[k].
  void permute(const std::vector<std::int32_t>& order);
  std::size_t bytes() const;
};

struct BedSpec {
  double d_l = 0.004;        // nominal large diameter                    [m]
  double size_ratio = 2.0;   // R = d_l / d_s                             [-]
  double spread = 0.1;       // relative half-width of the diameter spread [-]
  double density = 1000.0;   // [kg/m^3]
  double c_l = 0.5;          // target large volume concentration          [-]
  double length = 0.048;     // periodic x extent L                        [m]
  double width = 0.024;      // periodic y extent W                        [m]
  double depth = 0.048;      // bed depth if packed at solid fraction 0.6 (sets N) [m]
  double insert_fraction = 0.3;  // solid fraction of the loose insertion region [-]
  std::uint64_t seed = 1;
};

struct BedInfo {
  std::size_t n_large = 0, n_small = 0;
  double c_l = 0.0;            // realised volume concentration of large particles
  double insert_height = 0.0;  // top of the insertion region [m]
};

// How many particles of each species a bed spec asks for: the solid volume 0.6 L W depth split
// by c_l, over the mean sphere volume of each species (diameters uniform within the spread).
struct BedCounts {
  std::size_t n_large = 0, n_small = 0;
};
BedCounts bed_counts(const BedSpec& spec);

// The mean mass of the particles bed_counts asks for, each of its species' mean sphere mass
// (the bed stabilizer's gain is sized by it before the bed exists); 0 for an empty bed.
double expected_mean_mass(const BedSpec& spec);

// Random sequential insertion without overlaps at low solid fraction in [0,L)x[0,W)x[0,h],
// large particles first, seeded and reproducible (same seed, same bed, bit for bit).
BedInfo generate_bed(const BedSpec& spec, Particles& p);

// Realised large-particle volume concentration of a particle set.
double large_volume_fraction(const Particles& p);

}  // namespace segflow::dem
