// The continuum commands end to end: a band only where the closure file carries errors (and a
// zero band for zero errors), the report drawing bands only where the fields have them, a
// covariance no correlation can have refused naming its key; `segregate` giving back the shipped
// ranking from the shipped DEM profiles and refusing a force-meter run.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/h5.hpp"
#include "tests/support.hpp"

using namespace segflow;
using segflow::testing::max_abs_of;

namespace {

const std::string kClosure = std::string(SEGFLOW_SOURCE_DIR) + "/calibrate/data/closure_R2.toml";

}  // namespace

TEST_CASE("uncertainty: no covariance, no band", "[continuum][uncertainty][cli]") {
  namespace fs = std::filesystem;
  const fs::path dir = segflow::testing::fresh_dir("band");
  const fs::path closure = dir / "no_errors.toml";
  {
    std::ofstream f(closure);
    f << "[closure]\nmodel = \"tanh\"\n[tanh]\nF_l0 = 1.84\nF_s0 = 0.06\n";
  }
  const std::string chute = std::string(SEGFLOW_SOURCE_DIR) + "/cases/chute_1d.toml";
  const std::string base = std::string(SEGFLOW_BIN) + " solve " + chute + " --models tanh --set continuum.solver.cells_z=40";
  REQUIRE(segflow::testing::run_command(base + " --closure " + closure.string() + " -o " + (dir / "none").string()).status == 0);
  CHECK_FALSE(io::H5Reader(dir / "none" / "fields_tanh.h5").exists("/bands"));
  REQUIRE(segflow::testing::run_command(base + " --closure " + kClosure + " -o " + (dir / "fitted").string()).status == 0);
  const io::H5Reader r(dir / "fitted" / "fields_tanh.h5");
  REQUIRE(r.exists("/bands/sigma"));
  const auto sigma = r.doubles("/bands/sigma");
  CHECK(max_abs_of(sigma) > 0.0);
  for (double v : sigma) CHECK(std::isfinite(v));
  // errors of zero: a band, and it is zero everywhere
  {
    std::ofstream f(dir / "zero.toml");
    f << "[closure]\nmodel = \"tanh\"\n[tanh]\nF_l0 = 1.84\nF_l0_error = 0.0\nF_s0 = 0.06\nF_s0_error = 0.0\n"
         "covariance = 0.0\n";
  }
  REQUIRE(segflow::testing::run_command(base + " --closure " + (dir / "zero.toml").string() + " -o " + (dir / "zero").string())
              .status == 0);
  const io::H5Reader z(dir / "zero" / "fields_tanh.h5");
  REQUIRE(z.exists("/bands/sigma"));
  CHECK(max_abs_of(z.doubles("/bands/sigma")) == 0.0);
  CHECK(max_abs_of(z.doubles("/series/segregation_index_sigma")) == 0.0);
  // the report draws a band only where the fields carry one
  REQUIRE(segflow::testing::run_command(std::string(SEGFLOW_BIN) + " report " + (dir / "none").string() + " " +
                                        (dir / "fitted").string() + " -o " + (dir / "report").string() + " -q")
              .status == 0);
  const io::H5Reader rep(dir / "report" / "report_data.h5");
  bool with = false, without = false;
  for (const std::string& k : rep.children("/continuum")) {
    const std::string g = "/continuum/" + k + "/runs/tanh";
    (rep.exists(g + "/band_sigma") ? with : without) = true;
  }
  CHECK(with);
  CHECK(without);
  // a covariance in the file that no correlation can have is refused, naming the key
  {
    std::ofstream f(closure);
    f << "[closure]\nmodel = \"tanh\"\n[tanh]\nF_l0 = 1.84\nF_l0_error = 0.04\nF_s0 = 0.06\nF_s0_error = 0.02\n"
         "covariance = 0.001\n";
  }
  const auto bad = segflow::testing::run_command(base + " --closure " + closure.string() + " -o " + (dir / "bad").string());
  CHECK(bad.status != 0);
  CHECK_THAT(bad.output, Catch::Contains("tanh.covariance"));
}

