#include "dem/checkpoint.hpp"

#include <cstdint>
#include <sstream>
#include <vector>

#include "io/h5.hpp"

namespace segflow::dem {

namespace {

constexpr const char* kFormat = "segflow dem checkpoint 3";  // 3: effect counters count visits

std::vector<std::int64_t> widen(const std::vector<std::int32_t>& v) { return {v.begin(), v.end()}; }
std::vector<std::int64_t> widen(const std::vector<std::uint8_t>& v) { return {v.begin(), v.end()}; }
template <class T>
std::vector<T> narrow(const std::vector<std::int64_t>& v) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out[k] = static_cast<T>(v[k]);
  return out;
}

// The first line where two scene texts differ, with its table, for the refusal message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb, table;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(ia, la)), gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga && !gb) return "";
    if (ga && gb && la == lb) {
      if (!la.empty() && la[0] == '[') table = la + " ";
      continue;
    }
    return "checkpoint has " + (ga ? "\"" + table + la + "\"" : "nothing more") + ", this scene has " +
           (gb ? "\"" + table + lb + "\"" : "nothing more");
  }
}

}  // namespace

// Every member of System and ShearCell that the future of a run depends on, by name. Adding a
// member to either class means adding it here (the bit-identity test fails otherwise).
struct CheckpointAccess {
  template <class F>
  static void system_reals(System& s, F&& f) {
    f("time", s.st_.time);
    f("lid_z", s.st_.lid.z);
    f("lid_vz", s.st_.lid.vz);
    f("lid_pvz", s.st_.lid.pvz);
    f("lid_fz", s.st_.lid.fz);
    f("lid_x", s.st_.lid.x);
    f("vol_l", s.bed_.vol_l);
    f("vol_s", s.bed_.vol_s);
    f("mbar_l", s.bed_.mbar_l);
    f("mbar_s", s.bed_.mbar_s);
    f("Z_l", s.st_.Z_l);
    f("Z_s", s.st_.Z_s);
    f("spring_large", s.st_.spring.large);
    f("spring_small", s.st_.spring.small);
    f("spring_delta", s.st_.spring.delta);
    f("build_time", s.st_.build_time);
    f("build_shear", s.st_.build_shear);
    f("cut_max", s.bed_.cut_max);
    f("skin", s.nl_.skin);
    f("timer_integrate", s.timers_.integrate);
    f("timer_neighbor", s.timers_.neighbor);
    f("timer_contacts", s.timers_.contacts);
    f("timer_effects", s.timers_.effects);
  }
  template <class F>
  static void system_integers(System& s, F&& f) {
    f("gravity_visits", s.st_.counters.gravity);
    f("contacts_visits", s.st_.counters.contacts);
    f("walls_visits", s.st_.counters.walls);
    f("shear_stabilizer_visits", s.st_.counters.shear_stabilizer);
    f("restoring_spring_visits", s.st_.counters.restoring_spring);
    f("steps", s.st_.counters.steps);
    f("neighbor_builds", s.st_.counters.neighbor_builds);
    f("touching", s.st_.counters.touching);
    f("list_builds", s.nl_.builds);
  }
  template <class F>
  static void cell_series(ShearCell& c, F&& f) {
    f("t", c.t_);
    f("F_res_l", c.Fl_);
    f("F_res_s", c.Fs_);
    f("delta", c.delta_);
    f("lid", c.lid_);
    f("kinetic_energy", c.ke_);
    f("bin_u", c.bin_u_);
    f("bin_n", c.bin_n_);
    f("bin_vol", c.bin_vol_);
    f("bin_vol_l", c.bin_vol_l_);
    f("bin_sigma", c.bin_sigma_);
  }

