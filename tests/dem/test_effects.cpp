// Effects: the restoring spring applies its law and keeps the species mixed; absent effects apply
// no force; unstable steps are refused; overlapping and frictional polydisperse beds stay bounded.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "dem/scene_spec.hpp"
#include "dem/shear_cell.hpp"
#include "dem/system.hpp"
#include "io/scene.hpp"
#include "io/scene_schema.hpp"
#include "tests/dem/helpers.hpp"

using namespace segflow::dem;
using namespace segflow::dem::testing;

namespace {
ShearCellSpec small_cell(double R, double L_dl, double depth_dl) {
  ShearCellSpec s;
  s.bed.size_ratio = R;
  s.bed.length = L_dl * s.bed.d_l;
  s.bed.width = L_dl * s.bed.d_l;
  s.bed.depth = depth_dl * s.bed.d_l;
  s.numerics.skin = 0.2 * s.bed.d_l / R;
  s.effects = Effects::from_names(effect_names());
  return s;
}
}  // namespace

TEST_CASE("restoring spring alone: the forces on the particles are -K_r Delta / N_l and +K_r Delta / N_s", "[dem][effects]") {
  // A bed listing only the spring: whatever the particles feel is the spring. Delta is computed
  // here from the positions and volumes (physics.md 1.3), not taken from the System.
  BedSpec b;
  b.length = b.width = 0.016;
  b.depth = 0.012;
  Particles p;
  generate_bed(b, p);
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.species[k] == kLarge) p.z[k] += 0.002;  // a bed segregated by hand, Delta ~ +2 mm
  Effects fx;
  fx.restoring_spring = true;
  Physics ph = default_physics();
  ph.K_r = 50.0;
  System s(std::move(p), Box{b.length, b.width}, fx, ph, default_numerics());
  const Particles& q = s.particles();
  double zl = 0, vl = 0, zs = 0, vs = 0, n_l = 0, n_s = 0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (q.species[k] == kLarge) { zl += q.z[k] * q.volume[k]; vl += q.volume[k]; n_l += 1; }
    else { zs += q.z[k] * q.volume[k]; vs += q.volume[k]; n_s += 1; }
  }
  REQUIRE(n_l > 0);
  REQUIRE(n_s > 0);
  const double delta = zl / vl - zs / vs;
  REQUIRE(delta > 0.001);
  double sum_z = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    const double want = q.species[k] == kLarge ? -ph.K_r * delta / n_l : ph.K_r * delta / n_s;
    worst = std::max(worst, std::fabs(q.fz[k] - want) / std::fabs(want));
    CHECK(q.fx[k] == 0.0);
    CHECK(q.fy[k] == 0.0);
    sum_z += q.fz[k];
  }
  CHECK(worst < 1e-12);
  CHECK(std::fabs(sum_z) < 1e-12 * ph.K_r * delta);  // an internal force: the bed's momentum is kept
}

TEST_CASE("restoring spring in the sheared cell: the species stay mixed where the same bed released un-mixes", "[dem][effects]") {
  // Fails with the spring deleted or too weak: the sheared bed then segregates like the released
  // one (Delta +0.2 d_l in 1 s on the quick box), instead of staying within 0.1 d_l.
  auto run = [](bool release) {
    const ShearCellSpec spec = small_released_bed(release);
    ShearCell cell(spec);
    cell.prepare();
    const double d0 = cell.system().spring().delta;
    cell.shear();
    return std::make_pair(d0 / spec.bed.d_l, cell.system().spring().delta / spec.bed.d_l);
  };
  const auto held = run(false), free = run(true);
  INFO("held: Delta " << held.first << " -> " << held.second << " d_l; released: " << free.first << " -> " << free.second);
  CHECK(std::fabs(held.first) < 0.1);  // mixed at shear onset (the spring held it while it settled)
  CHECK(std::fabs(held.second) < 0.1);
  CHECK(free.second - held.second > 0.1);
}

