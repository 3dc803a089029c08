#include "io/scene_schema.hpp"

#include "io/dem_effect_names.hpp"

namespace segflow::io {

namespace {

// Dense granular flows have an inertial number I = gammadot d / sqrt(P / rho) below about 1: for
// any grain size and pressure met in practice that keeps gammadot below ~1e3 1/s. The bound sits
// ten times above, and keeps every rate the solvers form (D / dz^2, w / dz) finite.
constexpr double kMaxShearRate = 1e4;  // [1/s]

KeySpec real(std::string path, std::string unit, std::string help, std::optional<double> def,
             std::optional<double> min, std::optional<double> max, bool min_open = false,
             bool max_open = false) {
  KeySpec k;
  k.path = std::move(path);
  k.type = KeyType::real;
  k.unit = std::move(unit);
  k.help = std::move(help);
  if (def) k.default_value = *def;
  k.min = min;
  k.max = max;
  k.min_open = min_open;
  k.max_open = max_open;
  return k;
}

KeySpec integer(std::string path, std::string help, std::int64_t def, std::int64_t min, std::int64_t max) {
  KeySpec k;
  k.path = std::move(path);
  k.type = KeyType::integer;
  k.help = std::move(help);
  k.default_value = def;
  k.min = static_cast<double>(min);
  k.max = static_cast<double>(max);
  return k;
}

KeySpec choice(std::string path, std::string help, std::string def, std::vector<std::string> choices) {
  KeySpec k;
  k.path = std::move(path);
  k.type = KeyType::string;
  k.help = std::move(help);
  k.default_value = std::move(def);
  k.choices = std::move(choices);
  return k;
}

KeySpec text(std::string path, std::string help, std::string def) {
  KeySpec k;
  k.path = std::move(path);
  k.type = KeyType::string;
  k.help = std::move(help);
  k.default_value = std::move(def);
  return k;
}

KeySpec boolean(std::string path, std::string help, bool def) {
  KeySpec k;
  k.path = std::move(path);
  k.type = KeyType::boolean;
  k.help = std::move(help);
  k.default_value = def;
  return k;
}

std::vector<std::string> dem_effect_names() { return {kDemEffectNames.begin(), kDemEffectNames.end()}; }

KeySpec list(std::string path, std::string help, std::vector<std::string> def, std::vector<std::string> choices) {
  KeySpec k;
  k.path = std::move(path);
  k.type = KeyType::string_list;
  k.help = std::move(help);
  k.default_value = std::move(def);
  k.choices = std::move(choices);
  k.min_items = 1;
  return k;
}

KeySpec real_list(std::string path, std::string unit, std::string help, std::vector<double> def,
                  std::optional<double> min, std::optional<double> max, bool min_open, bool max_open) {
  KeySpec k;
  k.path = std::move(path);
  k.type = KeyType::real_list;
  k.unit = std::move(unit);
  k.help = std::move(help);
  k.default_value = std::move(def);
  k.min = min;
  k.max = max;
  k.min_open = min_open;
  k.max_open = max_open;
  k.min_items = 1;
  return k;
}

// A list that may be left empty (meaning "use the scene's single value").
KeySpec optional_list(KeySpec k) {
  k.min_items = 0;
  return k;
}

KeySpec optional(KeySpec k) {
  k.default_value.reset();
  k.optional = true;
  return k;
}

// A list whose values may repeat (coefficients, covariances, a box's sides).
KeySpec repeats_allowed(KeySpec k) {
  k.unique_items = false;
  return k;
}

// The key's default holds unless one of `others` is given; giving two is refused.
KeySpec alternative_to(KeySpec k, std::vector<std::string> others) {
  k.alternatives = std::move(others);
  return k;
}

const std::vector<std::string> kModels = {"tanh", "linear", "quadratic", "size", "volume", "monodisperse"};

}  // namespace

const Schema& scene_schema() {
  static const Schema schema("segflow scene", {
      real("mixture.size_ratio", "", "R = d_l/d_s, large over small diameter", std::nullopt, 1.0, 5.0),
      list("closure.models", "closures to compare", kModels, kModels),
      choice("closure.intruder", "source of F_l0, F_s0: the built-in Jing et al. 2020 model, or closure.F_l0/F_s0",
             "builtin", {"builtin", "custom"}),
      optional(real("closure.F_l0", "", "large-intruder limit of F_hat_l (closure.intruder = \"custom\")",
                    std::nullopt, 1.0, 100.0)),
      optional(real("closure.F_s0", "", "small-intruder limit of F_hat_s (closure.intruder = \"custom\")",
                    std::nullopt, 0.0, 1.0)),
      choice("closure.linear_match", "intruder limit the one-parameter linear closure reproduces", "large",
             {"large", "small"}),
      integer("closure.points", "concentrations in the closure table (c_l from 0 to 1)", 101, 2, 100001),
      // ---- calibrate ---- (DEM sweeps fitted to closures, physics.md 3)
      real_list("calibrate.concentrations", "", "large-species concentrations c_l of the sweep", {0.1, 0.3, 0.5, 0.7, 0.9},
                0.0, 1.0, true, true),
      optional_list(real_list("calibrate.size_ratios", "", "size ratios R of the sweep (default: mixture.size_ratio)", {},
                              1.0, 4.0, false, false)),
      optional_list(real_list("calibrate.shear_rates", "1/s", "shear rates of the sweep (default: dem.flow.shear_rate)", {},
                              0.0, kMaxShearRate, true, false)),
      integer("calibrate.replicas", "independent beds (seeds dem.seed, dem.seed + 1, ...) per point: their scatter "
              "is the point's error", 3, 1, 1000),
      optional(real("calibrate.dilute_below", "", "mixtures with c_l below this run in calibrate.dilute_box "
                    "(a dilute end measured in a larger box than the rest of the sweep)", std::nullopt, 0.0, 1.0, true, true)),
      repeats_allowed(optional(real_list("calibrate.dilute_box", "d_l", "length, width, depth of the box for c_l < "
                                         "calibrate.dilute_below (replacing dem.box.length, width, depth there)", {},
                                         0.0, std::nullopt, true, false))),
      choice("calibrate.point_errors", "a mixture's sigma: the pooled replica scale with the mixture's own replicas "
             "as a floor, or the pooled scale alone (calibrate/replicas.hpp)", "pooled_or_own", {"pooled_or_own", "pooled"}),
      real("calibrate.study_concentration", "", "the mixture's c_l of segflow calibrate --study", 0.5, 0.0, 1.0, true, true),
      choice("calibrate.study_stabilizer_forms", "the stabilizer forms --study stabilizer and stabilizer_limit take: "
             "both, or one gain for every particle, or the mass-scaled relaxation time", "both",
             {"both", "gain", "mass-scaled"}),
      integer("calibrate.jobs", "points run at once on this machine", 1, 1, 256),
      integer("calibrate.threads_per_point", "OpenMP threads of each point's DEM run", 1, 1, 256),
      // ---- continuum ---- (advection-diffusion-segregation, physics.md 4)
      choice("continuum.kinematics", "prescribed flow: DEM-like shear layer, periodic chute, 2D chute, 2D heap, "
             "rotating tumbler", "shear_layer", {"shear_layer", "chute_periodic", "chute_2d", "heap_2d", "tumbler_2d"}),
      list("continuum.terms", "terms of the transport equation that are evaluated", {"segregation", "diffusion"},
           {"advection", "segregation", "diffusion"}),
      real("continuum.c_mean", "", "mean (1D) or inflow (2D) large-species concentration c_l", 0.5, 0.0, 1.0, true, true),
      choice("continuum.initial", "initial state: mixed, or pure layers with the same mean", "uniform",
             {"uniform", "large_bottom", "large_top"}),
      real("continuum.d_l", "m", "large diameter d_l (d_s = d_l / mixture.size_ratio)", 0.004, 0.0, 1.0, true),
      real("continuum.depth", "m", "layer thickness h (heap: flowing-layer thickness delta)", 0.048, 0.0, std::nullopt, true),
      real("continuum.length", "m", "streamwise length L (2D)", 1.0, 0.0, std::nullopt, true),
      real("continuum.shear_rate", "1/s", "shear layer: gammadot; chute: u_surface / h", 10.0, 0.0, kMaxShearRate, true),
      real("continuum.heap_inflow", "m^2/s", "heap feed rate per unit width q0 (industrial heaps: ~1e-2)", 2e-3, 0.0, 1.0, true),
      real("continuum.heap_decay", "", "k of u ~ exp(k z / delta) in the heap's flowing layer (measured: 2-3)", 2.3, 0.0, 50.0, true),
      real("continuum.drum_radius", "m", "tumbler: drum radius R", 0.1, 0.0, 100.0, true),
      real("continuum.drum_fill", "", "tumbler: filled fraction of the drum's area, 0.1-0.5 (a flowing layer on a flat "
           "surface), or 1 (a full drum turning as a solid body)", 0.5, 0.1, 1.0),
      real("continuum.rotation_rate", "rad/s", "tumbler: angular velocity omega", 1.0, 0.0, 1e3, true),
      real("continuum.layer_thickness", "m", "tumbler: flowing-layer thickness delta_0 at the surface's middle (the "
           "layer's shear rate follows from its flux balance)", 0.01, 0.0, 100.0, true),
      choice("continuum.drag", "segregation coefficient K: constant, kappa gammadot, the Lueptow preset "
             "S gammadot/(F_l0 - 1), S = 0.26 d_s ln R, the mu(I) Stokes drag, or that drag with c_d measured in "
             "the DEM (continuum.drag_file)", "lueptow",
             {"constant", "shear_rate", "lueptow", "mu_I", "measured"}),
      text("continuum.drag_file", "the measured drag closure (drag.toml of segflow transport) for continuum.drag = "
           "\"measured\"; a relative path is taken from the scene file's folder", ""),
      real("continuum.density", "kg/m^3", "grain density rho (mu_I drag; the densest solids are ~2.3e4)", 1000.0, 0.0, 3e4, true),
      real("continuum.solid_fraction", "", "phi of the lithostatic pressure rho phi g (h - z) (mu_I drag)", 0.6, 0.0,
           1.0, true),
      real("continuum.top_pressure", "Pa", "overburden on top of the layer (mu_I drag; a shear cell's lid; grains crush "
           "well below 1e8)", 0.0, 0.0, 1e8),
      real("continuum.K", "m/s", "constant K (continuum.drag = \"constant\"; measured: below 1e-1)", 1e-3, 0.0, 10.0),
      real("continuum.kappa", "m", "K = kappa gammadot (continuum.drag = \"shear_rate\"; a fraction of d)", 1e-4, 0.0, 1.0),
      choice("continuum.diffusion", "D = 0.042 gammadot d_bar^2, or a constant continuum.D", "shear_rate",
             {"shear_rate", "constant"}),
      real("continuum.D", "m^2/s", "constant diffusivity (continuum.diffusion = \"constant\"; granular: ~1e-6)", 1e-6, 0.0, 1.0),
      real("continuum.lueptow_coefficient", "", "a of the Lueptow preset's segregation length S = a d_s ln R "
           "(continuum.drag = \"lueptow\"; fitted: 0.26)", 0.26, 0.0, 10.0, true),
      real("continuum.lueptow_coefficient_error", "", "its standard error (0: exact; > 0: carried into the bands)",
           0.0, 0.0, 10.0),
      real("continuum.diffusion_coefficient", "", "b of D = b gammadot d_bar^2 (continuum.diffusion = \"shear_rate\"; "
           "fitted: 0.042)", 0.042, 0.0, 10.0, true),
      real("continuum.diffusion_coefficient_error", "", "its standard error (0: exact; > 0: carried into the bands)",
           0.0, 0.0, 10.0),
      choice("continuum.solver.integrator", "CVODE BDF, ARKODE IMEX (implicit diffusion), or explicit RK", "bdf",
             {"bdf", "imex", "erk"}),
      choice("continuum.solver.reconstruction", "face states: first-order upwind or MUSCL with a limiter", "vanleer",
             {"upwind", "minmod", "vanleer", "mc"}),
      choice("continuum.solver.jacobian", "Newton Jacobian: difference quotients of the full scheme, or the "
             "first-order one from dG/dc", "dq", {"dq", "analytic"}),
      integer("continuum.solver.cells_z", "cells across the layer", 200, 2, 100000),
      integer("continuum.solver.cells_x", "cells along the flow (2D)", 200, 1, 100000),
      real("continuum.solver.rtol", "", "relative tolerance", 1e-6, 0.0, 0.5, true),
      real("continuum.solver.atol", "", "absolute tolerance on c", 1e-10, 0.0, 0.5, true),
      choice("continuum.solver.mode", "solve for the steady state, or integrate to end_time", "steady", {"steady", "transient"}),
      list("continuum.solver.implicit_terms", "imex: the terms integrated implicitly (the rest explicitly)", {"diffusion"},
           {"advection", "segregation", "diffusion"}),
      choice("continuum.solver.steady_method", "steady mode: Newton-Krylov with pseudo-transient continuation (the "
             "time march if it stalls), or march the transient until it stops changing", "newton", {"newton", "march"}),
      real("continuum.solver.end_time", "s", "transient: final time; steady: give up after this time", 1e5, 0.0,
           std::nullopt, true),
      integer("continuum.solver.outputs", "transient: equally spaced outputs", 20, 1, 100000),
      real("continuum.solver.steady_tol", "", "steady when every cell is this close to its steady c (|dc/dt| / its "
           "relaxation rate)", 1e-8, 0.0, 1.0, true),
      boolean("continuum.solver.positivity_constraints", "enforce c >= 0 exactly (costs ~atol in mass)", false),
      // ---- dem ---- (the sheared bed and the virtual-spring force meter, physics.md 1)
      list("dem.effects", "what the DEM simulates; an absent effect costs nothing", dem_effect_names(),
           dem_effect_names()),
      integer("dem.seed", "seed of the random bed (same seed, same bed)", 1, 0, 2147483647),
      real("dem.checkpoint_interval", "s", "wall time between checkpoints for --resume (0: none)", 300.0, 0.0,
           std::nullopt),
      choice("dem.device", "where the DEM runs: CPU (OpenMP) or the CUDA backend", "cpu", {"cpu", "gpu"}),
      // Optional, so a scene without it keeps its identity (and its finished points' content hash).
      optional(choice("dem.engine", "which DEM runs the scene (absent: segflow): segflow's own, or LAMMPS (lmp; "
                      "docs/lammps.md). Part of a run's identity: the engines' points are different points",
                      "", {"segflow", "lammps"})),
      real("dem.c_l", "", "large-species volume concentration c_l of the bed", 0.5, 0.0, 1.0),
      real("dem.material.d_l", "m", "nominal large diameter d_l (d_s = d_l / mixture.size_ratio)", 0.004, 0.0,
           std::nullopt, true),
      real("dem.material.spread", "", "diameters uniform in [1 - spread, 1 + spread] x nominal", 0.1, 0.0, 0.5),
      real("dem.material.density", "kg/m^3", "particle density rho", 1000.0, 0.0, std::nullopt, true),
      real("dem.material.collision_time", "s", "binary collision time t_c of every contact (of the lightest sphere pair under same_stiffness)", 1.5e-4, 0.0,
           std::nullopt, true),
      real("dem.material.restitution", "", "normal restitution e of every contact", 0.2, 0.0, 1.0, true, false),
      real("dem.material.friction", "", "Coulomb friction mu (particle-particle and particle-wall)", 0.5, 0.0,
           std::nullopt),
      choice("dem.material.tangential", "tangential contact force: Cundall-Strack spring with history (k_t = 2/7 k_n) "
             "and dashpot, or the dashpot alone (viscous; contacts slide, never stick); both Coulomb-capped",
             "spring", {"spring", "viscous"}),
      optional(real("dem.material.tangential_stiffness_ratio", "", "k_t / k_n of the tangential spring (absent: 2/7, "
                    "LAMMPS gran/hooke/history's; 1/2 is the other common choice)", std::nullopt, 0.0, 1.0, true)),
      optional(real("dem.material.tangential_damping_ratio", "", "eta_t / eta_n of the tangential dashpot (absent: "
                    "1/2, LAMMPS's; 0: no tangential dashpot)", std::nullopt, 0.0, 1.0)),
      choice("dem.material.pair_stiffness", "normal stiffness of a pair: k_n proportional to m_eff, so every pair "
             "collides in t_c (same_collision_time), or one k_n for every pair, that of the lightest sphere pair "
             "colliding in t_c (same_stiffness; heavier pairs collide in t_c sqrt(m_eff / m_ref))",
             "same_collision_time", {"same_collision_time", "same_stiffness"}),
      real("dem.box.length", "d_l", "periodic streamwise length L, in large diameters", 12.0, 0.0, std::nullopt, true),
      real("dem.box.width", "d_l", "periodic spanwise width W, in large diameters", 6.0, 0.0, std::nullopt, true),
      real("dem.box.depth", "d_l", "bed depth at solid fraction 0.6 (sets the particle numbers)", 12.0, 0.0,
           std::nullopt, true),
      real("dem.flow.shear_rate", "1/s", "imposed shear rate gammadot", 10.0, 0.0, kMaxShearRate),
      real("dem.flow.gravity", "m/s^2", "gravity g along -z", 9.81, 0.0, std::nullopt),
      real("dem.walls.overburden_depth", "d_l", "H_w of the lid load P_wall = rho phi g H_w", 20.0, 0.0, std::nullopt),
      real("dem.walls.overburden_solid_fraction", "", "phi of the lid load P_wall = rho phi g H_w", 0.6, 0.0, 1.0,
           true),
      choice("dem.walls.type", "flat walls, or bumpy: spheres glued at random to floor and lid (same type top and bottom)",
             "flat", {"flat", "bumpy"}),
      real("dem.walls.bumpy_diameter", "d_l", "diameter of the glued spheres of bumpy walls", 1.0, 0.0, 2.0, true),
      real("dem.walls.bumpy_coverage", "", "area fraction of each wall the glued spheres cover (random addition)", 0.45,
           0.0, 0.5, true),
      // three forms of one stabilizer: one gain, a gain per unit mass, or one gain sized by the bed
      alternative_to(real("dem.shear_stabilizer.gain", "N s/m", "K_s of F_x = -K_s (u - gammadot z), the same for every "
                          "particle (the paper's form)", 8e-2, 0.0, std::nullopt),
                     {"dem.shear_stabilizer.relaxation_time", "dem.shear_stabilizer.bed_relaxation_time"}),
      alternative_to(optional(real("dem.shear_stabilizer.relaxation_time", "s", "mass-scaled stabilizer instead of the "
                                   "gain: F_x = -(m_k / tau_s)(u - gammadot z), every particle relaxes in tau_s",
                                   std::nullopt, 0.0, std::nullopt, true)),
                     {"dem.shear_stabilizer.gain", "dem.shear_stabilizer.bed_relaxation_time"}),
      alternative_to(optional(real("dem.shear_stabilizer.bed_relaxation_time", "s", "one gain for every particle "
                                   "sized by the bed: K_s = m_mean / tau_b (m_mean: the bed's expected mean particle "
                                   "mass), so a uniform slip of the whole bed decays in tau_b at every composition",
                                   std::nullopt, 0.0, std::nullopt, true)),
                     {"dem.shear_stabilizer.gain", "dem.shear_stabilizer.relaxation_time"}),
      alternative_to(real("dem.restoring_spring.kappa", "", "spring sized by the bed: K_r = kappa M g / d_l (M: the "
                          "bed's mass), so <Delta>/d_l = c_l (F_hat_l - 1) / kappa in any box",
                          10.0, 0.0, std::nullopt, true),
                     {"dem.restoring_spring.stiffness"}),
      optional(real("dem.restoring_spring.stiffness", "N/m", "K_r of F_res,l = -K_r Delta / N_l, fixed (instead of "
                    "dem.restoring_spring.kappa)", std::nullopt, 0.0, std::nullopt)),
      choice("dem.restoring_spring.acts", "when the spring acts: the whole run (the force meter), or only while the bed "
             "settles, released at shear onset (free segregation from a mixed bed)",
             "always", {"always", "prepare"}),
      real("dem.species_drive.strength", "", "alpha of the species_drive effect: while shearing, each large particle "
           "is pushed along y by alpha mbar_l g and the small ones by the opposite total (their sum zero); the "
           "species' relative velocity measures the drag", 1.0, -10.0, 10.0),
      real("dem.run.settle_time", "s", "bed preparation: settling and compression, spring on, no shear", 0.5, 0.0,
           std::nullopt),
      real("dem.run.shear_time", "s", "shear duration", 5.0, 0.0, std::nullopt, true),
      real("dem.run.average_start", "s", "start of the averaging window after shear onset", 2.0, 0.0, std::nullopt),
      real("dem.run.sample_interval", "s", "restoring-force sampling interval", 0.01, 0.0, std::nullopt, true),
      real("dem.run.block_time", "s", "block length of the block-std error bar", 1.0, 0.0, std::nullopt, true),
      real("dem.run.snapshot_interval", "s", "particle snapshots during shear (0: none)", 0.5, 0.0, std::nullopt),
      real("dem.run.profile_bin", "d_s", "depth-profile bin width, in small diameters", 1.0, 0.0, std::nullopt, true),
      real("dem.run.core_margin", "d_l", "the core excludes this distance next to each wall", 2.0, 0.0, std::nullopt),
      integer("dem.numerics.steps_per_collision", "n_c = t_c/dt; dt > t_c/10 is refused", 20, 10, 100000),
      real("dem.numerics.skin", "d_s", "Verlet skin, in small diameters", 0.2, 0.0, std::nullopt, true),
      // ---- end dem ----
      text("output.dir", "folder for results (created if missing)", "results"),
  });
  return schema;
}

const Schema& closure_file_schema() {
  auto fit_keys = [](const std::string& model, std::vector<std::string> params) {
    std::vector<KeySpec> keys;
    for (const std::string& p : params) {
      keys.push_back(optional(real(model + "." + p, "", "best-fit parameter", std::nullopt, std::nullopt, std::nullopt)));
      keys.push_back(optional(real(model + "." + p + "_error", "", "standard error", std::nullopt, 0.0, std::nullopt)));
    }
    keys.push_back(optional(real(model + ".covariance", "", "covariance of the two parameters", std::nullopt,
                                 std::nullopt, std::nullopt)));
    keys.push_back(optional(real(model + ".reduced_chi2", "", "chi^2 per degree of freedom", std::nullopt, 0.0,
                                 std::nullopt)));
    KeySpec pts = integer(model + ".points", "points fitted", 0, 0, 1000000000);
    keys.push_back(optional(pts));
    keys.push_back(optional(choice(model + ".species", "data fitted", "both", {"large", "small", "both"})));
    return keys;
  };
  static const Schema schema = [&] {
    std::vector<KeySpec> keys = {
        choice("closure.model", "closure later stages use unless told otherwise", "tanh", kModels),
        optional(real("closure.size_ratio", "", "R of the data, when known", std::nullopt, 1.0, 5.0)),
        optional(text("closure.source", "data the fits came from", "")),
        optional(text("closure.written_by", "segflow version and revision", "")),
    };
    for (auto& k : fit_keys("tanh", {"F_l0", "F_s0"})) keys.push_back(k);
    keys.push_back(optional(real("tanh.c_l_crit", "", "c_l,crit of the fit", std::nullopt, 0.0, 1.0)));
    keys.push_back(optional(real("tanh.c_l_crit_error", "", "its standard error", std::nullopt, 0.0, std::nullopt)));
    keys.push_back(optional(real("tanh.c_s_crit", "", "c_s,crit of the fit", std::nullopt, 0.0, 1.0)));
    keys.push_back(optional(real("tanh.c_s_crit_error", "", "its standard error", std::nullopt, 0.0, std::nullopt)));
    for (auto& k : fit_keys("linear", {"B"})) keys.push_back(k);
    for (auto& k : fit_keys("quadratic", {"a", "b"})) keys.push_back(k);
    return Schema("segflow closure file", keys);
  }();
  return schema;
}

const Schema& drag_file_schema() {
  static const Schema schema("segflow drag file", {
      choice("drag.model", "c_d(c_l, I) of the Stokes-like drag K = rho g d_l^2 gammadot / (6 c_d mu(I) p)", "stokes_cd",
             {"stokes_cd"}),
      real("drag.size_ratio", "", "R of the DEM the drag was measured in", std::nullopt, 1.0, 5.0),
      list("drag.terms", "the basis of c_d = sum_k a_k b_k(c_l, I)", {"1"}, {"1", "c_l", "c_l^2", "I", "c_l*I"}),
      repeats_allowed(real_list("drag.coefficients", "", "a_k, one per term", {2.0}, std::nullopt, std::nullopt, false,
                                false)),
      repeats_allowed(optional_list(real_list("drag.covariance", "", "covariance of the a_k, row-major (terms x "
                                              "terms); empty: no errors", {}, std::nullopt, std::nullopt, false, false))),
      real("drag.I_min", "", "smallest inertial number measured", std::nullopt, 0.0, std::nullopt, true),
      real("drag.I_max", "", "largest inertial number measured", std::nullopt, 0.0, std::nullopt, true),
      optional(real("drag.reduced_chi2", "", "chi^2 per degree of freedom of the fit", std::nullopt, 0.0, std::nullopt)),
      optional(real("drag.p_value", "", "P(chi^2 >= chi^2 of the fit)", std::nullopt, 0.0, 1.0)),
      optional(integer("drag.points", "points fitted", 0, 0, 1000000000)),
      optional(text("drag.source", "the data the fit came from", "")),
      optional(text("drag.written_by", "segflow version and revision", "")),
  });
  return schema;
}

const char* default_scene_text() {
  return "# built-in default scene: every closure compared at size ratio R = 2\n"
         "[mixture]\n"
         "size_ratio = 2.0\n";
}

}  // namespace segflow::io
