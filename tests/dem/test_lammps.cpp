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
#include <vector>

#include <unistd.h>

#include "dem/lammps_contact.hpp"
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
    double k_n = 0, eta = 0;
    const std::string head = "fix floor" + t + " type" + t + " wall/gran granular hooke %lf %lf tangential";
    REQUIRE(std::sscanf(fix.c_str(), head.c_str(), &k_n, &eta) == 2);
    CHECK(fix.substr(fix.size() - 14) == " zplane 0 NULL");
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
  if (std::system("command -v lmp > /dev/null 2>&1") != 0) {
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

// Interpolated time at which the gap turns positive between steps k - 1 and k.
double parting_time(const std::vector<double>& gap, double dt) {
  for (std::size_t k = 1; k < gap.size(); ++k)
    if (gap[k - 1] < 0.0 && gap[k] >= 0.0)
      return dt * (static_cast<double>(k - 1) + gap[k - 1] / (gap[k - 1] - gap[k]));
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
       << "create_atoms 2 single " << 0.05 + touch << " 0.05 0.05\n"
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
  out.contact_time = parting_time(gap, dt);
  REQUIRE(out.contact_time > 0.0);
  return out;
}

// The same impact in segflow's own DEM (System), with the same law and step.
AfterImpact segflow_impact(bool spring, double friction, const Impact& im, int n_c) {
  Particles p;
  p.add(0.05, 0.05, 0.05, im.d_a, 1000.0, kLarge);
  p.add(0.05 + 0.5 * (im.d_a + im.d_b), 0.05, 0.05, im.d_b, 1000.0, kSmall);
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
  out.contact_time = parting_time(gap, dt);
  out.restitution = (q.vx[b] - q.vx[a]) / (2.0 * im.v0);
  out.vy_a = q.vy[a];
  out.wz_a = q.wz[a];
  return out;
}

}  // namespace

// LAMMPS evaluates the dashpots with v(n+1/2) where segflow uses the predicted v*(n+1): a lag of
// dt/2 that stiffens the contact by 1 + eta_n dt / (2 m_eff), so its t_c and e carry a first-order
// error in dt. The pair lines are right when those errors shrink in proportion to dt (halve from
// n_c = 50 to 100) and are within 1.5 % at n_c = 100.
TEST_CASE("two spheres colliding in LAMMPS through the pair lines give the scene's t_c and e", "[lammps]") {
  const std::filesystem::path root = lammps_scratch("segflow_lammps_");
  if (root.empty()) return;
  const Impact head_on{0.004, 0.002, 0.5, 0.0};
  for (bool spring : {true, false}) {
    const ContactLaw law = contact_law(t_c, e, mu, t_c / 50.0, spring);
    const AfterImpact c50 = lammps_impact(law, head_on, 50, root / (spring ? "spring50" : "viscous50"));
    const AfterImpact c100 = lammps_impact(law, head_on, 100, root / (spring ? "spring100" : "viscous100"));
    INFO((spring ? "spring" : "viscous") << ": n_c = 50: t = " << c50.contact_time << " s, e = " << c50.restitution
                                        << "; n_c = 100: t = " << c100.contact_time << " s, e = " << c100.restitution);
    CHECK(c100.contact_time == Approx(t_c).epsilon(0.015));
    CHECK(c100.restitution == Approx(e).epsilon(0.015));
    const double rt = std::fabs(c50.contact_time - t_c) / std::fabs(c100.contact_time - t_c);
    const double re = std::fabs(c50.restitution - e) / std::fabs(c100.restitution - e);
    CHECK(rt == Approx(2.0).margin(0.3));
    CHECK(re == Approx(2.0).margin(0.3));
  }
  std::filesystem::remove_all(root);
}

// The tangential part, engine against engine: an oblique impact of a large and a small sphere,
// sticking (mu = 10: the tangential spring and dashpot decide the outcome) and sliding (mu = 0.5
// at a fast slip: the Coulomb cap does), with each tangential law, run by LAMMPS and by segflow's
// System at the same step (n_c = 100). The spin and the tangential velocity after the impact agree
// within 2 % of the initial slip: the engines' known differences (the dashpots' time level, first
// order in dt, and pair granular's lever arm R - delta/2) are below that.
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
      const double w_scale = im.v_t / (0.5 * im.d_a);
      INFO((spring ? "spring" : "viscous") << ", mu = " << friction << ": LAMMPS vy " << l.vy_a << " wz " << l.wz_a
                                          << " t " << l.contact_time << "; segflow vy " << s.vy_a << " wz " << s.wz_a
                                          << " t " << s.contact_time);
      CHECK(l.vy_a == Approx(s.vy_a).margin(0.02 * im.v_t));
      CHECK(l.wz_a == Approx(s.wz_a).margin(0.02 * w_scale));
      CHECK(std::fabs(s.wz_a) > 0.1 * w_scale);  // the impact did spin the sphere: a tangential force acted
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
       << "create_atoms 1 single 0.03 0.05 " << types[0].radius << "\n"
       << "create_atoms 2 single 0.07 0.05 " << types[1].radius << "\n"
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
  a.contact_time = parting_time(gap1, dt);
  b.contact_time = parting_time(gap2, dt);
  a.restitution = v1 / v0;
  b.restitution = v2 / v0;
  return {a, b};
}

}  // namespace

// The floor as LAMMPS walls (one fix per type, the wall's m_eff the sphere's mass): both types
// converge on t_c and e at first order in dt. The wall's lag in e is larger than the pairs'
// (measured at n_c = 100: -1.96 % against -0.35 %), so e is held to 2.5 % there; that the errors
// halve with dt is what shows the coefficients right.
TEST_CASE("spheres of both types on the LAMMPS floor give the scene's t_c and e", "[lammps]") {
  const std::filesystem::path root = lammps_scratch("segflow_lammps_floor_");
  if (root.empty()) return;
  const ContactLaw law = contact_law(t_c, e, mu, t_c / 50.0, true);
  const std::vector<AfterImpact> f50 = lammps_on_floor(law, 50, root / "n50");
  const std::vector<AfterImpact> f100 = lammps_on_floor(law, 100, root / "n100");
  for (std::size_t k = 0; k < 2; ++k) {
    INFO("type " << k + 1 << ": n_c = 50: t = " << f50[k].contact_time << " s, e = " << f50[k].restitution
                 << "; n_c = 100: t = " << f100[k].contact_time << " s, e = " << f100[k].restitution);
    CHECK(f100[k].contact_time == Approx(t_c).epsilon(0.015));
    CHECK(f100[k].restitution == Approx(e).epsilon(0.025));
    CHECK(std::fabs(f50[k].contact_time - t_c) / std::fabs(f100[k].contact_time - t_c) == Approx(2.0).margin(0.3));
    CHECK(std::fabs(f50[k].restitution - e) / std::fabs(f100[k].restitution - e) == Approx(2.0).margin(0.3));
  }
  std::filesystem::remove_all(root);
}
