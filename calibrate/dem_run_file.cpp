#include "calibrate/dem_run_file.hpp"

#include <numeric>
#include <sstream>

#include "dem/scene_spec.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/scene_schema.hpp"
#include "io/xdmf.hpp"

namespace segflow::calibrate {

namespace fs = std::filesystem;

namespace {

// The ParaView sidecar: one temporal collection of point clouds per species, read from the
// snapshots in the HDF5 file.
std::string xdmf_text(const std::string& h5_name, const dem::ShearCellResult& r) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  const std::size_t T = r.snapshots.size();
  for (const char* sp : {"large", "small"}) {
    const bool large = std::string(sp) == "large";
    const std::size_t N = large ? r.n_large : r.n_small;
    if (N == 0 || T == 0) continue;
    o << "  <Grid Name=\"" << sp << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t t = 0; t < T; ++t) {
      o << "   <Grid Name=\"" << sp << "_" << t << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << r.snapshots[t].time << "\"/>\n"
        << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << N << "\"/>\n"
        << "    <Geometry GeometryType=\"XYZ\">\n"
        << io::xdmf_time_slice(h5_name, std::string("/particles/") + sp + "/position/value", t, T, {N, 3}, "     ")
        << "    </Geometry>\n"
        << "    <Attribute Name=\"diameter\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "     <DataItem Dimensions=\"" << N << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name
        << ":/particles/" << sp << "/diameter</DataItem>\n    </Attribute>\n   </Grid>\n";
    }
    o << "  </Grid>\n";
  }
  o << " </Domain>\n</Xdmf>\n";
  return o.str();
}

}  // namespace

void write_dem_run(const fs::path& h5, const fs::path& xdmf, const std::string& resolved_scene, const std::string& command,
                   const dem::ShearCell& cell, const dem::ShearCellResult& r, double wall_seconds,
                   const DemRunEngine& engine) {
  const bool own = engine.name.empty();
  const dem::System& sys = cell.system();
  io::H5Writer w(h5);
  io::write_provenance(w, resolved_scene, command);
  w.write("/series/time", r.t, "s");
  w.write("/series/F_res_l", r.F_res_l, "N");
  w.write("/series/F_res_s", r.F_res_s, "N");
  w.write("/series/F_hat_l", r.F_hat_l_series, "1");
  w.write("/series/F_hat_s", r.F_hat_s_series, "1");
  w.write("/series/delta", r.delta, "m");
  w.write("/series/lid_height", r.lid_height, "m");
  w.write("/series/kinetic_energy", r.kinetic_energy, "J");
  w.attribute("/series", "time_origin", std::string("shear onset"));
  if (!r.z.empty()) {
    w.write("/profiles/z", r.z, "m");
    w.write("/profiles/u", r.u, "m/s");
    w.write("/profiles/solid_fraction", r.phi, "1");
    w.write("/profiles/c_l", r.c_l_profile, "1");
    w.write("/profiles/pressure", r.pressure, "Pa");
    w.attribute("/profiles", "pressure_definition",
                std::string("sigma_zz from the vertical momentum balance: lid force plus the weight minus the "
                            "restoring force of the particles above, per area"));
    w.attribute("/profiles", "binning", std::string("particle centres; solid fraction = centre-binned volume"));
  }
  // Snapshots in id order per species (H5MD-like), with the diameters.
  const dem::Particles& p = sys.particles();
  std::vector<double> dl(r.n_large), ds(r.n_small);
  {
    std::vector<std::size_t> idx(p.size());
    for (std::size_t q = 0; q < p.size(); ++q) idx[static_cast<std::size_t>(p.id[q])] = q;
    std::size_t il = 0, is = 0;
    for (std::size_t q : idx) (p.species[q] == dem::kLarge ? dl[il++] : ds[is++]) = 2.0 * p.radius[q];
  }
  std::vector<double> times;
  for (const auto& s : r.snapshots) times.push_back(s.time);
  for (const char* sp : {"large", "small"}) {
    const bool large = std::string(sp) == "large";
    const std::size_t N = large ? r.n_large : r.n_small;
    const std::string g = std::string("/particles/") + sp;
    w.write(g + "/diameter", large ? dl : ds, "m");
    if (r.snapshots.empty() || N == 0) continue;
    std::vector<double> all;
    for (const auto& s : r.snapshots) {
      const auto& v = large ? s.large : s.small;
      all.insert(all.end(), v.begin(), v.end());
    }
    w.write(g + "/position/value", all, "m", {r.snapshots.size(), N, 3});
    w.write(g + "/position/time", times, "s");
  }
  w.group("/results");
  auto A = [&](const char* name, double v) { w.attribute("/results", name, v); };
  A("c_l", r.c_l);
  A("F_hat_l", r.F_hat_l);
  A("F_hat_s", r.F_hat_s);
  A("F_hat_l_se", r.F_hat_l_se);
  A("F_hat_s_se", r.F_hat_s_se);
  A("F_hat_l_block_std", r.F_hat_l_block);
  A("F_hat_s_block_std", r.F_hat_s_block);
  A("tau_int_l_samples", r.stats_l.tau_int);
  A("tau_int_s_samples", r.stats_s.tau_int);
  A("sum_rule_residual", r.sum_rule_residual);
  A("inertial_number", r.inertial_number);
  A("core_pressure", r.core_pressure);
  A("solid_fraction", r.solid_fraction);
  A("lid_height_mean", r.lid_mean);
  A("lid_height_std", r.lid_std);
  A("contacts_per_particle", r.contacts_per_particle);
  // the spring as it ran: K_r in N/m and as kappa = K_r d_l / (M g), whichever the scene gave
  A("restoring_stiffness", sys.physics().K_r);
  if (sys.physics().gravity > 0.0)
    A("restoring_kappa", sys.physics().K_r * cell.spec().bed.d_l / (sys.total_mass() * sys.physics().gravity));
  A("delta_mean_over_d_l", r.stats_delta.mean / cell.spec().bed.d_l);
  A("delta_tau_int_seconds", r.stats_delta.tau_int * cell.spec().sample_interval);  // the spring's relaxation
  if (own) A("neighbor_builds", static_cast<double>(sys.counters().neighbor_builds));
  A("wall_seconds", wall_seconds);
  // the whole run's wall time (preparation, sampling and output included), not stepping alone
  // as in `segflow bench dem`
  const double steps = own ? static_cast<double>(sys.counters().steps) : static_cast<double>(engine.steps);
  if (steps > 0) A("wall_ns_per_particle_step", 1e9 * wall_seconds / (steps * static_cast<double>(p.size())));
  w.attribute("/results", "n_large", static_cast<std::int64_t>(r.n_large));
  w.attribute("/results", "n_small", static_cast<std::int64_t>(r.n_small));
  w.attribute("/results", "threads", static_cast<std::int64_t>(own ? sys.threads() : 1));
  w.attribute("/results", "device", own ? std::string(sys.accelerated() ? "gpu" : "cpu") : engine.name);
  if (!own) w.attribute("/results", "mpi_ranks", static_cast<std::int64_t>(engine.ranks));
  if (!own) w.attribute("/results", "engine_version", engine.version);
  w.group("/quality");
  auto Q = [&](const char* name, bool ok) { w.attribute("/quality", name, static_cast<std::int64_t>(ok ? 1 : 0)); };
  w.attribute("/quality", "core_slope_over_shear_rate", r.quality.core_slope);
  w.attribute("/quality", "core_r2", r.quality.core_r2);
  w.attribute("/quality", "delta_at_window_start", r.quality.delta_at_start);
  w.attribute("/quality", "lid_fluctuation", r.quality.lid_fluctuation);
  Q("slope_ok", r.quality.slope_ok);
  Q("delta_ok", r.quality.delta_ok);
  Q("stationary_ok", r.quality.stationary_ok);
  Q("lid_ok", r.quality.lid_ok);
  Q("all_ok", r.quality.all_ok());
  w.commit();
  io::write_text_atomic(xdmf, xdmf_text(h5.filename().string(), r));
}


