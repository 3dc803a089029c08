#include "dem/scene_spec.hpp"

#include "dem/lammps_scene.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

namespace segflow::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
std::string g4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// Keys of [dem] that say how a run is carried out, not what it computes: changing them must not
// invalidate finished points.
bool run_control_key(const std::string& line, const std::string& table) {
  if (table != "[dem]") return false;
  for (const char* k : {"checkpoint_interval", "device"}) {
    const std::size_t n = std::char_traits<char>::length(k);
    if (line.compare(0, n, k) == 0 && line.size() > n && (line[n] == ' ' || line[n] == '=')) return true;
  }
  // The engine is part of a run's identity, except segflow's own, which is what a scene without
  // the key runs: naming it must not change a point's hash.
  return line.rfind("engine = \"segflow\"", 0) == 0;
}

}  // namespace

// The resolver writes help after "  # ". Other tables (closures, continuum, calibrate, output),
// keys added to them in later versions and reworded help do not change a run and must not
// invalidate its points or its checkpoint.
std::string run_physics_text(const std::string& resolved) {
  std::istringstream in(resolved);
  std::ostringstream out;
  std::string line, table;
  bool keep = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[') {
      table = line;
      keep = line == "[mixture]" || line.rfind("[dem", 0) == 0;
    }
    if (keep && !run_control_key(line, table)) out << line.substr(0, line.find("  # ")) << "\n";
  }
  return out.str();
}

