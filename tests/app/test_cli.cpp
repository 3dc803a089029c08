// The executable end to end: exit statuses, nothing written on bad input, results on good input.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tests/support.hpp"
#include "io/h5.hpp"

namespace fs = std::filesystem;
using segflow::testing::fresh_dir;

namespace {

int run(const std::string& args) {
  const std::string cmd = std::string(SEGFLOW_BIN) + " " + args + " > /dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}


void write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

}  // namespace

TEST_CASE("bad scenes exit with status 2 and write nothing", "[cli]") {
  const fs::path d = fresh_dir("cli_bad");
  const std::vector<std::string> bad = {
      "[mixture]\nsize_ratoi = 2\n", "[mixture]\nsize_ratio = 0.5\n", "", "[mixture\n", "[mixture]\nsize_ratio = nan\n",
      "[mixture]\nsize_ratio = 2\n[closure]\nintruder = \"custom\"\n",  // custom without F_l0/F_s0
      "[mixture]\nsize_ratio = 2\n[closure]\nF_l0 = 1.3\n",            // F_l0 with builtin limits
  };
  int k = 0;
  for (const std::string& text : bad) {
    const fs::path scene = d / ("s" + std::to_string(k++) + ".toml");
    write(scene, text);
    const fs::path out = d / "out";
    INFO(text);
    CHECK(run("closure table " + scene.string() + " -o " + out.string()) == 2);
    CHECK_FALSE(fs::exists(out));
  }
  CHECK(run("closure table /nonexistent.toml -o " + (d / "out").string()) == 2);
  CHECK(run("closure table --set mixture.size_ratio=9 -o " + (d / "out").string()) == 2);
  CHECK(run("closure table --no-such-flag") == 2);
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST_CASE("segflow dem refuses the LAMMPS engine's options on its own engine, writing nothing", "[cli]") {
  const fs::path d = fresh_dir("cli_engine_options");
  const std::string scene = std::string(SEGFLOW_SOURCE_DIR) + "/cases/shear_cell_quick.toml";
  CHECK(run("dem " + scene + " --ranks 2 -o " + (d / "out").string()) == 2);
  CHECK(run("dem " + scene + " --write-input -o " + (d / "out").string()) == 2);
  CHECK(run("dem " + scene + " --engine segflow --ranks 2 -o " + (d / "out").string()) == 2);
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST_CASE("the default closure table writes HDF5 and CSV with provenance", "[cli]") {
  const fs::path d = fresh_dir("cli_good");
  REQUIRE(run("closure table -q -o " + d.string()) == 0);
  REQUIRE(fs::exists(d / "closure_table.h5"));
  REQUIRE(fs::exists(d / "closure_table.csv"));
  segflow::io::H5Reader r(d / "closure_table.h5");
  const auto c = r.doubles("/closures/c_l");
  const auto Fl = r.doubles("/closures/tanh/F_hat_l"), Fs = r.doubles("/closures/tanh/F_hat_s");
  REQUIRE(c.size() == 101);
  for (std::size_t i = 0; i < c.size(); ++i) CHECK(c[i] * Fl[i] + (1 - c[i]) * Fs[i] == Approx(1.0).margin(1e-12));
  CHECK_THAT(r.attribute_string("/", "scene"), Catch::Contains("size_ratio = 2.0"));
  CHECK(r.attribute_double("/closures", "size_ratio") == 2.0);
  fs::remove_all(d);
}

TEST_CASE("version and help exit 0", "[cli]") {
  CHECK(run("--version") == 0);
  CHECK(run("--help") == 0);
  CHECK(run("closure fit --help") == 0);
  CHECK(run("") == 2);  // a command is required
}

TEST_CASE("closure fit on a bad data file exits 2 and writes no closure file", "[cli]") {
  const fs::path d = fresh_dir("cli_fit");
  write(d / "one.csv", "species,c_l,F_hat,sigma\nlarge,0.3,1.2,0.01\n");
  CHECK(run("closure fit " + (d / "one.csv").string() + " -o " + (d / "closure.toml").string()) == 2);
  CHECK_FALSE(fs::exists(d / "closure.toml"));
  fs::remove_all(d);
}

TEST_CASE("segflow solve: bad continuum scenes exit 2 and write nothing", "[cli][continuum]") {
  const fs::path d = fresh_dir("cli_solve_bad");
  const std::vector<std::string> bad = {
      "[mixture]\nsize_ratio = 2\n[continuum]\nterms = [\"advection\", \"segregation\"]\n",  // advection in 1D
      "[mixture]\nsize_ratio = 2\n[continuum]\nkinematics = \"heap_2d\"\n",                  // 2D without advection
      "[mixture]\nsize_ratio = 2\n[continuum]\nc_mean = 1.0\n",                              // pure: nothing to segregate
      "[mixture]\nsize_ratio = 2\n[continuum.solver]\nrtol = 0\n",
      "[mixture]\nsize_ratio = 2\n[continuum.solver]\nintegrator = \"rk4\"\n",
      "[mixture]\nsize_ratio = 2\n[continuum]\ndepht = 0.05\n",
      // found by the input fuzzer: rates that overflow double precision made CVODE fail (exit 1)
      "[mixture]\nsize_ratio = 2\n[continuum]\nshear_rate = 1e308\n",
      "[mixture]\nsize_ratio = 2\n[continuum]\ndepth = 1e-300\n",  // thinner than a grain
  };
  int k = 0;
  for (const std::string& text : bad) {
    const fs::path scene = d / ("s" + std::to_string(k++) + ".toml");
    write(scene, text);
    INFO(text);
    CHECK(run("solve " + scene.string() + " -o " + (d / "out").string()) == 2);
    CHECK_FALSE(fs::exists(d / "out"));
  }
  CHECK(run("solve --models tanh,nonsense -o " + (d / "out").string()) == 2);
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST_CASE("segflow solve writes fields, series and solver statistics that read back", "[cli][continuum]") {
  const fs::path d = fresh_dir("cli_solve_good");
  REQUIRE(run("solve " + std::string(SEGFLOW_SOURCE_DIR) + "/cases/shear_layer_1d.toml --models tanh,linear "
              "--set continuum.solver.cells_z=40 -o " + d.string()) == 0);
  for (const char* f : {"fields_tanh.h5", "fields_tanh.xdmf", "fields_linear.h5", "solve_summary.csv"})
    CHECK(fs::exists(d / f));
  segflow::io::H5Reader r(d / "fields_tanh.h5");
  std::vector<std::size_t> dims;
  const auto c = r.doubles("/fields/c", &dims);
  REQUIRE(dims.size() == 3);
  CHECK(dims[1] == 1);
  CHECK(dims[2] == 40);
  CHECK(r.doubles("/fields/time").size() == dims[0]);
  const auto mass = r.doubles("/series/mass");
  CHECK(std::fabs(mass.back() - mass.front()) <= 1e-12 * mass.front());
  CHECK(r.attribute_string("/fields/c", "unit") == "1");
  CHECK(r.attribute_int("/solver", "steady") == 1);
  CHECK(r.attribute_int("/solver", "steps") > 0);
  // steady mode solves for the steady state (KINSOL's counts), the march's table otherwise
  CHECK(r.attribute_string("/solver", "method") == "newton");
  CHECK_THAT(r.attribute_string("/solver", "sundials_statistics"), Catch::Contains("Newton iterations"));
  CHECK(r.attribute_string("/closure", "model") == "tanh");
  const auto S = r.doubles("/series/segregation_index");
  CHECK(S.front() == Approx(0.0).margin(1e-12));  // starts mixed
  CHECK(S.back() > 0.5);                          // ends segregated
  fs::remove_all(d);
}

TEST_CASE("bench dem times the bed of the scene it is given, and refuses a bad one", "[cli][dem]") {
  // The bed is read from the scene (here a tiny one), not built in the benchmark's code: its
  // particle count follows the scene's box. Counts come from `segflow dem --dry-run` on the same
  // scene, the path every DEM run takes.
  const fs::path d = fresh_dir("bench_scene");
  const fs::path scene = d / "tiny_bed.toml";
  write(scene, "base = \"" + (fs::path(SEGFLOW_SOURCE_DIR) / "cases" / "shear_cell_quick.toml").string() +
                   "\"\n[dem.box]\nlength = 4.0\nwidth = 3.0\ndepth = 3.0\n");
  const auto output_of = [](const std::string& args) {
    const std::string cmd = std::string(SEGFLOW_BIN) + " " + args + " 2>&1";
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p != nullptr);
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    CHECK(pclose(p) == 0);
    return out;
  };
  const std::string plan = output_of("dem " + scene.string() + " --dry-run");
  const std::string json =
      output_of("bench dem --scene " + scene.string() + " --steps 20 --warmup 10 --settle 0.001 --threads 1 --json");
  INFO(plan << "\n" << json);
  // the dry run states the steps and the particle-steps of the run: their ratio is the bed's size
  const auto number_before = [](const std::string& s, const std::string& key) {
    const auto at = s.find(key);
    REQUIRE(at != std::string::npos);
    std::size_t b = s.rfind(' ', at - 2);
    return std::stod(s.substr(b + 1, at - b - 1));
  };
  const double particles = number_before(plan, " particle-steps") / number_before(plan, " steps,");
  const auto at = json.find("\"particles\": ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(json.substr(at + 13)) == Approx(particles).epsilon(1e-3));
  CHECK(json.find(scene.string()) != std::string::npos);
  CHECK(run("bench dem --scene " + (d / "missing.toml").string() + " --steps 1") == 2);
  write(d / "bad.toml", "[dem.box]\nlength = -1.0\n");
  CHECK(run("bench dem --scene " + (d / "bad.toml").string() + " --steps 1") == 2);
}