TEST_CASE("absent effects apply no force: gravity alone is -m g on every particle, with contacts the bed's total is -M g", "[dem][effects]") {
  BedSpec b;
  b.length = b.width = 0.016;
  b.depth = 0.008;
  Physics ph = default_physics();
  ph.K_r = 100.0;  // set, so a spring, stabilizer or wall that ran although absent would show
  ph.K_s = 1e-2;
  ph.P_wall = 100.0;
  ph.lid_mass = 0.01;
  SECTION("gravity alone") {
    Particles p;
    generate_bed(b, p);
    for (std::size_t k = 0; k < p.size(); ++k) p.vx[k] = 0.01;  // a stabilizer would pull this back
    Effects fx;
    fx.gravity = true;
    System s(std::move(p), Box{b.length, b.width}, fx, ph, default_numerics());
    for (int step = 0; step < 50; ++step) {
      s.step();
      const Particles& q = s.particles();
      double worst = 0.0, other = 0.0;
      for (std::size_t k = 0; k < q.size(); ++k) {
        worst = std::max(worst, std::fabs(q.fz[k] + q.mass[k] * ph.gravity) / (q.mass[k] * ph.gravity));
        other = std::max({other, std::fabs(q.fx[k]), std::fabs(q.fy[k]), std::fabs(q.tx[k]), std::fabs(q.ty[k]),
                          std::fabs(q.tz[k])});
      }
      REQUIRE(worst < 1e-14);
      REQUIRE(other == 0.0);
    }
  }
  SECTION("gravity and contacts: the contacts are internal") {
    Particles p;
    generate_bed(b, p);
    for (std::size_t k = 0; k < p.size(); ++k) {  // neighbours moving apart and together: collisions
      p.vz[k] = k % 2 ? 0.2 : -0.2;
      p.vx[k] = k % 3 ? 0.1 : -0.2;
    }
    Effects fx;
    fx.gravity = fx.contacts = true;
    System s(std::move(p), Box{b.length, b.width}, fx, ph, default_numerics());
    double M = 0.0;
    for (double m : s.particles().mass) M += m;
    std::int64_t touching = 0;
    for (int step = 0; step < 2000; ++step) {
      s.step();
      const Particles& q = s.particles();
      double sx = 0, sy = 0, sz = 0, scale = 0;
      for (std::size_t k = 0; k < q.size(); ++k) {
        sx += q.fx[k]; sy += q.fy[k]; sz += q.fz[k];
        scale += std::fabs(q.fz[k] + q.mass[k] * ph.gravity);
      }
      touching += s.counters().touching;
      REQUIRE(std::fabs(sz + M * ph.gravity) <= 1e-12 * (M * ph.gravity + scale));
      REQUIRE(std::fabs(sx) <= 1e-12 * (M * ph.gravity + scale));
      REQUIRE(std::fabs(sy) <= 1e-12 * (M * ph.gravity + scale));
    }
    CHECK(touching > 0);  // the contacts did act
  }
}

