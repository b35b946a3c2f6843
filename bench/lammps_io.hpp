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

// The packing as a LAMMPS data file (atom_style sphere: id type diameter density x y z),
// Cartesian positions x = H s wrapped into the box, the box H's diagonal (a servo-compressed
// packing's H is diagonal; anything else is refused), velocities zero. `triclinic` adds the
// "0 0 0 xy xz yz" line (zero tilts) so that fix deform may shear the box.
inline void write_lammps_data(const dem::State& s, const std::string& source, const std::filesystem::path& path,
                              bool triclinic = false) {
  const dem::Mat3& H = s.cell.H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j && H(i, j) != 0.0) throw std::runtime_error("write_lammps_data: the cell is not orthorhombic");
  std::ofstream f(path);
  f << std::setprecision(17);
  f << "LAMMPS data file from granstiff's bench: " << source << "\n\n";
  f << s.particles.size() << " atoms\n1 atom types\n\n";
  f << "0 " << H(0, 0) << " xlo xhi\n0 " << H(1, 1) << " ylo yhi\n0 " << H(2, 2) << " zlo zhi\n";
  if (triclinic) f << "0 0 0 xy xz yz\n";
  f << "\nAtoms # sphere\n\n";
  for (std::size_t a = 0; a < s.particles.size(); ++a) {
    dem::Vec3 u = s.particles.position[a];
    for (int c = 0; c < 3; ++c) u[c] -= std::floor(u[c]);
    const dem::Vec3 x = H * u;
    const double r = s.particles.radius[a];
    const double density = s.particles.mass[a] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    f << a + 1 << " 1 " << 2.0 * r << ' ' << density << ' ' << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
  }
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace bench
