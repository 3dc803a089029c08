#include "dem/lammps_contact.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace segflow::dem {

double LammpsType::mass() const {
  const double pi = 3.14159265358979323846;
  return density * 4.0 / 3.0 * pi * radius * radius * radius;
}

LammpsPairCoefficients lammps_pair_coefficients(const ContactLaw& law, const LammpsType& a, const LammpsType& b) {
  const double m_a = a.mass(), m_b = b.mass();
  const double m_eff = m_a * m_b / (m_a + m_b);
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

std::string lammps_pair_lines(const ContactLaw& law, const std::vector<LammpsType>& types) {
  std::string out = "pair_style granular\n";
  char line[512];
  for (std::size_t i = 0; i < types.size(); ++i)
    for (std::size_t j = i; j < types.size(); ++j) {
      const LammpsPairCoefficients c = lammps_pair_coefficients(law, types[i], types[j]);
      if (c.history)
        std::snprintf(line, sizeof line,
                      "pair_coeff %zu %zu hooke %.17g %.17g tangential linear_history %.17g %.17g %.17g damping velocity\n",
                      i + 1, j + 1, c.k_n, c.eta_n, c.k_t, c.x_t, c.mu);
      else
        std::snprintf(line, sizeof line,
                      "pair_coeff %zu %zu hooke %.17g %.17g tangential linear_nohistory %.17g %.17g damping velocity\n",
                      i + 1, j + 1, c.k_n, c.eta_n, c.x_t, c.mu);
      out += line;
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
