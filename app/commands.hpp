// Subcommands of the segflow executable. Each registers itself on the CLI11 app and runs through
// run_guarded(), which turns bad input into a message and exit status 2.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/scene.hpp"

namespace segflow::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;    // the run itself failed
constexpr int kExitBadInput = 2;   // bad scene, data file or option: nothing was written

struct SceneOptions {
  std::string scene_path;             // empty: the built-in default scene
  std::vector<std::string> overrides; // --set KEY=VALUE
  std::string output_dir;             // -o; empty: the scene's output.dir
};
void add_scene_options(CLI::App* cmd, SceneOptions& opt);
// The scene named by opt (or the built-in default), with opt's overrides applied.
io::Scene load_scene(const SceneOptions& opt);
// -o if given, else the scene's output.dir.
std::filesystem::path output_dir(const SceneOptions& opt, const io::Scene& scene);

// Sets the exit status through `status` so main() can return it after CLI11 finishes parsing.
void register_closure_commands(CLI::App& app, int& status);
void register_scene_commands(CLI::App& app, int& status);
void register_solve_commands(CLI::App& app, int& status);  // segflow solve
void register_calibrate_commands(CLI::App& app, int& status);  // segflow calibrate
void register_dem_commands(CLI::App& app, int& status);  // segflow dem (and bench dem)
void register_report_commands(CLI::App& app, int& status);  // segflow report
void register_pipeline_commands(CLI::App& app, int& status);  // segflow pipeline (the main job)

// The `segflow bench` group, created by whichever benchmark registers first.
CLI::App* bench_group(CLI::App& app);

int run_guarded(const std::function<int()>& body);

// The command line as typed, for provenance.
const std::string& command_line();
void set_command_line(int argc, char** argv);

// This executable's path (/proc/self/exe), for the commands that run segflow stages as processes.
std::string self_executable();

}  // namespace segflow::app
