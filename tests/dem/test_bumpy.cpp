// Bumpy walls (glued_wall.hpp): a glued sphere is an infinitely massive, non-rotating partner of
// the contact law, so an impact on it lasts t_c and rebounds with e; a sphere in a pocket of
// three glued spheres rests at the overlap its weight implies; the random layer covers what was
// asked without overlaps; a sheared bed between bumpy walls stays stable and confined; and a
// checkpoint restores the glued contacts' springs.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "dem/checkpoint.hpp"
#include "dem/glued_wall.hpp"
#include "dem/shear_cell.hpp"
#include "tests/dem/helpers.hpp"
#include "tests/support.hpp"

using namespace segflow::dem;
using namespace segflow::dem::testing;
namespace fs = std::filesystem;

namespace {

constexpr double kBox = 0.1;

// One free sphere (diameter d) and the glued floor spheres at floor_xy (diameter D).
System glued_system(double d, double D, const std::vector<double>& floor_xy, Vec3 x, Vec3 v, double mu, double g,
                    int n_c) {
  Particles p;
  p.add(x.x, x.y, x.z, d, 1000.0, kLarge);
  p.vx[0] = v.x;
  p.vy[0] = v.y;
  p.vz[0] = v.z;
  Effects fx;
  fx.walls = true;
  fx.gravity = g > 0.0;
  Physics ph = default_physics();
  ph.friction = mu;
  ph.gravity = g;
  System s(std::move(p), Box{kBox, kBox}, fx, ph, default_numerics(4e-4, n_c));
  s.set_glued_walls(glued_walls_at(kBox, kBox, 0.5 * D, floor_xy, {}, 1, 0.5 * d));
  s.set_lid(1.0, 0.0);
  s.refresh();
  return s;
}

struct Impact {
  double contact_time, restitution;
};

// Straight down onto the top of a glued sphere, touching at t = 0.
Impact onto_glued(int n_c) {
  const double d = 0.004, D = 0.004, v0 = 0.5;
  System s = glued_system(d, D, {0.05, 0.05}, Vec3{0.05, 0.05, 0.5 * (d + D)}, Vec3{0.0, 0.0, -v0}, 0.5, 0.0, n_c);
  double t_prev = 0.0, ov_prev = 0.0;
  for (int k = 0; k < 100 * n_c; ++k) {
    s.step();
    const double ov = 0.5 * (d + D) - s.particles().z[0];
    if (ov < 0.0) {
      Impact c;
      c.contact_time = t_prev + (s.time() - t_prev) * ov_prev / (ov_prev - ov);
      s.step();
      c.restitution = s.particles().vz[0] / v0;
      return c;
    }
    t_prev = s.time();
    ov_prev = ov;
  }
  return {0.0, 0.0};
}

}  // namespace

TEST_CASE("impact on a glued sphere: contact time t_c and restitution e within 1%", "[dem][bumpy]") {
  const double t_c = 1.5e-4, e = 0.2;
  const Impact c20 = onto_glued(20), c50 = onto_glued(50);
  INFO("n_c = 20: t = " << c20.contact_time << " s, e = " << c20.restitution << "; n_c = 50: t = " << c50.contact_time
                        << " s, e = " << c50.restitution);
  CHECK(c50.contact_time == Approx(t_c).epsilon(0.01));
  CHECK(c50.restitution == Approx(e).epsilon(0.01));
  CHECK(c20.contact_time == Approx(t_c).epsilon(0.01));
  CHECK(c20.restitution == Approx(e).epsilon(0.015));
}

