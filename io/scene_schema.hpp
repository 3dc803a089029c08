// The one place where scene keys, their ranges and their defaults are defined.
#pragma once

#include <string>

#include "io/scene.hpp"

namespace segflow::io {

// Keys of a segflow scene file (cases/*.toml).
const Schema& scene_schema();

// Keys of a closure file (closure.toml, written by `segflow closure fit`).
const Schema& closure_file_schema();
// The measured drag closure (drag.toml, io/drag_io.hpp).
const Schema& drag_file_schema();

// The built-in default scene: the closure comparison at R = 2.
const char* default_scene_text();
constexpr const char* default_scene_name = "<built-in default scene>";

}  // namespace segflow::io