  // Non-const: an accelerated run's host copy is brought up to date first, and the walks below
  // take non-const references so that one list serves writing and reading (writing only reads).
  static void write(const std::filesystem::path& file, ShearCell& cell, const CheckpointInfo& info) {
    System& s = cell.sys_;
    s.synchronize();  // an accelerated run: bring the host copy up to date first
    io::H5Writer w(file);
    w.write("/identity", std::vector<std::string>{info.identity});
    w.group("/system");
    w.attribute("/", "format", std::string(kFormat));
    w.attribute("/", "threads", static_cast<std::int64_t>(info.threads));
    w.attribute("/", "wall_seconds", info.wall_seconds);
    w.attribute("/", "device", info.device);
    w.attribute("/", "particles", static_cast<std::int64_t>(s.p_.size()));
    for (const Particles::NamedArray& a : s.p_.double_arrays()) w.write(std::string("/particles/") + a.name, *a.values, "SI");
    w.write("/particles/species", widen(s.p_.species), "1");
    w.write("/particles/id", widen(s.p_.id), "1");
    w.write("/neighbors/start", widen(s.nl_.start), "1");
    w.write("/neighbors/j", widen(s.nl_.j), "1");
    w.write("/neighbors/m_eff", s.nl_.m_eff, "kg");
    w.write("/neighbors/xi", s.nl_.xi, "m");
    if (!s.glued_.empty()) {  // the glued spheres themselves follow from the scene; their springs do not
      w.write("/glued/slot_j", widen(s.glued_.slot_j), "1");
      w.write("/glued/slot_xi", s.glued_.slot_xi, "m");
    }
    system_reals(s, [&](const char* n, double& v) { w.attribute("/system", n, v); });
    system_integers(s, [&](const char* n, std::int64_t& v) { w.attribute("/system", n, v); });
    w.attribute("/system", "shearing", static_cast<std::int64_t>(s.shearing_));
    w.attribute("/system", "rebuild_due", static_cast<std::int64_t>(s.st_.rebuild_due));
    w.attribute("/system", "n_l", static_cast<std::int64_t>(s.bed_.n_l));
    w.attribute("/system", "n_s", static_cast<std::int64_t>(s.bed_.n_s));

    w.group("/cell");
    cell_series(cell, [&](const char* n, std::vector<double>& v) { w.write(std::string("/cell/") + n, v, "SI"); });
    w.attribute("/cell", "phase", static_cast<std::int64_t>(cell.phase_));
    w.attribute("/cell", "phase_step", cell.phase_step_);
    w.attribute("/cell", "touching_sum", cell.touching_sum_);
    w.attribute("/cell", "touching_samples", cell.touching_samples_);
    w.attribute("/cell", "delta_at_start", cell.delta_at_start_);
    w.attribute("/cell", "window_started", static_cast<std::int64_t>(cell.window_started_));
    w.attribute("/cell", "profile_samples", static_cast<std::int64_t>(cell.profile_samples_));
    std::vector<double> st, sl, ss;
    for (const Snapshot& sn : cell.snaps_) {
      st.push_back(sn.time);
      sl.insert(sl.end(), sn.large.begin(), sn.large.end());
      ss.insert(ss.end(), sn.small.begin(), sn.small.end());
    }
    w.write("/cell/snapshots/time", st, "s");
    w.write("/cell/snapshots/large", sl, "m");
    w.write("/cell/snapshots/small", ss, "m");
    w.commit();
  }

