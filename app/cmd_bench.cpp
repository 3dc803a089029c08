// `segflow bench dem [--json]`: the DEM throughput benchmark. The bed is a shipped scene
// (cases/bench_dem.toml: the quick shear cell in a 12 x 6 x 12 d_l box, ~4 400 particles at R = 2;
// --bed paper: cases/shear_cell_paper.toml; --scene: any shear-cell scene), settled and sheared
// for a warm-up, then timed for a fixed number of steps with 1 and 2 threads (each from the same
// warmed-up state). Reports particle-steps per second, the time split into the sections the
// System times, and the memory per particle.
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "dem/cuda/backend.hpp"
#include "dem/lammps_scene.hpp"
#include "dem/scene_spec.hpp"
#include "dem/shear_cell.hpp"
#include "dem/throughput.hpp"
#include "io/scene_schema.hpp"

namespace segflow::app {

namespace {

struct BenchOptions {
  bool json = false;
  int steps = 10000;
  int warmup = 2000;
  double settle = 0.3;  // s of settling before the shear warm-up
  double scale = 1.0;   // multiplies L and W (4: four times the particles)
  std::vector<int> threads = {1, 2};
  std::string device = "cpu";
  std::string bed = "quick";  // "quick": cases/bench_dem.toml; "paper": cases/shear_cell_paper.toml
  std::string scene;          // any shear-cell scene instead of the two above
  std::string cases;          // folder of the shipped scenes (default: ./cases, else the source tree's)
  double size_ratio = 0.0;    // > 0: replaces the scene's mixture.size_ratio
  int cpu_steps = 0;          // with --device gpu: also time the CPU on the GPU-prepared state
  std::string engine = "segflow";  // "lammps": the same bed (one diameter per species) in both engines
};

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;  // KiB on Linux
}

std::string cpu_name() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

// The bed: the scene's own shear cell (dem::shear_cell_spec validates it as `segflow dem` does),
// with --size-ratio replacing its R and --scale multiplying its L and W.
dem::ShearCellSpec bench_spec(const BenchOptions& o, std::string& scene_file) {
  const std::filesystem::path file =
      !o.scene.empty() ? std::filesystem::path(o.scene)
                       : shipped_cases_folder(o.cases) / (o.bed == "paper" ? "shear_cell_paper.toml" : "bench_dem.toml");
  scene_file = file.string();
  std::vector<std::string> overrides;
  // The LAMMPS engine takes one diameter per species; the comparison runs that bed in both.
  if (o.engine == "lammps") overrides.push_back("dem.material.spread=0");
  if (o.size_ratio > 0.0) {
    char r[32];
    std::snprintf(r, sizeof r, "%.17g", o.size_ratio);
    overrides.push_back(std::string("mixture.size_ratio=") + r);
  }
  dem::ShearCellSpec s = dem::shear_cell_spec(io::load_scene_file(scene_file, io::scene_schema(), overrides));
  s.bed.length *= o.scale;
  s.bed.width *= o.scale;
  return s;
}

// The same bed timed in LAMMPS: settled for the same steps, sheared for the warm-up, then `steps`
// timed (the last `run` of the input, read from LAMMPS's "Loop time"), on T MPI ranks each.
std::vector<dem::ThroughputRun> lammps_throughput(const dem::ShearCellSpec& spec_in, double dt,
                                                  std::int64_t settle_steps, const BenchOptions& o) {
  if (!dem::lmp_installed()) throw std::invalid_argument("--engine lammps: lmp not found (Debian: apt-get install lammps)");
  dem::ShearCellSpec spec = spec_in;
  spec.settle_time = static_cast<double>(settle_steps) * dt;
  spec.average_start = static_cast<double>(o.warmup) * dt;
  spec.shear_time = static_cast<double>(o.warmup + o.steps) * dt;
  spec.sample_interval = std::min(spec.sample_interval, 0.5 * static_cast<double>(o.steps) * dt);
  spec.snapshot_interval = 0.0;
  const dem::ShearCell cell(spec);
  const dem::LammpsFiles files = dem::lammps_shear_cell(cell);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("segflow_bench_lammps_" + std::to_string(::getpid()));
  std::vector<dem::ThroughputRun> runs;
  for (int T : o.threads) {
    std::filesystem::create_directories(dir);
    std::ofstream(dir / dem::kLammpsInput) << files.input;
    std::ofstream(dir / dem::kLammpsData) << files.data;
    if (std::system(dem::lammps_shell_command(dir, T).c_str()) != 0)
      throw std::runtime_error("LAMMPS failed: see " + (dir / "log.lammps").string());
    const dem::LammpsLoop loop = dem::last_lammps_loop(dir / "log.lammps");
    dem::ThroughputRun r;
    r.device = "lammps";
    r.particles = cell.system().particles().size();
    r.steps = static_cast<int>(loop.steps);
    r.threads = T;
    r.seconds = loop.seconds;
    r.particle_steps_per_s = static_cast<double>(r.particles) * static_cast<double>(r.steps) / r.seconds;
    r.ns_per_particle_step = 1e9 / r.particle_steps_per_s;
    runs.push_back(r);
    std::filesystem::remove_all(dir);
  }
  return runs;
}

int run_bench(const BenchOptions& o) {
  if (o.size_ratio != 0.0 && (o.size_ratio < 1.0 || o.size_ratio > 4.0))
    throw std::invalid_argument("--size-ratio: 1 <= R <= 4");
  const bool gpu = o.device == "gpu";
  if (gpu) {
    const dem::CudaStatus st = dem::cuda_status();
    if (!st.device) throw std::invalid_argument("--device gpu: " + st.detail);
  }
  if (gpu && o.engine == "lammps") throw std::invalid_argument("--engine lammps: not with --device gpu");
  std::string scene_file;
  const dem::ShearCellSpec spec = bench_spec(o, scene_file);
  omp_set_num_threads(1);
  dem::System base = dem::make_system(spec);
  const auto settle_steps = static_cast<std::int64_t>(o.settle / base.dt());
  if (!o.json)
    std::printf("segflow bench dem: %zu particles (%s, R = %g), %s, settling %lld steps, shear warm-up %d steps, "
                "timing %d steps\n",
                base.particles().size(), scene_file.c_str(), spec.bed.size_ratio, gpu ? "GPU" : "CPU",
                static_cast<long long>(settle_steps), o.warmup, o.steps);
  using dem::measure_throughput;
  std::vector<dem::ThroughputRun> runs;
  if (gpu) {
    // Prepared on the device (a paper-size bed would take minutes on the CPU), then timed there;
    // with --cpu-steps, the CPU is timed from the same prepared state for the speed-up.
    base.attach(dem::make_cuda_accelerator(base));
    base.run(settle_steps);
    base.set_shearing(true);
    base.run(o.warmup);
    runs.push_back(measure_throughput(base, o.steps, 0));
    if (o.cpu_steps > 0) {
      base.detach();
      for (int T : o.threads) {
        omp_set_num_threads(T);
        dem::System s = base;
        s.set_threads(T);
        runs.push_back(measure_throughput(s, o.cpu_steps, T));
      }
    }
  } else {
    base.run(settle_steps);
    base.set_shearing(true);
    base.run(o.warmup);
    for (int T : o.threads) {
      omp_set_num_threads(T);
      dem::System s = base;  // same warmed-up state for every thread count
      s.set_threads(T);
      runs.push_back(measure_throughput(s, o.steps, T));
    }
    if (o.engine == "lammps")
      for (const dem::ThroughputRun& r : lammps_throughput(spec, base.dt(), settle_steps, o)) runs.push_back(r);
  }
  if (o.json) {
    std::ostringstream j;
    j << "{\"benchmark\": \"dem\", \"scene\": \"" << scene_file << "\", \"size_ratio\": " << spec.bed.size_ratio
      << ", \"cpu\": \"" << cpu_name() << "\", \"cores\": " << sysconf(_SC_NPROCESSORS_ONLN) << ", \"gpu\": \""
      << (gpu ? dem::cuda_status().detail : std::string("none")) << "\", \"runs\": [";
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const dem::ThroughputRun& r = runs[k];
      if (r.device == "lammps") {  // LAMMPS's loop time only: no section split, no segflow memory
        j << (k ? ", " : "") << "{\"device\": \"lammps\", \"particles\": " << r.particles << ", \"steps\": " << r.steps
          << ", \"mpi_ranks\": " << r.threads << ", \"seconds\": " << r.seconds
          << ", \"particle_steps_per_s\": " << r.particle_steps_per_s << ", \"ns_per_particle_step\": " << r.ns_per_particle_step
          << "}";
        continue;
      }
      j << (k ? ", " : "") << "{\"device\": \"" << r.device << "\", \"particles\": " << r.particles << ", \"steps\": " << r.steps
        << ", \"threads\": " << r.threads << ", \"seconds\": " << r.seconds
        << ", \"particle_steps_per_s\": " << r.particle_steps_per_s
        << ", \"ns_per_particle_step\": " << r.ns_per_particle_step
        << ", \"bytes_per_particle\": " << static_cast<double>(r.data_bytes) / static_cast<double>(r.particles)
        << ", \"peak_rss_bytes\": " << peak_rss_kib() * 1024 << ", \"neighbor_builds\": " << r.rebuilds
        << ", \"contacts_per_particle\": " << r.contacts_per_particle
        << ", \"listed_per_particle\": ";
      if (r.device == "gpu") j << "null";  // the CUDA engine keeps a full list and counts no entries per step
      else j << r.listed_per_particle;
      j << ", \"time_split_s\": {\"contacts\": "
        << r.split.contacts << ", \"neighbor\": " << r.split.neighbor << ", \"effects\": " << r.split.effects
        << ", \"integration\": " << r.split.integrate << ", \"outside_sections\": "
        << r.seconds - r.split.contacts - r.split.neighbor - r.split.effects - r.split.integrate << "}}";
    }
    j << "]}\n";
    std::printf("%s", j.str().c_str());
  } else {
    std::printf("  CPU: %s, %ld cores online (shared machine: repeat and take the median)\n", cpu_name().c_str(),
                sysconf(_SC_NPROCESSORS_ONLN));
    for (const dem::ThroughputRun& r : runs) {
      const double tot = r.seconds;
      if (r.device == "lammps") {
        std::printf("  LAMMPS, %d MPI rank%s: %.2f M particle-steps/s (%.1f ns per particle-step), %.2f s (its loop time)\n",
                    r.threads, r.threads > 1 ? "s" : " ", r.particle_steps_per_s / 1e6, r.ns_per_particle_step, tot);
        continue;
      }
      if (r.device == "gpu")
        std::printf("  GPU (%s): %.2f M particle-steps/s (%.2f ns per particle-step), %.2f s\n",
                    dem::cuda_status().detail.c_str(), r.particle_steps_per_s / 1e6, r.ns_per_particle_step, tot);
      else
        std::printf("  %d thread%s: %.2f M particle-steps/s (%.1f ns per particle-step), %.2f s\n", r.threads,
                    r.threads > 1 ? "s" : " ", r.particle_steps_per_s / 1e6, r.ns_per_particle_step, tot);
      // The System times these sections of each step; the rest is the step loop between them.
      std::printf("    split: contacts %.0f%%  neighbour search %.0f%%  effects+walls %.0f%%  integration %.0f%%  "
                  "outside these %.0f%%\n",
                  100 * r.split.contacts / tot, 100 * r.split.neighbor / tot, 100 * r.split.effects / tot,
                  100 * r.split.integrate / tot,
                  100 * (tot - r.split.contacts - r.split.neighbor - r.split.effects - r.split.integrate) / tot);
      char listed[48] = "";  // the CUDA engine counts no list entries per step
      if (r.device != "gpu") std::snprintf(listed, sizeof listed, " (%.2f listed)", r.listed_per_particle);
      std::printf("    %lld neighbour rebuilds, %.2f contacts%s per particle, data %.0f bytes per particle "
                  "(peak RSS of the process %.1f MiB)\n",
                  static_cast<long long>(r.rebuilds), r.contacts_per_particle, listed,
                  static_cast<double>(r.data_bytes) / static_cast<double>(r.particles), static_cast<double>(peak_rss_kib()) / 1024.0);
    }
  }
  return kExitOk;
}

}  // namespace

