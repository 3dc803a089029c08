// The contact law written for LAMMPS (dem/lammps_contact.hpp), checked two ways: its coefficients
// against the exact damped-oscillator solution (no LAMMPS needed), and two spheres colliding in
// LAMMPS itself (reported as skipped where `lmp` is not installed).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include "dem/lammps_contact.hpp"
#include "dem/lammps_scene.hpp"
#include "dem/system.hpp"
#include "tests/dem/helpers.hpp"

using namespace segflow::dem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double t_c = 1.5e-4, e = 0.2, mu = 0.5;

// m x'' = -k x - eta x' with x(0) = 0: the half period of the damped oscillation and the ratio of
// the speeds at its ends, the contact time and restitution a linear spring-dashpot gives.
struct Oscillator {
  double contact_time, restitution;
};
Oscillator oscillator(double k, double eta, double m) {
  const double g = eta / (2.0 * m);
  const double w = std::sqrt(k / m - g * g);
  return {kPi / w, std::exp(-g * kPi / w)};
}

double m_eff(const LammpsType& a, const LammpsType& b) { return a.mass() * b.mass() / (a.mass() + b.mass()); }

}  // namespace

TEST_CASE("LAMMPS pair coefficients: every type pair collides in t_c with restitution e", "[dem][contact][lammps_input]") {
  const std::vector<LammpsType> types = lammps_types(0.004, 0.002, 1000.0, 0.0);
  for (bool spring : {true, false}) {
    const ContactLaw law = contact_law(t_c, e, mu, t_c / 20.0, spring);
    for (std::size_t i = 0; i < types.size(); ++i)
      for (std::size_t j = i; j < types.size(); ++j) {
        const LammpsPairCoefficients c = lammps_pair_coefficients(law, types[i], types[j]);
        const Oscillator o = oscillator(c.k_n, c.eta_n, m_eff(types[i], types[j]));
        INFO("types " << i + 1 << " " << j + 1 << (spring ? ", spring" : ", viscous"));
        CHECK(o.contact_time == Approx(t_c).epsilon(1e-12));
        CHECK(o.restitution == Approx(e).epsilon(1e-12));
        CHECK(c.history == spring);
        CHECK(c.k_t == Approx(spring ? 2.0 / 7.0 * c.k_n : 0.0).margin(1e-12 * c.k_n));
        CHECK(c.x_t == Approx(0.5));
        CHECK(c.mu == mu);
      }
  }
}

TEST_CASE("LAMMPS pair coefficients under one stiffness: the lightest pair in t_c, heavier pairs slower, e kept",
          "[dem][contact][lammps_input]") {
  const std::vector<LammpsType> types = lammps_types(0.004, 0.002, 1000.0, 0.0);
  const double m_ref = m_eff(types[1], types[1]);  // the lightest pair: two small spheres
  const ContactLaw law = contact_law(t_c, e, mu, t_c / 20.0, true, m_ref);
  const double k_ref = lammps_pair_coefficients(law, types[1], types[1]).k_n;
  for (std::size_t i = 0; i < types.size(); ++i)
    for (std::size_t j = i; j < types.size(); ++j) {
      const LammpsPairCoefficients c = lammps_pair_coefficients(law, types[i], types[j]);
      const double m = m_eff(types[i], types[j]);
      const Oscillator o = oscillator(c.k_n, c.eta_n, m);
      INFO("types " << i + 1 << " " << j + 1);
      CHECK(c.k_n == Approx(k_ref).epsilon(1e-12));
      CHECK(o.contact_time == Approx(t_c * std::sqrt(m / m_ref)).epsilon(1e-12));
      CHECK(o.restitution == Approx(e).epsilon(1e-12));
    }
}

TEST_CASE("LAMMPS pair lines carry each pair's coefficients, and a diameter spread is refused naming its key",
          "[dem][contact][lammps_input]") {
  const std::vector<LammpsType> types = lammps_types(0.004, 0.002, 1000.0, 0.0);
  for (bool spring : {true, false}) {
    const ContactLaw law = contact_law(t_c, e, mu, t_c / 20.0, spring);
    std::istringstream in(lammps_pair_lines(law, types));
    std::string line;
    std::getline(in, line);
    CHECK(line == "pair_style granular");
    int pairs = 0;
    while (std::getline(in, line)) {
      unsigned i = 0, j = 0;
      double k_n = 0, eta = 0, k_t = 0, x_t = 0, m = 0;
      char model[32] = {0};
      const int got = std::sscanf(line.c_str(), "pair_coeff %u %u hooke %lf %lf tangential %31s", &i, &j, &k_n, &eta, model);
      REQUIRE(got == 5);
      const std::string rest = line.substr(line.find(model) + std::string(model).size());
      if (spring) {
        CHECK(std::string(model) == "linear_history");
        REQUIRE(std::sscanf(rest.c_str(), " %lf %lf %lf damping velocity", &k_t, &x_t, &m) == 3);
      } else {
        CHECK(std::string(model) == "linear_nohistory");
        REQUIRE(std::sscanf(rest.c_str(), " %lf %lf damping velocity", &x_t, &m) == 2);
      }
      CHECK(line.substr(line.size() - 16) == "damping velocity");
      const LammpsPairCoefficients c = lammps_pair_coefficients(law, types[i - 1], types[j - 1]);
      CHECK(k_n == c.k_n);  // %.17g round-trips a double
      CHECK(eta == c.eta_n);
      CHECK(k_t == c.k_t);
      CHECK(x_t == c.x_t);
      CHECK(m == mu);
      ++pairs;
    }
    CHECK(pairs == 3);  // 1-1, 1-2, 2-2
  }
  try {
    (void)lammps_types(0.004, 0.002, 1000.0, 0.1);
    FAIL("a diameter spread was accepted");
  } catch (const std::invalid_argument& ex) {
    CHECK(std::string(ex.what()).find("dem.material.spread") != std::string::npos);
    CHECK(std::string(ex.what()).find("allowed: 0") != std::string::npos);
  }
}

