#include <hdf5.h>

#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "app/commands.hpp"
#include "io/h5.hpp"
#include "io/scene.hpp"
#include "io/scene_schema.hpp"

namespace segflow::app {

void add_scene_options(CLI::App* cmd, SceneOptions& opt) {
  cmd->add_option("scene", opt.scene_path, "scene file (TOML); default: the built-in default scene");
  cmd->add_option("--set", opt.overrides, "override a scene key, e.g. --set mixture.size_ratio=3 (repeatable)");
  cmd->add_option("-o,--output", opt.output_dir, "output folder (default: the scene's output.dir)");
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

std::filesystem::path shipped_cases_folder(const std::string& given) {
  namespace fs = std::filesystem;
  if (!given.empty()) {
    if (!fs::is_directory(given)) throw std::invalid_argument("--cases " + given + ": no such folder");
    return given;
  }
  if (fs::exists("cases/calibrate_R2.toml")) return "cases";
#ifdef SEGFLOW_SOURCE_DIR
  if (fs::exists(fs::path(SEGFLOW_SOURCE_DIR) / "cases" / "calibrate_R2.toml"))
    return fs::path(SEGFLOW_SOURCE_DIR) / "cases";
#endif
  throw std::invalid_argument("cannot find the shipped scenes (cases/); pass --cases DIR");
}

}  // namespace segflow::app