TEST_CASE("segregate: the shipped DEM profiles give back the shipped ranking, a force-meter run is refused",
          "[segregate][cli]") {
  namespace fs = std::filesystem;
  const fs::path dir = segflow::testing::fresh_dir("segregate");
  const fs::path data = fs::path(SEGFLOW_SOURCE_DIR) / "calibrate" / "data" / "free_segregation_R2";
  // the shipped comparison's own inputs: the measured drag and D(z) of the transport dataset
  const fs::path transport = fs::path(SEGFLOW_SOURCE_DIR) / "calibrate" / "data" / "transport_R2";
  const auto run = segflow::testing::run_command(std::string(SEGFLOW_BIN) + " segregate " +
                                                 (data / "dem_profiles.h5").string() + " --closure " + kClosure +
                                                 " --drag " + (transport / "drag.toml").string() + " --transport " +
                                                 (transport / "transport.h5").string() + " -o " + dir.string());
  INFO(run.output);
  REQUIRE(run.status == 0);
  const io::H5Reader shipped(data / "comparison.h5"), again(dir / "comparison.h5");
  for (const std::string& p : shipped.children("/predictions")) {
    INFO(p);
    const std::string g = "/predictions/" + p;
    CHECK(again.attribute_int(g, "rank") == shipped.attribute_int(g, "rank"));
    CHECK(again.attribute_double(g, "profile_rms_error") ==
          Approx(shipped.attribute_double(g, "profile_rms_error")).epsilon(1e-4));  // the solves agree to ~rtol
  }
  // a bed held mixed by the spring during shear did not segregate freely: refused, naming the key
  const fs::path meter = dir / "meter";
  REQUIRE(segflow::testing::run_command(std::string(SEGFLOW_BIN) + " dem " + SEGFLOW_SOURCE_DIR +
                                        "/cases/shear_cell_quick.toml --set dem.box.length=4 --set dem.box.width=3 "
                                        "--set dem.box.depth=3 --set dem.run.settle_time=0.01 --set dem.run.shear_time=0.05 "
                                        "--set dem.run.average_start=0.02 --set dem.run.snapshot_interval=0.01 --threads 1 -o " +
                                        meter.string())
              .status == 0);
  const auto bad = segflow::testing::run_command(std::string(SEGFLOW_BIN) + " segregate " + (meter / "dem_run.h5").string() +
                                                 " " + (meter / "dem_run.h5").string() + " --closure " + kClosure +
                                                 " -o " + (dir / "bad").string());
  CHECK(bad.status == 2);
  CHECK_THAT(bad.output, Catch::Contains("dem.restoring_spring.acts"));
  CHECK_FALSE(fs::exists(dir / "bad"));
}

TEST_CASE("bench continuum --targets times the three target scenes and writes their rows", "[cli][bench]") {
  namespace fs = std::filesystem;
  // the shipped scenes on coarse grids, resolved into a cases folder of their own
  const fs::path dir = segflow::testing::fresh_dir("bench_targets"), cases = dir / "cases";
  fs::create_directories(cases);
  const std::string bin = SEGFLOW_BIN;
  for (const char* s : {"shear_layer_1d", "tumbler_2d", "heap_2d"}) {
    const std::string grid = std::string(s) == "shear_layer_1d"
                                 ? " --set continuum.solver.cells_z=40"
                                 : " --set continuum.solver.cells_x=16 --set continuum.solver.cells_z=8";
    const auto r = segflow::testing::run_command(bin + " scene check " + SEGFLOW_SOURCE_DIR + "/cases/" + s + ".toml" +
                                                 grid + " 2>/dev/null");
    REQUIRE(r.status == 0);
    std::ofstream(cases / (std::string(s) + ".toml")) << r.output;
  }
  const auto run = segflow::testing::run_command(bin + " bench continuum --targets --cases " + cases.string() + " -o " +
                                                 (dir / "out").string());
  INFO(run.output);
  REQUIRE(run.status == 0);
  std::ifstream csv(dir / "out" / "bench_continuum_scenes.csv");
  std::string line, all;
  int rows = 0;
  std::getline(csv, line);
  CHECK(line.rfind("scene,cells_x,cells_z,method,steps,seconds,target_seconds", 0) == 0);
  while (std::getline(csv, line)) {
    ++rows;
    all += line + "\n";
  }
  CHECK(rows == 3);
  CHECK_THAT(all, Catch::Contains("tumbler_2d,16,8,"));
  CHECK_THAT(all, Catch::Contains("shear_layer_1d,1,40,"));
}
