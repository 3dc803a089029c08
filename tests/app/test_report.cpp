// `segflow report` on the committed fixtures (tests/data/report, made by make_fixtures.sh):
// figures are real images, the page links only to files that exist, and every number printed from
// an input equals that input; missing, partial and corrupt inputs give a report with notices.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "io/h5.hpp"
#include "tests/support.hpp"

namespace fs = std::filesystem;
using segflow::testing::fresh_dir;

namespace {

const fs::path kFixtures = fs::path(SEGFLOW_SOURCE_DIR) / "tests" / "data" / "report";

int run(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + std::string(SEGFLOW_BIN) + " " + args + " > /dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct PngSize {
  bool valid = false;
  std::uint32_t width = 0, height = 0;
};

PngSize png_size(const fs::path& p) {
  const std::string b = slurp(p);
  PngSize s;
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 33 || b.compare(0, 8, std::string(reinterpret_cast<const char*>(sig), 8)) != 0 ||
      b.compare(12, 4, "IHDR") != 0)
    return s;
  auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(b[at + k]);
    return v;
  };
  s.width = be32(16);
  s.height = be32(20);
  s.valid = b.compare(b.size() - 8, 4, "IEND") == 0;  // the whole file was written
  return s;
}

std::vector<std::string> captures(const std::string& text, const std::string& pattern) {
  std::vector<std::string> out;
  const std::regex re(pattern);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1].str());
  return out;
}

// The value a data-h5 source names: "DATASET[INDEX]" (INDEX -1: the last) or "OBJECT@ATTRIBUTE".
double source_value(const std::string& file, const std::string& source) {
  const segflow::io::H5Reader r(file);
  const auto at = source.find('@');
  if (at != std::string::npos) return r.attribute_double(source.substr(0, at), source.substr(at + 1));
  const auto br = source.find('[');
  const std::string ds = source.substr(0, br);
  const long idx = std::strtol(source.c_str() + br + 1, nullptr, 10);
  std::vector<double> v;
  try {
    v = r.doubles(ds);
  } catch (const segflow::io::H5Error&) {
    for (std::int64_t x : r.integers(ds)) v.push_back(static_cast<double>(x));
  }
  REQUIRE(!v.empty());
  return v.at(idx < 0 ? v.size() - 1 : static_cast<std::size_t>(idx));
}

// One unit in the last place the text shows ("0.0169" -> 1e-4, "3.5e-16" -> 1e-17, "263.7" -> 0.1).
double last_place(const std::string& shown) {
  const auto e = shown.find_first_of("eE");
  const std::string mant = shown.substr(0, e);
  const int exponent = e == std::string::npos ? 0 : std::atoi(shown.c_str() + e + 1);
  const auto dot = mant.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mant.size() - dot - 1);
  return std::pow(10.0, exponent - decimals);
}

}  // namespace