TEST_CASE("LAMMPS floor lines: one wall fix per type whose coefficients collide in t_c with e", "[dem][contact][lammps_input]") {
  const std::vector<LammpsType> types = lammps_types(0.004, 0.002, 1000.0, 0.0);
  const ContactLaw law = contact_law(t_c, e, mu, t_c / 20.0, true);
  std::istringstream in(lammps_floor_lines(law, types, 0.0));
  std::string group, fix;
  for (std::size_t k = 0; k < types.size(); ++k) {
    REQUIRE(std::getline(in, group));
    REQUIRE(std::getline(in, fix));
    const std::string t = std::to_string(k + 1);
    CHECK(group == "group type" + t + " type " + t);
    double k_n = 0, eta = 0, k_t = 0, x_t = 0, m = 0;
    const std::string form = "fix floor" + t + " type" + t +
                             " wall/gran granular hooke %lf %lf tangential linear_history %lf %lf %lf damping velocity";
    REQUIRE(std::sscanf(fix.c_str(), form.c_str(), &k_n, &eta, &k_t, &x_t, &m) == 5);
    CHECK(fix.substr(fix.size() - 14) == " zplane 0 NULL");
    CHECK(k_t == Approx(2.0 / 7.0 * k_n).epsilon(1e-12));
    CHECK(x_t == Approx(0.5).epsilon(1e-12));
    CHECK(m == mu);
    const Oscillator o = oscillator(k_n, eta, types[k].mass());
    CHECK(o.contact_time == Approx(t_c).epsilon(1e-12));
    CHECK(o.restitution == Approx(e).epsilon(1e-12));
  }
  CHECK_FALSE(std::getline(in, group));
}

