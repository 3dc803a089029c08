#include "dem/lammps_contact.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace segflow::dem {

double LammpsType::mass() const {
  const double pi = 3.14159265358979323846;
  return density * 4.0 / 3.0 * pi * radius * radius * radius;
}

namespace {

// The law's coefficients for a contact of effective mass m_eff.
LammpsPairCoefficients coefficients(const ContactLaw& law, double m_eff) {
  // the kernels' per-pair scale (contact_force): s^2 on the springs, s on the dashpots
  const double s2 = law.m_ref > 0.0 ? law.m_ref / m_eff : 1.0;
  const double s1 = std::sqrt(s2);
  LammpsPairCoefficients c;
  c.k_n = s2 * law.a_n * m_eff;
  c.eta_n = s1 * law.b_n * m_eff;
  c.k_t = s2 * law.a_t * m_eff;
  c.x_t = law.b_n > 0.0 ? law.b_t / law.b_n : 0.0;
  c.mu = law.mu;
  c.history = law.a_t > 0.0;
  return c;
}

}  // namespace

std::string lammps_model_arguments(const LammpsPairCoefficients& c) {
  char text[384];
  if (c.history)
    std::snprintf(text, sizeof text, "hooke %.17g %.17g tangential linear_history %.17g %.17g %.17g damping velocity",
                  c.k_n, c.eta_n, c.k_t, c.x_t, c.mu);
  else
    std::snprintf(text, sizeof text, "hooke %.17g %.17g tangential linear_nohistory %.17g %.17g damping velocity", c.k_n,
                  c.eta_n, c.x_t, c.mu);
  return text;
}

LammpsPairCoefficients lammps_pair_coefficients(const ContactLaw& law, const LammpsType& a, const LammpsType& b) {
  const double m_a = a.mass(), m_b = b.mass();
  return coefficients(law, m_a * m_b / (m_a + m_b));
}

// A flat wall is a partner of infinite mass: m_eff is the sphere's own (as the CPU's walls take it).
LammpsPairCoefficients lammps_wall_coefficients(const ContactLaw& law, const LammpsType& t) {
  return coefficients(law, t.mass());
}

std::string lammps_pair_lines(const ContactLaw& law, const std::vector<LammpsType>& types) {
  std::string out = "pair_style granular\n";
  for (std::size_t i = 0; i < types.size(); ++i)
    for (std::size_t j = i; j < types.size(); ++j)
      out += "pair_coeff " + std::to_string(i + 1) + " " + std::to_string(j + 1) + " " +
             lammps_model_arguments(lammps_pair_coefficients(law, types[i], types[j])) + "\n";
  return out;
}

std::string lammps_floor_lines(const ContactLaw& law, const std::vector<LammpsType>& types, double z_floor) {
  std::string out;
  char z[32];
  std::snprintf(z, sizeof z, "%.17g", z_floor);
  for (std::size_t i = 0; i < types.size(); ++i) {
    const std::string t = std::to_string(i + 1);
    out += "group type" + t + " type " + t + "\n";
    out += "fix floor" + t + " type" + t + " wall/gran granular " + lammps_model_arguments(lammps_wall_coefficients(law, types[i])) +
           " zplane " + z + " NULL\n";
  }
  return out;
}

std::vector<LammpsType> lammps_types(double d_l, double d_s, double density, double spread) {
  if (spread != 0.0)
    throw std::invalid_argument(
        "dem.material.spread = " + std::to_string(spread) +
        ": the LAMMPS engine needs one diameter per species (allowed: 0); its pair coefficients are per "
        "type pair, and a spread gives every pair its own effective mass");
  return {LammpsType{0.5 * d_l, density}, LammpsType{0.5 * d_s, density}};
}

}  // namespace segflow::dem