TEST_CASE("report from the fixtures: real figures, existing links, numbers equal to the inputs", "[report]") {
  const fs::path d = fresh_dir("report_full");
  const fs::path rep = d / "rep";
  REQUIRE(run("report " + kFixtures.string() + " -o " + rep.string()) == 0);
  const std::string html = slurp(rep / "index.html");
  REQUIRE(!html.empty());
  // no two labels of a figure collide once drawn (the plotting script measures every title, axis
  // and tick label and colour-bar label; tight_layout let the tumbler's colour-bar label run into
  // the profile panel's axis label)
  CHECK(slurp(rep / "plot_log.txt").find("OVERLAP") == std::string::npos);

  // every link points at a file in the report folder, and every figure is a whole PNG of page size
  std::vector<std::string> refs = captures(html, "src=\"([^\"]+)\"");
  for (const std::string& h : captures(html, "href=\"([^\"#][^\"]*)\"")) refs.push_back(h);
  std::size_t figures = 0;
  for (const std::string& ref : refs) {
    INFO(ref);
    REQUIRE(ref.find("://") == std::string::npos);
    REQUIRE(fs::is_regular_file(rep / ref));
    if (fs::path(ref).extension() == ".png") {
      const PngSize s = png_size(rep / ref);
      CHECK(s.valid);
      CHECK(s.width >= 500);
      CHECK(s.width <= 3000);
      CHECK(s.height >= 250);
      CHECK(s.height <= 3000);
      ++figures;
    }
  }
  // forces, partition, flux, c_crit, continuum profiles and segregation index of the chute and of
  // the tumbler, DEM cost, DEM cost study, continuum cost
  CHECK(figures == 11);
  CHECK(html.find("was not drawn") == std::string::npos);

  // numbers in the tables equal the numbers in the inputs
  const std::regex cell(
      "<td class=\"n\" data-h5-file=\"([^\"]+)\" data-h5=\"([^\"]+)\" data-value=\"([^\"]+)\">([^<]*)</td>");
  std::size_t checked = 0, from_calibration = 0, from_fields = 0, from_bench = 0, from_study = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator(); ++it) {
    const std::string file = (*it)[1], source = (*it)[2], shown = (*it)[4];
    const double value = std::strtod((*it)[3].str().c_str(), nullptr);
    INFO(file << " " << source << " shown " << shown);
    const double truth = source_value(file, source);
    if (std::isnan(truth)) {
      CHECK(std::isnan(value));
      CHECK(shown == "–");
    } else {
      CHECK(value == truth);
      // the text is the value rounded to the digits shown
      CHECK(std::abs(std::strtod(shown.c_str(), nullptr) - truth) <= 0.5 * last_place(shown) * (1.0 + 1e-9));
    }
    ++checked;
    from_calibration += file.find("calibration.h5") != std::string::npos;
    from_fields += file.find("fields_") != std::string::npos;
    from_bench += file.find("bench_continuum.h5") != std::string::npos;
    from_study += file.find("study_cost.h5") != std::string::npos;
  }
  CHECK(from_calibration >= 6 * 7);  // every point of the sweep, every column
  CHECK(from_fields >= 6 * 4);       // every closure of the chute
  CHECK(from_bench >= 1);            // the Pareto front
  CHECK(from_study >= 13 * 6);       // every row of the cost study
  CHECK(checked == from_calibration + from_fields + from_bench + from_study);

  // ... and a column means what its header says, recomputed here from the inputs themselves rather
  // than from the HDF5 location the report declares (fails for a mislabelled column, e.g. the first
  // output's index under "final segregation index"): the chute's final index from its final
  // profile, sqrt(<(c - <c>)^2> / (<c> (1 - <c>))) over the cells
  std::size_t recomputed = 0;
  const std::regex index_cell("data-h5-file=\"([^\"]+/chute_1d/fields_[a-z]+\\.h5)\" "
                              "data-h5=\"/series/segregation_index\\[-1\\]\" data-value=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), index_cell); it != std::sregex_iterator(); ++it) {
    const segflow::io::H5Reader r((*it)[1].str());
    std::vector<std::size_t> dims;
    const std::vector<double> c = r.doubles("/fields/c", &dims);
    REQUIRE(dims.size() == 3);
    const std::size_t n = dims[1] * dims[2], last = (dims[0] - 1) * n;
    double m = 0.0, v = 0.0;
    for (std::size_t k = 0; k < n; ++k) m += c[last + k] / static_cast<double>(n);
    for (std::size_t k = 0; k < n; ++k) v += (c[last + k] - m) * (c[last + k] - m) / static_cast<double>(n);
    const double S = m > 0.0 && m < 1.0 ? std::sqrt(v / (m * (1.0 - m))) : 0.0;
    INFO((*it)[1].str());
    CHECK(std::strtod((*it)[2].str().c_str(), nullptr) == Approx(S).epsilon(1e-9).margin(1e-12));
    ++recomputed;
  }
  CHECK(recomputed >= 6);  // every closure of the chute
  CHECK(html.find("run failed") != std::string::npos);  // the study's refused settings are shown as such
}