namespace {

// A scratch folder for one test's LAMMPS runs, or an empty path (and the test reported as skipped)
// where lmp is not installed.
std::filesystem::path lammps_scratch(const std::string& name) {
  if (!segflow::dem::lmp_installed()) {
    std::cout << "SKIPPED: lmp not found (Debian: apt-get install lammps)" << std::endl;
    WARN("SKIPPED: lmp not found (Debian: apt-get install lammps)");
    return {};
  }
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

// Runs lmp on dir/input and returns its thermo rows (every step: the step, then `columns` values).
std::vector<std::vector<double>> run_lammps(const std::filesystem::path& dir, const std::string& input, int columns) {
  const std::string cmd = "cd '" + dir.string() + "' && lmp -in " + input + " -log log.lammps -screen none";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream log(dir / "log.lammps");
  std::string line;
  while (std::getline(log, line)) {  // to the thermo header, "Step v_..."
    const std::size_t p = line.find_first_not_of(' ');
    if (p != std::string::npos && line.compare(p, 5, "Step ") == 0) break;
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(log, line)) {
    std::istringstream fields(line);
    std::vector<double> row(static_cast<std::size_t>(columns));
    long step = 0;
    if (!(fields >> step)) break;
    for (double& v : row)
      if (!(fields >> v)) return rows;
    rows.push_back(row);
  }
  return rows;
}

// Two spheres (diameters d_a at x = 0.05 and d_b touching it on +x) approach head-on at 2 v0 while
// sliding past each other at 2 v_t along y; the state after they part.
struct Impact {
  double d_a, d_b, v0, v_t;
};
struct AfterImpact {
  double contact_time = 0.0;   // [s]
  double restitution = 0.0;    // separation speed over approach speed [-]
  double vy_a = 0.0, wz_a = 0.0;  // a's tangential velocity and spin [m/s, rad/s]
};

// Every run starts kGap0 apart and closes it within a few steps, so the contact begins between two
// steps in both engines (starting exactly at touching leaves it to round-off whether the first
// step already feels the dashpot: LAMMPS tests pairs with r < r_a + r_b, walls with r <= r).
constexpr double kGap0 = 1e-5;  // [m]

// The duration of the first contact in a gap series sampled every dt: from the interpolated sign
// change into overlap to the one out of it (0 if it never parts).
double contact_duration(const std::vector<double>& gap, double dt) {
  double t_in = -1.0;
  for (std::size_t k = 1; k < gap.size(); ++k) {
    const double t = dt * (static_cast<double>(k - 1) + gap[k - 1] / (gap[k - 1] - gap[k]));
    if (t_in < 0.0 && gap[k - 1] > 0.0 && gap[k] <= 0.0) t_in = t;
    else if (t_in >= 0.0 && gap[k - 1] < 0.0 && gap[k] >= 0.0) return t - t_in;
  }
  return 0.0;
}

// The impact integrated by LAMMPS with the law's pair lines at dt = t_c / n_c (atom types: a, b).
AfterImpact lammps_impact(const ContactLaw& law, const Impact& im, int n_c, const std::filesystem::path& dir) {
  const std::vector<LammpsType> types = {LammpsType{0.5 * im.d_a, 1000.0}, LammpsType{0.5 * im.d_b, 1000.0}};
  std::filesystem::create_directories(dir);
  const double dt = t_c / n_c, touch = 0.5 * (im.d_a + im.d_b);
  {
    std::ofstream in(dir / "in.impact");
    in.precision(17);
    in << "units si\natom_style sphere\natom_modify map array\nboundary p p p\ncomm_modify vel yes\n"
       << "region box block 0 0.1 0 0.1 0 0.1\ncreate_box 2 box\n"
       << "create_atoms 1 single 0.05 0.05 0.05\n"
       << "create_atoms 2 single " << 0.05 + touch + kGap0 << " 0.05 0.05\n"
       << "set atom 1 diameter " << im.d_a << " density 1000\n"
       << "set atom 2 diameter " << im.d_b << " density 1000\n"
       << "group a id 1\ngroup b id 2\nvelocity a set " << im.v0 << " " << im.v_t << " 0\nvelocity b set " << -im.v0
       << " " << -im.v_t << " 0\n"
       << lammps_pair_lines(law, types)
       << "neighbor 0.001 bin\nneigh_modify delay 0 every 1 check yes\nfix 1 all nve/sphere\n"
       << "timestep " << dt << "\n"
       << "variable gap equal \"sqrt((x[2]-x[1])^2+(y[2]-y[1])^2+(z[2]-z[1])^2)-" << touch << "\"\n"
       << "variable v1 equal vx[1]\nvariable v2 equal vx[2]\nvariable vy1 equal vy[1]\ncompute spin all property/atom omegaz\nvariable wz1 equal c_spin[1]\n"
       << "thermo_style custom step v_gap v_v1 v_v2 v_vy1 v_wz1\nthermo_modify format float %.17g\nthermo 1\n"
       << "run " << 3 * n_c << "\n";
  }
  const std::vector<std::vector<double>> rows = run_lammps(dir, "in.impact", 5);
  std::vector<double> gap;
  AfterImpact out;
  for (const auto& r : rows) {  // gap, vx1, vx2, vy1, wz1
    gap.push_back(r[0]);
    out.restitution = (r[2] - r[1]) / (2.0 * im.v0);
    out.vy_a = r[3];
    out.wz_a = r[4];
  }
  REQUIRE(gap.size() == static_cast<std::size_t>(3 * n_c + 1));
  out.contact_time = contact_duration(gap, dt);
  REQUIRE(out.contact_time > 0.0);
  return out;
}

// The same impact in segflow's own DEM (System), with the same law and step.
AfterImpact segflow_impact(bool spring, double friction, const Impact& im, int n_c) {
  Particles p;
  p.add(0.05, 0.05, 0.05, im.d_a, 1000.0, kLarge);
  p.add(0.05 + 0.5 * (im.d_a + im.d_b) + kGap0, 0.05, 0.05, im.d_b, 1000.0, kSmall);
  p.vx[0] = im.v0;
  p.vy[0] = im.v_t;
  p.vx[1] = -im.v0;
  p.vy[1] = -im.v_t;
  Effects fx;
  fx.contacts = true;
  Physics ph = testing::default_physics();
  ph.friction = friction;
  ph.tangential_spring = spring;
  System s(std::move(p), Box{0.1, 0.1}, fx, ph, testing::default_numerics(4e-4, n_c));
  const double dt = t_c / n_c;
  std::vector<double> gap{-testing::overlap(s, testing::index_of(s, 0), testing::index_of(s, 1))};
  for (int k = 0; k < 3 * n_c; ++k) {
    s.step();
    gap.push_back(-testing::overlap(s, testing::index_of(s, 0), testing::index_of(s, 1)));
  }
  const Particles& q = s.particles();
  const std::size_t a = testing::index_of(s, 0), b = testing::index_of(s, 1);
  AfterImpact out;
  out.contact_time = contact_duration(gap, dt);
  out.restitution = (q.vx[b] - q.vx[a]) / (2.0 * im.v0);
  out.vy_a = q.vy[a];
  out.wz_a = q.wz[a];
  return out;
}

}  // namespace

// LAMMPS's integration of a normal collision, written out: velocity Verlet (nve/sphere) whose
// force at x(n+1) uses the half-step velocity v(n+1/2), for the gap g of a pair (or of a sphere
// and the floor) closing at speed w0 from g0 > 0; F = k delta + eta delta' on m_eff while
// delta = -g > 0. The reference the LAMMPS runs are held to: same coefficients, same scheme, the
// same contact-time measurement, an independent implementation.
Oscillator lammps_scheme(double k, double eta, double m, double g0, double w0, double dt) {
  double g = g0, w = -w0, a = 0.0;
  std::vector<double> gap{g};
  for (int step = 0; step < 100000; ++step) {
    w += 0.5 * dt * a;  // half kick
    g += dt * w;        // drift
    const double delta = -g;
    a = delta > 0.0 ? (k * delta - eta * w) / m : 0.0;  // delta' = -w (the half-step velocity)
    w += 0.5 * dt * a;  // closing kick
    gap.push_back(g);
    if (gap.size() > 3 && g > 0.0 && gap[gap.size() - 2] < 0.0) {
      for (int more = 0; more < 3; ++more) gap.push_back(g += dt * w);  // free flight after parting
      return {contact_duration(gap, dt), w / w0};
    }
  }
  return {0.0, 0.0};
}

// Two spheres head-on in LAMMPS: the contact time and restitution of the reference scheme above
// with the pair's coefficients (to 1e-6: the coefficients mean in LAMMPS what the mapping says),
// and that scheme converging on the scene's t_c and e as dt -> 0 (LAMMPS's half-step dashpots lag
// by dt/2: an error first order in dt, a few per cent at n_c = 100, 0.3 % at n_c = 1 000).
TEST_CASE("two spheres colliding in LAMMPS through the pair lines give the scene's t_c and e", "[lammps]") {
  const std::filesystem::path root = lammps_scratch("segflow_lammps_");
  if (root.empty()) return;
  const Impact head_on{0.004, 0.002, 0.5, 0.0};
  const std::vector<LammpsType> types = lammps_types(head_on.d_a, head_on.d_b, 1000.0, 0.0);
  for (bool spring : {true, false})
    for (int n_c : {50, 100}) {
      const ContactLaw law = contact_law(t_c, e, mu, t_c / n_c, spring);
      const AfterImpact l = lammps_impact(law, head_on, n_c, root / ((spring ? "spring" : "viscous") + std::to_string(n_c)));
      const LammpsPairCoefficients c = lammps_pair_coefficients(law, types[0], types[1]);
      const double m = m_eff(types[0], types[1]);
      const Oscillator r = lammps_scheme(c.k_n, c.eta_n, m, kGap0, 2.0 * head_on.v0, t_c / n_c);
      INFO((spring ? "spring" : "viscous") << ", n_c = " << n_c << ": LAMMPS t = " << l.contact_time << " s, e = "
                                          << l.restitution << "; reference t = " << r.contact_time << ", e = " << r.restitution);
      CHECK(l.contact_time == Approx(r.contact_time).epsilon(1e-6));
      CHECK(l.restitution == Approx(r.restitution).epsilon(1e-6));
    }
  const ContactLaw law = contact_law(t_c, e, mu, t_c / 1000.0, true);
  const LammpsPairCoefficients c = lammps_pair_coefficients(law, types[0], types[1]);
  const Oscillator fine = lammps_scheme(c.k_n, c.eta_n, m_eff(types[0], types[1]), kGap0, 2.0 * head_on.v0, t_c / 1000.0);
  CHECK(fine.contact_time == Approx(t_c).epsilon(0.005));
  CHECK(fine.restitution == Approx(e).epsilon(0.005));
  std::filesystem::remove_all(root);
}

// The tangential part, engine against engine: an oblique impact of a large and a small sphere,
// sticking (mu = 10: the tangential spring and dashpot decide the outcome) and sliding (mu = 0.5
// at a fast slip: the Coulomb cap does), with each tangential law, run by LAMMPS and by segflow's
// System at the same step (n_c = 100). The spin agrees within 1 % and the tangential velocity
// within 0.05 % of the slip (measured: 0.3 % and 0.006 %; the engines' known differences are the
// dashpots' time level, first order in dt, and pair granular's lever arm R - delta/2), and the
// other tangential law's outcome lies outside those bands, so a swapped law or a wrong damping
// multiplier would fail.
TEST_CASE("an oblique impact gives the same tangential outcome in LAMMPS and in segflow", "[lammps]") {
  const std::filesystem::path root = lammps_scratch("segflow_lammps_oblique_");
  if (root.empty()) return;
  const int n_c = 100;
  for (bool spring : {true, false})
    for (double friction : {10.0, 0.5}) {
      const Impact im{0.004, 0.002, 0.5, friction > 1.0 ? 0.05 : 1.0};
      const ContactLaw law = contact_law(t_c, e, friction, t_c / n_c, spring);
      const AfterImpact l = lammps_impact(law, im, n_c, root / ((spring ? "spring_mu" : "viscous_mu") + std::to_string(friction)));
      const AfterImpact s = segflow_impact(spring, friction, im, n_c);
      const AfterImpact other = segflow_impact(!spring, friction, im, n_c);
      const double slip = 2.0 * im.v_t;
      INFO((spring ? "spring" : "viscous") << ", mu = " << friction << ": LAMMPS vy " << l.vy_a << " wz " << l.wz_a
                                          << " t " << l.contact_time << "; segflow vy " << s.vy_a << " wz " << s.wz_a
                                          << " t " << s.contact_time << "; the other law vy " << other.vy_a << " wz "
                                          << other.wz_a);
      CHECK(l.wz_a == Approx(s.wz_a).epsilon(0.01));
      CHECK(l.vy_a == Approx(s.vy_a).margin(5e-4 * slip));
      CHECK(std::fabs(other.wz_a - l.wz_a) > 0.01 * std::fabs(s.wz_a));
      CHECK(std::fabs(other.vy_a - l.vy_a) > 5e-4 * slip);
      CHECK(l.contact_time == Approx(s.contact_time).epsilon(0.015));
    }
  std::filesystem::remove_all(root);
}

namespace {

// A sphere of each type resting on the floor at t = 0 and moving into it at v0, integrated by
// LAMMPS with the law's floor lines: its contact time and restitution.
std::vector<AfterImpact> lammps_on_floor(const ContactLaw& law, int n_c, const std::filesystem::path& dir) {
  const std::vector<LammpsType> types = lammps_types(0.004, 0.002, 1000.0, 0.0);
  const double v0 = 0.5, dt = t_c / n_c;
  std::filesystem::create_directories(dir);
  {
    std::ofstream in(dir / "in.floor");
    in.precision(17);
    in << "units si\natom_style sphere\natom_modify map array\nboundary p p f\ncomm_modify vel yes\n"
       << "region box block 0 0.1 0 0.1 0 0.1\ncreate_box 2 box\n"
       << "create_atoms 1 single 0.03 0.05 " << types[0].radius + kGap0 << "\n"
       << "create_atoms 2 single 0.07 0.05 " << types[1].radius + kGap0 << "\n"
       << "set atom 1 diameter " << 2.0 * types[0].radius << " density 1000\n"
       << "set atom 2 diameter " << 2.0 * types[1].radius << " density 1000\n"
       << "velocity all set 0 0 " << -v0 << "\n"
       << lammps_pair_lines(law, types) << lammps_floor_lines(law, types, 0.0)
       << "neighbor 0.001 bin\nneigh_modify delay 0 every 1 check yes\nfix 1 all nve/sphere\n"
       << "timestep " << dt << "\n"
       << "variable gap1 equal \"z[1]-" << types[0].radius << "\"\nvariable gap2 equal \"z[2]-" << types[1].radius
       << "\"\nvariable vz1 equal vz[1]\nvariable vz2 equal vz[2]\n"
       << "thermo_style custom step v_gap1 v_gap2 v_vz1 v_vz2\nthermo_modify format float %.17g\nthermo 1\n"
       << "run " << 3 * n_c << "\n";
  }
  const std::vector<std::vector<double>> rows = run_lammps(dir, "in.floor", 4);
  std::vector<double> gap1, gap2;
  double v1 = 0, v2 = 0;
  for (const auto& r : rows) {  // gap1, gap2, vz1, vz2
    gap1.push_back(r[0]);
    gap2.push_back(r[1]);
    v1 = r[2];
    v2 = r[3];
  }
  REQUIRE(gap1.size() == static_cast<std::size_t>(3 * n_c + 1));
  AfterImpact a, b;
  a.contact_time = contact_duration(gap1, dt);
  b.contact_time = contact_duration(gap2, dt);
  a.restitution = v1 / v0;
  b.restitution = v2 / v0;
  return {a, b};
}

}  // namespace

// The floor as LAMMPS walls (one fix per type, the wall's m_eff the sphere's mass): each type's
// rebound is the reference scheme's with its wall coefficients, for both tangential laws.
TEST_CASE("spheres of both types on the LAMMPS floor give the scene's t_c and e", "[lammps]") {
  const std::filesystem::path root = lammps_scratch("segflow_lammps_floor_");
  if (root.empty()) return;
  const std::vector<LammpsType> types = lammps_types(0.004, 0.002, 1000.0, 0.0);
  const double v0 = 0.5;
  for (bool spring : {true, false})
    for (int n_c : {50, 100}) {
      const ContactLaw law = contact_law(t_c, e, mu, t_c / n_c, spring);
      const std::vector<AfterImpact> f = lammps_on_floor(law, n_c, root / ((spring ? "spring" : "viscous") + std::to_string(n_c)));
      for (std::size_t k = 0; k < 2; ++k) {
        const LammpsPairCoefficients c = lammps_wall_coefficients(law, types[k]);
        const Oscillator r = lammps_scheme(c.k_n, c.eta_n, types[k].mass(), kGap0, v0, t_c / n_c);
        INFO((spring ? "spring" : "viscous") << ", n_c = " << n_c << ", type " << k + 1 << ": LAMMPS t = " << f[k].contact_time
                                            << " s, e = " << f[k].restitution << "; reference t = " << r.contact_time
                                            << ", e = " << r.restitution);
        CHECK(f[k].contact_time == Approx(r.contact_time).epsilon(1e-6));
        CHECK(f[k].restitution == Approx(r.restitution).epsilon(1e-6));
      }
    }
  std::filesystem::remove_all(root);
}

// ---- The shear cell as a LAMMPS run (dem/lammps_scene.hpp) ----

namespace {

// A small bed with one diameter per species (the LAMMPS engine's condition), short phases.
ShearCellSpec lammps_cell_spec() {
  ShearCellSpec spec = segflow::dem::testing::small_released_bed(false);
  spec.bed.spread = 0.0;
  spec.bed.length = spec.bed.width = 4.0 * spec.bed.d_l;
  spec.bed.depth = 5.0 * spec.bed.d_l;
  spec.physics.K_s = 0.08;  // the shipped scenes' gain
  spec.settle_time = 0.3;
  spec.shear_time = 1.0;
  spec.average_start = 0.4;
  spec.block_time = 0.2;
  spec.snapshot_interval = 0.5;
  return spec;
}

std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  return out;
}

std::vector<double> numbers_after(const std::string& line, const std::string& key) {
  std::istringstream in(line.substr(line.find(key) + key.size()));
  std::vector<double> v;
  double x = 0.0;
  while (in >> x) v.push_back(x);
  return v;
}

}  // namespace