void register_bench_dem(CLI::App& app, int& status) {
  CLI::App* bench = bench_group(app);
  static BenchOptions o;
  CLI::App* dem = bench->add_subcommand(
      "dem", "DEM throughput on the bed of cases/bench_dem.toml (the quick shear cell, 12 x 6 x 12 d_l, ~4 400 particles "
      "at R = 2) on 1 and 2 threads,\nor --bed paper (cases/shear_cell_paper.toml) / --scene FILE / --device gpu (the CUDA backend)");
  dem->add_flag("--json", o.json, "print one JSON object");
  dem->add_option("--steps", o.steps, "timed steps per thread count")->capture_default_str()->check(CLI::Range(1, 100000000));
  dem->add_option("--warmup", o.warmup, "shear steps before timing")->capture_default_str();
  dem->add_option("--scale", o.scale, "multiply L and W (4 gives ~4x the particles at --scale 2)")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 16.0));
  dem->add_option("--threads", o.threads, "thread counts to time")->delimiter(',')->capture_default_str();
  dem->add_option("--settle", o.settle, "seconds of settling before the shear warm-up")->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  dem->add_option("--device", o.device, "cpu or gpu (the CUDA backend)")->capture_default_str()
      ->check(CLI::IsMember({"cpu", "gpu"}));
  dem->add_option("--bed", o.bed, "quick (cases/bench_dem.toml: 12 x 6 x 12 d_l, ~4 400 particles at R = 2) or paper "
                                  "(cases/shear_cell_paper.toml: 35 x 10 x 25 d_l, ~44 000 at R = 2)")
      ->capture_default_str()
      ->check(CLI::IsMember({"quick", "paper"}));
  dem->add_option("--scene", o.scene, "benchmark this shear-cell scene instead of --bed's");
  dem->add_option("--cases", o.cases, "folder of the shipped scenes (default: ./cases, else the source tree's)");
  dem->add_option("--size-ratio", o.size_ratio, "replace the scene's R = d_l / d_s (1 to 4)");
  dem->add_option("--engine", o.engine,
                  "lammps: also time the same bed in LAMMPS (lmp, one MPI rank per --threads entry); the bed then has "
                  "one diameter per species in both engines (dem.material.spread = 0)")
      ->capture_default_str()
      ->check(CLI::IsMember({"segflow", "lammps"}));
  dem->add_option("--cpu-steps", o.cpu_steps,
                  "with --device gpu: also time the CPU (--threads) for this many steps from the GPU-prepared state")
      ->capture_default_str();
  dem->callback([&status] { status = run_guarded([] { return run_bench(o); }); });
}

}  // namespace segflow::app
