// Prescribed kinematics and transport coefficients (physics.md section 4), sampled on the grid.
//
//   shear_layer     uniform shear gammadot in a column of depth h (the DEM shear cell), 1D
//   chute_periodic  fully developed inclined chute, Bagnold profile u = u_s [1 - (1 - z/h)^{3/2}],
//                   gammadot = (3/2)(u_s/h)(1 - z/h)^{1/2} (zero at the free surface), 1D in depth
//   chute_2d        the same profile, steady x-z flow from a mixed inflow at x = 0 to an outflow at
//                   x = L; the velocity vanishes at the base and the residence time diverges there
//   heap_2d         bounded heap (Fan et al., JFM 2013): flowing layer -delta < z < 0 with
//                   u = (q(x)/delta) k/(1 - e^{-k}) e^{k z/delta}, q(x) = q0 (1 - x/L),
//                   gammadot = du/dz, w from discrete continuity (w = 0 at the free surface, the
//                   layer deposits through its base); gammadot -> 0 at the end wall and with depth
//   tumbler_2d      quasi-2D drum of radius R rotating at omega (counterclockwise), filled to an area
//                   fraction f <= 1/2, in axes along (x, |x| < L) and normal to (z) its flat free
//                   surface z = h_s (drum centre at the origin, L^2 = R^2 - h_s^2). Below a thin
//                   flowing layer the bed turns as a solid body, psi_bed = -omega (x^2 + z^2) / 2.
//                   In the layer h_s - delta(x) < z < h_s the streamwise velocity falls linearly
//                   from the surface to the layer's base at one shear rate gammadot (the
//                   constant-shear-rate layer of Khakhar et al., Phys. Fluids 9, 31, 1997):
//                     psi = psi_s + (psi_bed(x, h_s - delta) - psi_s)(2 s - s^2),  s = (h_s - z)/delta,
//                   psi_s = -omega R^2 / 2 (the wall's streamline, which the surface's ends touch).
//                   The layer carries what the bed feeds it, gammadot delta^2 / 2 = psi_bed - psi_s:
//                     (gammadot + omega) delta^2 - 2 omega h_s delta - omega (L^2 - x^2) = 0,
//                   and gammadot follows from the layer's thickness delta_0 at x = 0. Velocities on
//                   faces are differences of psi on cell corners, so every cell is divergence free
//                   exactly; corners touching a cell outside the drum take psi_s, so no face of the
//                   domain's staircase boundary carries flow. Segregation and diffusion act in the
//                   layer only (the bed is not sheared). f = 1: a full drum turning as a solid body
//                   (no surface, no layer, nothing segregates).
// Transport:
//   drag  constant       K [m/s]
//         shear_rate     K = kappa gammadot                         (kappa [m])
//         lueptow        K = S gammadot / (F_l0 - 1), S = a d_s ln R, a = 0.26: the Lueptow-group
//                        velocity w_l = S gammadot c_s for the linear closure, and the same
//                        large-intruder velocity for every other closure
//         mu_I           Stokes-like drag with the mu(I) rheology (Duan et al., JFM 2025):
//                        K = rho g d_l^2 gammadot / (6 c_d mu(I) p), c_d = 2 - 7 e^{-2.6 R} + 0.57 I R,
//                        mu(I) = mu_s + (mu_2 - mu_s) / (I_c / I + 1), I = gammadot d_bar / sqrt(p / rho),
//                        mu_s = 0.364, mu_2 = 0.772, I_c = 0.434; p = P_top + rho phi g (h - z), the
//                        lithostatic pressure below an overburden P_top. At a free surface p -> 0 and
//                        the formula diverges; p is floored at the weight of one large-grain layer,
//                        rho phi g d_l, where a continuum pressure stops meaning anything.
//         measured       the same Stokes-like form with c_d(c_l, I) measured in the DEM by the species
//                        drive (closures/drag.hpp), evaluated at the mean concentration and the local I
//   diffusion            D = b gammadot d_bar^2, b = 0.042, d_bar = c_l d_l + c_s d_s at the mean
//                        concentration; or a constant D [m^2/s]
#pragma once

#include <string>
#include <vector>

#include "closures/drag.hpp"
#include "continuum/problem.hpp"

