// Which scene a command runs: a file (or the built-in default scene), its --set overrides and
// the output folder, as every command line gives them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/scene.hpp"

namespace segflow::io {

struct SceneOptions {
  std::string scene_path;             // empty: the built-in default scene
  std::vector<std::string> overrides; // --set KEY=VALUE
  std::string output_dir;             // -o; empty: the scene's output.dir
};
// The scene named by opt (or the built-in default), with opt's overrides applied.
Scene load_scene(const SceneOptions& opt);
// -o if given, else the scene's output.dir.
std::filesystem::path output_dir(const SceneOptions& opt, const Scene& scene);

// The command line as typed, stored in every result file (provenance).
const std::string& command_line();
void set_command_line(int argc, char** argv);
// This executable's path (/proc/self/exe), for the stages that run segflow as child processes.
std::string self_executable();

}  // namespace segflow::io