TEST_CASE("LAMMPS scene: every setting of the shear cell reaches the input, read from the file", "[dem][lammps_scene]") {
  const ShearCellSpec spec = lammps_cell_spec();
  const ShearCell cell(spec);
  const System& sys = cell.system();
  const LammpsFiles f = lammps_shear_cell(cell);
  const Physics& ph = sys.physics();
  const double dt = sys.dt();
  // The time step and the phases' step counts.
  REQUIRE(lines_starting(f.input, "timestep ").size() == 1);
  CHECK(numbers_after(lines_starting(f.input, "timestep ")[0], "timestep")[0] == Approx(dt).epsilon(1e-15));
  const auto runs = lines_starting(f.input, "run ");
  REQUIRE(runs.size() == 3);  // settle; shear to the window; the window
  // step counts, exact in double
  auto steps_of = [&](double t) { return static_cast<double>(std::llround(t / dt)); };
  CHECK(numbers_after(runs[0], "run")[0] == steps_of(spec.settle_time));
  CHECK(numbers_after(runs[1], "run")[0] + numbers_after(runs[2], "run")[0] == steps_of(spec.shear_time));
  CHECK(numbers_after(runs[1], "run")[0] == steps_of(spec.average_start));
  // The spring: K_r as the bed's kappa gives it, between the species' centres along z only.
  const auto spring = lines_starting(f.input, "fix spring type1 spring couple type2 ");
  REQUIRE(spring.size() == 1);
  CHECK(spring[0].find(" NULL NULL 0.0 0.0") != std::string::npos);
  CHECK(numbers_after(spring[0], "couple type2")[0] == Approx(spec.spring_kappa * sys.total_mass() * ph.gravity / spec.bed.d_l));
  // The lid: its load P_wall L W, its mass M in the data file (the last atom, type 3).
  const auto load = lines_starting(f.input, "variable lidnet equal v_lidf-");
  REQUIRE(load.size() == 1);
  CHECK(std::stod(load[0].substr(load[0].find('-') + 1)) == Approx(ph.P_wall * sys.lid_area()).epsilon(1e-14));
  const auto atoms = lines_starting(f.data, std::to_string(sys.particles().size() + 1) + " 3 ");
  REQUIRE(atoms.size() == 1);
  {
    std::istringstream a(atoms[0]);
    double id, type, d, rho, x, y, z;
    a >> id >> type >> d >> rho >> x >> y >> z;
    CHECK(rho * kPi / 6.0 * d * d * d == Approx(ph.lid_mass).epsilon(1e-14));
    CHECK(z == sys.lid_z());
  }
  // The bed: every particle once, with its type's diameter; large first in type 1.
  std::size_t large = 0, small = 0;
  for (const auto& line : lines_starting(f.data, "")) {
    std::istringstream a(line);
    double id, type, d, rho, x, y, z;
    if (!(a >> id >> type >> d >> rho >> x >> y >> z) || line.find("atoms") != std::string::npos) continue;
    if (type == 1) { ++large; CHECK(d == Approx(spec.bed.d_l).epsilon(1e-15)); CHECK(rho == Approx(spec.bed.density)); }
    if (type == 2) { ++small; CHECK(d == Approx(spec.bed.d_l / spec.bed.size_ratio).epsilon(1e-15)); }
  }
  CHECK(large == sys.n_large());
  CHECK(small == sys.n_small());
  // Gravity, the stabilizer's gain and shear rate, the floor and the lid's walls for both types.
  CHECK(lines_starting(f.input, "fix gravity bed gravity " + std::string("9.8100000000000005 vector 0 0 -1")).size() == 1);
  const auto stab = lines_starting(f.input, "variable fstab atom ");
  REQUIRE(stab.size() == 1);
  CHECK(std::stod(stab[0].substr(stab[0].find("-(") + 2)) == Approx(ph.K_s).epsilon(1e-15));
  CHECK(stab[0].find("*mass)*(vx-v_gd*z)") != std::string::npos);  // F_x = -K (u - gammadot z)
  {  // the mass-scaled form: K_s,k = m_k / tau_s
    ShearCellSpec scaled = spec;
    scaled.physics.K_s = 0.0;
    scaled.physics.K_s_per_mass = 1.0 / 4.19e-4;
    const auto line = lines_starting(lammps_shear_cell(ShearCell(scaled)).input, "variable fstab atom ");
    REQUIRE(line.size() == 1);
    const std::string gain = line[0].substr(line[0].find("-(") + 2);
    CHECK(std::stod(gain) == 0.0);
    CHECK(std::stod(gain.substr(gain.find('+') + 1)) == Approx(1.0 / 4.19e-4).epsilon(1e-15));
  }
  const auto gd = lines_starting(f.input, "variable gd equal ");
  REQUIRE(gd.size() == 2);  // 0 while settling, gammadot while shearing
  CHECK(numbers_after(gd[0], "equal")[0] == 0.0);
  CHECK(numbers_after(gd[1], "equal")[0] == ph.shear_rate);
  CHECK(lines_starting(f.input, "fix floor").size() == 2);
  CHECK(lines_starting(f.input, "fix lidwall").size() == 2);
  CHECK(lines_starting(f.input, "fix lidmove lid move variable NULL NULL NULL v_ulid NULL NULL").size() == 1);
}