TEST_CASE("a sphere in a pocket of three glued spheres rests at the overlap of its weight", "[dem][bumpy]") {
  // Frictionless, so the equilibrium is unique: three equal normal forces k_n delta along the
  // lines of centres carry m g, 3 k_n delta cos(theta) = m g, with k_n = m (pi^2 + ln^2 e)/t_c^2
  // (m_eff = m against an infinite mass) and cos(theta) = z / (r + R_g - delta).
  const double d = 0.004, D = 0.004, r = 0.5 * d, Rg = 0.5 * D, side = 1.2 * D;
  const double cx = 0.05, cy = 0.05, rho = side / std::sqrt(3.0);
  std::vector<double> xy;
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * kPi * k / 3.0;
    xy.push_back(cx + rho * std::cos(a));
    xy.push_back(cy + rho * std::sin(a));
  }
  const double z_touch = std::sqrt((r + Rg) * (r + Rg) - rho * rho);
  System s = glued_system(d, D, xy, Vec3{cx, cy, z_touch + 1e-4}, Vec3{0.0, 0.0, 0.0}, 0.0, 9.81, 20);
  for (int k = 0; k < 40000; ++k) s.step();  // 0.3 s: many damping times
  const Particles& p = s.particles();
  const double m = p.mass[0], g = 9.81, t_c = 1.5e-4, le = std::log(0.2);
  const double k_n = m * (kPi * kPi + le * le) / (t_c * t_c);
  double delta = 0.0;  // fixed point of delta = m g / (3 k_n cos theta(delta))
  for (int it = 0; it < 50; ++it) {
    const double L = r + Rg - delta;
    delta = m * g / (3.0 * k_n * (std::sqrt(L * L - rho * rho) / L));
  }
  const double dist = std::sqrt((p.z[0]) * (p.z[0]) + rho * rho);
  INFO("delta measured " << r + Rg - dist << " m, expected " << delta << " m");
  CHECK(r + Rg - dist == Approx(delta).epsilon(0.01));
  CHECK(std::fabs(p.x[0] - cx) < 1e-9);
  CHECK(std::fabs(p.y[0] - cy) < 1e-9);
  CHECK(std::fabs(p.vz[0]) < 1e-6);
  CHECK(p.z[0] > r);  // held by the glued spheres, clear of the flat floor
}

TEST_CASE("random glued layer: the coverage asked for, no overlaps, seeded, bad input refused", "[dem][bumpy]") {
  const double L = 0.048, W = 0.024, D = 0.004;
  const GluedWalls G = random_glued_walls(L, W, D, 0.45, 7, 10, 0.0022);
  CHECK(G.coverage(0) >= 0.45);
  CHECK(G.coverage(1) >= 0.45);
  CHECK(G.coverage(0) < 0.45 + kPi * 0.25 * D * D / (L * W) + 1e-12);
  for (std::size_t a = 0; a < G.count(); ++a)
    for (std::size_t b = a + 1; b < G.count(); ++b) {
      if ((a < G.n_floor) != (b < G.n_floor)) continue;  // different walls
      double dx = G.x[a] - G.x[b], dy = G.y[a] - G.y[b];
      dx -= L * std::round(dx / L);
      dy -= W * std::round(dy / W);
      CHECK(dx * dx + dy * dy >= D * D * (1.0 - 1e-12));
    }
  const GluedWalls H = random_glued_walls(L, W, D, 0.45, 7, 10, 0.0022);
  CHECK(H.x == G.x);
  CHECK(random_glued_walls(L, W, D, 0.45, 8, 10, 0.0022).x != G.x);
  CHECK_THROWS_AS(random_glued_walls(L, W, D, 0.6, 7, 10, 0.0022), std::invalid_argument);
  CHECK_THROWS_AS(random_glued_walls(L, W, D, 0.0, 7, 10, 0.0022), std::invalid_argument);
  CHECK_THROWS_AS(glued_walls_at(L, W, 0.5 * D, {0.01, 0.01, 0.012, 0.01}, {}, 1, 0.002), std::invalid_argument);
}

namespace {

ShearCellSpec bumpy_spec() {
  ShearCellSpec s;
  s.bed.length = 5.0 * s.bed.d_l;
  s.bed.width = 4.0 * s.bed.d_l;
  s.bed.depth = 5.0 * s.bed.d_l;
  s.numerics.skin = 0.1 * s.bed.d_l;
  s.effects = Effects::from_names(effect_names());
  s.overburden_depth = 20.0 * s.bed.d_l;
  s.bumpy_walls = true;
  s.bumpy_diameter = s.bed.d_l;
  s.settle_time = 0.1;
  s.shear_time = 0.2;
  s.average_start = 0.1;
  s.sample_interval = 0.005;
  s.block_time = 0.05;
  s.snapshot_interval = 0.0;
  s.core_margin = 1.0 * s.bed.d_l;
  return s;
}

}  // namespace

