// The CUDA backend's engine (dem/cuda/engine.hpp) against the CPU System, on the same random
// bidisperse packing: forces and torques within 1e-12 relative, and trajectories over
// 1 000 steps that separate no faster than the CPU's own rounding-level perturbation does.
// "[dem][backend]" runs the engine through its host execution policy (serial loops; every CPU
// machine runs it); "[gpu]" runs the same checks on the device, and SKIPS with a message when the
// build has no CUDA backend or no device is present.
#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>

#include "dem/cuda/backend.hpp"
#include "dem/shear_cell.hpp"
#include "dem/system.hpp"

using namespace segflow::dem;

namespace {

using Factory = std::function<std::unique_ptr<Accelerator>(const System&)>;

// ~1 500 particles, R = 2, every effect, settled 2 000 steps and sheared 500: open contacts with
// tangential springs, wall contacts, a moving lid.
System packing() {
  ShearCellSpec s;
  s.bed.length = 8.0 * s.bed.d_l;
  s.bed.width = 5.0 * s.bed.d_l;
  s.bed.depth = 7.0 * s.bed.d_l;
  s.bed.seed = 7;
  s.numerics.skin = 0.1 * s.bed.d_l;
  s.effects = Effects::from_names(effect_names());
  s.physics.drive_alpha = 0.5;  // every effect acts, the species drive too (once shearing)
  System sys = make_system(s);
  sys.run(2000);
  sys.set_shearing(true);
  sys.run(500);
  return sys;
}

struct Diff {
  double force = 0.0, torque = 0.0;  // max over particles of |a - b| / scale
};

// Per particle, by id: |F_a - F_b| / (|F_a| + m g) and |T_a - T_b| / (|T_a| + m g r).
Diff compare_forces(const System& a, const System& b) {
  const Particles &p = a.particles(), &q = b.particles();
  REQUIRE(p.size() == q.size());
  std::vector<std::size_t> at(p.size());
  for (std::size_t k = 0; k < q.size(); ++k) at[static_cast<std::size_t>(q.id[k])] = k;
  Diff d;
  const double g = 9.81;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t m = at[static_cast<std::size_t>(p.id[k])];
    const double df = std::hypot(std::hypot(p.fx[k] - q.fx[m], p.fy[k] - q.fy[m]), p.fz[k] - q.fz[m]);
    const double dt = std::hypot(std::hypot(p.tx[k] - q.tx[m], p.ty[k] - q.ty[m]), p.tz[k] - q.tz[m]);
    const double f = std::hypot(std::hypot(p.fx[k], p.fy[k]), p.fz[k]);
    const double t = std::hypot(std::hypot(p.tx[k], p.ty[k]), p.tz[k]);
    d.force = std::max(d.force, df / (f + p.mass[k] * g));
    d.torque = std::max(d.torque, dt / (t + p.mass[k] * g * p.radius[k]));
  }
  return d;
}

double max_position_diff(const System& a, const System& b) {
  const Particles &p = a.particles(), &q = b.particles();
  std::vector<std::size_t> at(p.size());
  for (std::size_t k = 0; k < q.size(); ++k) at[static_cast<std::size_t>(q.id[k])] = k;
  const double L = a.box().length, W = a.box().width;
  double d = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t m = at[static_cast<std::size_t>(p.id[k])];
    double dx = p.x[k] - q.x[m], dy = p.y[k] - q.y[m];
    dx -= L * std::round(dx / L);
    dy -= W * std::round(dy / W);
    d = std::max(d, std::hypot(std::hypot(dx, dy), p.z[k] - q.z[m]));
  }
  return d;
}

