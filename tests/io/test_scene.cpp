// Scene loader: every bad scene gets a message that names the file, the line and the key, and
// what is allowed; good scenes resolve with defaults and round-trip through their resolved text.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support.hpp"

#include "io/scene.hpp"
#include "io/scene_schema.hpp"

using namespace segflow::io;
namespace fs = std::filesystem;

namespace {

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load_scene_text(text, "bad.toml", scene_schema(), overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("bad scenes: each error names the file, line, key and what is allowed", "[scene]") {
  struct Bad {
    const char* name;
    std::string text;
    std::vector<std::string> expect;  // substrings of the message
  };
  const std::string garbage("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xfe", 18);
  const std::vector<Bad> cases = {
      {"misspelt key", "[mixture]\nsize_ratoi = 2\n", {"bad.toml:2", "unknown key 'mixture.size_ratoi'", "did you mean 'mixture.size_ratio'"}},
      {"misspelt table", "[mixtur]\nsize_ratio = 2\n", {"bad.toml:", "unknown key 'mixtur", "did you mean 'mixture"}},
      {"key in wrong table", "[closure]\nsize_ratio = 2\n", {"unknown key 'closure.size_ratio'", "did you mean 'mixture.size_ratio'"}},
      {"wrong type", "[mixture]\nsize_ratio = \"two\"\n", {"bad.toml:2", "mixture.size_ratio", "\"two\"", "wrong type", "a number in [1.0, 5.0]"}},
      {"R below 1", "[mixture]\nsize_ratio = 0.5\n", {"bad.toml:2", "mixture.size_ratio", "0.5", "out of range", "[1.0, 5.0]"}},
      {"negative R", "[mixture]\nsize_ratio = -2.0\n", {"mixture.size_ratio", "-2.0", "out of range"}},
      {"missing required key", "[closure]\npoints = 11\n", {"bad.toml", "missing required key 'mixture.size_ratio'"}},
      {"empty file", "", {"missing required key 'mixture.size_ratio'"}},
      {"malformed TOML", "[mixture\nsize_ratio = 2\n", {"bad.toml:1", "malformed TOML"}},
      {"binary garbage", garbage, {"bad.toml", "not a text file"}},
      {"huge number", "[mixture]\nsize_ratio = 1e400\n", {"bad.toml"}},
      {"nan", "[mixture]\nsize_ratio = nan\n", {"bad.toml:2", "mixture.size_ratio", "not a finite number"}},
      {"inf", "[mixture]\nsize_ratio = inf\n", {"bad.toml:2", "not a finite number"}},
      {"integer out of range", "[mixture]\nsize_ratio = 2\n[closure]\npoints = 1\n", {"bad.toml:4", "closure.points", "[2.0, 100001.0]"}},
      {"integer given a float", "[mixture]\nsize_ratio = 2\n[closure]\npoints = 10.5\n", {"closure.points", "wrong type"}},
      {"unknown choice", "[mixture]\nsize_ratio = 2\n[closure]\nintruder = \"fitted\"\n", {"bad.toml:4", "closure.intruder", "one of \"builtin\", \"custom\""}},
      {"unknown model in list", "[mixture]\nsize_ratio = 2\n[closure]\nmodels = [\"tanh\", \"lineal\"]\n", {"closure.models", "unknown item \"lineal\""}},
      {"repeated model", "[mixture]\nsize_ratio = 2\n[closure]\nmodels = [\"tanh\", \"tanh\"]\n", {"closure.models", "repeats \"tanh\""}},
      {"empty model list", "[mixture]\nsize_ratio = 2\n[closure]\nmodels = []\n", {"closure.models", "at least 1"}},
      {"table given a value", "mixture = 2\n", {"bad.toml:1", "'mixture' must be a table"}},
      {"F_s0 above 1", "[mixture]\nsize_ratio = 2\n[closure]\nintruder = \"custom\"\nF_l0 = 1.2\nF_s0 = 1.5\n", {"bad.toml:6", "closure.F_s0", "out of range"}},
      {"duplicate key", "[mixture]\nsize_ratio = 2\nsize_ratio = 3\n", {"bad.toml:3", "malformed TOML"}},
  };
  for (const Bad& b : cases) {
    const std::string msg = error_of(b.text);
    INFO(b.name << ": " << msg);
    REQUIRE_FALSE(msg.empty());
    for (const std::string& e : b.expect) CHECK_THAT(msg, Catch::Contains(e));
  }
}

TEST_CASE("overrides are validated like file keys and name their origin", "[scene]") {
  const char* base = "[mixture]\nsize_ratio = 2\n";
  CHECK_THAT(error_of(base, {"mixture.size_ratio=0.2"}), Catch::Contains("--set mixture.size_ratio=0.2"));
  CHECK_THAT(error_of(base, {"mixture.size_ratoi=3"}), Catch::Contains("did you mean 'mixture.size_ratio'"));
  CHECK_THAT(error_of(base, {"nonsense"}), Catch::Contains("KEY=VALUE"));
  const Scene s = load_scene_text(base, "ok.toml", scene_schema(), {"mixture.size_ratio=3", "closure.intruder=custom",
                                                                    "closure.F_l0=1.4", "closure.F_s0=0.3"});
  CHECK(s.real("mixture.size_ratio") == 3.0);
  CHECK(s.string("closure.intruder") == "custom");
}

TEST_CASE("defaults fill in, integers are accepted as reals, resolved text round-trips", "[scene]") {
  const Scene s = load_scene_text("[mixture]\nsize_ratio = 3\n", "ok.toml", scene_schema());
  CHECK(s.real("mixture.size_ratio") == 3.0);
  CHECK(s.integer("closure.points") == 101);
  CHECK(s.string("closure.intruder") == "builtin");
  CHECK(s.string_list("closure.models").size() == 6);
  CHECK_FALSE(s.has("closure.F_l0"));
  CHECK(s.origin_of("mixture.size_ratio") == "ok.toml:2");
  const std::string resolved = s.resolved_toml();
  CHECK_THAT(resolved, Catch::Contains("size_ratio = 3.0"));
  CHECK_THAT(resolved, Catch::Contains("points = 101"));
  const Scene again = load_scene_text(resolved, "resolved.toml", scene_schema());
  auto body = [](const std::string& text) { return text.substr(text.find('\n')); };  // skip the "from FILE" line
  CHECK(body(again.resolved_toml()) == body(resolved));
  CHECK(load_scene_text(default_scene_text(), default_scene_name, scene_schema()).real("mixture.size_ratio") == 2.0);
}

TEST_CASE("every shipped scene in cases/ is valid", "[scene]") {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SEGFLOW_SOURCE_DIR) + "/cases")) {
    if (e.path().extension() != ".toml") continue;
    INFO(e.path());
    CHECK_NOTHROW(load_scene_file(e.path().string(), scene_schema()));
    ++n;
  }
  CHECK(n >= 9);
  CHECK_THROWS_WITH(load_scene_file("/nonexistent/scene.toml", scene_schema()), Catch::Contains("cannot open"));
}