TEST_CASE("each effect counts what its own loop visited: an absent effect's loop never runs", "[dem][effects]") {
  // On the CPU the counters are incremented inside each effect's loop (system.cpp), not by the step
  // driver from the scene's flags: a loop that ran for an absent effect, or skipped a listed one,
  // shows here. (The CUDA engine's fused kernel books n visits per listed effect from the flags, so
  // this holds for the CPU backend only; the engine's tests compare forces, not these counts.)
  // Expected counts are built from what this test sees: particles per force evaluation (the
  // constructor's, then one per step) and the neighbour-list entries each evaluation walked.
  BedSpec b;
  b.length = b.width = 0.016;
  b.depth = 0.008;
  Physics ph = default_physics();
  ph.P_wall = 100.0;
  ph.lid_mass = 0.01;
  const auto visits = [](const Counters& c) {
    return std::vector<std::int64_t>{c.gravity, c.contacts, c.walls, c.shear_stabilizer, c.restoring_spring,
                                     c.bumpy_walls};
  };
  for (const std::vector<std::string>& listed :
       {std::vector<std::string>{"gravity"}, std::vector<std::string>{"contacts"},
        std::vector<std::string>{"contacts", "shear_stabilizer"},
        std::vector<std::string>{"gravity", "contacts", "walls", "restoring_spring"}, effect_names()}) {
    Particles p;
    generate_bed(b, p);
    const auto n = static_cast<std::int64_t>(p.size());
    System s(std::move(p), Box{b.length, b.width}, Effects::from_names(listed), ph, default_numerics());
    s.set_shearing(true);
    std::int64_t evaluations = 1, entries = static_cast<std::int64_t>(s.neighbors().j.size());
    for (int step = 0; step < 30; ++step) {
      s.step();
      ++evaluations;
      entries += static_cast<std::int64_t>(s.neighbors().j.size());  // the list this step's forces used
    }
    const Effects& e = s.effects();
    const std::vector<std::int64_t> expected = {e.gravity ? evaluations * n : 0, e.contacts ? entries : 0,
                                                e.walls ? evaluations * n : 0, e.shear_stabilizer ? evaluations * n : 0,
                                                e.restoring_spring ? evaluations * n : 0, 0};  // flat walls
    INFO("effects: " << Catch::Detail::stringify(listed));
    CHECK(visits(s.counters()) == expected);
    if (e.contacts) CHECK(entries > 0);
  }
}

TEST_CASE("a time step above t_c/10 is refused", "[dem][effects]") {
  Particles p;
  p.add(0.05, 0.05, 0.05, 0.004, 1000.0, kLarge);
  Effects fx;
  fx.contacts = true;
  CHECK_THROWS_AS(System(p, Box{0.1, 0.1}, fx, default_physics(), default_numerics(4e-4, 9)), std::invalid_argument);
  // From a scene: the loader names the key, the value and the allowed range.
  try {
    segflow::io::load_scene_text("[mixture]\nsize_ratio = 2.0\n[dem.numerics]\nsteps_per_collision = 9\n", "bad.toml",
                                 segflow::io::scene_schema());
    FAIL("accepted n_c = 9");
  } catch (const segflow::io::SceneError& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK(m.find("dem.numerics.steps_per_collision") != std::string::npos);
    CHECK(m.find("9") != std::string::npos);
    CHECK(m.find("bad.toml:4") != std::string::npos);
  }
}

TEST_CASE("a bed inserted with 10 % overlaps relaxes without NaN or escape", "[dem][effects]") {
  // Simple cubic lattice of bidisperse spheres at spacing 0.9 d: every neighbour overlaps 10 %.
  const double d = 0.004;
  Particles p;
  const int n = 6;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const bool large = (i + j + k) % 2 == 0;
        p.add((i + 0.5) * 0.9 * d, (j + 0.5) * 0.9 * d, 0.5 * d + k * 0.9 * d, large ? d : 0.9 * d, 1000.0,
              large ? kLarge : kSmall);
      }
  const double L = n * 0.9 * d;
  Physics ph = default_physics();
  ph.P_wall = 200.0;
  ph.lid_mass = ph.P_wall * L * L / 9.81;
  Effects fx;
  fx.gravity = fx.contacts = fx.walls = true;
  System s(std::move(p), Box{L, L}, fx, ph, default_numerics(2e-4));
  s.set_lid(n * 0.9 * d, 0.0);
  s.refresh();
  double ke_max = 0.0;
  // The stored elastic energy (~0.5 J, 1e5 times m g d per particle) throws the bed and the
  // lid up by ~0.3 m; it falls back and comes to rest within ~1 s (measured).
  for (int k = 0; k < 160000; ++k) {
    s.step();
    if (k % 100 == 0) ke_max = std::max(ke_max, s.kinetic_energy());
  }
  REQUIRE(s.finite());
  const Particles& q = s.particles();
  for (std::size_t k = 0; k < q.size(); ++k) {
    CHECK(q.z[k] > 0.0);
    CHECK(q.z[k] < s.lid_z());
  }
  INFO("KE max " << ke_max << " J, final " << s.kinetic_energy() << " J");
  CHECK(s.kinetic_energy() < 1e-4 * ke_max);
  CHECK(s.lid_z() < n * d);  // back down, and compressed below the lattice height
}

