// Checkpoint and resume: with one thread, a run checkpointed half-way and continued in
// a fresh ShearCell equals the uninterrupted run bit for bit (particles, neighbour list with
// contact history, lid, clock, every measurement); a checkpoint of another scene or a damaged one is refused; and
// the command line's kill-and-resume gives the uninterrupted run's results.
#include <omp.h>
#include <sys/wait.h>

#include <hdf5.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "dem/checkpoint.hpp"
#include "dem/shear_cell.hpp"
#include "io/h5.hpp"
#include "tests/support.hpp"

using namespace segflow::dem;
namespace fs = std::filesystem;

namespace {

// ~180 particles through both phases: preparation, then shear with the window, profiles and
// snapshots running, so every kind of state is live at the checkpoint.
ShearCellSpec tiny_spec() {
  ShearCellSpec s;
  s.bed.length = 4.0 * s.bed.d_l;
  s.bed.width = 3.0 * s.bed.d_l;
  s.bed.depth = 3.0 * s.bed.d_l;
  s.numerics.skin = 0.1 * s.bed.d_l;
  s.effects = Effects::from_names(effect_names());
  s.overburden_depth = 20.0 * s.bed.d_l;
  s.settle_time = 0.02;
  s.shear_time = 0.04;
  s.average_start = 0.01;
  s.sample_interval = 0.0025;
  s.block_time = 0.01;
  s.snapshot_interval = 0.01;
  s.core_margin = 0.5 * s.bed.d_l;
  return s;
}

// Runs the protocol; after_step sees the total step count.
void run_all(ShearCell& c, const std::function<void()>& after_step = {}) {
  c.prepare({}, after_step);
  c.shear({}, after_step);
}

int run_cli(const std::string& args) {
  const std::string cmd = std::string(SEGFLOW_BIN) + " " + args + " > /dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Replaces one dataset of an HDF5 file in place by `values` (a damaged checkpoint).
void replace_dataset(const fs::path& file, const char* dataset, const std::vector<double>& values) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  REQUIRE(H5Ldelete(f, dataset, H5P_DEFAULT) >= 0);
  const hsize_t n = values.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(f, dataset, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(d >= 0);
  REQUIRE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
}

}  // namespace

TEST_CASE("checkpoint half-way, restore into a fresh cell: bit-identical to the uninterrupted run", "[dem][checkpoint]") {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const fs::path dir = segflow::testing::fresh_dir("dem_checkpoint");
  const fs::path file = dir / "ckpt.h5";
  const std::string identity = "[dem]\nc_l = 0.5\n";

  // Uninterrupted reference, writing a checkpoint mid-shear (after the window has started) on
  // the way: writing must not disturb the run either.
  ShearCell ref(tiny_spec());
  const ProtocolSteps plan = protocol_steps(ref.spec(), ref.system().dt());
  const std::int64_t total = plan.settle + plan.shear;
  const std::int64_t at = total * 3 / 4;
  run_all(ref, [&] {
    if (ref.system().counters().steps == at) write_checkpoint(file, ref, CheckpointInfo{identity, 1, 0.0, "cpu"});
  });
  REQUIRE(fs::exists(file));

  ShearCell resumed(tiny_spec());
  const CheckpointInfo info = read_checkpoint(file, resumed, identity);
  CHECK(info.threads == 1);
  CHECK(resumed.phase() == Phase::shear);
  CHECK(resumed.system().counters().steps == at);
  run_all(resumed);
  omp_set_num_threads(saved);

  const System &a = ref.system(), &b = resumed.system();
  CHECK(b.counters().steps == total);
  CHECK(a.time() == b.time());
  const Particles &pa = a.particles(), &pb = b.particles();
  CHECK(pa.id == pb.id);
  CHECK(pa.x == pb.x);
  CHECK(pa.y == pb.y);
  CHECK(pa.z == pb.z);
  CHECK(pa.vx == pb.vx);
  CHECK(pa.vz == pb.vz);
  CHECK(pa.wy == pb.wy);
  CHECK(pa.fx == pb.fx);
  CHECK(pa.fz == pb.fz);
  CHECK(pa.ty == pb.ty);
  CHECK(pa.xib_x == pb.xib_x);
  CHECK(pa.xit_x == pb.xit_x);
  CHECK(a.neighbors().j == b.neighbors().j);
  CHECK(a.neighbors().xi == b.neighbors().xi);
  CHECK(a.lid_z() == b.lid_z());
  CHECK(a.lid_vz() == b.lid_vz());
  CHECK(a.counters().neighbor_builds == b.counters().neighbor_builds);
  const ShearCellResult ra = ref.analyze(), rb = resumed.analyze();
  REQUIRE(ra.F_hat_l_series.size() > 8);
  CHECK(ra.F_hat_l_series == rb.F_hat_l_series);
  CHECK(ra.F_hat_s_series == rb.F_hat_s_series);
  CHECK(ra.delta == rb.delta);
  CHECK(ra.kinetic_energy == rb.kinetic_energy);
  CHECK(ra.u == rb.u);
  CHECK(ra.pressure == rb.pressure);
  CHECK(ra.F_hat_l == rb.F_hat_l);
  CHECK(ra.contacts_per_particle == rb.contacts_per_particle);
  REQUIRE(ra.snapshots.size() == rb.snapshots.size());
  CHECK(ra.snapshots.back().small == rb.snapshots.back().small);
  // The neighbour list held open contacts with springs: history really was carried.
  bool some_history = false;
  for (double v : b.neighbors().xi) some_history |= v != 0.0;
  CHECK(some_history);

  // Another scene's checkpoint: refused, naming what differs.
  ShearCell other(tiny_spec());
  try {
    read_checkpoint(file, other, "[dem]\nc_l = 0.4\n");
    FAIL("a checkpoint of another scene was accepted");
  } catch (const CheckpointMismatch& e) {
    CHECK(std::string(e.what()).find("c_l = 0.5") != std::string::npos);
  }
  ShearCellSpec bigger = tiny_spec();
  bigger.bed.depth *= 2;
  ShearCell other_bed(bigger);
  CHECK_THROWS_AS(read_checkpoint(file, other_bed, identity), CheckpointMismatch);

  // A damaged checkpoint of this scene: refused, naming the file and what is inconsistent.
  auto refusal = [&](const char* dataset, std::vector<double> values) -> std::string {
    const fs::path damaged = dir / "damaged.h5";
    fs::copy_file(file, damaged, fs::copy_options::overwrite_existing);
    replace_dataset(damaged, dataset, values);
    ShearCell fresh(tiny_spec());
    try {
      read_checkpoint(damaged, fresh, identity);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string short_list = refusal("/neighbors/m_eff", {1e-3});
  CHECK(short_list.find("damaged.h5") != std::string::npos);
  CHECK(short_list.find("inconsistent particle or neighbour arrays") != std::string::npos);
  const std::string short_array = refusal("/particles/vx", {0.0, 0.0});
  CHECK(short_array.find("/particles/vx has the wrong length") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("segflow dem: killed after a checkpoint, --resume gives the uninterrupted results", "[dem][checkpoint][cli]") {
  const fs::path d = segflow::testing::fresh_dir("dem_resume_cli");
  const std::string scene = std::string(SEGFLOW_SOURCE_DIR) + "/tests/dem/data/dem_tiny.toml";
  REQUIRE(run_cli("dem " + scene + " --threads 1 -o " + (d / "whole").string()) == 0);
  // SIGKILL right after the checkpoint at step 7000 (mid-shear), then resume.
  CHECK(run_cli("dem " + scene + " --threads 1 --debug-kill-after-step 7000 -o " + (d / "cut").string()) == 128 + 9);
  CHECK(fs::exists(d / "cut" / "dem_checkpoint.h5"));
  CHECK_FALSE(fs::exists(d / "cut" / "dem_run.h5"));
  // Another scene (one key changed) is refused with exit status 2, and the checkpoint survives.
  CHECK(run_cli("dem " + scene + " --threads 1 --resume --set dem.c_l=0.4 -o " + (d / "cut").string()) == 2);
  CHECK(run_cli("dem " + scene + " --threads 1 --resume -o " + (d / "nothing").string()) == 2);
  REQUIRE(run_cli("dem " + scene + " --threads 1 --resume -o " + (d / "cut").string()) == 0);
  CHECK_FALSE(fs::exists(d / "cut" / "dem_checkpoint.h5"));  // superseded by the results
  segflow::io::H5Reader a(d / "whole" / "dem_run.h5"), b(d / "cut" / "dem_run.h5");
  for (const char* s : {"/series/F_hat_l", "/series/F_hat_s", "/series/lid_height", "/profiles/u",
                        "/particles/small/position/value"}) {
    INFO(s);
    CHECK(a.doubles(s) == b.doubles(s));
  }
  CHECK(a.attribute_double("/results", "F_hat_l") == b.attribute_double("/results", "F_hat_l"));
  CHECK(a.attribute_double("/results", "neighbor_builds") == b.attribute_double("/results", "neighbor_builds"));
  fs::remove_all(d);
}
