#pragma once
// A whole text file in memory (scenes, a run's scene.toml); errors name the file.
#include <string>

namespace dem {

std::string read_text(const std::string& path);

}  // namespace dem
