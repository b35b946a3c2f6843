// libFuzzer target: the scene parser on arbitrary text. A scene is refused by an exception naming
// the file and line; anything else (a crash, a sanitizer report, a hang) is a finding.
#include <cstdint>
#include <exception>
#include <string>

#include "libdem/protocol/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)dem::parse_scene(text, "fuzz.toml");
  } catch (const std::exception&) {
  }
  return 0;
}
