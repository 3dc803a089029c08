// Integrator and conservation laws: free fall is exact for velocity Verlet (constant force),
// a sphere at rest on the floor sits at overlap m g / k_n, and pair forces conserve linear
// momentum to round-off.
#include <catch2/catch.hpp>
#include <cmath>
#include <omp.h>

#include <random>

#include "dem/shear_cell.hpp"
#include "dem/system.hpp"
#include "tests/dem/helpers.hpp"

using namespace segflow::dem;
using namespace segflow::dem::testing;

TEST_CASE("free fall is exact to round-off (velocity Verlet, constant force)", "[dem][integrator]") {
  Particles p;
  p.add(0.05, 0.05, 1.0, 0.004, 1000.0, kLarge);
  p.vz[0] = 0.3;
  Effects fx;
  fx.gravity = true;
  System s(std::move(p), Box{0.1, 0.1}, fx, default_physics(), default_numerics());
  const double g = 9.81;
  for (int k = 0; k < 20000; ++k) s.step();
  const double t = s.time();
  // 4e4 half kicks of round-off each: relative 1e-10 is round-off, any O(dt) slip is 1e-5.
  CHECK(s.particles().z[0] == Approx(1.0 + 0.3 * t - 0.5 * g * t * t).epsilon(1e-10));
  CHECK(s.particles().vz[0] == Approx(0.3 - g * t).epsilon(1e-10));
}

TEST_CASE("a sphere resting on the floor has overlap m g / k_n", "[dem][integrator]") {
  for (double d : {0.004, 0.002, 0.001}) {
    Particles p;
    p.add(0.05, 0.05, 0.5 * d, d, 1000.0, kSmall);
    Effects fx;
    fx.gravity = fx.walls = true;
    System s(std::move(p), Box{0.1, 0.1}, fx, default_physics(), default_numerics());
    s.set_lid(1.0, 0.0);
    s.refresh();
    for (int k = 0; k < 4000; ++k) s.step();  // 0.03 s: the dashpot damps e^-300
    const double m = s.particles().mass[0], t_c = 1.5e-4, le = std::log(0.2);
    const double k_n = m * (kPi * kPi + le * le) / (t_c * t_c);
    CHECK(0.5 * d - s.particles().z[0] == Approx(m * 9.81 / k_n).epsilon(1e-9));
  }
}

TEST_CASE("linear momentum of a dense periodic packing is constant over 1e4 steps", "[dem][integrator]") {
  // Bidisperse bed without gravity and walls, compressed by 35 % in z (solid fraction 0.46) to create many
  // contacts (friction on), with random velocities.
  BedSpec b;
  b.length = b.width = 0.016;
  b.depth = 0.008;
  b.seed = 7;
  Particles p;
  generate_bed(b, p);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.z[k] *= 0.65;
    p.vx[k] = u(rng);
    p.vy[k] = u(rng);
    p.vz[k] = u(rng);
    p.wz[k] = 100 * u(rng);
  }
  Effects fx;
  fx.contacts = true;
  System s(std::move(p), Box{b.length, b.width}, fx, default_physics(), default_numerics());
  REQUIRE(2 * s.counters().touching > static_cast<std::int64_t>(s.particles().size()));  // > 1 contact per particle
  double scale = 0.0;
  for (std::size_t k = 0; k < s.particles().size(); ++k)
    scale += s.particles().mass[k] * std::fabs(s.particles().vx[k]);
  const Vec3 p0 = s.momentum();
  for (int k = 0; k < 10000; ++k) {
    s.step();
    double sc = 0.0;  // round-off scales with the largest momentum magnitudes seen
    for (std::size_t q = 0; q < s.particles().size(); ++q) sc += s.particles().mass[q] * std::fabs(s.particles().vx[q]);
    scale = std::max(scale, sc);
  }
  const Vec3 p1 = s.momentum();
  INFO("N = " << s.particles().size() << ", rebuilds = " << s.counters().neighbor_builds);
  CHECK(s.counters().neighbor_builds > 1);
  CHECK(std::fabs(p1.x - p0.x) < 1e-12 * scale);
  CHECK(std::fabs(p1.y - p0.y) < 1e-12 * scale);
  CHECK(std::fabs(p1.z - p0.z) < 1e-12 * scale);
}

TEST_CASE("one thread is bit-for-bit reproducible (bed generation and 2000 steps)", "[dem][integrator]") {
  // > 1024 particles, so the OpenMP code path runs (with a team of one).
  auto run = [] {
    omp_set_num_threads(1);
    BedSpec b;
    b.length = b.width = 0.024;
    b.depth = 0.024;
    b.seed = 42;
    Particles p;
    generate_bed(b, p);
    Physics ph = default_physics();
    ph.K_r = 200.0;
    ph.K_s = 2e-2;
    ph.P_wall = 400.0;
    ph.lid_mass = ph.P_wall * b.length * b.width / 9.81;
    System s(std::move(p), Box{b.length, b.width}, Effects::from_names(effect_names()), ph, default_numerics());
    s.run(1000);
    s.set_shearing(true);
    s.run(1000);
    return s;
  };
  const int saved = omp_get_max_threads();
  const System a = run(), b = run();
  omp_set_num_threads(saved);
  REQUIRE(a.particles().size() > 1024);
  CHECK(a.particles().x == b.particles().x);
  CHECK(a.particles().z == b.particles().z);
  CHECK(a.particles().wy == b.particles().wy);
  CHECK(a.neighbors().xi == b.neighbors().xi);
  CHECK(a.lid_z() == b.lid_z());
}

