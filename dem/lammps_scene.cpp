#include "dem/lammps_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "dem/lammps_contact.hpp"
#include "io/shell_word.hpp"

namespace segflow::dem {

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

std::optional<LammpsRefusal> lammps_refusal(const ShearCellSpec& spec) {
  const Effects& e = spec.effects;
  if (!e.contacts) return LammpsRefusal{"dem.effects", "the LAMMPS engine runs the contact law: list \"contacts\""};
  if (!e.walls) return LammpsRefusal{"dem.effects", "the LAMMPS engine runs the walled shear cell: list \"walls\""};
  if (spec.bed.spread != 0.0)
    return LammpsRefusal{"dem.material.spread",
                         "the LAMMPS engine needs one diameter per species (allowed: 0): its pair coefficients are "
                         "per type pair, and a spread gives every pair its own effective mass"};
  return std::nullopt;
}

LammpsFiles lammps_shear_cell(const ShearCell& cell) {
  const ShearCellSpec& spec = cell.spec();
  if (const auto no = lammps_refusal(spec)) throw std::invalid_argument(no->key + ": " + no->reason);
  const System& sys = cell.system();
  const Physics& ph = sys.physics();
  const Particles& p = sys.particles();
  const double d_l = spec.bed.d_l, d_s = d_l / spec.bed.size_ratio;
  const std::vector<LammpsType> types = lammps_types(d_l, d_s, spec.bed.density, spec.bed.spread);
  const double L = sys.box().length, W = sys.box().width, H0 = sys.lid_z();
  const double z_top = 1.25 * H0 + d_l;  // the box's fixed top: the lid only sinks from its start
  const std::size_t n = p.size();
  const std::string lid_id = std::to_string(n + 1);
  const double dt = sys.dt();
  const ProtocolSteps st = protocol_steps(spec, dt);
  const double N_l = static_cast<double>(sys.n_large()), N_s = static_cast<double>(sys.n_small());
  const double g = spec.effects.gravity ? ph.gravity : 0.0;
  const double pi = 3.14159265358979323846;
  // Bumpy walls: the glued spheres as atoms of type 4 (floor, never moved) and 5 (lid, moved with
  // the lid's point mass), after the lid.
  const GluedWalls& G = sys.glued_walls();
  const std::size_t n_glued = G.count();
  const bool bumpy = n_glued > 0;

  LammpsFiles out;
  {  // the bed as generated (id order, velocities and spins included) and the lid's point mass
    std::ostringstream d;
    d << "segflow shear cell: the generated bed, and the lid as atom " << lid_id << "\n\n"
      << n + 1 + n_glued << " atoms\n" << (bumpy ? 5 : 3) << " atom types\n\n"
      << "0 " << num(L) << " xlo xhi\n0 " << num(W) << " ylo yhi\n0 " << num(z_top) << " zlo zhi\n\nAtoms # sphere\n\n";
    std::vector<std::size_t> by_id(n);
    for (std::size_t q = 0; q < n; ++q) by_id[static_cast<std::size_t>(p.id[q])] = q;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t q = by_id[k];
      d << k + 1 << " " << (p.species[q] == kLarge ? 1 : 2) << " " << num(2.0 * p.radius[q]) << " "
        << num(p.mass[q] / (pi / 6.0 * std::pow(2.0 * p.radius[q], 3))) << " " << num(p.x[q]) << " " << num(p.y[q]) << " "
        << num(p.z[q]) << "\n";
    }
    // The lid: one diameter d_s (it takes part in no pair), its density giving the lid mass M.
    d << lid_id << " 3 " << num(d_s) << " " << num(ph.lid_mass / (pi / 6.0 * d_s * d_s * d_s)) << " " << num(0.5 * L) << " "
      << num(0.5 * W) << " " << num(H0) << "\n";
    // Glued spheres (density: the bed's; their mass enters no force, the coefficients are given).
    for (std::size_t k = 0; k < n_glued; ++k) {
      const bool floor = k < G.n_floor;
      d << n + 2 + k << (floor ? " 4 " : " 5 ") << num(2.0 * G.radius) << " " << num(spec.bed.density) << " " << num(G.x[k])
        << " " << num(G.y[k]) << " " << num(floor ? 0.0 : H0) << "\n";
    }
    d << "\nVelocities\n\n";
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t q = by_id[k];
      d << k + 1 << " " << num(p.vx[q]) << " " << num(p.vy[q]) << " " << num(p.vz[q]) << " " << num(p.wx[q]) << " "
        << num(p.wy[q]) << " " << num(p.wz[q]) << "\n";
    }
    for (std::size_t k = 0; k <= n_glued; ++k) d << n + 1 + k << " 0 0 0 0 0 0\n";
    out.data = d.str();
  }

  std::ostringstream in;
  const ContactLaw& law = sys.law();
  in << "# segflow shear cell (docs/lammps.md): settle " << spec.settle_time << " s, shear " << spec.shear_time
     << " s at gammadot = " << ph.shear_rate << " 1/s\n"
     << "units si\natom_style sphere\natom_modify map array\nboundary p p f\ncomm_modify vel yes\n"
     // Ranks split the periodic plane only: the settled bed fills the bottom half of the box's
     // height, so a split in z gave one of two ranks every atom (measured: no speed-up at 2 ranks).
     << "processors * * 1\n"
     << "read_data " << kLammpsData << "\n"
     << "group bed type 1 2\ngroup lid id " << lid_id << "\n"
     << lammps_pair_lines(law, types);
  // The lid's point mass is excluded from every pair; its lines only complete the table.
  for (int t = 1; t <= 3; ++t)
    in << "pair_coeff " << t << " 3 " << lammps_model_arguments(lammps_wall_coefficients(law, types[1])) << "\n";
  if (bumpy) {
    // A bed sphere on a glued one: the sphere-sphere law with m_eff = m_k, as on a flat wall.
    for (int t = 1; t <= 2; ++t)
      for (int gt = 4; gt <= 5; ++gt)
        in << "pair_coeff " << t << " " << gt << " "
           << lammps_model_arguments(lammps_wall_coefficients(law, types[static_cast<std::size_t>(t - 1)])) << "\n";
    for (const char* pair : {"3 4", "3 5", "4 4", "4 5", "5 5"})
      in << "pair_coeff " << pair << " " << lammps_model_arguments(lammps_wall_coefficients(law, types[1])) << "\n";
    in << "neigh_modify exclude type 3 4 exclude type 3 5 exclude type 4 4 exclude type 4 5 exclude type 5 5\n"
       << "group lidglued type 5\n";
  }
  in << "neigh_modify exclude type 1 3 exclude type 2 3 exclude type 3 3\n"
     << "neighbor " << num(sys.numerics().skin) << " bin\nneigh_modify delay 0 every 1 check yes\n"
     << "timestep " << num(dt) << "\n"
     << lammps_floor_lines(law, types, 0.0);
  // The lid's wall follows its point mass: x by the unwrapped travel, z by the height.
  in << "compute lidxu lid property/atom xu\n"
     << "variable lidx equal c_lidxu[" << lid_id << "]-" << num(0.5 * L) << "\n"
     << "variable lidz equal z[" << lid_id << "]\n"
     << "variable liddz equal z[" << lid_id << "]-" << num(H0) << "\n"
     << "region lidplane plane 0 0 " << num(H0) << " 0 0 -1 side in move v_lidx NULL v_liddz units box\n";
  for (std::size_t t = 0; t < types.size(); ++t) {
    const std::string T = std::to_string(t + 1);
    in << "fix lidwall" << T << " type" << T << " wall/gran/region granular "
       << lammps_model_arguments(lammps_wall_coefficients(law, types[t])) << " region lidplane contacts\n"
       << "compute lidf" << T << " type" << T << " reduce sum f_lidwall" << T << "[4]\n";
  }
  // The particles' z force on the lid is minus the lid walls' forces on the particles, plus the
  // pair forces on the lid's glued spheres.
  if (bumpy) in << "compute gluedf lidglued reduce sum fz\n";
  in << "variable lidf equal -(c_lidf1+c_lidf2)" << (bumpy ? "+c_gluedf" : "") << "\n"
     << "variable lidnet equal v_lidf-" << num(ph.P_wall * L * W) << "\n"
     << "fix lidload lid addforce 0.0 0.0 v_lidnet\n";
  if (g > 0.0) in << "fix gravity bed gravity " << num(g) << " vector 0 0 -1\n";
  in << "variable gd equal 0.0\nvariable ulid equal v_gd*z[" << lid_id << "]\n";
  // The lid's glued spheres ride with its point mass: displaced as it is since the fix was made,
  // at its velocity, and held in y (fix move integrates a dimension left NULL from the force, and
  // the bed's contacts push on them).
  const std::string glued_move = "fix gluedmove lidglued move variable v_gx v_zero v_gz v_ulid v_zero v_lidvz\n";
  if (bumpy)
    in << "variable lidvz equal vz[" << lid_id << "]\nvariable gx equal v_lidx\nvariable gz equal v_liddz\n"
       << "variable zero equal 0.0\n";
  if (spec.effects.shear_stabilizer) {
    in << "variable fstab atom -(" << num(ph.K_s) << "+" << num(ph.K_s_per_mass) << "*mass)*(vx-v_gd*z)\n"
       << "fix stabilizer bed addforce v_fstab 0.0 0.0\n";
  }
  const bool spring = spec.effects.restoring_spring;
  if (spring) {
    in << "fix spring type1 spring couple type2 " << num(ph.K_r) << " NULL NULL 0.0 0.0\n"
       << "variable Fl equal f_spring[3]/" << num(N_l) << "\nvariable Fs equal -f_spring[3]/" << num(N_s) << "\n";
  } else {
    in << "variable Fl equal 0.0\nvariable Fs equal 0.0\n";
  }
  // the lid's glued spheres after the lid itself: they take its position of the same step
  in << "fix integrate bed nve/sphere\nfix lidint lid nve\n" << (bumpy ? glued_move : std::string())
     << "variable delta equal xcm(type1,z)-xcm(type2,z)\n"
     << "thermo " << std::max<long long>(1, st.settle / 20) << "\nthermo_style custom step atoms v_lidz v_delta\n"
     << "run " << st.settle << "\n"
     << "print \"prepared $(v_delta:%.17g) $(v_lidz:%.17g)\" file prepared.txt screen no\n";

  // Shear: the step counter restarts at shear onset (the lid's motion fix is time dependent, so
  // it is made after the reset).
  in << "unfix lidint\n" << (bumpy ? "unfix gluedmove\n" : "") << "reset_timestep 0\n"
     << "variable gd equal " << num(ph.shear_rate) << "\n"
     << "fix lidmove lid move variable NULL NULL NULL v_ulid NULL NULL\n";
  if (bumpy)  // made anew, its displacements from the lid's state at shear onset (x: none yet)
    in << "variable gz equal v_liddz-$(v_liddz:%.17g)\n" << glued_move;
  if (spring && spec.release_spring_at_shear) in << "unfix spring\nvariable Fl equal 0.0\nvariable Fs equal 0.0\n";
  if (spec.effects.species_drive && ph.drive_alpha != 0.0) {
    const double f_l = ph.drive_alpha * sys.mean_mass(kLarge) * ph.gravity;
    in << "fix drive_l type1 addforce 0.0 " << num(f_l) << " 0.0\n"
       << "fix drive_s type2 addforce 0.0 " << num(-f_l * N_l / N_s) << " 0.0\n";
  }
  in << "compute ket bed ke\ncompute ker bed erotate/sphere\nvariable ke equal c_ket+c_ker\n"
     << "compute ncontact bed contact/atom\ncompute contacts bed reduce sum c_ncontact\n"
     << "variable contacts equal c_contacts\n"
     << "fix series all ave/time " << st.every << " 1 " << st.every
     << " v_Fl v_Fs v_delta v_lidz v_ke v_lidf v_contacts file " << kLammpsSeries << " format \" %.17g\"\n";
  if (st.snap_every > 0)
    in << "dump snapshots bed custom " << st.snap_every << " snapshots.txt id type x y z\n"
       << "dump_modify snapshots sort id format float %.17g first no\n";
  in << "run " << st.start << "\n"
     << "print \"$(v_delta:%.17g)\" file delta_at_start.txt screen no\n";
  if (st.profile_samples() > 0) {
    // The window's bins from z = 0 to the box top (read back up to the bins ShearCell keeps):
    // per-sample sums, averaged over the samples (norm none).
    // (one diameter per species: a type's volume is a constant)
    const double V_l = pi / 6.0 * d_l * d_l * d_l, V_s = pi / 6.0 * d_s * d_s * d_s;
    in << "variable vol atom (type==1)*" << num(V_l) << "+(type==2)*" << num(V_s) << "\n"
       << "variable voll atom (type==1)*" << num(V_l) << "\n"
       << "variable w atom mass*" << num(g) << "-(type==1)*v_Fl-(type==2)*v_Fs\n"
       << "compute bins bed chunk/atom bin/1d z 0.0 " << num(spec.profile_bin) << " bound z 0.0 " << num(z_top)
       << " units box discard yes\n"
       << "fix profiles bed ave/chunk " << st.every << " " << st.profile_samples() << " " << st.last_profile
       << " bins vx v_vol v_voll v_w norm none file " << kLammpsProfiles << " format \" %.17g\"\n";
  }
  in << "run " << st.shear - st.start << "\n";
  out.input = in.str();
  return out;
}