void forces_agree(const Factory& make) {
  omp_set_num_threads(1);
  System cpu = packing();
  System dev = cpu;  // the same state, history included
  dev.attach(make(dev));
  INFO("engine: " << dev.device_name());
  // Forces of the current state, springs read (not updated), fresh lists on both sides.
  cpu.refresh();
  dev.refresh();
  // A stale host copy is refused, not read: the state is brought over only when asked.
  CHECK_THROWS_AS(dev.particles(), std::logic_error);
  dev.synchronize();
  const Diff d0 = compare_forces(cpu, dev);
  INFO("refresh: force " << d0.force << ", torque " << d0.torque);
  CHECK(d0.force <= 1e-12);
  CHECK(d0.torque <= 1e-12);
  CHECK(dev.lid_force() == Approx(cpu.lid_force()).epsilon(1e-12).margin(1e-15));
  CHECK(dev.counters().touching == cpu.counters().touching);
  // One full step (history updated, rotated, capped): the same again.
  const Counters c0 = cpu.counters(), d0c = dev.counters();
  cpu.step();
  dev.step();
  dev.synchronize();
  const Diff d1 = compare_forces(cpu, dev);
  INFO("one step: force " << d1.force << ", torque " << d1.torque);
  CHECK(d1.force <= 1e-12);
  CHECK(d1.torque <= 1e-12);
  // Delta is a small difference of two ~2 cm means: the device's tree-ordered sums change it by
  // ~1e-17 m, hence an absolute margin next to the relative one.
  CHECK(dev.spring().delta == Approx(cpu.spring().delta).epsilon(1e-12).margin(1e-15));
  // The step's scalar state, advanced by the one step driver on both: the lid (height, velocity,
  // x travel), the spring's forces, the clock. Of the counters only the list's means something on
  // the engine's side (it books n visits per listed effect from the flags, and the steps are the
  // System's own): the device's full list holds each pair twice, so its contact loop examined
  // exactly twice the CPU's half-list entries; fails if the device list misses or repeats pairs.
  CHECK(dev.lid_z() == Approx(cpu.lid_z()).epsilon(1e-14));
  CHECK(dev.lid_vz() == Approx(cpu.lid_vz()).epsilon(1e-9).margin(1e-12));
  CHECK(dev.lid_travel() == Approx(cpu.lid_travel()).epsilon(1e-14));
  CHECK(dev.spring().large == Approx(cpu.spring().large).epsilon(1e-9).margin(1e-15));
  CHECK(dev.time() == cpu.time());
  const Counters &a = cpu.counters(), &b = dev.counters();
  CHECK(a.contacts - c0.contacts > 0);
  CHECK(b.contacts - d0c.contacts == 2 * (a.contacts - c0.contacts));
  CHECK(b.neighbor_builds - d0c.neighbor_builds == a.neighbor_builds - c0.neighbor_builds);
}

void trajectories_agree(const Factory& make) {
  omp_set_num_threads(1);
  const System start = packing();
  System cpu = start, perturbed = start, dev = start;
  // The CPU's own sensitivity: every x moved by one ulp.
  for (double& x : perturbed.particles_mutable().x) x = std::nextafter(x, 1.0);
  dev.attach(make(dev));
  const int steps = 1000;
  for (int k = 0; k < steps; ++k) {
    cpu.step();
    perturbed.step();
    dev.step();
  }
  dev.synchronize();
  const double d_l = 0.004;
  const double chaos = max_position_diff(cpu, perturbed), d = max_position_diff(cpu, dev);
  INFO("after " << steps << " steps: device vs CPU " << d / d_l << " d_l; one-ulp perturbation " << chaos / d_l
                << " d_l; " << dev.counters().neighbor_builds << " neighbour builds on the device");
  CHECK(chaos > 0.0);
  // Rounding differences (summation order, FMA on the GPU) are injected every step, the ulp once:
  // allow two orders of magnitude above the single perturbation, and a small absolute floor.
  CHECK(d <= std::max(100.0 * chaos, 1e-12 * d_l));
  CHECK(d < 1e-6 * d_l);
  CHECK(dev.finite());
  CHECK(std::fabs(dev.kinetic_energy() / cpu.kinetic_energy() - 1.0) < 1e-6);
  // The device rebuilt its list on the way (history carried by pair keys across those builds).
  CHECK(dev.counters().neighbor_builds > start.counters().neighbor_builds);
  // The lid travelled along x at U = gammadot H on both (the glued spheres' frame), by the same
  // distance: its travel is summed in the same order on every backend.
  const double L = cpu.box().length;
  const double travelled = cpu.lid_travel() - start.lid_travel();
  INFO("lid travel: CPU " << cpu.lid_travel() << " m, device " << dev.lid_travel() << " m, from " << start.lid_travel());
  CHECK(std::fabs(travelled - L * std::round(travelled / L)) > 1e-4);
  CHECK(dev.lid_travel() == Approx(cpu.lid_travel()).epsilon(1e-9));
}

bool have_device() {
  const CudaStatus st = cuda_status();
  if (!st.device) {
    std::cout << "SKIPPED: no CUDA device: " << st.detail << std::endl;
    WARN("SKIPPED: no CUDA device: " << st.detail);
    return false;
  }
  std::cout << "CUDA device: " << st.detail << std::endl;
  return true;
}

}  // namespace

