#include "libdem/io/export_lammps.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "libdem/io/atomic_file.hpp"

namespace dem {

void write_lammps_data(const State& s, const std::string& title, const std::string& path, const LammpsDataOptions& o) {
  const Mat3& H = s.cell.H;
  if (H(1, 0) != 0.0 || H(2, 0) != 0.0 || H(2, 1) != 0.0)
    throw std::invalid_argument(path + ": the cell is not upper triangular (LAMMPS's box has a along x and b in "
                                "the xy plane); rotate the packing first");
  const Particles& p = s.particles;
  write_text_atomically(path, [&](std::ostream& f) {
    f << std::setprecision(17);
    f << title << "\n\n" << p.size() << " atoms\n1 atom types\n\n";
    f << "0 " << H(0, 0) << " xlo xhi\n0 " << H(1, 1) << " ylo yhi\n0 " << H(2, 2) << " zlo zhi\n";
    if (o.tilt_line || H(0, 1) != 0.0 || H(0, 2) != 0.0 || H(1, 2) != 0.0)
      f << H(0, 1) << ' ' << H(0, 2) << ' ' << H(1, 2) << " xy xz yz\n";
    f << "\nAtoms # sphere\n\n";
    for (std::size_t a = 0; a < p.size(); ++a) {
      Vec3 u = p.position[a];
      for (int c = 0; c < 3; ++c) u[c] -= std::floor(u[c]);
      const Vec3 x = H * u;
      const double r = p.radius[a];
      const double density = p.mass[a] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
      f << a + 1 << " 1 " << 2.0 * r << ' ' << density << ' ' << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
    }
    if (o.velocities) {
      f << "\nVelocities\n\n";
      for (std::size_t a = 0; a < p.size(); ++a) {
        const Vec3 w = p.rotates() ? p.angular_velocity[a] : Vec3::Zero();
        f << a + 1 << ' ' << p.velocity[a][0] << ' ' << p.velocity[a][1] << ' ' << p.velocity[a][2] << ' ' << w[0]
          << ' ' << w[1] << ' ' << w[2] << '\n';
      }
    }
  });
}

std::pair<std::string, std::string> export_lammps(const Checkpoint& c, const std::string& source, const std::string& dir,
                                                  bool overwrite) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const std::string data = (fs::path(dir) / "packing.data").string(), deck = (fs::path(dir) / "in.granstiff").string();
  if (!overwrite)
    for (const auto& p : {data, deck})
      if (fs::exists(p)) throw std::runtime_error(p + " exists (pass --force to overwrite it)");
  const State& s = c.state;
  const Material& m = c.meta.material;
  double d_mean = 0;
  for (double r : s.particles.radius) d_mean += 2 * r;
  d_mean /= static_cast<double>(s.particles.size());
  write_lammps_data(s, "LAMMPS data file of " + source + " (granstiff export lammps)", data);
  write_text_atomically(deck, [&](std::ostream& f) {
    f << std::setprecision(17);
    f << "# LAMMPS input of " << source << ", written by granstiff export lammps.\n"
         "# The contact law is granstiff's: Hertz normal force from E and nu (hertz/material, no damping), the\n"
         "# Mindlin tangential spring (k_t from E and nu) capped at mu f_N, no rolling or twisting resistance.\n"
         "# LAMMPS cannot be given the state's tangential history: every contact starts with f_T = 0.\n"
         "# Run: lmp -in in.granstiff -var steps N (or mpirun -n K lmp ...), at fixed cell. At the end it\n"
         "# writes atoms.dump and contacts.dump, which granstiff reads back:\n"
         "#   granstiff import lammps atoms.dump --contacts contacts.dump --material ... --friction "
      << s.friction << "\n"
         "variable steps index 0\n"
         "units si\natom_style sphere\ndimension 3\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
         "read_data packing.data\n"
         "pair_style granular\n"
         "pair_coeff * * hertz/material " << m.young() << " 0.0 " << m.poisson << " tangential mindlin NULL 0.0 "
      << s.friction << "\n"
         "neighbor " << 0.1 * d_mean << " bin\n"
         "neigh_modify delay 0 every 1 check yes\n"
         "fix integrate all nve/sphere\n"
         "timestep " << s.time_step << "\n"
         "# pair/local of pair granular: p1 p2 p3 the tangential force on patom1, p10 p11 p12 x_1 - x_2\n"
         "compute gs_pairs all pair/local p1 p2 p3 p10 p11 p12\n"
         "compute gs_atoms all property/local patom1 patom2\n"
         "# Frames at step 0 and at the end; granstiff reads the last.\n"
         "variable gs_every equal ${steps}+(${steps}==0)\n"
         "dump gs_a all custom ${gs_every} atoms.dump id x y z radius vx vy vz omegax omegay omegaz tqx tqy tqz\n"
         "dump_modify gs_a format float %.17g sort id\n"
         "dump gs_c all local ${gs_every} contacts.dump c_gs_atoms[1] c_gs_atoms[2] c_gs_pairs[1] c_gs_pairs[2] "
         "c_gs_pairs[3] c_gs_pairs[4] c_gs_pairs[5] c_gs_pairs[6]\n"
         "dump_modify gs_c format float %.17g\n"
         "thermo_style custom step pe ke press\n"
         "run ${steps}\n";
  });
  return {data, deck};
}

}  // namespace dem