ShearCellSpec shear_cell_spec(const io::Scene& sc) {
  ShearCellSpec s;
  const double R = sc.real("mixture.size_ratio");
  if (R > 4.0) throw sc.error("mixture.size_ratio", "the DEM bed generation covers 1 <= R <= 4");
  const double d_l = sc.real("dem.material.d_l"), d_s = d_l / R;
  s.bed.d_l = d_l;
  s.bed.size_ratio = R;
  s.bed.spread = sc.real("dem.material.spread");
  s.bed.density = sc.real("dem.material.density");
  s.bed.c_l = sc.real("dem.c_l");
  s.bed.length = sc.real("dem.box.length") * d_l;
  s.bed.width = sc.real("dem.box.width") * d_l;
  s.bed.depth = sc.real("dem.box.depth") * d_l;
  s.bed.seed = static_cast<std::uint64_t>(sc.integer("dem.seed"));
  s.effects = Effects::from_names(sc.string_list("dem.effects"));
  s.physics.collision_time = sc.real("dem.material.collision_time");
  s.physics.restitution = sc.real("dem.material.restitution");
  s.physics.friction = sc.real("dem.material.friction");
  s.physics.tangential_spring = sc.string("dem.material.tangential") == "spring";
  s.physics.one_stiffness = sc.string("dem.material.pair_stiffness") == "same_stiffness";
  // absent keys leave the LAMMPS defaults (and every earlier scene's resolved text) as they were
  if (sc.has("dem.material.tangential_stiffness_ratio"))
    s.physics.tangential_stiffness_ratio = sc.real("dem.material.tangential_stiffness_ratio");
  if (sc.has("dem.material.tangential_damping_ratio"))
    s.physics.tangential_damping_ratio = sc.real("dem.material.tangential_damping_ratio");
  s.physics.gravity = sc.real("dem.flow.gravity");
  s.physics.shear_rate = sc.real("dem.flow.shear_rate");
  // The gain key the scene's stabilizer is sized by, named in its errors.
  std::string gain_key = "dem.shear_stabilizer.gain";
  if (sc.has("dem.shear_stabilizer.relaxation_time")) {
    s.physics.K_s = 0.0;
    s.physics.K_s_per_mass = 1.0 / sc.real("dem.shear_stabilizer.relaxation_time");
  } else if (sc.has("dem.shear_stabilizer.bed_relaxation_time")) {
    // one gain for every particle with sum_k K_s / sum_k m_k = 1 / tau_b (in expectation, the
    // diameters being drawn): a uniform slip of the whole bed decays in tau_b, whatever its
    // composition (physics.md 1.3)
    gain_key = "dem.shear_stabilizer.bed_relaxation_time";
    s.physics.K_s = expected_mean_mass(s.bed) / sc.real(gain_key);
  } else {
    s.physics.K_s = sc.real(gain_key);
  }
  if (sc.has("dem.restoring_spring.stiffness")) s.physics.K_r = sc.real("dem.restoring_spring.stiffness");
  else s.spring_kappa = sc.real("dem.restoring_spring.kappa");
  s.release_spring_at_shear = sc.string("dem.restoring_spring.acts") == "prepare";
  s.physics.drive_alpha = sc.real("dem.species_drive.strength");
  s.numerics.steps_per_collision = static_cast<int>(sc.integer("dem.numerics.steps_per_collision"));
  s.numerics.skin = sc.real("dem.numerics.skin") * d_s;
  s.overburden_depth = sc.real("dem.walls.overburden_depth") * d_l;
  s.overburden_solid_fraction = sc.real("dem.walls.overburden_solid_fraction");
  s.bumpy_walls = sc.string("dem.walls.type") == "bumpy";
  s.bumpy_diameter = sc.real("dem.walls.bumpy_diameter") * d_l;
  s.bumpy_coverage = sc.real("dem.walls.bumpy_coverage");
  if (s.bumpy_walls && s.bumpy_diameter < (1.0 + s.bed.spread) * d_s)
    throw sc.error("dem.walls.bumpy_diameter", "must be at least the largest small diameter (1 + spread) d_s = " +
                                                   g4((1.0 + s.bed.spread) / R) + " d_l");
  s.settle_time = sc.real("dem.run.settle_time");
  s.shear_time = sc.real("dem.run.shear_time");
  s.average_start = sc.real("dem.run.average_start");
  s.sample_interval = sc.real("dem.run.sample_interval");
  s.block_time = sc.real("dem.run.block_time");
  s.snapshot_interval = sc.real("dem.run.snapshot_interval");
  s.profile_bin = sc.real("dem.run.profile_bin") * d_s;
  s.core_margin = sc.real("dem.run.core_margin") * d_l;
  if (s.average_start >= s.shear_time)
    throw sc.error("dem.run.average_start", "must be below dem.run.shear_time (" + g4(s.shear_time) + " s)");
  if (s.sample_interval > s.shear_time - s.average_start)
    throw sc.error("dem.run.sample_interval", "is longer than the averaging window");
  if (s.bed.length < 2.0 * (1.0 + s.bed.spread) * d_l + 2.0 * s.numerics.skin ||
      s.bed.width < 2.0 * (1.0 + s.bed.spread) * d_l + 2.0 * s.numerics.skin)
    throw sc.error("dem.box.width", "the periodic box must be wider than two large diameters plus two skins");
  // the stabilizer is integrated explicitly: its relaxation time must be resolved by the step
  const double dt = time_step(s);
  if (s.effects.shear_stabilizer && s.physics.K_s_per_mass > 0.0 && 1.0 / s.physics.K_s_per_mass < dt)
    throw sc.error("dem.shear_stabilizer.relaxation_time", "must be at least the time step dt = t_c / n_c = " +
                                                               g4(dt) + " s");
  if (s.effects.restoring_spring && std::isfinite(s.spring_kappa) && s.physics.gravity == 0.0)
    throw sc.error("dem.restoring_spring.kappa", "sizes K_r by the bed's weight, which needs g > 0; without gravity "
                                                 "give dem.restoring_spring.stiffness [N/m] instead");
  if (s.release_spring_at_shear && !s.effects.restoring_spring)
    throw sc.error("dem.restoring_spring.acts", "is \"prepare\", but \"restoring_spring\" is not in dem.effects; list it "
                                                "(it holds the bed mixed while it settles) or leave this key out");
  if (s.effects.walls && s.physics.gravity == 0.0)
    throw sc.error("dem.flow.gravity", "the lid load rho phi g H_w needs g > 0 when \"walls\" is listed");
  // The lightest sphere under one gain K_s relaxes in m_min / K_s: the same bound as above.
  const double m_min = s.bed.density * kPi / 6.0 * std::pow((1.0 - s.bed.spread) * d_s, 3);
  if (s.effects.shear_stabilizer && s.physics.K_s > 0.0 && m_min / s.physics.K_s < dt)
    throw sc.error(gain_key, "gives K_s = " + g4(s.physics.K_s) + " N s/m, which relaxes the lightest sphere in "
                             "m_min / K_s = " + g4(m_min / s.physics.K_s) + " s, below the time step dt = " + g4(dt) +
                             " s; weaken the stabilizer or use relaxation_time");
  const BedCounts n = bed_counts(s.bed);
  if (n.n_large + n.n_small == 0)
    throw sc.error("dem.box.depth", "the box holds no particle (L x W x depth too small for d_l = " + g4(d_l) +
                                        " m)");
  if (static_cast<double>(n.n_large) + static_cast<double>(n.n_small) > kMaxParticles)
    throw sc.error("dem.box.depth", "the bed would hold " +
                                        g4(static_cast<double>(n.n_large) + static_cast<double>(n.n_small)) +
                                        " particles (dem.box.length x width x depth at R = " + g4(R) + "); at most " +
                                        g4(kMaxParticles));
  if (sc.has("dem.engine") && sc.string("dem.engine") == "lammps")
    if (const auto no = lammps_refusal(s)) throw sc.error(no->key, no->reason);
  return s;
}

}  // namespace segflow::dem