TEST_CASE("LAMMPS scene: bumpy walls' glued spheres are atoms, the lid's moving with it", "[dem][lammps_scene]") {
  ShearCellSpec spec = lammps_cell_spec();
  spec.bumpy_walls = true;
  const ShearCell cell(spec);
  const System& sys = cell.system();
  const GluedWalls& G = sys.glued_walls();
  REQUIRE(G.count() > G.n_floor);
  REQUIRE(G.n_floor > 0);
  const LammpsFiles f = lammps_shear_cell(cell);
  const std::size_t n = sys.particles().size();
  CHECK(lines_starting(f.data, std::to_string(n + 1 + G.count()) + " atoms").size() == 1);
  CHECK(lines_starting(f.data, "5 atom types").size() == 1);
  std::size_t floor = 0, lid = 0;
  for (const auto& line : lines_starting(f.data, "")) {
    std::istringstream a(line);
    double id, type, d, rho, x, y, z;
    if (!(a >> id >> type >> d >> rho >> x >> y >> z) || line.find("atoms") != std::string::npos) continue;
    if (type == 4) { ++floor; CHECK(z == 0.0); CHECK(d == Approx(2.0 * G.radius)); }
    if (type == 5) { ++lid; CHECK(z == sys.lid_z()); }
  }
  CHECK(floor == G.n_floor);
  CHECK(lid == G.count() - G.n_floor);
  // A bed sphere on a glued one: the wall's coefficients of its type (m_eff = m_k).
  const std::vector<LammpsType> types = lammps_types(spec.bed.d_l, spec.bed.d_l / spec.bed.size_ratio, spec.bed.density, 0.0);
  for (int t = 1; t <= 2; ++t)
    for (int g = 4; g <= 5; ++g) {
      const auto line = lines_starting(f.input, "pair_coeff " + std::to_string(t) + " " + std::to_string(g) + " ");
      REQUIRE(line.size() == 1);
      CHECK(numbers_after(line[0], "hooke")[0] ==
            Approx(lammps_wall_coefficients(sys.law(), types[static_cast<std::size_t>(t - 1)]).k_n).epsilon(1e-15));
    }
  // The lid's spheres move with its point mass, and their pair forces load it.
  CHECK(lines_starting(f.input, "fix gluedmove lidglued move variable v_gx v_zero v_gz v_ulid v_zero v_lidvz").size() == 2);
  CHECK(lines_starting(f.input, "variable lidf equal -(c_lidf1+c_lidf2)+c_gluedf").size() == 1);
}

