// The contact law of a scene (contact.hpp) written as LAMMPS's pair_style granular coefficients,
// one pair_coeff line for each pair of atom types (docs/lammps.md). The first piece of the LAMMPS
// engine: LAMMPS then integrates the same law the CPU and CUDA backends do.
//
// For a pair of types I, J with masses m_I, m_J (m_eff = m_I m_J / (m_I + m_J)) the law's per-unit-mass
// constants (ContactLaw) become the pair's SI coefficients exactly as the kernels scale them:
//   s = sqrt(m_ref / m_eff) under same_stiffness, 1 under same_collision_time
//   k_n = s^2 a_n m_eff,   eta_n = s b_n m_eff,   k_t = s^2 a_t m_eff,   x_t = b_t / b_n
//   pair_coeff I J hooke k_n eta_n tangential linear_history k_t x_t mu damping velocity
// ("linear_nohistory x_t mu" for the viscous law, whose k_t is 0). "damping velocity" takes eta_n
// as given (LAMMPS's eta_n = eta_n0), so one line per type pair is exact when every sphere of a type
// has one diameter; a bed with a diameter spread has a different m_eff for every pair, which pair
// coefficients cannot carry, and is refused (lammps_types()).
//
// Where LAMMPS's integration differs in detail (measured in tests/dem/test_lammps.cpp, stated in
// docs/lammps.md): its velocity Verlet evaluates the dashpots with the half-step velocities
// v(n+1/2), where segflow uses the predicted v*(n+1) (contact.hpp), a lag first order in dt; and
// pair granular applies the tangential force at the overlap's centre, lever arm R - delta/2, where
// segflow uses R.
#pragma once

#include <string>
#include <vector>

#include "dem/contact.hpp"

namespace segflow::dem {

// One LAMMPS atom type: every sphere of it has this radius and density.
struct LammpsType {
  double radius = 0.0;   // [m]
  double density = 0.0;  // [kg/m^3]
  double mass() const;
};

// The coefficients of one type pair, in SI (LAMMPS's "units si").
struct LammpsPairCoefficients {
  double k_n = 0.0, eta_n = 0.0, k_t = 0.0, x_t = 0.0, mu = 0.0;
  bool history = true;  // linear_history (a tangential spring) or linear_nohistory (viscous)
};

// The granular model's arguments ("hooke ... damping velocity"), as pair_coeff, fix wall/gran and
// fix wall/gran/region all take them.
std::string lammps_model_arguments(const LammpsPairCoefficients& c);

LammpsPairCoefficients lammps_pair_coefficients(const ContactLaw& law, const LammpsType& a, const LammpsType& b);

// The coefficients of a type's contact with a flat wall (m_eff: the sphere's mass).
LammpsPairCoefficients lammps_wall_coefficients(const ContactLaw& law, const LammpsType& t);

// "pair_style granular" and one pair_coeff line for every I <= J (types numbered from 1 in the
// order given), numbers written to round-trip a double.
std::string lammps_pair_lines(const ContactLaw& law, const std::vector<LammpsType>& types);

// The floor at z = z_floor for every type: a group per type and one fix wall/gran granular each,
// since the wall's coefficients follow the sphere's mass (the box must not be periodic in z). The
// groups are static: write these lines after the atoms exist.
std::string lammps_floor_lines(const ContactLaw& law, const std::vector<LammpsType>& types, double z_floor);

// The atom types of a bidisperse bed (large, then small), or std::invalid_argument naming
// dem.material.spread when the diameters spread (allowed: 0 for the LAMMPS engine).
std::vector<LammpsType> lammps_types(double d_l, double d_s, double density, double spread);

}  // namespace segflow::dem
