// What the LAMMPS benchmarks share (bench_dem_throughput, bench_probe_vs_lammps): a packing as a
// LAMMPS data file, finding the binary, quoting for the shell, the loop times of a log.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "libdem/core/state.hpp"
#include "libdem/io/export_lammps.hpp"

namespace bench {

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// `name` if it is a path to a file, else the first executable `name` on PATH ("" if none).
inline std::string find_on_path(const std::string& name) {
  namespace fs = std::filesystem;
  if (name.find('/') != std::string::npos) return fs::exists(name) ? name : "";
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

// The packing as a LAMMPS data file (dem::write_lammps_data: atom_style sphere, positions wrapped
// into the box), velocities zero. `triclinic` adds the "xy xz yz" line even for zero tilts, so
// that fix deform may shear the box.
inline void write_lammps_data(const dem::State& s, const std::string& source, const std::filesystem::path& path,
                              bool triclinic = false) {
  dem::LammpsDataOptions options;
  options.tilt_line = triclinic;
  options.velocities = false;
  dem::write_lammps_data(s, "LAMMPS data file from granstiff's bench: " + source, path.string(), options);
}

}  // namespace bench
