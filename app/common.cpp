#include <hdf5.h>

#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "app/commands.hpp"
#include "io/h5.hpp"
#include "io/scene.hpp"
#include "io/scene_schema.hpp"

namespace segflow::app {

namespace {
std::string g_command_line;
}

void set_command_line(int argc, char** argv) {
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) g_command_line += (i ? " " : "") + std::string(argv[i]);
}

const std::string& command_line() { return g_command_line; }

std::string self_executable() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("segflow") : p.string();
}

void add_scene_options(CLI::App* cmd, SceneOptions& opt) {
  cmd->add_option("scene", opt.scene_path, "scene file (TOML); default: the built-in default scene");
  cmd->add_option("--set", opt.overrides, "override a scene key, e.g. --set mixture.size_ratio=3 (repeatable)");
  cmd->add_option("-o,--output", opt.output_dir, "output folder (default: the scene's output.dir)");
}

io::Scene load_scene(const SceneOptions& opt) {
  if (opt.scene_path.empty())
    return io::load_scene_text(io::default_scene_text(), io::default_scene_name, io::scene_schema(), opt.overrides);
  return io::load_scene_file(opt.scene_path, io::scene_schema(), opt.overrides);
}

std::filesystem::path output_dir(const SceneOptions& opt, const io::Scene& scene) {
  return opt.output_dir.empty() ? std::filesystem::path(scene.string("output.dir")) : std::filesystem::path(opt.output_dir);
}

CLI::App* bench_group(CLI::App& app) {
  for (CLI::App* s : app.get_subcommands([](CLI::App*) { return true; }))
    if (s->get_name() == "bench") return s;
  CLI::App* bench = app.add_subcommand("bench", "benchmarks: what the DEM and the continuum solver cost");
  bench->require_subcommand(1);
  return bench;
}

int run_guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const io::SceneError& e) {
    std::cerr << "segflow: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "segflow: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const io::H5Error& e) {
    std::cerr << "segflow: HDF5 error: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "segflow: error: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace segflow::app