TEST_CASE("a sweep that names its base scene resolves to the same DEM tables as the written-out one", "[scene]") {
  using namespace segflow::io;
  const std::string src = SEGFLOW_SOURCE_DIR;
  const Scene layered = load_scene_file(src + "/cases/calibrate_R2_quick.toml", scene_schema());
  const Scene full = load_scene_file(src + "/tests/data/calibrate_R2_quick_written_out.toml", scene_schema());
  auto dem_tables = [](const Scene& s) {
    std::istringstream in(s.resolved_toml());
    std::string line, out;
    bool keep = false;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] == '[') keep = line == "[mixture]" || line.rfind("[dem", 0) == 0;
      if (keep) out += line + "\n";
    }
    return out;
  };
  CHECK(dem_tables(layered).size() > 1000);
  CHECK(dem_tables(layered) == dem_tables(full));
  // a key of the base names the base file as its origin, the sweep's own keys their file
  CHECK_THAT(layered.origin_of("dem.box.length"), Catch::Contains("shear_cell_quick.toml:"));
  CHECK_THAT(layered.origin_of("calibrate.concentrations"), Catch::Contains("calibrate_R2_quick.toml:"));
  CHECK(layered.real_list("calibrate.concentrations").front() == 0.03);  // the sweep's own value, not the default
  // base is a file's key, not an override
  CHECK_THROWS_WITH(load_scene_file(src + "/cases/shear_cell_quick.toml", scene_schema(), {"base=\"x.toml\""}),
                    Catch::Contains("--set"));
}

TEST_CASE("base scenes: the child's keys win, its spring replaces the base's, bad bases are named", "[scene]") {
  using namespace segflow::io;
  const fs::path d = fs::temp_directory_path() / ("segflow_base_" + std::to_string(::getpid()));
  fs::create_directories(d);
  auto write = [&](const char* name, const std::string& text) {
    std::ofstream(d / name) << text;
    return (d / name).string();
  };
  write("cell.toml", "[mixture]\nsize_ratio = 2.0\n[dem.box]\nlength = 9.0\n[dem.restoring_spring]\nkappa = 4.0\n");
  const Scene s = load_scene_file(write("sweep.toml", "base = \"cell.toml\"\n[dem.box]\nwidth = 7.0\n"
                                                      "[dem.restoring_spring]\nstiffness = 50.0\n"),
                                  scene_schema());
  CHECK(s.real("dem.box.length") == 9.0);
  CHECK(s.real("dem.box.width") == 7.0);
  CHECK(s.real("dem.restoring_spring.stiffness") == 50.0);
  CHECK_FALSE(s.has("dem.restoring_spring.kappa"));
  CHECK_THROWS_WITH(load_scene_file(write("a.toml", "base = \"missing.toml\"\n"), scene_schema()),
                    Catch::Contains("a.toml") && Catch::Contains("base") && Catch::Contains("missing.toml"));
  CHECK_THROWS_WITH(load_scene_file(write("b.toml", "base = 3\n"), scene_schema()), Catch::Contains("must be a string"));
  write("c1.toml", "base = \"c2.toml\"\n");
  CHECK_THROWS_WITH(load_scene_file(write("c2.toml", "base = \"c1.toml\"\n"), scene_schema()), Catch::Contains("cycle"));
  CHECK_THROWS_WITH(load_scene_file(write("e.toml", "base = \"cell.toml\"\n[dem.box]\nlenght = 3.0\n"), scene_schema()),
                    Catch::Contains("e.toml") && Catch::Contains("unknown key 'dem.box.lenght'"));
  fs::remove_all(d);
}

TEST_CASE("every key's alternatives are keys of the schema that name it back", "[scene]") {
  // a misspelt alternative would silently let two forms of one quantity through
  for (const KeySpec& k : scene_schema().keys())
    for (const std::string& other : k.alternatives) {
      INFO(k.path << " -> " << other);
      const KeySpec* o = scene_schema().find(other);
      REQUIRE(o != nullptr);
      CHECK(o->path != k.path);
      CHECK(same_quantity(scene_schema(), other, k.path));
    }
}