DemRunFile read_dem_run(const std::filesystem::path& path, bool need_snapshots) {
  const io::H5Reader r(path);
  if (!r.exists("/results") || !r.has_attribute("/", "scene"))
    throw io::SceneError(path.string() + ": not a segflow dem_run.h5 (no /results or scene)");
  DemRunFile f{path.string(), io::load_scene_text(r.attribute_string("/", "scene"), path.string(), io::scene_schema()),
               {}, {}};
  f.spec = dem::shear_cell_spec(f.scene);
  f.c_l = r.attribute_double("/results", "c_l");
  f.inertial_number = r.attribute_double("/results", "inertial_number");
  f.core_pressure = r.attribute_double("/results", "core_pressure");
  f.solid_fraction = r.attribute_double("/results", "solid_fraction");
  f.F_hat_l = r.attribute_double("/results", "F_hat_l");
  f.F_hat_l_se = r.attribute_double("/results", "F_hat_l_se");
  f.wall_seconds = r.attribute_double("/results", "wall_seconds");
  f.quality_ok = r.has_attribute("/quality", "all_ok") && r.attribute_int("/quality", "all_ok") == 1;
  const std::vector<double> lid = r.doubles("/series/lid_height");
  f.lid_height = lid.empty() ? 0.0 : std::accumulate(lid.begin(), lid.end(), 0.0) / static_cast<double>(lid.size());
  if (!r.exists("/particles/large/position/value")) {
    if (need_snapshots)
      throw io::SceneError(path.string() + ": no particle snapshots (dem.run.snapshot_interval = 0)");
    return f;
  }
  dem::SnapshotSeries& s = f.snapshots;
  s.time = r.doubles("/particles/large/position/time");
  s.d_large = r.doubles("/particles/large/diameter");
  s.d_small = r.doubles("/particles/small/diameter");
  const auto L = r.doubles("/particles/large/position/value"), S = r.doubles("/particles/small/position/value");
  const std::size_t T = s.time.size(), nl = 3 * s.d_large.size(), ns = 3 * s.d_small.size();
  if (L.size() != T * nl || S.size() != T * ns)
    throw io::SceneError(path.string() + ": particle snapshots of the wrong size");
  for (std::size_t t = 0; t < T; ++t) {
    s.large.emplace_back(L.begin() + static_cast<long>(t * nl), L.begin() + static_cast<long>((t + 1) * nl));
    s.small.emplace_back(S.begin() + static_cast<long>(t * ns), S.begin() + static_cast<long>((t + 1) * ns));
  }
  return f;
}

}  // namespace segflow::calibrate
