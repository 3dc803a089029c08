// Subcommands of the segflow executable. Each registers itself on the CLI11 app and runs through
// run_guarded(), which turns bad input into a message and exit status 2.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/scene.hpp"
#include "io/scene_options.hpp"

namespace segflow::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;    // the run itself failed
constexpr int kExitBadInput = 2;   // bad scene, data file or option: nothing was written

using io::load_scene;
using io::output_dir;
using io::SceneOptions;
void add_scene_options(CLI::App* cmd, SceneOptions& opt);

// Sets the exit status through `status` so main() can return it after CLI11 finishes parsing.
void register_closure_commands(CLI::App& app, int& status);
void register_scene_commands(CLI::App& app, int& status);
void register_solve_commands(CLI::App& app, int& status);  // segflow solve
void register_calibrate_commands(CLI::App& app, int& status);  // segflow calibrate
void register_dem_commands(CLI::App& app, int& status);  // segflow dem (and bench dem)
void register_report_commands(CLI::App& app, int& status);  // segflow report
void register_pipeline_commands(CLI::App& app, int& status);  // segflow pipeline (the main job)
void register_segregate_commands(CLI::App& app, int& status);  // segflow segregate (free segregation)
void register_transport_commands(CLI::App& app, int& status);  // segflow transport (drag and diffusivity)

// The `segflow bench` group, created by whichever benchmark registers first.
CLI::App* bench_group(CLI::App& app);

int run_guarded(const std::function<int()>& body);

// The folder of the shipped scenes: `given` if not empty, else ./cases, else the source tree's.
std::filesystem::path shipped_cases_folder(const std::string& given);

using io::command_line;
using io::self_executable;
using io::set_command_line;

}  // namespace segflow::app