TEST_CASE("LAMMPS scene: parts without a LAMMPS equivalent are refused, naming the key", "[dem][lammps_scene]") {
  auto refused = [](ShearCellSpec spec, const std::string& key) {
    const ShearCell cell(spec);
    try {
      (void)lammps_shear_cell(cell);
      FAIL("not refused: " << key);
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Matchers::Contains(key));
    }
  };
  ShearCellSpec spread = lammps_cell_spec();
  spread.bed.spread = 0.1;
  refused(spread, "dem.material.spread");
  ShearCellSpec open = lammps_cell_spec();
  open.effects.walls = false;
  refused(open, "dem.effects");
}

TEST_CASE("LAMMPS scene: the small shear cell in LAMMPS against this DEM", "[lammps]") {
  const std::filesystem::path dir = lammps_scratch("segflow_lammps_cell");
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  const ShearCellSpec spec = lammps_cell_spec();
  const ShearCell start(spec);
  const LammpsFiles f = lammps_shear_cell(start);
  std::ofstream(dir / kLammpsInput) << f.input;
  std::ofstream(dir / kLammpsData) << f.data;
  REQUIRE(std::system(lammps_shell_command(dir, 1).c_str()) == 0);
  const ShearRecord rec = read_lammps_record(dir, start);
  const ShearCellResult lmp = analyze_shear_record(spec, rec, start.bed_facts());

  ShearCell own(spec);
  own.prepare();
  const double own_prepared_lid = own.system().lid_z(), own_prepared_delta = own.system().spring().delta;
  own.shear();
  const ShearCellResult seg = own.analyze();

  // LAMMPS's spring applies segflow's law: F_res,l = -K_r Delta / N_l at every sample, with the
  // Delta LAMMPS measured (its own centres of mass).
  const double K_r = start.system().physics().K_r, N_l = static_cast<double>(start.system().n_large());
  REQUIRE(rec.t.size() == seg.t.size());
  for (std::size_t k = 0; k < rec.t.size(); ++k)
    CHECK(rec.F_res_l[k] == Approx(-K_r * rec.delta[k] / N_l).epsilon(1e-9).margin(1e-15));
  // The prepared bed (settled under the lid, spring on, no shear): the lid's height agrees, and
  // both beds are mixed. (The runs are chaotic: beyond this they are two beds, not one.)
  double prepared_delta = 1.0, prepared_lid = 0.0;
  {
    std::ifstream p(dir / "prepared.txt");
    std::string word;
    p >> word >> prepared_delta >> prepared_lid;
  }
  CHECK(prepared_lid == Approx(own_prepared_lid).epsilon(0.02));
  CHECK(std::fabs(prepared_delta) < 0.1 * spec.bed.d_l);
  CHECK(std::fabs(own_prepared_delta) < 0.1 * spec.bed.d_l);
  // Sheared: the lid's mean height agrees, and the stabilizer holds LAMMPS's core near the
  // imposed profile. The force meter's agreement is a statistical question for replica beds
  // (docs/lammps.md), not for one short run of each.
  CHECK(lmp.lid_mean == Approx(seg.lid_mean).epsilon(0.02));
  CHECK(std::fabs(lmp.quality.core_slope - 1.0) < 0.15);
  CHECK(lmp.F_hat_l > 1.0);  // the large species rises in both engines' beds (F_hat_l > 1)
  CHECK(seg.F_hat_l > 1.0);
  CHECK(lmp.snapshots.size() == seg.snapshots.size());
  std::filesystem::remove_all(dir);
}

TEST_CASE("LAMMPS scene: the run command and the timing read from a log", "[dem][lammps_scene]") {
  CHECK(lammps_shell_command("/tmp/x", 1) == "cd '/tmp/x' && lmp -in in.segflow -log log.lammps -screen none");
  const std::string mpi = lammps_shell_command("/tmp/x", 4);
  CHECK_THAT(mpi, Catch::Matchers::Contains("mpirun -np 4 lmp -in in.segflow"));
  CHECK_THAT(mpi, Catch::Matchers::Contains("OMPI_ALLOW_RUN_AS_ROOT=1"));
  const auto log = std::filesystem::temp_directory_path() / ("segflow_loop_" + std::to_string(::getpid()) + ".lammps");
  {
    std::ofstream f(log);
    f << "Loop time of 0.937335 on 1 procs for 13333 steps with 414 atoms\n\nStep Atoms\n"
      << "Loop time of 2.5 on 2 procs for 2000 steps with 4456 atoms\n\n22.1% CPU use\n";
  }
  const LammpsLoop l = last_lammps_loop(log);
  CHECK(l.seconds == 2.5);
  CHECK(l.steps == 2000);
  CHECK(l.procs == 2);
  { std::ofstream f(log); f << "ERROR: Lost atoms\n"; }
  CHECK_THROWS_WITH(last_lammps_loop(log), Catch::Matchers::Contains("Loop time"));
  std::filesystem::remove(log);
}