TEST_CASE("backend engine (host emulation): forces and torques equal the CPU's within 1e-12", "[dem][backend]") {
  const int saved = omp_get_max_threads();
  forces_agree(make_host_emulation);
  omp_set_num_threads(saved);
}

TEST_CASE("backend engine (host emulation): 1000-step trajectories agree to chaotic growth", "[dem][backend]") {
  const int saved = omp_get_max_threads();
  trajectories_agree(make_host_emulation);
  omp_set_num_threads(saved);
}

TEST_CASE("backend engine: a state moved to the engine and back continues on the CPU", "[dem][backend]") {
  omp_set_num_threads(1);
  System a = packing();
  System b = a;
  b.attach(make_host_emulation(b));
  b.run(200);
  b.detach();  // the host now holds the engine's state (its particle order and half list)
  a.run(200);
  a.run(300);
  b.run(300);
  CHECK(max_position_diff(a, b) < 1e-6 * 0.004);
  CHECK(b.finite());
}

TEST_CASE("gpu: forces and torques on the device equal the CPU's within 1e-12", "[gpu]") {
  if (!have_device()) return;
  const int saved = omp_get_max_threads();
  forces_agree(make_cuda_accelerator);
  omp_set_num_threads(saved);
}

TEST_CASE("gpu: 1000-step trajectories on the device agree with the CPU to chaotic growth", "[gpu]") {
  if (!have_device()) return;
  const int saved = omp_get_max_threads();
  trajectories_agree(make_cuda_accelerator);
  omp_set_num_threads(saved);
}

TEST_CASE("gpu: the quick shear cell's F_hat on the device agrees with the CPU's within error bars", "[gpu]") {
  if (!have_device()) return;
  // cases/shear_cell_quick.toml's protocol (R = 2, c_l = 0.5, 8 x 5 x 8 d_l, 0.4 s preparation,
  // 3 s shear, window from 1.5 s). The runs separate chaotically: they are independent samples.
  auto run = [](bool gpu) {
    ShearCellSpec s;
    s.bed.length = 8.0 * s.bed.d_l;
    s.bed.width = 5.0 * s.bed.d_l;
    s.bed.depth = 8.0 * s.bed.d_l;
    s.numerics.skin = 0.1 * s.bed.d_l;
    s.effects = Effects::from_names(effect_names());
    s.settle_time = 0.4;
    s.shear_time = 3.0;
    s.average_start = 1.5;
    s.block_time = 0.5;
    s.snapshot_interval = 0.0;
    ShearCell c(s);
    if (gpu) c.system().attach(make_cuda_accelerator(c.system()));
    c.prepare();
    c.shear();
    return c.analyze();
  };
  const int saved = omp_get_max_threads();
  omp_set_num_threads(std::min(8, saved));
  const ShearCellResult cpu = run(false), gpu = run(true);
  omp_set_num_threads(saved);
  // As for 1 vs 2 threads (test_statistics.cpp): the larger of the tau_int error and the block
  // scatter, since F_hat wanders on time scales a short window's tau_int underestimates.
  auto err = [](double se, double block, std::size_t blocks) {
    return std::max(se, blocks > 1 ? block / std::sqrt(static_cast<double>(blocks)) : 0.0);
  };
  const double el = std::hypot(err(cpu.F_hat_l_se, cpu.F_hat_l_block, cpu.stats_l.blocks),
                               err(gpu.F_hat_l_se, gpu.F_hat_l_block, gpu.stats_l.blocks));
  std::cout << "quick shear cell: F_hat_l CPU " << cpu.F_hat_l << " +- " << cpu.F_hat_l_se << ", GPU " << gpu.F_hat_l
            << " +- " << gpu.F_hat_l_se << "; core slope CPU " << cpu.quality.core_slope << ", GPU "
            << gpu.quality.core_slope << std::endl;
  INFO("F_hat_l CPU " << cpu.F_hat_l << ", GPU " << gpu.F_hat_l << ", combined error " << el);
  CHECK(std::fabs(cpu.F_hat_l - gpu.F_hat_l) < 3.0 * el);
  CHECK(gpu.sum_rule_residual < 1e-10);
  CHECK(std::fabs(gpu.quality.core_slope - 1.0) < 0.05);
  CHECK(gpu.F_hat_l > 1.0);
  CHECK(gpu.F_hat_s < 1.0);
}

