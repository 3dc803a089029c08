// End to end: `segflow dem cases/shear_cell_quick.toml` (label "physics", about 2 minutes). One
// thread: on a 2-core machine shared with other jobs, two OpenMP threads can stall at every
// barrier (measured: 94 s alone, 564 s under a parallel ctest).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "io/h5.hpp"
#include "tests/support.hpp"

TEST_CASE("quick shear cell: linear profile, a dense flow, F_hat_l > 1 > F_hat_s, the meter's bookkeeping closes", "[physics]") {
  const auto dir = segflow::testing::fresh_dir("dem_quick");
  const std::string cmd = std::string(SEGFLOW_BIN) + " dem " + SEGFLOW_SOURCE_DIR +
                          "/cases/shear_cell_quick.toml --threads 1 -o " + dir.string() + " > " + (dir / "log.txt").string() +
                          " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  segflow::io::H5Reader r(dir / "dem_run.h5");
  const double slope = r.attribute_double("/quality", "core_slope_over_shear_rate");
  const double r2 = r.attribute_double("/quality", "core_r2");
  const double Fl = r.attribute_double("/results", "F_hat_l"), Fs = r.attribute_double("/results", "F_hat_s");
  const double Fl_se = r.attribute_double("/results", "F_hat_l_se"), Fs_se = r.attribute_double("/results", "F_hat_s_se");
  const double c_l = r.attribute_double("/results", "c_l");
  INFO("slope " << slope << " R^2 " << r2 << " F_hat_l " << Fl << " +- " << Fl_se << " F_hat_s " << Fs << " +- " << Fs_se);
  CHECK(std::fabs(slope - 1.0) < 0.05);
  CHECK(r2 > 0.98);
  CHECK(Fl - 3 * Fl_se > 1.0);
  CHECK(Fs + 3 * Fs_se < 1.0);
  // A dense frictional flow (mu = 0.5) at gammadot = 10/s: I in the dense range 0.01-0.1 and the
  // core's solid fraction that of a sheared random packing, phi(I) ~ phi_max - a I with
  // phi_max ~ 0.6 (GDR MiDi, EPJ E 14, 341, 2004); measured I = 0.04, phi = 0.58-0.59.
  const double I = r.attribute_double("/results", "inertial_number");
  const double phi = r.attribute_double("/results", "solid_fraction");
  INFO("I = " << I << ", phi = " << phi);
  CHECK(I > 0.01);
  CHECK(I < 0.1);
  CHECK(phi > 0.55);
  CHECK(phi < 0.62);
  // Bookkeeping, not physics: with F_hat_i defined from one pressure partition the weights
  // c_l F_hat_l + c_s F_hat_s add up to 1 by construction; this checks the meter's arithmetic.
  CHECK(std::fabs(c_l * Fl + (1 - c_l) * Fs - 1.0) < 1e-10);
  CHECK(r.attribute_double("/results", "sum_rule_residual") < 1e-10);
  // Files people open: series, profiles, snapshots and the ParaView sidecar.
  CHECK(r.exists("/series/F_res_l"));
  CHECK(r.exists("/profiles/u"));
  CHECK(r.exists("/particles/large/position/value"));
  CHECK(std::filesystem::exists(dir / "dem_run.xdmf"));
}