bool lmp_installed() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }

std::string lammps_shell_command(const std::filesystem::path& dir, int ranks) {
  const std::string lmp = ranks > 1 ? "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np " +
                                          std::to_string(ranks) + " lmp"
                                    : std::string("lmp");
  return "cd " + io::shell_word(dir.string()) + " && " + lmp + " -in " + kLammpsInput + " -log log.lammps -screen none";
}

LammpsLoop last_lammps_loop(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line;
  LammpsLoop loop;
  bool found = false;
  while (std::getline(in, line)) {
    LammpsLoop l;
    if (std::sscanf(line.c_str(), "Loop time of %lf on %d procs for %lld steps", &l.seconds, &l.procs, &l.steps) == 3) {
      loop = l;
      found = true;
    }
  }
  if (!found) throw std::runtime_error(log.string() + ": no \"Loop time\" line (LAMMPS did not finish a run)");
  return loop;
}

namespace {

std::runtime_error bad_file(const std::filesystem::path& f, const std::string& why) {
  return std::runtime_error(f.string() + ": " + why);
}

// The numeric rows of a LAMMPS output file, comments (#) skipped.
std::vector<std::vector<double>> numeric_rows(const std::filesystem::path& f) {
  std::ifstream in(f);
  if (!in) throw bad_file(f, "missing (the LAMMPS run did not write it; see log.lammps beside it)");
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::vector<double> row;
    double v = 0.0;
    while (s >> v) row.push_back(v);
    if (!row.empty()) rows.push_back(std::move(row));
  }
  return rows;
}