TEST_CASE("R = 3 and R = 4 frictional beds run 1e5 steps with bounded kinetic energy", "[dem][effects]") {
  // Settling under gravity and the lid load, friction on, no shear: the synchronized history
  // keeps the energy bounded (an energy-gaining scheme heats the bed instead of letting it rest).
  for (double R : {3.0, 4.0}) {
    ShearCellSpec spec = small_cell(R, 3.0, 2.0);
    spec.effects.shear_stabilizer = false;
    spec.effects.restoring_spring = false;
    System s = make_system(spec);
    double ke_max = 0.0, ke_late = 0.0;
    for (int k = 0; k < 100000; ++k) {
      s.step();
      if (k % 100 == 0) {
        const double ke = s.kinetic_energy();
        ke_max = std::max(ke_max, ke);
        if (k >= 50000) ke_late = std::max(ke_late, ke);
      }
    }
    INFO("R = " << R << ", N = " << s.particles().size() << ": KE max " << ke_max << " J, max over the second half "
                << ke_late << " J, final " << s.kinetic_energy() << " J");
    REQUIRE(s.finite());
    CHECK(ke_late < 1e-3 * ke_max);
  }
}

TEST_CASE("spring sized by kappa: K_r = kappa M g / d_l follows the bed's weight", "[dem][effects]") {
  // Two beds, one twice as deep: the resolved K_r must follow each bed's mass, summed here from
  // the particles' diameters (rho pi d^3 / 6), not from the System's bookkeeping.
  double K[2], M[2];
  for (int k = 0; k < 2; ++k) {
    ShearCellSpec spec = small_cell(2.0, 4.0, k == 0 ? 3.0 : 6.0);
    spec.spring_kappa = 7.5;
    const System s = make_system(spec);
    M[k] = 0.0;
    const Particles& p = s.particles();
    const double pi = std::acos(-1.0);
    for (std::size_t q = 0; q < p.size(); ++q) M[k] += spec.bed.density * pi * std::pow(2.0 * p.radius[q], 3) / 6.0;
    K[k] = s.physics().K_r;
    CHECK(K[k] == Approx(7.5 * M[k] * spec.physics.gravity / spec.bed.d_l).epsilon(1e-9));
  }
  CHECK(M[1] > 1.8 * M[0]);
  CHECK(K[1] / K[0] == Approx(M[1] / M[0]).epsilon(1e-9));
  // without kappa the given K_r stands
  ShearCellSpec fixed = small_cell(2.0, 4.0, 3.0);
  fixed.physics.K_r = 123.0;
  CHECK(make_system(fixed).physics().K_r == 123.0);
}

