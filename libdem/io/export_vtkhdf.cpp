#include "libdem/io/export_vtkhdf.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/h5_util.hpp"

namespace dem {

namespace {

constexpr std::uint8_t vtk_vertex = 1, vtk_line = 3, vtk_hexahedron = 12;

struct Grid {
  std::vector<Vec3> points;
  std::vector<std::int64_t> connectivity, offsets{0};
  std::vector<std::uint8_t> types;
  void cell(std::uint8_t type, std::initializer_list<std::int64_t> ids) {
    connectivity.insert(connectivity.end(), ids);
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    types.push_back(type);
  }
};

struct Field {
  std::string name, unit;
  std::vector<double> values;  // rows x width
  int width = 1;
};

void write_grid(const std::string& path, const Grid& g, const std::vector<Field>& point_data,
                const std::vector<Field>& cell_data) {
  write_file_atomically(path, [&](const std::string& tmp) {
    h5::Id f = h5::create_file(tmp);
    h5::Id root = h5::create_group(f, "/VTKHDF");
    h5::write_attr(root, "Version", std::vector<int>{1, 0});
    h5::write_attr(root, "Type", std::string("UnstructuredGrid"));
    const auto n_points = static_cast<std::int64_t>(g.points.size()), n_cells = static_cast<std::int64_t>(g.types.size());
    const auto n_ids = static_cast<std::int64_t>(g.connectivity.size());
    h5::write_dataset(root, "NumberOfPoints", H5T_NATIVE_INT64, &n_points, {1}, "");
    h5::write_dataset(root, "NumberOfCells", H5T_NATIVE_INT64, &n_cells, {1}, "");
    h5::write_dataset(root, "NumberOfConnectivityIds", H5T_NATIVE_INT64, &n_ids, {1}, "");
    h5::write_dataset(root, "Points", H5T_NATIVE_DOUBLE, g.points.data(), {g.points.size(), 3}, "m");
    h5::write_dataset(root, "Offsets", H5T_NATIVE_INT64, g.offsets.data(), {g.offsets.size()}, "");
    h5::write_dataset(root, "Connectivity", H5T_NATIVE_INT64, g.connectivity.data(), {g.connectivity.size()}, "");
    h5::write_dataset(root, "Types", H5T_NATIVE_UINT8, g.types.data(), {g.types.size()}, "");
    for (const auto& [group, fields] : {std::pair{"PointData", &point_data}, std::pair{"CellData", &cell_data}}) {
      h5::Id data = h5::create_group(root, group);
      for (const Field& x : *fields) {
        const hsize_t rows = x.values.size() / static_cast<std::size_t>(x.width);
        if (x.width == 1) h5::write_dataset(data, x.name, H5T_NATIVE_DOUBLE, x.values.data(), {rows}, x.unit);
        else h5::write_dataset(data, x.name, H5T_NATIVE_DOUBLE, x.values.data(), {rows, hsize_t(x.width)}, x.unit);
      }
    }
    if (!f.close()) throw h5::Error(tmp + ": cannot close (disk full?)");
  });
}

void append(Field& f, const Vec3& v) { f.values.insert(f.values.end(), {v.x(), v.y(), v.z()}); }

}  // namespace

std::vector<std::string> export_vtkhdf(const Checkpoint& c, const std::string& dir, bool overwrite) {
  namespace fs = std::filesystem;
  const State& s = c.state;
  expect_pair_forces(s, "export_vtkhdf");
  fs::create_directories(dir);
  const std::vector<std::string> paths = {(fs::path(dir) / "grains.vtkhdf").string(),
                                          (fs::path(dir) / "contacts.vtkhdf").string(),
                                          (fs::path(dir) / "cell.vtkhdf").string()};
  if (!overwrite)
    for (const auto& p : paths)
      if (fs::exists(p)) throw std::runtime_error(p + " exists (pass --force to overwrite it)");
  const Particles& p = s.particles;
  const Mat3& H = s.cell.H;
  const std::size_t n = p.size();
  std::vector<Vec3> wrapped(n);  // the centres inside the cell
  for (std::size_t a = 0; a < n; ++a) {
    Vec3 u = p.position[a];
    for (int d = 0; d < 3; ++d) u[d] -= std::floor(u[d]);
    wrapped[a] = H * u;
  }

  Grid grains;
  Field radius{"radius", "m"}, velocity{"velocity", "m s-1", {}, 3}, spin{"angular_velocity", "rad s-1", {}, 3},
      force{"force", "N", {}, 3}, id{"id", "1"};
  for (std::size_t a = 0; a < n; ++a) {
    grains.points.push_back(wrapped[a]);
    grains.cell(vtk_vertex, {static_cast<std::int64_t>(a)});
    radius.values.push_back(p.radius[a]);
    append(velocity, p.velocity[a]);
    append(spin, p.rotates() ? p.angular_velocity[a] : Vec3::Zero());
    append(force, p.force[a]);
    id.values.push_back(static_cast<double>(p.id[a]));
  }
  write_grid(paths[0], grains, {radius, velocity, spin, force, id}, {});

  Grid contacts;
  Field fn{"normal_force", "N"}, ft{"tangential_force", "N", {}, 3}, normal{"normal", "1", {}, 3},
      overlap{"overlap", "m"}, sliding{"sliding", "1"};
  const PairForces& pf = s.pair_forces;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    if (!(pf.overlap[k] > 0)) continue;
    const std::int32_t i = s.pairs.first[k], j = s.pairs.second[k];
    const Vec3 branch = H * (p.position[j] + s.pairs.shift[k].cast<double>() - p.position[i]);
    const auto first_point = static_cast<std::int64_t>(contacts.points.size());
    contacts.points.push_back(wrapped[i]);
    contacts.points.push_back(wrapped[i] + branch);
    contacts.cell(vtk_line, {first_point, first_point + 1});
    fn.values.push_back(pf.normal_force[k]);
    append(ft, s.history.empty() ? Vec3::Zero() : s.history.tangential_force[k]);
    append(normal, pf.normal[k]);
    overlap.values.push_back(pf.overlap[k]);
    sliding.values.push_back(s.history.empty() ? 0.0 : s.history.sliding[k]);
  }
  write_grid(paths[1], contacts, {}, {fn, ft, normal, overlap, sliding});

  Grid cell;
  for (const Vec3 corner : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 0, 1),
                            Vec3(1, 1, 1), Vec3(0, 1, 1)})
    cell.points.push_back(H * corner);
  cell.cell(vtk_hexahedron, {0, 1, 2, 3, 4, 5, 6, 7});
  write_grid(paths[2], cell, {}, {});
  return paths;
}

}  // namespace dem
