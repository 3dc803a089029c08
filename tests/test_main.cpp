// Catch2 v2 main, in its own translation unit so it is compiled once. The scratch folders of
// fresh_dir (support.hpp) are removed when every test of the run passed and kept for a look when
// one failed (or when SEGFLOW_KEEP_TEST_DIRS is set).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdlib>
#include <system_error>

#include "support.hpp"

int main(int argc, char* argv[]) {
  const int failed = Catch::Session().run(argc, argv);
  if (failed == 0 && !std::getenv("SEGFLOW_KEEP_TEST_DIRS")) {
    std::error_code ec;  // a folder that cannot be removed is left, silently: the tests' verdict stands
    for (const auto& d : segflow::testing::scratch_dirs()) std::filesystem::remove_all(d, ec);
  }
  return failed;
}