TEST_CASE("backend engine (host emulation) runs the whole shear-cell protocol like the CPU", "[dem][backend]") {
  // The System/accelerator plumbing: sampling, profiles, snapshots, counters and the lid read the
  // engine's state after the shear cell's synchronize_state() calls (a read it missed would throw). Over this short run the two stay close (chaos has not
  // yet amplified the summation-order differences): the series agree to 1e-6 relative.
  omp_set_num_threads(1);
  auto run = [](bool emulate) {
    ShearCellSpec s;
    s.bed.length = 4.0 * s.bed.d_l;
    s.bed.width = 3.0 * s.bed.d_l;
    s.bed.depth = 3.0 * s.bed.d_l;
    s.numerics.skin = 0.1 * s.bed.d_l;
    s.effects = Effects::from_names(effect_names());
    s.settle_time = 0.01;
    s.shear_time = 0.02;
    s.average_start = 0.005;
    s.sample_interval = 0.0025;
    s.block_time = 0.005;
    s.snapshot_interval = 0.01;
    s.core_margin = 0.5 * s.bed.d_l;
    ShearCell c(s);
    if (emulate) c.system().attach(make_host_emulation(c.system()));
    c.prepare();
    c.shear();
    return std::make_pair(c.analyze(), c.system().counters());
  };
  const auto [cpu, cc] = run(false);
  const auto [emu, ec] = run(true);
  REQUIRE(emu.F_hat_l_series.size() == cpu.F_hat_l_series.size());
  REQUIRE(emu.snapshots.size() == cpu.snapshots.size());
  REQUIRE(emu.u.size() == cpu.u.size());
  for (std::size_t k = 0; k < cpu.lid_height.size(); ++k) {
    CHECK(emu.lid_height[k] == Approx(cpu.lid_height[k]).epsilon(1e-6));
    CHECK(emu.kinetic_energy[k] == Approx(cpu.kinetic_energy[k]).epsilon(1e-6));
  }
  CHECK(emu.F_hat_l == Approx(cpu.F_hat_l).epsilon(1e-6));
  CHECK(emu.contacts_per_particle == Approx(cpu.contacts_per_particle).epsilon(1e-3));
  CHECK(ec.steps == cc.steps);
  CHECK(ec.restoring_spring == cc.restoring_spring);
  CHECK(ec.neighbor_builds > 0);
}

TEST_CASE("segflow dem/bench --device gpu without a usable GPU: exit status 2, nothing written", "[dem][backend][cli]") {
  if (cuda_status().device) {  // a GPU is there: the [gpu] tests cover it, and this one reports skipped
    std::cout << "SKIPPED: a CUDA device is present, so the refusal without one cannot be tested here" << std::endl;
    WARN("SKIPPED: a CUDA device is present");
    return;
  }
  const auto d = std::filesystem::temp_directory_path() / ("segflow_test_nogpu_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  const std::string scene = std::string(SEGFLOW_SOURCE_DIR) + "/tests/dem/data/dem_tiny.toml";
  auto run = [](const std::string& args) {
    const int st = std::system((std::string(SEGFLOW_BIN) + " " + args + " > /dev/null 2>&1").c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  CHECK(run("dem " + scene + " --device gpu -o " + d.string()) == 2);
  CHECK(run("dem " + scene + " --set dem.device=gpu -o " + d.string()) == 2);
  CHECK(run("bench dem --device gpu --steps 1") == 2);
  CHECK_FALSE(std::filesystem::exists(d));
}

TEST_CASE("particle view: every member points at the array of the same name, in double_arrays() order",
          "[dem][backend]") {
  Particles p;
  p.resize(5);
  const ParticleView v = p.view();
  CHECK(v.n == 5);
  double* const* members[] = {&v.x,   &v.y,   &v.z,   &v.vx,  &v.vy,  &v.vz,  &v.wx,     &v.wy,     &v.wz,
                              &v.fx,  &v.fy,  &v.fz,  &v.tx,  &v.ty,  &v.tz,  &v.pvx,    &v.pvy,    &v.pvz,
                              &v.pwx, &v.pwy, &v.pwz, &v.radius, &v.mass, &v.inv_mass, &v.inv_inertia, &v.volume,
                              &v.xib_x, &v.xib_y, &v.xit_x, &v.xit_y, &v.x0, &v.y0, &v.z0};
  const auto arrays = p.double_arrays();
  REQUIRE(arrays.size() == sizeof(members) / sizeof(members[0]));
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    INFO(arrays[a].name);
    CHECK(*members[a] == arrays[a].values->data());
  }
  CHECK(v.species == p.species.data());
  CHECK(v.id == p.id.data());
}