namespace segflow::continuum {

enum class Kinematics { shear_layer, chute_periodic, chute_2d, heap_2d, tumbler_2d };
const char* kinematics_name(Kinematics k);
Kinematics kinematics_from_name(const std::string& s);
bool is_two_dimensional(Kinematics k);

enum class Drag { constant, shear_rate, lueptow, mu_I, measured };
Drag drag_from_name(const std::string& s);

struct FlowSpec {
  Kinematics kinematics = Kinematics::shear_layer;
  std::vector<Term> terms = {Term::segregation, Term::diffusion};
  int nx = 1, nz = 200;
  double depth = 0.048;      // [m] h (heap: flowing-layer thickness delta)
  double length = 1.0;       // [m] L (2D)
  double shear_rate = 10.0;  // [1/s] shear layer: uniform; chute: u_s / h
  double heap_q0 = 2e-3;     // [m^2/s] heap inflow per unit width
  double heap_k = 2.3;       // [-] exponential decay of u with depth (u falls to 10 % at z = -delta)
  double drum_radius = 0.1;      // [m] tumbler R
  double drum_fill = 0.5;        // [-] tumbler: filled area fraction, in [0.1, 0.5] or 1
  double rotation_rate = 1.0;    // [rad/s] tumbler omega (counterclockwise)
  double layer_thickness = 0.01; // [m] tumbler: flowing-layer thickness delta_0 at the surface's middle
  double d_l = 4e-3;         // [m]
  double size_ratio = 2.0;   // R
  double c_mean = 0.5;       // mean (1D) or inflow (2D) large-species concentration
  Drag drag = Drag::lueptow;
  double K = 1e-3;           // [m/s] constant drag
  double kappa = 1e-4;       // [m]   K = kappa gammadot
  double density = 1000.0;         // [kg/m^3] grain density rho (mu_I drag)
  double solid_fraction = 0.6;     // [-] phi of the lithostatic pressure (mu_I drag)
  double top_pressure = 0.0;       // [Pa] overburden on the layer (shear layer under a lid)
  double gravity = 9.81;           // [m/s^2]
  bool diffusion_from_shear = true;  // false: constant D below
  double D = 1e-6;           // [m^2/s]
  // A measured D(z) instead (both empty: none): piecewise linear through (D_z_at[k], D_z[k]),
  // constant beyond the ends. Acts where a depth-constant D would.
  std::vector<double> D_z_at, D_z;   // [m], [m^2/s]
  closures::DragClosure measured_drag;  // Drag::measured
  double lueptow_coefficient = 0.26;     // a of S = a d_s ln R
  double diffusion_coefficient = 0.042;  // b of D = b gammadot d_bar^2
};

// Face and cell fields for `spec`, with the closure's intruder limit for the lueptow drag.
Physics build_physics(const FlowSpec& spec, const closures::Closure& closure);

// d_bar = c_mean d_l + (1 - c_mean) d_s: the mean diameter the diffusivity and mu(I) use [m].
double mean_diameter(const FlowSpec& spec);

// The mu(I) drag coefficient K [m/s] at shear rate gammadot [1/s] and pressure p [Pa].
double mu_I_drag(const FlowSpec& spec, double gammadot, double p);

enum class InitialState { uniform, large_bottom, large_top };
InitialState initial_from_name(const std::string& s);
// Uniform c_mean, or pure layers with the same mean (large below or above).
std::vector<double> initial_field(const Grid& g, InitialState s, double c_mean);
// The same on the domain's active cells; inactive ones hold 0.
std::vector<double> initial_field(const Physics& p, InitialState s, double c_mean);

// The tumbler's free-surface height h_s for a filled area fraction f in (0, 1) (drum centre at 0).
double tumbler_surface_height(double radius, double fill);
// Its layer thickness delta(x) and shear rate (see tumbler_2d above).
struct TumblerLayer {
  double radius, surface, half_length, omega, shear_rate;
  double thickness(double x) const;
};
TumblerLayer tumbler_layer(const FlowSpec& spec);

// Intensity of segregation S = sqrt(<(c - <c>)^2> / (<c>(1 - <c>))), <.> a weighted mean: 0
// mixed, 1 fully segregated (the variance over that of a fully segregated mixture of the same
// mean); 0 without weight or at <c> = 0 or 1. Every index below is this one with its weights.
double weighted_segregation_index(const std::vector<double>& weight, const std::vector<double>& c);
// Of a column, every cell alike; for 2D fields, per column (a function of x).
double segregation_index(const double* c, int n);
std::vector<double> segregation_index_by_column(const Grid& g, const std::vector<double>& c);
// Of the material leaving an open domain (x outflow, and the heap's deposit through the layer
// base), each outflow face weighted by its volume flux; 0 for a closed domain.
double outflow_segregation_index(const Physics& p, const std::vector<double>& c);
// Over the active cells of the whole domain (a closed 2D domain such as the tumbler).
double domain_segregation_index(const Physics& p, const std::vector<double>& c);

}  // namespace segflow::continuum