TEST_CASE("report with missing, partial or corrupt inputs shows what there is, with notices", "[report]") {
  const fs::path d = fresh_dir("report_partial");

  SECTION("only continuum results") {
    REQUIRE(run("report " + (kFixtures / "chute_1d").string() + " -o " + (d / "r1").string()) == 0);
    const std::string html = slurp(d / "r1" / "index.html");
    CHECK(html.find("No DEM calibration in the inputs") != std::string::npos);
    CHECK(html.find("fig_continuum_0.png") != std::string::npos);
    CHECK(html.find("fig_cost_dem.png") == std::string::npos);
  }
  SECTION("a truncated, a corrupt and a partial HDF5 file are skipped by name") {
    const fs::path in = d / "in";
    fs::create_directories(in);
    const std::string whole = slurp(kFixtures / "calibration.h5");
    std::ofstream(in / "truncated.h5", std::ios::binary) << whole.substr(0, whole.size() / 2);
    std::ofstream(in / "corrupt.h5", std::ios::binary) << "this is not HDF5 at all\n";
    {
      segflow::io::H5Writer w(in / "partial.h5");  // a calibration with its points cut short
      w.write("/points/F_hat_l", std::vector<double>{1.2, 1.1}, "1");
      w.write("/points/c_l", std::vector<double>{0.2}, "1");
      w.commit();
    }
    fs::copy_file(kFixtures / "chute_1d" / "fields_tanh.h5", in / "fields_tanh.h5");
    REQUIRE(run("report " + in.string() + " -o " + (d / "r2").string()) == 0);
    const std::string html = slurp(d / "r2" / "index.html");
    for (const char* name : {"truncated.h5", "corrupt.h5", "partial.h5"}) {
      INFO(name);
      const auto at = html.find(std::string(name) + ": ");
      REQUIRE(at != std::string::npos);
      CHECK(html.find("skipped", at) != std::string::npos);
    }
    CHECK(html.find("fig_continuum_0.png") != std::string::npos);
  }
  SECTION("a standalone DEM run that failed its quality checks is reported as failing") {
    // Two runs, identical but for /quality/all_ok: the report must tell them apart.
    for (const char* name : {"good", "bad"}) {
      fs::create_directories(d / "dem" / name);
      segflow::io::H5Writer w(d / "dem" / name / "dem_run.h5");
      w.group("/results");
      for (const char* key : {"c_l", "F_hat_l", "F_hat_l_se", "F_hat_s", "F_hat_s_se", "wall_seconds"})
        w.attribute("/results", key, 0.5);
      w.write("/series/F_hat_l", std::vector<double>{1.4, 1.5, 1.6}, "1");
      w.group("/quality");
      w.attribute("/quality", "all_ok", static_cast<std::int64_t>(std::string(name) == "good" ? 1 : 0));
      w.commit();
    }
    REQUIRE(run("report " + (d / "dem").string() + " -o " + (d / "r7").string()) == 0);
    const std::string html = slurp(d / "r7" / "index.html");
    CHECK(html.find("DEM: 2 runs") != std::string::npos);
    CHECK(html.find("1 failed a quality check") != std::string::npos);
  }
  SECTION("files on which libhdf5 itself crashes or loops are skipped by name (fuzzer finds)") {
    // tests/data/corrupt_h5: a fields file with a damaged object header (libhdf5 1.10 segfaults in
    // H5Aopen) and a study file with a damaged heap (libhdf5 loops in its metadata cache)
    const fs::path in = d / "corrupt";
    fs::create_directories(in);
    for (const char* name : {"crashes_libhdf5.h5", "loops_libhdf5.h5"})
      fs::copy_file(fs::path(SEGFLOW_SOURCE_DIR) / "tests" / "data" / "corrupt_h5" / name, in / name);
    REQUIRE(run("report " + in.string() + " -o " + (d / "r8").string(), "SEGFLOW_PYTHON=/nonexistent/python3") == 0);
    const std::string html = slurp(d / "r8" / "index.html");
    for (const char* name : {"crashes_libhdf5.h5", "loops_libhdf5.h5"}) {  // the words depend on the library's fall
      INFO(name);
      const auto at = html.find(std::string(name) + ": ");
      REQUIRE(at != std::string::npos);
      CHECK(html.find("skipped", at) != std::string::npos);
    }
  }
  SECTION("an empty folder gives a report that says so") {
    fs::create_directories(d / "empty");
    REQUIRE(run("report " + (d / "empty").string() + " -o " + (d / "r3").string()) == 0);
    CHECK(slurp(d / "r3" / "index.html").find("no HDF5 files found") != std::string::npos);
  }
  SECTION("a path that does not exist is bad input: status 2, nothing written") {
    CHECK(run("report " + (d / "nowhere").string() + " -o " + (d / "r4").string()) == 2);
    CHECK(!fs::exists(d / "r4"));
  }
  SECTION("without Python the report has its tables and says why the figures are missing") {
    REQUIRE(run("report " + kFixtures.string() + " -o " + (d / "r5").string(), "SEGFLOW_PYTHON=/nonexistent/python3") == 0);
    const std::string html = slurp(d / "r5" / "index.html");
    CHECK(html.find("no Python interpreter at /nonexistent/python3") != std::string::npos);
    CHECK(html.find("<img") == std::string::npos);
    CHECK(html.find("data-h5=\"/points/F_hat_l[0]\"") != std::string::npos);
  }
  SECTION("a second report replaces the first whole") {
    REQUIRE(run("report " + (kFixtures / "chute_1d").string() + " -o " + (d / "r6").string()) == 0);
    REQUIRE(run("report " + kFixtures.string() + " -o " + (d / "r6").string()) == 0);
    CHECK(fs::exists(d / "r6" / "fig_forces.png"));
    for (const auto& e : fs::directory_iterator(d)) CHECK(e.path().filename().string().rfind(".r6.", 0) != 0);
  }
}