TEST_CASE("the spring is set by kappa or by stiffness, never both", "[dem][effects][scene]") {
  using namespace segflow::io;
  const std::string base = "[mixture]\nsize_ratio = 2.0\n[dem.restoring_spring]\n";
  const Scene by_default = load_scene_text("[mixture]\nsize_ratio = 2.0\n", "t.toml", scene_schema());
  CHECK(by_default.real("dem.restoring_spring.kappa") == 10.0);
  CHECK_FALSE(by_default.has("dem.restoring_spring.stiffness"));
  const Scene fixed = load_scene_text(base + "stiffness = 150.0\n", "t.toml", scene_schema());
  CHECK(fixed.real("dem.restoring_spring.stiffness") == 150.0);
  CHECK_FALSE(fixed.has("dem.restoring_spring.kappa"));
  // the resolved scene keeps only the one given, so a point's scene file loads again
  CHECK_NOTHROW(load_scene_text(fixed.resolved_toml(), "resolved.toml", scene_schema()));
  try {
    load_scene_text(base + "stiffness = 150.0\nkappa = 4.0\n", "t.toml", scene_schema());
    FAIL("both keys were accepted");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::Contains("dem.restoring_spring.kappa") && Catch::Contains("dem.restoring_spring.stiffness") &&
                             Catch::Contains("t.toml"));
  }
  // --set is a layer on top of the file: it replaces the file's choice; two --set of it are refused
  const Scene over = load_scene_text(base + "stiffness = 150.0\n", "t.toml", scene_schema(), {"dem.restoring_spring.kappa=3"});
  CHECK(over.real("dem.restoring_spring.kappa") == 3.0);
  CHECK_FALSE(over.has("dem.restoring_spring.stiffness"));
  CHECK_THROWS_AS(load_scene_text(base, "t.toml", scene_schema(),
                                  {"dem.restoring_spring.kappa=3", "dem.restoring_spring.stiffness=9"}),
                  SceneError);
}

TEST_CASE("mass-scaled stabilizer: every particle relaxes to the imposed profile in tau_s, whatever its mass",
          "[dem][effects]") {
  // two free spheres (no gravity, no contacts), 8x apart in mass, both lagging the imposed profile
  // u = gammadot z by the same amount: with F = -(m/tau)(u - gammadot z) the lag decays as
  // exp(-t/tau) for both; with one gain K_s for both, the small one would relax 8x faster
  const double tau = 2e-3, gd = 10.0;
  Particles p;
  p.add(0.004, 0.004, 0.010, 0.004, 1000.0, kLarge);
  p.add(0.012, 0.012, 0.010, 0.002, 1000.0, kSmall);
  for (std::size_t k = 0; k < 2; ++k) p.vx[k] = gd * p.z[k] - 0.05;
  Effects fx;
  fx.shear_stabilizer = true;
  Physics ph = default_physics();
  ph.K_s = 0.0;
  ph.K_s_per_mass = 1.0 / tau;
  ph.shear_rate = gd;
  System s(std::move(p), Box{0.016, 0.016}, fx, ph, default_numerics());
  s.set_shearing(true);
  const auto steps = static_cast<int>(std::llround(tau / s.dt()));
  for (int k = 0; k < steps; ++k) s.step();
  const Particles& q = s.particles();
  for (std::size_t k = 0; k < 2; ++k) {
    const double lag = gd * q.z[k] - q.vx[k];
    INFO("particle " << k << " mass " << q.mass[k]);
    CHECK(lag == Approx(0.05 * std::exp(-1.0)).epsilon(0.01));
  }
  // the scene: relaxation_time replaces the gain, never both
  using namespace segflow::io;
  const Scene sc = load_scene_text("[mixture]\nsize_ratio = 2.0\n[dem.shear_stabilizer]\nrelaxation_time = 0.002\n",
                                   "t.toml", scene_schema());
  CHECK_FALSE(sc.has("dem.shear_stabilizer.gain"));
  CHECK_THROWS_AS(load_scene_text("[mixture]\nsize_ratio = 2.0\n[dem.shear_stabilizer]\nrelaxation_time = 0.002\ngain = 0.1\n",
                                  "t.toml", scene_schema()),
                  SceneError);
}

