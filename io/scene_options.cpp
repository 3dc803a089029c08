#include "io/scene_options.hpp"

#include "io/scene_schema.hpp"

namespace segflow::io {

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

Scene load_scene(const SceneOptions& opt) {
  if (opt.scene_path.empty())
    return load_scene_text(default_scene_text(), default_scene_name, scene_schema(), opt.overrides);
  return load_scene_file(opt.scene_path, scene_schema(), opt.overrides);
}

std::filesystem::path output_dir(const SceneOptions& opt, const Scene& scene) {
  return opt.output_dir.empty() ? std::filesystem::path(scene.string("output.dir")) : std::filesystem::path(opt.output_dir);
}

}  // namespace segflow::io
