// Scene loaders: BezierView .bv, Wavefront .obj and .off. Each reads from a path or from text,
// returns a whole SceneData or throws ParseError (never a partial scene).
#pragma once
#include <string>
#include <string_view>

#include "bezcore/limits.hpp"
#include "bezcore/scene_data.hpp"

namespace bezcore {

SceneData parse_bv(std::string_view text, const std::string& path, const LoadLimits& limits);
SceneData parse_obj(std::string_view text, const std::string& path, const LoadLimits& limits);
SceneData parse_off(std::string_view text, const std::string& path, const LoadLimits& limits);

// Reads a whole file, refusing one larger than limits.max_file_bytes (ParseError at line 0).
std::string read_text_file(const std::string& path, const LoadLimits& limits);

// format: "bv", "obj", "off", or "" to choose by the path's extension.
SceneData load_scene(const std::string& path, const std::string& format, const LoadLimits& limits);

}  // namespace bezcore