TEST_CASE("bed-sized stabilizer: one gain whose total pull relaxes the bed's mean velocity in tau_b",
          "[dem][effects][scene]") {
  using namespace segflow::io;
  const double tau_b = 2.5e-4;
  const std::string base = "[mixture]\nsize_ratio = 2.0\n[dem]\nc_l = 0.25\n";
  const std::string bed_key = "[dem.shear_stabilizer]\nbed_relaxation_time = 2.5e-4\n";
  // sum_k K_s / sum_k m_k = 1 / tau_b, checked on the beds generated from the scene (the gain is
  // sized before the bed exists, from the counts it asks for)
  for (const char* spread : {"0.0", "0.5"}) {
    const Scene sc = load_scene_text(base + bed_key + "[dem.material]\nspread = " + spread + "\n", "t.toml", scene_schema());
    CHECK_FALSE(sc.has("dem.shear_stabilizer.gain"));
    const ShearCellSpec spec = shear_cell_spec(sc);
    CHECK(spec.physics.K_s_per_mass == 0.0);
    Particles p;
    generate_bed(spec.bed, p);
    // the bed's mean mass and its sampling error (each species' count is fixed, its masses drawn)
    double mass = 0.0, var_sum = 0.0;
    for (std::uint8_t sp : {kLarge, kSmall}) {
      double n = 0.0, m1 = 0.0, m2 = 0.0;
      for (std::size_t k = 0; k < p.size(); ++k)
        if (p.species[k] == sp) n += 1.0, m1 += p.mass[k], m2 += p.mass[k] * p.mass[k];
      mass += m1;
      if (n > 1.0) var_sum += n * (m2 - m1 * m1 / n) / (n - 1.0);
    }
    const double N = static_cast<double>(p.size()), mean = mass / N, se = std::sqrt(var_sum) / N;
    INFO("spread " << spread << ": K_s tau_b = " << spec.physics.K_s * tau_b << ", drawn mean mass " << mean << " +- " << se);
    if (std::string(spread) == "0.0") {
      CHECK(spec.physics.K_s * tau_b == Approx(mean).epsilon(1e-12));  // every diameter nominal: exact
    } else {
      // the expected mean cube of a +-50 % spread is 1.25 times the nominal one: within 4 sampling
      // errors of the drawn bed (a gain from nominal masses would sit tens of errors away)
      CHECK(std::fabs(spec.physics.K_s * tau_b - mean) < 4.0 * se);
      CHECK(std::fabs(spec.physics.K_s * tau_b / 1.25 - mean) > 10.0 * se);
    }
  }
  // one species (R = 1, no spread): every particle has the bed's mean mass, so the bed's gain is
  // the mass-scaled form with tau_s = tau_b
  const Scene mono = load_scene_text("[mixture]\nsize_ratio = 1.0\n[dem.material]\nspread = 0.0\n" + bed_key, "t.toml",
                                     scene_schema());
  const ShearCellSpec ms = shear_cell_spec(mono);
  const double m = 1000.0 * 3.14159265358979323846 / 6.0 * std::pow(0.004, 3);
  CHECK(stabilizer_gain(ms.physics.K_s, ms.physics.K_s_per_mass, m) == Approx(stabilizer_gain(0.0, 1.0 / tau_b, m)));
  // one of the three forms at a time; a --set of another replaces the file's
  for (const char* other : {"gain = 0.08\n", "relaxation_time = 4e-4\n"}) {
    try {
      load_scene_text(base + bed_key + other, "t.toml", scene_schema());
      FAIL("two stabilizer forms were accepted");
    } catch (const SceneError& e) {
      CHECK_THAT(e.what(), Catch::Contains("dem.shear_stabilizer.bed_relaxation_time"));
    }
  }
  const Scene over = load_scene_text(base + bed_key, "t.toml", scene_schema(), {"dem.shear_stabilizer.gain=0.08"});
  CHECK(over.real("dem.shear_stabilizer.gain") == 0.08);
  CHECK_FALSE(over.has("dem.shear_stabilizer.bed_relaxation_time"));
  const Scene back = load_scene_text(base + "[dem.shear_stabilizer]\nrelaxation_time = 4e-4\n", "t.toml", scene_schema(),
                                     {"dem.shear_stabilizer.bed_relaxation_time=2.5e-4"});
  CHECK_FALSE(back.has("dem.shear_stabilizer.relaxation_time"));
  CHECK_FALSE(back.has("dem.shear_stabilizer.gain"));
  // a gain the step cannot resolve is refused by the key that set it
  const Scene stiff = load_scene_text(base + "[dem.shear_stabilizer]\nbed_relaxation_time = 1e-7\n", "t.toml",
                                      scene_schema());
  try {
    shear_cell_spec(stiff);
    FAIL("an unresolvable stabilizer was accepted");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::Contains("dem.shear_stabilizer.bed_relaxation_time") && Catch::Contains("time step"));
  }
}