TEST_CASE("the main job without the DEM runs every stage and ends in a report", "[report][pipeline]") {
  const fs::path d = fresh_dir("pipeline_no_dem");
  REQUIRE(run("pipeline --no-dem --cases " + (fs::path(SEGFLOW_SOURCE_DIR) / "cases").string() + " -o " + d.string()) == 0);
  const std::string html = slurp(d / "report" / "index.html");
  CHECK(html.find("fig_continuum_0.png") != std::string::npos);
  CHECK(html.find("fig_cost_continuum.png") != std::string::npos);
  CHECK(fs::exists(d / "chute_1d" / "fields_tanh.h5"));
  // the measured dataset shipped in calibrate/data/ stands in the report beside the run's results
  REQUIRE(fs::exists(fs::path(SEGFLOW_SOURCE_DIR) / "calibrate" / "data" / "calibration.h5"));
  CHECK(html.find("calibrate/data/calibration.h5") != std::string::npos);
}

TEST_CASE("report: each calibration's point errors against held-out beds, and what sets each point's sigma",
          "[report]") {
  // the nine-bed pool of the main job's scene: c_l = 0.25 scatters above the pooled scale and is
  // floored by its own replicas; the other mixtures are inside their ranges
  const fs::path pool = fs::path(SEGFLOW_SOURCE_DIR) / "calibrate" / "data" / "R2_depth12_seeds1-9" / "calibration.h5";
  REQUIRE(fs::exists(pool));
  const fs::path d = fresh_dir("report_held_out");
  fs::copy_file(pool, d / "calibration.h5");
  REQUIRE(run("report " + (d / "calibration.h5").string() + " -o " + (d / "r").string()) == 0);
  const std::string html = slurp(d / "r" / "index.html");
  const auto at = html.find("Point errors against held-out beds");
  REQUIRE(at != std::string::npos);
  const auto start = html.find("<table>", at);
  const std::string table = html.substr(start, html.find("</table>", start) - start);
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto p = table.find(what); p != std::string::npos; p = table.find(what, p + 1)) ++n;
    return n;
  };
  CHECK(count("<tr>") == 9);  // the header and eight mixtures
  CHECK(count("above: floored by its own replicas") == 1);
  CHECK(count(">0.248<") == 1);
  CHECK(count("inside") == 7);
  fs::remove_all(d);
}
