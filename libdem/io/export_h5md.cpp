#include "libdem/io/export_h5md.hpp"

#include <filesystem>
#include <stdexcept>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/h5_util.hpp"

namespace dem {

namespace {

constexpr double nm_per_m = 1e9;

void unit_attr(hid_t ds, const std::string& unit) {
  h5::Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  h5::Id space(H5Screate(H5S_SCALAR), H5Sclose);
  h5::Id a(H5Acreate2(ds, "unit", type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* text = unit.c_str();
  if (a < 0 || H5Awrite(a, type, &text) < 0) throw h5::Error(h5::object_path(ds) + ": cannot write its unit");
}

// An H5MD time-dependent element with one frame: value [1][...], step [1], time [1] (s).
void element(hid_t group, const std::string& name, const std::vector<double>& value, std::vector<hsize_t> dims,
             const std::string& unit, std::int64_t step, double time) {
  h5::Id g = h5::create_group(group, name);
  dims.insert(dims.begin(), 1);
  h5::write_dataset(g, "value", H5T_NATIVE_DOUBLE, value.data(), dims, "");
  h5::write_dataset(g, "step", H5T_NATIVE_INT64, &step, {1}, "");
  h5::write_dataset(g, "time", H5T_NATIVE_DOUBLE, &time, {1}, "");
  h5::Id v(H5Dopen2(g, "value", H5P_DEFAULT), H5Dclose);
  unit_attr(v, unit);
  h5::Id t(H5Dopen2(g, "time", H5P_DEFAULT), H5Dclose);
  unit_attr(t, "s");
}

std::vector<double> flat(const std::vector<Vec3>& v, double scale) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& x : v) out.insert(out.end(), {scale * x.x(), scale * x.y(), scale * x.z()});
  return out;
}

}  // namespace

void export_h5md(const Checkpoint& c, const std::string& path, bool overwrite) {
  if (!overwrite && std::filesystem::exists(path)) throw std::runtime_error(path + " exists (pass --force to overwrite it)");
  const State& s = c.state;
  const Particles& p = s.particles;
  const hsize_t n = p.size();
  std::vector<Vec3> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = s.cell.to_cartesian(p.position[k]);
  write_file_atomically(path, [&](const std::string& tmp) {
    h5::Id f = h5::create_file(tmp);
    h5::write_h5md_header(f);
    h5::Id particles = h5::create_group(f, "particles");
    h5::Id g = h5::create_group(particles, "grains");
    {
      h5::Id box = h5::create_group(g, "box");
      h5::write_attr_int64(box, "dimension", 3);
      h5::write_attr_fixed_strings(box, "boundary", {"periodic", "periodic", "periodic"});
      std::vector<double> edges(9);  // rows are the cell vectors
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) edges[static_cast<std::size_t>(3 * i + j)] = nm_per_m * s.cell.H(j, i);
      element(box, "edges", edges, {3, 3}, "nm", s.step, s.time);
    }
    element(g, "position", flat(x, nm_per_m), {n, 3}, "nm", s.step, s.time);
    element(g, "velocity", flat(p.velocity, 1.0), {n, 3}, "m s-1", s.step, s.time);
    element(g, "force", flat(p.force, 1.0), {n, 3}, "N", s.step, s.time);
    if (!f.close()) throw h5::Error(tmp + ": cannot close (disk full?)");
  });
}

}  // namespace dem
