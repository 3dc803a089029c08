#include "app/continuum_setup.hpp"

#include <algorithm>
#include <cmath>

namespace segflow::app {

using namespace continuum;

ContinuumSetup continuum_from_scene(const io::Scene& s) {
  ContinuumSetup out;
  FlowSpec& f = out.flow;
  f.kinematics = kinematics_from_name(s.string("continuum.kinematics"));
  f.terms.clear();
  for (const std::string& t : s.string_list("continuum.terms"))
    f.terms.push_back(t == "advection" ? Term::advection : t == "segregation" ? Term::segregation : Term::diffusion);
  const bool two_d = is_two_dimensional(f.kinematics);
  const bool advection = s.string_list("continuum.terms").end() !=
                         std::find(s.string_list("continuum.terms").begin(), s.string_list("continuum.terms").end(), "advection");
  if (two_d && !advection)
    throw s.error("continuum.terms", "a 2D flow (" + s.string("continuum.kinematics") + ") needs \"advection\" listed");
  if (!two_d && advection)
    throw s.error("continuum.terms", "\"advection\" does nothing in a 1D depth problem (" + s.string("continuum.kinematics") +
                                         "): the flow is uniform along x; remove it");
  f.nz = static_cast<int>(s.integer("continuum.solver.cells_z"));
  f.nx = two_d ? static_cast<int>(s.integer("continuum.solver.cells_x")) : 1;
  f.depth = s.real("continuum.depth");
  f.length = s.real("continuum.length");
  f.shear_rate = s.real("continuum.shear_rate");
  f.heap_q0 = s.real("continuum.heap_inflow");
  f.heap_k = s.real("continuum.heap_decay");
  f.drum_radius = s.real("continuum.drum_radius");
  f.drum_fill = s.real("continuum.drum_fill");
  f.rotation_rate = s.real("continuum.rotation_rate");
  f.layer_thickness = s.real("continuum.layer_thickness");
  if (f.kinematics == Kinematics::tumbler_2d) {
    if (f.drum_fill > 0.5 && f.drum_fill < 1.0)
      throw s.error("continuum.drum_fill", "allowed: 0.1-0.5 (a flowing layer on a flat surface) or 1 (a full drum); "
                                           "above one half the layer would meet the wall below the surface");
    if (f.drum_fill < 1.0) {
      const double L = std::sqrt(std::max(0.0, f.drum_radius * f.drum_radius -
                                                   std::pow(tumbler_surface_height(f.drum_radius, f.drum_fill), 2)));
      if (!(f.layer_thickness < 0.5 * L))
        throw s.error("continuum.layer_thickness", "must be below half the free surface's half-length (" +
                                                       std::to_string(0.5 * L) + " m): the flowing layer is thin");
      if (f.layer_thickness < 2.0 * f.d_l)
        throw s.error("continuum.layer_thickness", "is thinner than two large grains (continuum.d_l = " +
                                                       std::to_string(f.d_l) + " m): no continuum layer");
    }
  }
  f.d_l = s.real("continuum.d_l");
  f.size_ratio = s.real("mixture.size_ratio");
  f.c_mean = s.real("continuum.c_mean");
  f.drag = drag_from_name(s.string("continuum.drag"));
  f.K = s.real("continuum.K");
  f.kappa = s.real("continuum.kappa");
  f.diffusion_from_shear = s.string("continuum.diffusion") == "shear_rate";
  f.D = s.real("continuum.D");
  f.density = s.real("continuum.density");
  f.solid_fraction = s.real("continuum.solid_fraction");
  f.top_pressure = s.real("continuum.top_pressure");
  // A continuum layer is many grains thick; one thinner than a grain has no concentration field.
  if (f.depth < f.d_l)
    throw s.error("continuum.depth", "is thinner than one large grain (continuum.d_l = " + std::to_string(f.d_l) + " m)");
  if (f.drag == Drag::lueptow && f.size_ratio == 1.0)
    throw s.error("continuum.drag", "the Lueptow preset S = 0.26 d_s ln R vanishes at R = 1; use \"constant\"");

  Numerics& n = out.numerics;
  n.integrator = integrator_from_name(s.string("continuum.solver.integrator"));
  n.reconstruction = reconstruction_from_name(s.string("continuum.solver.reconstruction"));
  n.analytic_jacobian = s.string("continuum.solver.jacobian") == "analytic";
  n.rtol = s.real("continuum.solver.rtol");
  n.atol = s.real("continuum.solver.atol");
  n.steady_tol = s.real("continuum.solver.steady_tol");
  n.positivity_constraints = s.boolean("continuum.solver.positivity_constraints");
  n.steady_method = steady_method_from_name(s.string("continuum.solver.steady_method"));
  n.implicit_terms.clear();
  for (const std::string& t : s.string_list("continuum.solver.implicit_terms")) {
    const auto listed = s.string_list("continuum.terms");
    if (std::find(listed.begin(), listed.end(), t) == listed.end())
      throw s.error("continuum.solver.implicit_terms", "names \"" + t + "\", which continuum.terms does not list");
    n.implicit_terms.push_back(t == "advection" ? Term::advection : t == "segregation" ? Term::segregation : Term::diffusion);
  }

  RunPlan& p = out.plan;
  p.until_steady = s.string("continuum.solver.mode") == "steady";
  p.t_max = s.real("continuum.solver.end_time");
  if (!p.until_steady) {
    const auto k = s.integer("continuum.solver.outputs");
    for (std::int64_t i = 1; i <= k; ++i) p.output_times.push_back(p.t_max * static_cast<double>(i) / static_cast<double>(k));
  }
  out.initial = initial_from_name(s.string("continuum.initial"));
  if (two_d && out.initial != InitialState::uniform)
    throw s.error("continuum.initial", "2D flows start from the inflow state; only \"uniform\" is allowed");
  return out;
}

}  // namespace segflow::app
