#include "libdem/io/packing_arrays.hpp"

#include <stdexcept>

#include "libdem/io/h5_util.hpp"

namespace dem {

namespace {

constexpr hsize_t max_rows = hsize_t{1} << 28;  // past any packing granstiff can hold

// The rows of `name` ([rows][width], or [rows] for width 0) read as `mem_type`, whose class the
// file's must share (an integer dataset for indices: a float would be truncated silently).
template <class T>
std::vector<T> read_table(hid_t file, const std::string& path, const std::string& name, hid_t mem_type, hsize_t width) {
  h5::Id ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw std::invalid_argument(path + ": " + name + " cannot be opened as a dataset");
  h5::Id type(H5Dget_type(ds), H5Tclose);
  const H5T_class_t want = H5Tget_class(mem_type), have = H5Tget_class(type);
  if (have != want && !(want == H5T_FLOAT && have == H5T_INTEGER))
    throw std::invalid_argument(path + ": " + name + " has dtype " + h5::type_name(type) + ", expected " +
                                (want == H5T_INTEGER ? "integers" : "numbers"));
  const std::vector<hsize_t> dims = h5::shape(ds);
  const bool ok = width == 0 ? dims.size() == 1 || (dims.size() == 2 && dims[1] == 1)
                             : dims.size() == 2 && dims[1] == width;
  if (!ok) {
    std::string s = "(";
    for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
    throw std::invalid_argument(path + ": " + name + " has shape " + s + "), expected (rows" +
                                (width ? ", " + std::to_string(width) : std::string()) + ")");
  }
  if (dims[0] > max_rows) throw std::invalid_argument(path + ": " + name + " claims " + std::to_string(dims[0]) + " rows");
  const hsize_t per_row = width ? width : 1;
  std::vector<T> out(static_cast<std::size_t>(dims[0] * per_row * H5Tget_size(mem_type) / sizeof(T)));
  if (!out.empty() && H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw std::invalid_argument(path + ": " + name + " cannot be read (damaged, or a value that does not fit)");
  return out;
}

std::vector<Vec3> vec3_rows(const std::vector<double>& flat) {
  std::vector<Vec3> v(flat.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return v;
}

}  // namespace

ForeignPacking read_packing_arrays(const std::string& path) {
  h5::silence_errors();
  h5::Id file;
  try {
    file = h5::open_file(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  ForeignPacking p;
  p.source = path;
  for (const char* required : {"/positions", "/radii", "/cell"})
    if (!h5::exists(file, required))
      throw std::invalid_argument(path + ": no dataset " + required + " (an arrays file needs /positions, /radii and /cell)");
  p.position = vec3_rows(read_table<double>(file, path, "/positions", H5T_NATIVE_DOUBLE, 3));
  p.radius = read_table<double>(file, path, "/radii", H5T_NATIVE_DOUBLE, 0);
  const std::vector<double> cell = read_table<double>(file, path, "/cell", H5T_NATIVE_DOUBLE, 3);
  if (cell.size() != 9) throw std::invalid_argument(path + ": /cell has " + std::to_string(cell.size() / 3) + " rows, expected 3 (the vectors a, b, c)");
  for (int r = 0; r < 3; ++r)  // rows of the file are the cell vectors: columns of H
    for (int c = 0; c < 3; ++c) p.H(c, r) = cell[static_cast<std::size_t>(3 * r + c)];
  if (h5::exists(file, "/velocities")) p.velocity = vec3_rows(read_table<double>(file, path, "/velocities", H5T_NATIVE_DOUBLE, 3));
  if (h5::exists(file, "/angular_velocities"))
    p.angular_velocity = vec3_rows(read_table<double>(file, path, "/angular_velocities", H5T_NATIVE_DOUBLE, 3));
  if (h5::exists(file, "/ids")) p.id = read_table<std::int64_t>(file, path, "/ids", H5T_NATIVE_INT64, 0);
  if (h5::exists(file, "/contacts")) {
    for (const char* required : {"/contacts/pairs", "/contacts/shifts", "/contacts/tangential_forces"})
      if (!h5::exists(file, required))
        throw std::invalid_argument(path + ": /contacts has no " + std::string(required).substr(10) +
                                    " (contacts need pairs, shifts and tangential_forces)");
    const auto pairs = read_table<std::int64_t>(file, path, "/contacts/pairs", H5T_NATIVE_INT64, 2);
    const auto shifts = read_table<std::int64_t>(file, path, "/contacts/shifts", H5T_NATIVE_INT64, 3);
    const auto forces = read_table<double>(file, path, "/contacts/tangential_forces", H5T_NATIVE_DOUBLE, 3);
    const std::size_t m = pairs.size() / 2;
    if (shifts.size() / 3 != m || forces.size() / 3 != m)
      throw std::invalid_argument(path + ": /contacts/pairs has " + std::to_string(m) + " rows, shifts " +
                                  std::to_string(shifts.size() / 3) + ", tangential_forces " + std::to_string(forces.size() / 3));
    p.has_contacts = true;
    p.contacts.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      ForeignContact& c = p.contacts[k];
      c.first = pairs[2 * k];
      c.second = pairs[2 * k + 1];
      for (int d = 0; d < 3; ++d) {
        const std::int64_t s = shifts[3 * k + static_cast<std::size_t>(d)];
        if (s < -1000000 || s > 1000000)
          throw std::invalid_argument(path + ": /contacts/shifts row " + std::to_string(k) + " holds " + std::to_string(s) + " cells");
        c.shift[d] = static_cast<int>(s);
        c.tangential_force[d] = forces[3 * k + static_cast<std::size_t>(d)];
      }
    }
  }
  return p;
}

}  // namespace dem