double single_value(const std::filesystem::path& f, std::size_t index) {
  std::ifstream in(f);
  std::vector<double> v;
  double x = 0.0;
  while (in >> x) v.push_back(x);
  if (v.size() <= index) throw bad_file(f, "missing or truncated");
  return v[index];
}

}  // namespace

ShearRecord read_lammps_record(const std::filesystem::path& dir, const ShearCell& cell) {
  const ShearCellSpec& spec = cell.spec();
  const System& sys = cell.system();
  const ProtocolSteps st = protocol_steps(spec, sys.dt());
  ShearRecord rec;

  // The series: one row per sampling step k = every, 2 every, ... (the row at step 0 is the
  // state at shear onset, which ShearCell does not sample).
  const std::filesystem::path series = dir / kLammpsSeries;
  std::map<long long, std::vector<double>> by_step;
  for (auto& row : numeric_rows(series)) {
    if (row.size() != 8) throw bad_file(series, "a row without its 8 columns (step and 7 values)");
    const auto step = std::llround(row[0]);
    if (step > 0) by_step.emplace(step, std::move(row));
  }
  const long long samples = st.shear / st.every;
  if (static_cast<long long>(by_step.size()) != samples)
    throw bad_file(series, std::to_string(by_step.size()) + " samples where the scene has " + std::to_string(samples) +
                               " (an unfinished run, or another scene's)");
  double lid_force_window = 0.0;
  for (const auto& [step, row] : by_step) {
    rec.t.push_back(rec.t.empty() ? spec.sample_interval : rec.t.back() + spec.sample_interval);
    rec.F_res_l.push_back(row[1]);
    rec.F_res_s.push_back(row[2]);
    rec.delta.push_back(row[3]);
    rec.lid.push_back(row[4]);
    rec.kinetic_energy.push_back(row[5]);
    rec.touching_sum += std::llround(0.5 * row[7]);  // contact/atom counts each pair contact twice
    ++rec.touching_samples;
    if (step >= st.first_profile && step <= st.last_profile) lid_force_window += row[6];
  }
  rec.delta_at_start = single_value(dir / "delta_at_start.txt", 0);
  rec.window_started = true;

  const long long ns = st.profile_samples();
  if (ns > 0) {
    const std::filesystem::path prof = dir / kLammpsProfiles;
    const auto rows = numeric_rows(prof);
    // The last block: "step chunks count", then one row per chunk (chunk, z, count, 4 values).
    if (rows.empty()) throw bad_file(prof, "no averaged bins");
    std::size_t h = rows.size();
    while (h-- > 0)
      if (rows[h].size() == 3) break;
    if (h == static_cast<std::size_t>(-1) || std::llround(rows[h][0]) != st.last_profile)
      throw bad_file(prof, "no block of bins at the window's last sample");
    const auto chunks = static_cast<std::size_t>(std::llround(rows[h][1]));
    if (rows.size() < h + 1 + chunks) throw bad_file(prof, "truncated block of bins");
    // ShearCell keeps ceil(1.2 max(H, bin) / bin) bins, H the lid at the window's first sample.
    const double bw = spec.profile_bin;
    const double H = by_step.at(st.first_profile)[4];
    const auto nb = std::min(chunks, static_cast<std::size_t>(std::ceil(1.2 * std::max(H, bw) / bw)));
    const double S = static_cast<double>(ns);
    std::vector<double> weight(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      const auto& r = rows[h + 1 + b];
      if (r.size() != 7) throw bad_file(prof, "a bin row without its 7 columns");
      rec.bin_n.push_back(S * r[2]);
      rec.bin_u.push_back(S * r[3]);
      rec.bin_vol.push_back(S * r[4]);
      rec.bin_vol_l.push_back(S * r[5]);
      weight[b] = r[6];  // per-sample mean of sum(m g - F_res) in the bin
    }
    // sigma_zz at a bin's centre, summed over the samples as ShearCell sums it (linear in the
    // lid force and the weights, so the sums follow from their means).
    const double area = sys.lid_area();
    rec.bin_sigma.assign(nb, 0.0);
    double sigma = lid_force_window / area;  // sum over the samples at the top of the top bin
    for (std::size_t b = nb; b-- > 0;) {
      rec.bin_sigma[b] = sigma + 0.5 * S * weight[b] / area;
      sigma += S * weight[b] / area;
    }
    rec.profile_samples = static_cast<std::size_t>(ns);
  }

  if (st.snap_every > 0) {  // the dump: "ITEM: TIMESTEP", then the atoms by id, large and small
    const std::filesystem::path f = dir / "snapshots.txt";
    std::ifstream in(f);
    if (!in) throw bad_file(f, "missing");
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("ITEM: TIMESTEP", 0) != 0) continue;
      long long step = 0;
      std::size_t count = 0;
      in >> step;
      while (std::getline(in, line) && line.rfind("ITEM: ATOMS", 0) != 0)
        if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) in >> count;
      Snapshot s;
      s.time = static_cast<double>(step) * sys.dt();
      for (std::size_t k = 0; k < count; ++k) {
        long long id = 0;
        int type = 0;
        double x = 0, y = 0, z = 0;
        if (!(in >> id >> type >> x >> y >> z)) throw bad_file(f, "truncated snapshot");
        auto& dst = type == 1 ? s.large : s.small;
        dst.insert(dst.end(), {x, y, z});
      }
      if (step > 0) rec.snapshots.push_back(std::move(s));  // the dump's step 0 is shear onset, not a snapshot
    }
  }
  return rec;
}

}  // namespace segflow::dem