namespace {

struct MeanSem {
  double mean = 0.0, sem = 0.0;
};
MeanSem mean_sem(const std::vector<double>& v) {
  MeanSem m;
  for (double x : v) m.mean += x / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  m.sem = std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  return m;
}

}  // namespace

// Label "physics" as well (tests/CMakeLists.txt): four beds on each engine take a few minutes, too
// long for the sanitizer build.
TEST_CASE("LAMMPS scene: four small beds on each engine agree within the replicas' scatter", "[lammps_replicas]") {
  const std::filesystem::path dir = lammps_scratch("segflow_lammps_replicas");
  if (dir.empty()) return;
  // The bed of "the small shear cell" test, sheared longer: 1.2 s, the window from 0.4 s.
  ShearCellSpec spec = lammps_cell_spec();
  spec.shear_time = 1.2;
  spec.snapshot_interval = 0.0;
  std::vector<double> F_own, F_lmp, H_own, H_lmp, slope_own, slope_lmp, P_own, P_lmp;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    spec.bed.seed = seed;
    const std::filesystem::path d = dir / ("seed" + std::to_string(seed));
    std::filesystem::create_directories(d);
    const ShearCell start(spec);
    const LammpsFiles f = lammps_shear_cell(start);
    std::ofstream(d / kLammpsInput) << f.input;
    std::ofstream(d / kLammpsData) << f.data;
    REQUIRE(std::system(lammps_shell_command(d, 1).c_str()) == 0);
    const ShearCellResult lmp = analyze_shear_record(spec, read_lammps_record(d, start), start.bed_facts());
    ShearCell own(spec);
    own.prepare();
    own.shear();
    const ShearCellResult seg = own.analyze();
    F_own.push_back(seg.F_hat_l);
    F_lmp.push_back(lmp.F_hat_l);
    H_own.push_back(seg.lid_mean);
    H_lmp.push_back(lmp.lid_mean);
    slope_own.push_back(seg.quality.core_slope);
    slope_lmp.push_back(lmp.quality.core_slope);
    P_own.push_back(seg.core_pressure);
    P_lmp.push_back(lmp.core_pressure);
  }
  // Each engine's mean against the other's within three combined standard errors of the mean
  // (the beds' scatter). Measured on this bed as a scene (shear_cell_quick.toml with this test's
  // box, one diameter per species, its phases) through `segflow dem` on both engines
  // (scripts/compare_engines.py): F_hat_l 1.763 +- 0.088 (segflow) against 1.661 +- 0.12 (LAMMPS),
  // -0.7 sigma; the lid 21.446 against 21.397 mm, -1.3 sigma; core slopes 0.997 and 0.989.
  for (const auto& [name, a, b] : {std::tuple{"F_hat_l", F_own, F_lmp}, std::tuple{"lid height", H_own, H_lmp},
                                   std::tuple{"core slope", slope_own, slope_lmp},
                                   std::tuple{"core pressure", P_own, P_lmp}}) {
    const MeanSem x = mean_sem(a), y = mean_sem(b);
    INFO(name << ": segflow " << x.mean << " +- " << x.sem << ", LAMMPS " << y.mean << " +- " << y.sem);
    REQUIRE(x.sem > 0.0);
    REQUIRE(y.sem > 0.0);
    CHECK(std::fabs(x.mean - y.mean) < 3.0 * std::hypot(x.sem, y.sem));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("LAMMPS scene: bumpy walls in LAMMPS, the lid's glued spheres riding with the lid", "[lammps]") {
  const std::filesystem::path dir = lammps_scratch("segflow_lammps_bumpy");
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  ShearCellSpec spec = lammps_cell_spec();
  spec.bumpy_walls = true;
  spec.shear_time = 0.5;
  spec.snapshot_interval = 0.0;
  const ShearCell start(spec);
  const LammpsFiles f = lammps_shear_cell(start);
  const std::size_t n = start.system().particles().size();
  const std::string lid = std::to_string(n + 1), glued = std::to_string(n + 2 + start.system().glued_walls().n_floor);
  // After the run: one of the lid's glued spheres against the lid's point mass.
  std::ofstream(dir / kLammpsInput) << f.input << "variable gz equal z[" << glued << "]\nvariable gvx equal vx[" << glued
                                    << "]\nvariable lz equal z[" << lid << "]\nvariable lvx equal vx[" << lid << "]\n"
                                    << "variable gy equal y[" << glued << "]\n"
                                    << "print \"$(v_gz:%.17g) $(v_gvx:%.17g) $(v_lz:%.17g) $(v_lvx:%.17g) $(v_gy:%.17g)\" "
                                       "file glued.txt screen no\n";
  std::ofstream(dir / kLammpsData) << f.data;
  REQUIRE(std::system(lammps_shell_command(dir, 1).c_str()) == 0);
  double gz = 0, gvx = 0, lz = 0, lvx = 0, gy = -1;
  std::ifstream(dir / "glued.txt") >> gz >> gvx >> lz >> lvx >> gy;
  // held in y where it was glued, though the bed's contacts push on it
  CHECK(gy == Approx(start.system().glued_walls().y[start.system().glued_walls().n_floor]).margin(1e-12));
  const double U = spec.physics.shear_rate * lz;
  // U = gammadot H from the lid's height of the step before (a lag of vz dt, ~1e-6 relative here)
  CHECK(lvx == Approx(U).epsilon(1e-5));
  CHECK(gvx == Approx(U).epsilon(1e-5));
  CHECK(std::fabs(gz - lz) < 1e-6 * spec.bed.d_l);  // the lid's height of the same step
  // The prepared beds: the lids settle to the same height (measured 1.3 % apart for this bed).
  double prepared_delta = 1.0, prepared_lid = 0.0;
  {
    std::ifstream p(dir / "prepared.txt");
    std::string word;
    p >> word >> prepared_delta >> prepared_lid;
  }
  ShearCell own(spec);
  own.prepare();
  CHECK(prepared_lid == Approx(own.system().lid_z()).epsilon(0.02));
  CHECK(std::fabs(prepared_delta) < 0.1 * spec.bed.d_l);
  const ShearCellResult lmp = analyze_shear_record(spec, read_lammps_record(dir, start), start.bed_facts());
  CHECK(std::fabs(lmp.quality.core_slope - 1.0) < 0.15);
  std::filesystem::remove_all(dir);
}

TEST_CASE("LAMMPS scene: a run's output files read back as ShearCell records them", "[dem][lammps_scene]") {
  // Synthetic output of a run whose window opens between two samples: the series at every sample
  // (with the rows LAMMPS repeats or adds at a run's start), one block of bins, Delta at the start.
  ShearCellSpec spec = lammps_cell_spec();
  spec.shear_time = 0.1;
  spec.sample_interval = 0.01;
  spec.average_start = 0.035;
  spec.snapshot_interval = 0.0;
  const ShearCell cell(spec);
  const double dt = cell.system().dt(), area = cell.system().lid_area();
  const long long every = std::llround(spec.sample_interval / dt), steps = std::llround(spec.shear_time / dt);
  const long long first = 4 * every, last = 10 * every;  // the window's samples: 0.04 ... 0.10 s
  REQUIRE(std::llround(spec.average_start / dt) > 3 * every);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("segflow_lammps_read_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const double F_lid = 12.5, H = 0.02;
  {
    std::ofstream s(dir / kLammpsSeries);
    s << "# Time-averaged data for fix series\n# TimeStep v_Fl v_Fs v_delta v_lidz v_ke v_lidf v_contacts\n";
    s << "0 9 9 9 9 9 9 9\n";  // shear onset: not a sample
    for (long long k = every; k <= steps; k += every) {
      s << k << " " << -1e-3 * static_cast<double>(k / every) << " 2e-4 " << 1e-5 * static_cast<double>(k / every) << " "
        << H << " 0.5 " << F_lid << " 300\n";
      if (k == 3 * every) s << k << " 7 7 7 7 7 7 7\n";  // a run's repeated first row: the first one counts
    }
  }
  std::ofstream(dir / "delta_at_start.txt") << "3.5e-5\n";
  const std::size_t chunks = 20;
  const double count = 4.0, vx_sum = 0.1, vol = 2e-7, vol_l = 1e-7, w = 0.05;
  {
    std::ofstream p(dir / kLammpsProfiles);
    p << "# Chunk-averaged data for fix profiles and group bed\n# Timestep Number-of-chunks Total-count\n"
      << "# Chunk Coord1 Ncount vx v_vol v_voll v_w\n" << last << " " << chunks << " 80\n";
    for (std::size_t b = 0; b < chunks; ++b)
      p << b + 1 << " " << (static_cast<double>(b) + 0.5) * spec.profile_bin << " " << count << " " << vx_sum << " " << vol << " " << vol_l << " "
        << w << "\n";
  }
  const ShearRecord rec = read_lammps_record(dir, cell);
  REQUIRE(rec.t.size() == static_cast<std::size_t>(steps / every));
  CHECK(rec.t.front() == Approx(spec.sample_interval));
  CHECK(rec.t.back() == Approx(spec.shear_time));
  CHECK(rec.F_res_l[2] == Approx(-3e-3));  // the first row of step 3 every, not the repeat
  CHECK(rec.touching_sum == 150 * static_cast<std::int64_t>(rec.t.size()));
  CHECK(rec.delta_at_start == 3.5e-5);
  // The window's samples and ShearCell's bins: ceil(1.2 H / bin) of them, sums over the samples.
  const double S = static_cast<double>((last - first) / every + 1);
  REQUIRE(rec.profile_samples == 7);
  const auto nb = static_cast<std::size_t>(std::ceil(1.2 * H / spec.profile_bin));
  REQUIRE(rec.bin_n.size() == nb);
  CHECK(rec.bin_n[0] == Approx(S * count));
  CHECK(rec.bin_u[3] == Approx(S * vx_sum));
  CHECK(rec.bin_vol_l[nb - 1] == Approx(S * vol_l));
  // sigma_zz at bin b: the lid's force plus the weight of the bins above and half its own, per area
  for (std::size_t b = 0; b < nb; ++b)
    CHECK(rec.bin_sigma[b] / S == Approx(F_lid / area + (static_cast<double>(nb - 1 - b) + 0.5) * w / area));
  // An unfinished run's series is refused, naming the file.
  {
    std::ofstream s(dir / kLammpsSeries);
    s << every << " 0 0 0 0.02 0 1 0\n";
  }
  CHECK_THROWS_WITH(read_lammps_record(dir, cell), Catch::Matchers::Contains(kLammpsSeries));
  std::filesystem::remove_all(dir);
}

TEST_CASE("LAMMPS scene: the window opening at shear onset", "[dem][lammps_scene]") {
  ShearCellSpec spec = lammps_cell_spec();
  spec.average_start = 0.0;
  const ShearCell cell(spec);
  const LammpsFiles f = lammps_shear_cell(cell);
  const double dt = cell.system().dt();
  const long long every = std::llround(spec.sample_interval / dt), steps = std::llround(spec.shear_time / dt);
  // ShearCell samples from k = every on: so do the profiles (LAMMPS refuses Nrepeat Nevery > Nfreq)
  const auto prof = lines_starting(f.input, "fix profiles bed ave/chunk ");
  REQUIRE(prof.size() == 1);
  const std::vector<double> v = numbers_after(prof[0], "ave/chunk");
  REQUIRE(v.size() >= 3);
  CHECK(v[0] == static_cast<double>(every));
  CHECK(v[1] == static_cast<double>(steps / every));
  CHECK(v[2] == static_cast<double>(steps / every * every));
  CHECK(v[1] * v[0] <= v[2]);
}

TEST_CASE("ShearCell: a window opening at shear onset records Delta there", "[dem][lammps_scene]") {
  ShearCellSpec spec = lammps_cell_spec();
  spec.settle_time = 0.02;
  spec.shear_time = 0.02;
  spec.average_start = 0.0;
  spec.block_time = 0.01;
  spec.snapshot_interval = 0.0;
  ShearCell cell(spec);
  cell.prepare();
  const double onset = cell.system().spring().delta;
  cell.shear();
  const ShearCellResult r = cell.analyze();
  CHECK(r.quality.delta_at_start == onset);
  CHECK(r.quality.delta_ok == (std::fabs(onset) <= 0.1 * spec.bed.d_l));
  CHECK(r.stats_l.n == r.t.size());  // every sample is in the window
}
