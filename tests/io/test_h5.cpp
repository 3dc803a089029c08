// HDF5 layer: round trip of every stored kind, units and provenance at the root, and atomicity:
// an exception mid-write leaves nothing under the final name.
#include <catch2/catch.hpp>
#include <filesystem>

#include "tests/support.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/version.hpp"

using namespace segflow::io;
namespace fs = std::filesystem;
using segflow::testing::fresh_dir;

namespace {

std::size_t count_files(const fs::path& d) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator{}));
}

}  // namespace

TEST_CASE("HDF5 round trip of every stored kind", "[h5]") {
  const fs::path dir = fresh_dir("h5rt");
  const fs::path file = dir / "rt.h5";
  const std::vector<double> d1 = {1.0, -2.5, 1e-300, 3.14159265358979};
  std::vector<double> d2(12);
  for (std::size_t i = 0; i < d2.size(); ++i) d2[i] = 0.5 * static_cast<double>(i);
  const std::vector<std::int64_t> ints = {0, -7, 1LL << 40};
  const std::vector<std::string> strs = {"tanh", "", "unicode: \xc3\xa9"};
  {
    H5Writer w(file);
    write_provenance(w, "[mixture]\nsize_ratio = 2.0\n", "segflow test");
    w.write("/a/b/one_d", d1, "m");
    w.write("/a/two_d", d2, "m/s", {3, 4});
    w.write("/ints", ints, "1");
    w.write("/strings", strs);
    w.write("/empty", std::vector<double>{}, "Pa");
    w.group("/g");
    w.attribute("/g", "x", 2.5);
    w.attribute("/g", "n", std::int64_t{42});
    w.attribute("/g", "s", std::string("hello"));
    CHECK_FALSE(fs::exists(file));  // nothing under the final name until commit
    w.commit();
  }
  REQUIRE(fs::exists(file));
  CHECK(count_files(dir) == 1);  // the temporary is gone
  H5Reader r(file);
  CHECK(r.doubles("/a/b/one_d") == d1);
  std::vector<std::size_t> dims;
  CHECK(r.doubles("/a/two_d", &dims) == d2);
  CHECK(dims == std::vector<std::size_t>{3, 4});
  CHECK(r.integers("/ints") == ints);
  CHECK(r.strings("/strings") == strs);
  CHECK(r.doubles("/empty").empty());
  CHECK(r.attribute_string("/a/b/one_d", "unit") == "m");
  CHECK(r.attribute_string("/a/two_d", "unit") == "m/s");
  CHECK(r.attribute_double("/g", "x") == 2.5);
  CHECK(r.attribute_int("/g", "n") == 42);
  CHECK(r.attribute_string("/g", "s") == "hello");
  CHECK(r.attribute_string("/", "segflow_version") == segflow::version());
  CHECK(r.attribute_string("/", "git_revision") == segflow::git_revision());
  CHECK(r.attribute_string("/", "scene") == "[mixture]\nsize_ratio = 2.0\n");
  CHECK(r.exists("/a/b/one_d"));
  CHECK_FALSE(r.exists("/a/nope/x"));
  CHECK_THROWS_AS(r.doubles("/missing"), H5Error);
  CHECK_THROWS_AS(r.doubles("/ints"), H5Error);  // wrong type is an error, not a silent cast
  fs::remove_all(dir);
}

TEST_CASE("a write aborted half-way leaves no file under the final name", "[h5]") {
  const fs::path dir = fresh_dir("h5abort");
  const fs::path file = dir / "result.h5";
  try {
    H5Writer w(file);
    w.write("/x", std::vector<double>(1000, 1.0), "m");
    throw std::runtime_error("simulated crash mid-write");
  } catch (const std::runtime_error&) {
  }
  CHECK_FALSE(fs::exists(file));
  CHECK(count_files(dir) == 0);
  // A shape mismatch is caught before anything reaches disk under the final name, too.
  try {
    H5Writer w(file);
    w.write("/x", std::vector<double>(5, 1.0), "m", {2, 3});
    w.commit();
  } catch (const H5Error& e) {
    CHECK_THAT(e.what(), Catch::Contains("do not fill"));
  }
  CHECK_FALSE(fs::exists(file));
  fs::remove_all(dir);
}

TEST_CASE("a previous result survives a failed rewrite", "[h5]") {
  const fs::path dir = fresh_dir("h5keep");
  const fs::path file = dir / "result.h5";
  {
    H5Writer w(file);
    w.write("/x", std::vector<double>{1.0}, "m");
    w.commit();
  }
  try {
    H5Writer w(file);
    w.write("/x", std::vector<double>{2.0}, "m");
    throw std::runtime_error("crash");
  } catch (const std::runtime_error&) {
  }
  CHECK(H5Reader(file).doubles("/x") == std::vector<double>{1.0});
  fs::remove_all(dir);
}

TEST_CASE("text files are written atomically, unreadable inputs are errors", "[h5]") {
  const fs::path dir = fresh_dir("txt");
  write_text_atomic(dir / "a.csv", "x,y\n1,2\n");
  CHECK(read_text(dir / "a.csv") == "x,y\n1,2\n");
  CHECK(count_files(dir) == 1);
  CHECK_THROWS_AS(write_text_atomic(dir / "no_such_dir" / "a.csv", "x"), std::runtime_error);
  write_text_atomic(dir / "junk.h5", "this is not HDF5");
  CHECK_THROWS_WITH(H5Reader(dir / "junk.h5"), Catch::Contains("not a readable HDF5 file"));
  fs::remove_all(dir);
}
