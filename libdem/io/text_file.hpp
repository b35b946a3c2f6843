#pragma once
// A whole text file in memory (scenes, a run's scene.toml); errors name the file.
#include <cstddef>
#include <string>

namespace dem {

// Scenes are short texts: a larger file is not one (a device, a data file given by mistake), and
// reading it whole could take all the memory.
constexpr std::size_t max_scene_bytes = std::size_t{1} << 20;

// The file's bytes, at most max_bytes of them (more is an error naming the file and the limit).
std::string read_text(const std::string& path, std::size_t max_bytes = max_scene_bytes);

}  // namespace dem