TEST_CASE("a sheared bed between bumpy walls: stable, confined, the lid drags the top layer", "[dem][bumpy]") {
  // No stabilizer: the lid's glued spheres alone must set the bed in motion.
  ShearCellSpec spec = bumpy_spec();
  spec.effects.shear_stabilizer = false;
  ShearCell c(spec);
  c.prepare();
  c.shear();
  const System& s = c.system();
  REQUIRE(s.finite());
  const Particles& p = s.particles();
  const double H = s.lid_z(), U = s.physics().shear_rate * H, d_l = c.spec().bed.d_l;
  double u_top = 0.0, n_top = 0.0, u_bottom = 0.0, n_bottom = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    CHECK(p.z[k] > 0.0);
    CHECK(p.z[k] < H);
    if (p.z[k] > H - 1.5 * d_l) {
      u_top += p.vx[k];
      n_top += 1.0;
    }
    if (p.z[k] < 1.5 * d_l) {
      u_bottom += p.vx[k];
      n_bottom += 1.0;
    }
  }
  REQUIRE(n_top > 0.0);
  REQUIRE(n_bottom > 0.0);
  u_top /= n_top;
  u_bottom /= n_bottom;
  INFO("top-layer u = " << u_top << " m/s, bottom-layer u = " << u_bottom << " m/s, U = " << U << " m/s");
  // measured: u_top = 0.71 U, u_bottom = 0.03 U after 0.2 s of shear
  CHECK(u_top > 0.5 * U);
  CHECK(u_bottom < 0.25 * U);
  CHECK(s.lid_force() > 0.0);
  // The glued contacts carry tangential springs across steps.
  bool spring = false;
  for (double v : s.glued_walls().slot_xi) spring |= v != 0.0;
  CHECK(spring);
}

TEST_CASE("bumpy walls count the particles whose glued spheres they looked up, flat walls none", "[dem][bumpy][effects]") {
  // Expected from the positions this test sees: after a step, the particles and the lid stand
  // where that step's forces were evaluated (the closing half kick moves only velocities). A
  // particle reaches a glued sphere of radius R_g when z < r + R_g or z + r > H - R_g.
  ShearCellSpec spec = bumpy_spec();
  spec.settle_time = 0.03;  // settled onto the floor's glued spheres, the lid on top
  ShearCell c(spec);
  c.prepare();
  System& s = c.system();
  s.set_shearing(true);
  const double Rg = s.glued_walls().radius;
  REQUIRE(Rg > 0.0);
  const std::int64_t before = s.counters().bumpy_walls;
  std::int64_t expected = 0;
  for (int step = 0; step < 40; ++step) {
    s.step();
    const Particles& p = s.particles();
    for (std::size_t k = 0; k < p.size(); ++k)
      expected += p.z[k] < p.radius[k] + Rg || p.z[k] + p.radius[k] > s.lid_z() - Rg ? 1 : 0;
  }
  CHECK(expected > 40);  // some particles are that close every step
  CHECK(s.counters().bumpy_walls - before == expected);
  CHECK(s.counters().walls > s.counters().bumpy_walls);  // the flat walls still check every particle

  spec.bumpy_walls = false;
  ShearCell flat(spec);
  flat.system().run(40);
  CHECK(flat.system().counters().bumpy_walls == 0);
  CHECK(flat.system().counters().walls > 0);
}

TEST_CASE("bumpy walls: checkpoint and restore give the uninterrupted run bit for bit", "[dem][bumpy][checkpoint]") {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const fs::path dir = segflow::testing::fresh_dir("dem_bumpy_checkpoint");
  const fs::path file = dir / "ckpt.h5";
  const std::string identity = "[dem.walls]\ntype = \"bumpy\"\n";
  ShearCellSpec spec = bumpy_spec();
  spec.settle_time = 0.02;
  spec.shear_time = 0.04;
  spec.average_start = 0.01;
  spec.sample_interval = 0.0025;
  spec.block_time = 0.01;
  ShearCell ref(spec);
  const ProtocolSteps plan = protocol_steps(spec, ref.system().dt());
  const std::int64_t total = plan.settle + plan.shear;
  const std::int64_t at = total / 2;
  ref.prepare({}, [&] {
    if (ref.system().counters().steps == at) write_checkpoint(file, ref, CheckpointInfo{identity, 1, 0.0, "cpu"});
  });
  ref.shear({}, [&] {
    if (ref.system().counters().steps == at) write_checkpoint(file, ref, CheckpointInfo{identity, 1, 0.0, "cpu"});
  });
  REQUIRE(fs::exists(file));
  ShearCell resumed(spec);
  read_checkpoint(file, resumed, identity);
  resumed.prepare();
  resumed.shear();
  omp_set_num_threads(saved);
  const System &a = ref.system(), &b = resumed.system();
  CHECK(a.particles().x == b.particles().x);
  CHECK(a.particles().z == b.particles().z);
  CHECK(a.particles().vx == b.particles().vx);
  CHECK(a.lid_z() == b.lid_z());
  CHECK(a.lid_travel() == b.lid_travel());
  CHECK(a.glued_walls().slot_j == b.glued_walls().slot_j);
  CHECK(a.glued_walls().slot_xi == b.glued_walls().slot_xi);
  CHECK(ref.analyze().F_hat_l_series == resumed.analyze().F_hat_l_series);
  fs::remove_all(dir);
}
