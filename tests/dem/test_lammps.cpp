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

namespace {

bool have_lmp() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }

// A large and a small sphere touching at t = 0, approaching head-on at 2 v0, integrated by LAMMPS
// with the law's pair lines at dt = t_c / n_c; contact time from the interpolated sign change of
// the gap, restitution from the separation speed after the contact.
Oscillator lammps_head_on(const ContactLaw& law, int n_c, const std::filesystem::path& dir) {
  const double d_l = 0.004, d_s = 0.002, v0 = 0.5;
  const std::vector<LammpsType> types = lammps_types(d_l, d_s, 1000.0, 0.0);
  std::filesystem::create_directories(dir);
  const double dt = t_c / n_c;
  {
    std::ofstream in(dir / "in.two_spheres");
    in.precision(17);
    in << "units si\natom_style sphere\natom_modify map array\nboundary p p p\ncomm_modify vel yes\n"
       << "region box block 0 0.1 0 0.1 0 0.1\ncreate_box 2 box\n"
       << "create_atoms 1 single 0.05 0.05 0.05\n"
       << "create_atoms 2 single " << 0.05 + 0.5 * (d_l + d_s) << " 0.05 0.05\n"
       << "set atom 1 diameter " << d_l << " density 1000\n"
       << "set atom 2 diameter " << d_s << " density 1000\n"
       << "group a id 1\ngroup b id 2\nvelocity a set " << v0 << " 0 0\nvelocity b set " << -v0 << " 0 0\n"
       << lammps_pair_lines(law, types)
       << "neighbor 0.001 bin\nneigh_modify delay 0 every 1 check yes\nfix 1 all nve/sphere\n"
       << "timestep " << dt << "\n"
       << "variable gap equal \"x[2]-x[1]-" << 0.5 * (d_l + d_s) << "\"\n"
       << "variable v1 equal vx[1]\nvariable v2 equal vx[2]\n"
       << "thermo_style custom step v_gap v_v1 v_v2\nthermo_modify format float %.17g\nthermo 1\n"
       << "run " << 3 * n_c << "\n";
  }
  const std::string cmd = "cd '" + dir.string() + "' && lmp -in in.two_spheres -log log.lammps -screen none";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream log(dir / "log.lammps");
  std::string line;
  while (std::getline(log, line) && line.find("Step v_gap") == std::string::npos) {
  }
  std::vector<double> gap, v1, v2;
  long step = 0;
  double g = 0, a = 0, b = 0;
  while (std::getline(log, line) && std::sscanf(line.c_str(), "%ld %lf %lf %lf", &step, &g, &a, &b) == 4) {
    gap.push_back(g);
    v1.push_back(a);
    v2.push_back(b);
  }
  REQUIRE(gap.size() == static_cast<std::size_t>(3 * n_c + 1));
  for (std::size_t k = 1; k < gap.size(); ++k)
    if (gap[k - 1] < 0.0 && gap[k] >= 0.0) {
      const double t0 = static_cast<double>(k - 1) * dt, t1 = static_cast<double>(k) * dt;
      const double t = t0 + (t1 - t0) * gap[k - 1] / (gap[k - 1] - gap[k]);
      return {t, (v2.back() - v1.back()) / (2.0 * v0)};
    }
  FAIL("the spheres never separated in LAMMPS");
  return {0.0, 0.0};
}

}  // namespace

// LAMMPS evaluates the dashpots with v(n+1/2) where segflow uses the predicted v*(n+1): a lag of
// dt/2 that stiffens the contact by 1 + eta_n dt / (2 m_eff), so its t_c and e carry a first-order
// error in dt. The pair lines are right when those errors shrink in proportion to dt (halve from
// n_c = 50 to 100) and are within 1.5 % at n_c = 100.
TEST_CASE("two spheres colliding in LAMMPS through the pair lines give the scene's t_c and e", "[lammps]") {
  if (!have_lmp()) {
    std::cout << "SKIPPED: lmp not found (Debian: apt-get install lammps)" << std::endl;
    WARN("SKIPPED: lmp not found (Debian: apt-get install lammps)");
    return;
  }
  const std::filesystem::path root = std::filesystem::temp_directory_path() / ("segflow_lammps_" + std::to_string(::getpid()));
  for (bool spring : {true, false}) {
    const ContactLaw law = contact_law(t_c, e, mu, t_c / 50.0, spring);
    const Oscillator c50 = lammps_head_on(law, 50, root / (spring ? "spring50" : "viscous50"));
    const Oscillator c100 = lammps_head_on(law, 100, root / (spring ? "spring100" : "viscous100"));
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
