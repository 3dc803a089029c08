#include "continuum/scene_setup.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/drag_io.hpp"

namespace segflow::continuum {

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
  f.lueptow_coefficient = s.real("continuum.lueptow_coefficient");
  f.diffusion_coefficient = s.real("continuum.diffusion_coefficient");
  out.lueptow_coefficient_error = s.real("continuum.lueptow_coefficient_error");
  out.diffusion_coefficient_error = s.real("continuum.diffusion_coefficient_error");
  if (out.lueptow_coefficient_error > 0.0 && f.drag != Drag::lueptow)
    throw s.error("continuum.lueptow_coefficient_error",
                  "is only used with continuum.drag = \"lueptow\" (it is \"" + s.string("continuum.drag") + "\")");
  if (out.diffusion_coefficient_error > 0.0 && !f.diffusion_from_shear)
    throw s.error("continuum.diffusion_coefficient_error", "is only used with continuum.diffusion = \"shear_rate\"");
  // A continuum layer is many grains thick; one thinner than a grain has no concentration field.
  if (f.depth < f.d_l)
    throw s.error("continuum.depth", "is thinner than one large grain (continuum.d_l = " + std::to_string(f.d_l) + " m)");
  if (f.drag == Drag::measured) {
    const std::string given = s.string("continuum.drag_file");
    if (given.empty()) throw s.error("continuum.drag_file", "is needed with continuum.drag = \"measured\"");
    std::filesystem::path path(given);
    if (path.is_relative() && !s.file().empty()) path = std::filesystem::path(s.file()).parent_path() / path;
    if (!std::filesystem::exists(path)) throw s.error("continuum.drag_file", "names " + path.string() + ", which does not exist");
    const io::DragFile d = io::read_drag_file(path.string());
    if (std::fabs(d.size_ratio - f.size_ratio) > 1e-9)
      throw s.error("continuum.drag_file", "was measured at R = " + std::to_string(d.size_ratio) + ", the scene has R = " +
                                               std::to_string(f.size_ratio));
    f.measured_drag = d.closure;
    out.drag_file = path.string();
  }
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

UncertainModel uncertain_model(const ContinuumSetup& setup, const closures::Closure& closure,
                               const std::vector<double>& closure_covariance) {
  UncertainModel u;
  ParameterSet& p = u.parameters;
  const auto fitted = closure.parameters();
  const std::size_t m = fitted.size();
  if (!closure_covariance.empty()) {
    if (closure_covariance.size() != m * m)
      throw std::invalid_argument(std::string(closure.name()) + ": covariance does not match its parameters");
    for (const auto& [name, value] : fitted) {
      p.names.push_back(name);
      p.values.push_back(value);
    }
    p.covariance = closure_covariance;
  }
  const std::size_t n_closure = p.size();
  // the measured drag's coefficients with their covariance (none given: exact, no band from them)
  const std::size_t n_drag = setup.flow.drag == Drag::measured && !setup.flow.measured_drag.covariance.empty()
                                 ? setup.flow.measured_drag.coefficients.size()
                                 : 0;
  if (n_drag) {
    std::vector<std::string> names;
    for (closures::DragTerm t : setup.flow.measured_drag.terms) names.push_back(std::string("c_d[") + closures::drag_term_name(t) + "]");
    p.add_correlated(names, setup.flow.measured_drag.coefficients, setup.flow.measured_drag.covariance);
  }
  const bool lueptow = setup.lueptow_coefficient_error > 0.0, diffusion = setup.diffusion_coefficient_error > 0.0;
  if (lueptow) p.add_independent("lueptow_coefficient", setup.flow.lueptow_coefficient, setup.lueptow_coefficient_error);
  if (diffusion)
    p.add_independent("diffusion_coefficient", setup.flow.diffusion_coefficient, setup.diffusion_coefficient_error);
  const FlowSpec flow = setup.flow;
  const Reconstruction recon = setup.numerics.reconstruction;
  u.factory = [flow, recon, closure, n_closure, n_drag, lueptow, diffusion](const std::vector<double>& v) {
    FlowSpec f = flow;
    const closures::Closure cl =
        n_closure ? closure.with_parameters(std::vector<double>(v.begin(), v.begin() + static_cast<long>(n_closure)))
                  : closure;
    std::size_t k = n_closure;
    for (std::size_t i = 0; i < n_drag; ++i) f.measured_drag.coefficients[i] = v[k++];
    if (lueptow) f.lueptow_coefficient = v[k++];
    if (diffusion) f.diffusion_coefficient = v[k++];
    return Operator(build_physics(f, cl), cl, recon);
  };
  return u;
}

}  // namespace segflow::continuum