TEST_CASE("the tangential ratios reach the contact law, absent, they leave the resolved scene as before", "[dem][effects][scene]") {
  using namespace segflow::io;
  const std::string base = "[mixture]\nsize_ratio = 2.0\n";
  const Scene plain = load_scene_text(base, "t.toml", scene_schema());
  CHECK_FALSE(plain.has("dem.material.tangential_stiffness_ratio"));
  CHECK(plain.resolved_toml().find("tangential_stiffness_ratio") == std::string::npos);  // point hashes unchanged
  const auto d = segflow::dem::shear_cell_spec(plain);
  CHECK(d.physics.tangential_stiffness_ratio == Approx(2.0 / 7.0));
  CHECK(d.physics.tangential_damping_ratio == Approx(0.5));
  const Scene set = load_scene_text(base + "[dem.material]\ntangential_stiffness_ratio = 0.5\ntangential_damping_ratio = 0.0\n",
                                    "t.toml", scene_schema());
  const auto s = segflow::dem::shear_cell_spec(set);
  CHECK(s.physics.tangential_stiffness_ratio == 0.5);
  CHECK(s.physics.tangential_damping_ratio == 0.0);
  try {
    load_scene_text(base + "[dem.material]\ntangential_stiffness_ratio = 1.5\n", "t.toml", scene_schema());
    FAIL("k_t/k_n = 1.5 was accepted");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::Contains("dem.material.tangential_stiffness_ratio") && Catch::Contains("t.toml"));
  }
}

TEST_CASE("the engine is part of a run's identity, segflow's own the same as none named", "[dem][scene][lammps_scene]") {
  using namespace segflow::io;
  const std::string base = "[mixture]\nsize_ratio = 2.0\n[dem.material]\nspread = 0.0\n";
  auto identity = [&](const std::string& extra) {
    return run_physics_text(load_scene_text(base + extra, "t.toml", scene_schema()).resolved_toml());
  };
  const std::string none = identity("");
  CHECK(none.find("engine") == std::string::npos);  // the finished points of older scenes keep their hash
  CHECK(identity("[dem]\nengine = \"segflow\"\n") == none);
  const std::string lammps = identity("[dem]\nengine = \"lammps\"\n");
  CHECK(lammps != none);
  CHECK(lammps.find("engine = \"lammps\"") != std::string::npos);
}

TEST_CASE("a scene for the LAMMPS engine is refused at validation, naming the key", "[dem][scene][lammps_scene]") {
  using namespace segflow::io;
  auto refusal = [](const std::string& text) -> std::string {
    try {
      (void)shear_cell_spec(load_scene_text("[mixture]\nsize_ratio = 2.0\n" + text, "t.toml", scene_schema()));
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  CHECK(refusal("[dem]\nengine = \"lammps\"\n[dem.material]\nspread = 0.0\n").empty());
  CHECK_THAT(refusal("[dem]\nengine = \"lammps\"\n"), Catch::Matchers::Contains("dem.material.spread"));
  CHECK(refusal("[dem]\nengine = \"segflow\"\n").empty());  // spread is fine for segflow's own DEM
  CHECK(refusal("[dem]\nengine = \"lammps\"\n[dem.material]\nspread = 0.0\n[dem.walls]\ntype = \"bumpy\"\n").empty());
  CHECK_THAT(refusal("[dem]\nengine = \"lammps\"\neffects = [\"gravity\", \"contacts\", \"shear_stabilizer\"]\n"
                     "[dem.material]\nspread = 0.0\n"),
             Catch::Matchers::Contains("dem.effects"));
}
