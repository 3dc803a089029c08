#include "calibrate/dem_run_file.hpp"

#include <numeric>

#include "dem/scene_spec.hpp"
#include "io/h5.hpp"
#include "io/scene_schema.hpp"

namespace segflow::calibrate {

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
