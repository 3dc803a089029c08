// segflow transport end to end on tiny species-drive runs: it reduces them, groups the replicas,
// writes transport.h5, transport.csv and drag.toml, and refuses a run without the drive.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "io/drag_io.hpp"
#include "io/h5.hpp"
#include "tests/support.hpp"

namespace fs = std::filesystem;
using namespace segflow;

TEST_CASE("segflow transport: drive runs -> K, c_d, D per bin and drag.toml, a run without the drive is refused",
          "[transport][cli]") {
  const fs::path dir = segflow::testing::fresh_dir("transport");
  const std::string bin = SEGFLOW_BIN, tiny = std::string(SEGFLOW_SOURCE_DIR) + "/tests/dem/data/dem_tiny.toml";
  // a fast shear so that the MSD's lags (3-10 strains) fit the short run
  const std::string drive =
      " --set 'dem.effects=[\"gravity\", \"contacts\", \"walls\", \"shear_stabilizer\", \"restoring_spring\", "
      "\"species_drive\"]' --set dem.flow.shear_rate=100 --set dem.run.shear_time=0.15 --set dem.run.snapshot_interval=0.005 "
      "--threads 1";
  std::string runs;
  for (const char* c : {"0.3", "0.6"})
    for (int seed : {1, 2}) {
      const fs::path out = dir / (std::string("c") + c + "_s" + std::to_string(seed));
      const auto r = segflow::testing::run_command(bin + " dem " + tiny + drive + " --set dem.c_l=" + c +
                                                   " --set dem.seed=" + std::to_string(seed) + " -o " + out.string());
      INFO(r.output);
      REQUIRE(r.status == 0);
      runs += " " + (out / "dem_run.h5").string();
    }
  const auto t = segflow::testing::run_command(bin + " transport" + runs + " --terms 1 -o " + (dir / "reduced").string());
  INFO(t.output);
  REQUIRE(t.status == 0);
  const io::H5Reader h(dir / "reduced" / "transport.h5");
  const auto K = h.doubles("/points/K"), K_se = h.doubles("/points/K_se"), beds = h.doubles("/points/beds");
  REQUIRE(K.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(beds[k] == 2.0);
    CHECK(std::isfinite(K[k]));
    CHECK(K_se[k] > 0.0);  // two independent beds never agree exactly
  }
  CHECK(h.doubles("/points/profile_0/D").size() >= 2);
  CHECK(fs::exists(dir / "reduced" / "transport.csv"));
  const io::DragFile d = io::read_drag_file((dir / "reduced" / "drag.toml").string());
  CHECK(d.closure.terms.size() == 1);
  // a force-meter run has no drive to measure: refused naming the effect, nothing written
  const fs::path meter = dir / "meter";
  REQUIRE(segflow::testing::run_command(bin + " dem " + tiny + " --threads 1 -o " + meter.string()).status == 0);
  const auto bad = segflow::testing::run_command(bin + " transport " + (meter / "dem_run.h5").string() + " -o " +
                                                 (dir / "bad").string());
  CHECK(bad.status == 2);
  CHECK_THAT(bad.output, Catch::Contains("species_drive"));
  CHECK_FALSE(fs::exists(dir / "bad"));
}