TEST_CASE("two threads give one thread's forces and step to rounding on the same state", "[dem][integrator]") {
  // The threaded force region (blocks balanced on list entries, spills across blocks, the final
  // kick after one barrier) against one thread, from the same settled, sheared state: any pair
  // force lost, doubled or added to the wrong particle at a block edge shows as an O(1) relative
  // difference.
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  ShearCellSpec spec;
  spec.bed.length = 8.0 * spec.bed.d_l;
  spec.bed.width = 5.0 * spec.bed.d_l;
  spec.bed.depth = 8.0 * spec.bed.d_l;  // ~1 600 particles: above the OpenMP threshold of 1 024
  spec.effects = Effects::from_names(effect_names());
  spec.settle_time = 0.15;
  ShearCell cell(spec);
  cell.prepare();
  System& one = cell.system();
  one.set_shearing(true);
  one.run(300);
  const auto n = static_cast<std::int64_t>(one.particles().size());
  REQUIRE(n > 1024);
  REQUIRE(one.counters().touching > n);  // a dense bed: pairs touch across every block edge
  System two = one;
  two.set_threads(2);
  auto worst = [](const System& a, const System& c) {
    const Particles &P = a.particles(), &Q = c.particles();
    double df = 0.0, dv = 0.0;
    for (std::size_t k = 0; k < P.size(); ++k) {
      const double scale = std::hypot(std::hypot(P.fx[k], P.fy[k]), P.fz[k]) + P.mass[k] * 9.81;
      df = std::max(df, std::hypot(std::hypot(P.fx[k] - Q.fx[k], P.fy[k] - Q.fy[k]), P.fz[k] - Q.fz[k]) / scale);
      df = std::max(df, std::hypot(std::hypot(P.tx[k] - Q.tx[k], P.ty[k] - Q.ty[k]), P.tz[k] - Q.tz[k]) /
                            (scale * P.radius[k]));
      dv = std::max(dv, std::fabs(P.vz[k] - Q.vz[k]) + std::fabs(P.vx[k] - Q.vx[k]) + std::fabs(P.wy[k] - Q.wy[k]));
    }
    return std::make_pair(df, dv);
  };
  for (int step = 0; step < 3; ++step) {
    omp_set_num_threads(1);
    one.step();
    omp_set_num_threads(2);
    two.step();
    const auto [df, dv] = worst(one, two);
    INFO("step " << step << ": force " << df << " relative, velocity " << dv << " m/s");
    CHECK(df < 1e-11);
    CHECK(dv < 1e-12);
    CHECK(two.lid_force() == Approx(one.lid_force()).epsilon(1e-12));
    CHECK(two.counters().touching == one.counters().touching);
  }
  omp_set_num_threads(saved);
}

TEST_CASE("a run's plan counts the steps the protocol takes and the particles it draws", "[dem][shear_cell]") {
  // run_plan prices a point before its bed exists (the sweep's ETA, segflow dem --dry-run): its
  // steps are the ones prepare() and shear() take, its particles the drawn bed's within the
  // rounding of the generator's counts. Phase lengths that are not whole steps check the rounding.
  ShearCellSpec spec;
  spec.bed.length = 6.0 * spec.bed.d_l;
  spec.bed.width = 4.0 * spec.bed.d_l;
  spec.bed.depth = 4.0 * spec.bed.d_l;
  spec.settle_time = 0.00304;
  spec.shear_time = 0.00397;
  spec.average_start = 0.002;
  spec.sample_interval = 0.001;
  spec.snapshot_interval = 0.0;
  spec.physics.collision_time = 1.5e-4;  // dt = 7.5 us, the arithmetic below
  spec.numerics.steps_per_collision = 20;
  const RunPlan plan = run_plan(spec);
  ShearCell cell(spec);
  std::int64_t steps = 0;
  const auto count = [&] { ++steps; };
  cell.prepare({}, count);
  cell.shear({}, count);
  CHECK(plan.steps == static_cast<double>(steps));
  // By hand, dt = 0.15 ms / 20 = 7.5 us: 3.04 ms is 405.3 steps, 3.97 ms 529.3 (their sum, 7.01
  // ms, would round to 935); samples every 1 ms = 133.3 -> 133 steps, the window opening at 2 ms =
  // 266.7 -> 267, so the series is sampled at 133, 266 and 399 and the profiles at 399 only (the
  // next sample, 532, lies past the shear's 529 steps).
  CHECK(steps == 405 + 529);
  CHECK(cell.analyze().t.size() == 3);
  const ProtocolSteps st = protocol_steps(spec, plan.dt);
  CHECK(st.every == 133);
  CHECK(st.start == 267);
  CHECK(st.first_profile == 399);
  CHECK(st.last_profile == 399);
  CHECK(st.profile_samples() == 1);
  const auto drawn = static_cast<double>(cell.system().particles().size());
  CHECK(plan.particles == Approx(drawn).epsilon(0.02));
}