  static CheckpointInfo read(const std::filesystem::path& file, ShearCell& cell, const std::string& identity) {
    io::H5Reader r(file);
    const std::string name = file.string();
    std::string format;
    try {
      format = r.attribute_string("/", "format");
    } catch (const std::exception&) {
    }
    if (format != kFormat) throw std::runtime_error(name + ": not a segflow DEM checkpoint (format \"" + format + "\")");
    CheckpointInfo info;
    const auto ids = r.strings("/identity");
    info.identity = ids.empty() ? "" : ids[0];
    if (info.identity != identity)
      throw CheckpointMismatch(name + " was written for a different scene: " + first_difference(info.identity, identity));
    info.threads = static_cast<int>(r.attribute_int("/", "threads"));
    info.wall_seconds = r.attribute_double("/", "wall_seconds");
    info.device = r.attribute_string("/", "device");
    System& s = cell.sys_;
    if (s.accelerated()) throw std::logic_error("read_checkpoint: restore before attaching an accelerator");
    const auto n = static_cast<std::size_t>(r.attribute_int("/", "particles"));
    if (n != s.p_.size())
      throw CheckpointMismatch(name + " holds " + std::to_string(n) + " particles, this scene's bed " +
                               std::to_string(s.p_.size()));
    for (const Particles::NamedArray& a : s.p_.double_arrays()) {
      *a.values = r.doubles(std::string("/particles/") + a.name);
      if (a.values->size() != n) throw std::runtime_error(name + ": /particles/" + a.name + " has the wrong length");
    }
    s.p_.species = narrow<std::uint8_t>(r.integers("/particles/species"));
    s.p_.id = narrow<std::int32_t>(r.integers("/particles/id"));
    s.nl_.start = narrow<std::int32_t>(r.integers("/neighbors/start"));
    s.nl_.j = narrow<std::int32_t>(r.integers("/neighbors/j"));
    s.nl_.m_eff = r.doubles("/neighbors/m_eff");
    s.nl_.xi = r.doubles("/neighbors/xi");
    if (s.p_.species.size() != n || s.p_.id.size() != n || s.nl_.start.size() != n + 1 ||
        s.nl_.m_eff.size() != s.nl_.j.size() || s.nl_.xi.size() != 3 * s.nl_.j.size() ||
        static_cast<std::size_t>(s.nl_.start.back()) != s.nl_.j.size())
      throw std::runtime_error(name + ": inconsistent particle or neighbour arrays");
    if (!s.glued_.empty()) {
      auto j = narrow<std::int32_t>(r.integers("/glued/slot_j"));
      auto xi = r.doubles("/glued/slot_xi");
      if (j.size() != s.glued_.slot_j.size() || xi.size() != s.glued_.slot_xi.size())
        throw std::runtime_error(name + ": inconsistent bumpy-wall springs");
      s.glued_.slot_j = std::move(j);
      s.glued_.slot_xi = std::move(xi);
    }
    system_reals(s, [&](const char* k, double& v) { v = r.attribute_double("/system", k); });
    system_integers(s, [&](const char* k, std::int64_t& v) { v = r.attribute_int("/system", k); });
    s.shearing_ = r.attribute_int("/system", "shearing") != 0;
    s.st_.rebuild_due = r.attribute_int("/system", "rebuild_due") != 0;
    s.bed_.n_l = static_cast<std::size_t>(r.attribute_int("/system", "n_l"));
    s.bed_.n_s = static_cast<std::size_t>(r.attribute_int("/system", "n_s"));

    cell_series(cell, [&](const char* k, std::vector<double>& v) { v = r.doubles(std::string("/cell/") + k); });
    cell.phase_ = static_cast<Phase>(r.attribute_int("/cell", "phase"));
    cell.phase_step_ = r.attribute_int("/cell", "phase_step");
    cell.touching_sum_ = r.attribute_int("/cell", "touching_sum");
    cell.touching_samples_ = r.attribute_int("/cell", "touching_samples");
    cell.delta_at_start_ = r.attribute_double("/cell", "delta_at_start");
    cell.window_started_ = r.attribute_int("/cell", "window_started") != 0;
    cell.profile_samples_ = static_cast<std::size_t>(r.attribute_int("/cell", "profile_samples"));
    const auto st = r.doubles("/cell/snapshots/time"), sl = r.doubles("/cell/snapshots/large"),
               ss = r.doubles("/cell/snapshots/small");
    const std::size_t nl3 = 3 * s.bed_.n_l, ns3 = 3 * s.bed_.n_s;
    if (sl.size() != st.size() * nl3 || ss.size() != st.size() * ns3)
      throw std::runtime_error(name + ": inconsistent snapshot arrays");
    cell.snaps_.clear();
    for (std::size_t k = 0; k < st.size(); ++k) {
      Snapshot sn;
      sn.time = st[k];
      sn.large.assign(sl.begin() + static_cast<std::ptrdiff_t>(k * nl3), sl.begin() + static_cast<std::ptrdiff_t>((k + 1) * nl3));
      sn.small.assign(ss.begin() + static_cast<std::ptrdiff_t>(k * ns3), ss.begin() + static_cast<std::ptrdiff_t>((k + 1) * ns3));
      cell.snaps_.push_back(std::move(sn));
    }
    return info;
  }
};

void write_checkpoint(const std::filesystem::path& file, ShearCell& cell, const CheckpointInfo& info) {
  CheckpointAccess::write(file, cell, info);
}

CheckpointInfo read_checkpoint(const std::filesystem::path& file, ShearCell& cell, const std::string& identity) {
  return CheckpointAccess::read(file, cell, identity);
}

}  // namespace segflow::dem
