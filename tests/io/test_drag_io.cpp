// The drag file: written from a fit, read back the same; bad files refused naming file and key.
#include <catch2/catch.hpp>
#include <filesystem>

#include "closures/drag.hpp"
#include "io/atomic_file.hpp"
#include "io/drag_io.hpp"
#include "io/scene.hpp"
#include "tests/support.hpp"

using namespace segflow;
namespace fs = std::filesystem;
using segflow::testing::fresh_dir;

namespace {
closures::DragFit sample_fit() {
  std::vector<closures::DragPoint> pts;
  for (double I : {0.04, 0.1})
    for (double c : {0.1, 0.3, 0.5, 0.7, 0.9}) pts.push_back({c, I, 1.8 + 0.3 * c + 2.0 * I + 0.01 * (c - 0.5), 0.05});
  return closures::fit_drag(pts, {closures::DragTerm::one, closures::DragTerm::c_l, closures::DragTerm::I});
}
}  // namespace

TEST_CASE("drag.toml: a fit written and read back gives the same closure and covariance", "[drag_io]") {
  const fs::path d = fresh_dir("drag_rt");
  const closures::DragFit f = sample_fit();
  io::write_text_atomic(d / "drag.toml", io::drag_file_text(f, 2.0, 0.04, 0.1, 10, "synthetic"));
  const io::DragFile r = io::read_drag_file((d / "drag.toml").string());
  REQUIRE(r.closure.terms == f.closure.terms);
  for (std::size_t k = 0; k < 3; ++k) CHECK(r.closure.coefficients[k] == f.closure.coefficients[k]);
  REQUIRE(r.closure.covariance.size() == 9);
  for (std::size_t k = 0; k < 9; ++k) CHECK(r.closure.covariance[k] == f.closure.covariance[k]);
  CHECK(r.size_ratio == 2.0);
  CHECK(r.I_min == 0.04);
  CHECK(r.closure.c_d(0.5, 0.05) == Approx(f.closure.c_d(0.5, 0.05)).epsilon(1e-15));
}

TEST_CASE("drag.toml: a bad file is refused naming the file and the key", "[drag_io]") {
  const fs::path d = fresh_dir("drag_bad");
  const std::string head = "[drag]\nmodel = \"stokes_cd\"\nsize_ratio = 2.0\nI_min = 0.04\nI_max = 0.1\n";
  const auto refused = [&](const std::string& body, const std::string& key) {
    io::write_text_atomic(d / "bad.toml", head + body);
    INFO(body);
    CHECK_THROWS_WITH(io::read_drag_file((d / "bad.toml").string()),
                      Catch::Contains("bad.toml") && Catch::Contains(key));
  };
  refused("terms = [\"1\", \"I\"]\ncoefficients = [2.0]\n", "drag.coefficients");
  refused("terms = [\"1\", \"q\"]\ncoefficients = [2.0, 1.0]\n", "drag.terms");
  refused("terms = [\"1\"]\ncoefficients = [2.0]\ncovariance = [0.1, 0.0]\n", "drag.covariance");
  refused("terms = [\"1\", \"c_l\"]\ncoefficients = [0.5, -1.0]\n", "drag.coefficients");  // c_d < 0 at c_l = 1
  io::write_text_atomic(d / "bad.toml", "[drag]\nterms = [\"1\"]\ncoefficients = [2.0]\n");
  CHECK_THROWS_AS(io::read_drag_file((d / "bad.toml").string()), io::SceneError);  // no size_ratio, no I range
}
