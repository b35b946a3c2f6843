#include "libdem/io/h5_util.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <zlib.h>

namespace dem::h5 {

namespace {

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::ostringstream s;
  s << '[';
  for (std::size_t k = 0; k < dims.size(); ++k) s << (k ? "," : "") << dims[k];
  s << ']';
  return s.str();
}

std::string join(const std::string& loc_path, const std::string& name) {
  if (!name.empty() && name.front() == '/') return name;
  return loc_path == "/" ? "/" + name : loc_path + "/" + name;
}

// Same class, width and signedness: what a native-typed dataset of ours has.
bool same_type(hid_t file_type, hid_t mem_type) {
  const H5T_class_t c = H5Tget_class(file_type);
  if (c != H5Tget_class(mem_type) || H5Tget_size(file_type) != H5Tget_size(mem_type)) return false;
  if (c == H5T_INTEGER) return H5Tget_sign(file_type) == H5Tget_sign(mem_type);
  return c == H5T_FLOAT;
}

// Strings are written fixed-length, never variable-length: a variable-length string lives in
// HDF5's global heap, and HDF5 1.10 reads a damaged heap entry without bounds checks (found by
// flipping bytes of a checkpoint under AddressSanitizer). A fixed-length string is stored
// inline and read into a buffer of the size we allocate. UTF-8, null-padded; an empty string
// takes one NUL byte since HDF5 types cannot have size 0.
Id fixed_string_type(std::size_t length) {
  Id t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, std::max<std::size_t>(length, 1));
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}
std::string padded(const std::string& s) { return s.empty() ? std::string(1, '\0') : s; }

Id scalar_space() { return Id(H5Screate(H5S_SCALAR), H5Sclose); }

Id open_attr(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0)
    throw Error(object_path(obj) + " has no attribute " + name);
  Id a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (a < 0) throw Error(object_path(obj) + ": attribute " + name + " cannot be opened");
  return a;
}

// Attribute holding exactly one element (scalar dataspace or shape [1]).
void check_single(hid_t obj, const std::string& name, hid_t attr) {
  Id space(H5Aget_space(attr), H5Sclose);
  if (H5Sget_simple_extent_npoints(space) != 1)
    throw Error(object_path(obj) + " attribute " + name + " has " +
                std::to_string(H5Sget_simple_extent_npoints(space)) + " elements, expected 1");
}

// A damaged header can claim any shape; before allocating for it, check the claim against the
// file's size (we never compress, so a dataset of ours always fits in the file).
void check_fits(hid_t obj, const std::string& where, double bytes) {
  Id file(H5Iget_file_id(obj), H5Fclose);
  hsize_t size = 0;
  if (file < 0 || H5Fget_filesize(file, &size) < 0 || bytes > static_cast<double>(size))
    throw Error(where + " claims " + std::to_string(static_cast<unsigned long long>(bytes)) +
                " bytes, more than the file's " + std::to_string(size) + " (damaged header?)");
}

// Reads a fixed-length string from an attribute or a dataset.
template <class Read>
std::string read_string(hid_t obj, const std::string& where, hid_t type, hid_t space, Read read) {
  if (H5Tget_class(type) != H5T_STRING)
    throw Error(where + " has dtype " + type_name(type) + ", expected string");
  if (H5Sget_simple_extent_npoints(space) != 1)
    throw Error(where + " holds " + std::to_string(H5Sget_simple_extent_npoints(space)) +
                " strings, expected 1");
  if (H5Tis_variable_str(type) > 0)
    throw Error(where + " is a variable-length string, expected fixed-length (as granstiff "
                "writes)");
  // Read with the file's own type: no conversion, so null-padded text keeps its last byte.
  const std::size_t n = H5Tget_size(type);
  check_fits(obj, where, static_cast<double>(n));
  Id mem(H5Tcopy(type), H5Tclose);
  std::string s(n, '\0');
  if (read(mem.get(), static_cast<void*>(s.data())) < 0) throw Error(where + " cannot be read");
  s.resize(s.find('\0') == std::string::npos ? n : s.find('\0'));
  return s;
}

}  // namespace

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::string type_name(hid_t type) {
  const std::size_t bits = 8 * H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    case H5T_FLOAT: return "float" + std::to_string(bits);
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_ENUM: return "enum";
    case H5T_ARRAY: return "array";
    case H5T_REFERENCE: return "reference";
    case H5T_OPAQUE: return "opaque";
    case H5T_BITFIELD: return "bitfield";
    case H5T_VLEN: return "vlen";
    case H5T_TIME: return "time";
    default: return "unknown";
  }
}

// ---- files and groups --------------------------------------------------------------------

Id create_file(const std::string& path) {
  // STRONG close: closing the file closes anything still open in it, so the temp file can be
  // removed or renamed right after, even on an error path.
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  Id f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
  if (f < 0) throw Error("cannot create " + path + " (does the folder exist and is it writable?)");
  return f;
}

Id create_memory_file(const std::string& name) {
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  if (H5Pset_fapl_core(fapl, 1 << 20, /*backing_store=*/0) < 0)
    throw Error("cannot set up an in-memory HDF5 file for " + name);
  Id f(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
  if (f < 0) throw Error("cannot create the in-memory HDF5 file for " + name);
  return f;
}

void save_memory_file(Id& file, const std::string& path) {
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw Error("cannot flush the in-memory file for " + path);
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size < 0) throw Error("cannot take the image of the in-memory file for " + path);
  std::vector<char> image(static_cast<std::size_t>(size));
  if (size > 0 && H5Fget_file_image(file, image.data(), image.size()) != size)
    throw Error("cannot take the image of the in-memory file for " + path);
  if (!file.close()) throw Error("cannot close the in-memory file for " + path);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error("cannot create " + path + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < image.size()) {
    const ssize_t n = ::write(fd, image.data() + done, image.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw Error("cannot write " + path + " (" + std::to_string(done) + " of " + std::to_string(image.size()) +
                  " bytes written): " + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw Error("cannot close " + path + ": " + std::strerror(errno));
}

Id open_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("file does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error("is not a regular file");
  const htri_t is = H5Fis_hdf5(path.c_str());
  if (is <= 0) throw Error("is not an HDF5 file (no HDF5 signature)");
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl), H5Fclose);
  if (f < 0)
    throw Error("HDF5 cannot open the file of " + std::to_string(std::filesystem::file_size(path, ec)) +
                " bytes (truncated or damaged?)");
  return f;
}

Id create_group(hid_t loc, const std::string& name) {
  Id g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (g < 0) throw Error(join(object_path(loc), name) + ": cannot create group");
  return g;
}

bool exists(hid_t loc, const std::string& path) {
  // H5Lexists fails rather than answering "no" when an intermediate group is missing, so test
  // each prefix "/a", "/a/b", ... in turn.
  for (std::size_t end = path.find('/', 1); ; end = path.find('/', end + 1)) {
    const std::string prefix = path.substr(0, end);
    if (!prefix.empty() && prefix != "/") {
      if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
      if (H5Oexists_by_name(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;  // dangling
    }
    if (end == std::string::npos) return true;
  }
}

Id open_group(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) throw Error(path + " is missing");
  Id g(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), H5Gclose);
  if (g < 0) throw Error(path + " is not a group");
  return g;
}

Id open_or_create_group(hid_t loc, const std::string& name) {
  return exists(loc, name) ? open_group(loc, name) : create_group(loc, name);
}

std::string object_path(hid_t obj) {
  const ssize_t n = H5Iget_name(obj, nullptr, 0);
  if (n <= 0) return "?";
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  H5Iget_name(obj, s.data(), s.size());
  s.resize(static_cast<std::size_t>(n));
  return s;
}

void hard_link(hid_t loc, const std::string& target, const std::string& link_name) {
  if (H5Lcreate_hard(loc, target.c_str(), loc, link_name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw Error(link_name + ": cannot link to " + target);
}

// ---- writing -----------------------------------------------------------------------------

void write_dataset(hid_t loc, const std::string& name, hid_t mem_type, const void* data,
                   const std::vector<hsize_t>& dims, const std::string& unit, bool time_series) {
  const std::string where = join(object_path(loc), name);
  std::vector<hsize_t> maxdims = dims;
  Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (time_series && !dims.empty()) {
    // An extensible first dimension needs chunked storage; one chunk holds the whole dataset
    // (chunk dims must be positive, hence the max with 1).
    maxdims[0] = H5S_UNLIMITED;
    std::vector<hsize_t> chunk = dims;
    for (hsize_t& c : chunk) c = c ? c : 1;
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
  }
  Id space(dims.empty() ? H5Screate(H5S_SCALAR)
                        : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
           H5Sclose);
  Id ds(H5Dcreate2(loc, name.c_str(), mem_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw Error(where + ": cannot create dataset");
  if (H5Sget_simple_extent_npoints(space) > 0 &&
      H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw Error(where + ": cannot write dataset");
  if (!unit.empty()) write_attr(ds, "unit", unit);
}

void write_string_dataset(hid_t loc, const std::string& name, const std::string& text) {
  Id type = fixed_string_type(text.size());
  Id space = scalar_space();
  Id ds(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose);
  if (ds < 0 || H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, padded(text).data()) < 0)
    throw Error(join(object_path(loc), name) + ": cannot write string dataset");
}

void write_strings_dataset(hid_t loc, const std::string& name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  std::string buffer(width * values.size(), '\0');
  for (std::size_t k = 0; k < values.size(); ++k) buffer.replace(k * width, values[k].size(), values[k]);
  Id type = fixed_string_type(width);
  const hsize_t n = values.size();
  Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Id ds(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (ds < 0 || (n > 0 && H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0))
    throw Error(join(object_path(loc), name) + ": cannot write string dataset");
}

namespace {
void write_attr_raw(hid_t obj, const std::string& name, hid_t type, hid_t space, const void* v) {
  Id a(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a < 0 || H5Awrite(a, type, v) < 0)
    throw Error(object_path(obj) + ": cannot write attribute " + name);
}
}  // namespace

void write_attr(hid_t obj, const std::string& name, const std::string& value) {
  Id type = fixed_string_type(value.size());
  write_attr_raw(obj, name, type, scalar_space(), padded(value).data());
}

void write_attr(hid_t obj, const std::string& name, double value) {
  write_attr_raw(obj, name, H5T_NATIVE_DOUBLE, scalar_space(), &value);
}

void write_attr_int64(hid_t obj, const std::string& name, std::int64_t value) {
  write_attr_raw(obj, name, H5T_NATIVE_INT64, scalar_space(), &value);
}

void write_attr(hid_t obj, const std::string& name, const std::vector<int>& value) {
  const hsize_t n = value.size();
  Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  write_attr_raw(obj, name, H5T_NATIVE_INT, space, value.data());
}

void write_attr_fixed_strings(hid_t obj, const std::string& name,
                              const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  std::string buffer(width * values.size(), '\0');
  for (std::size_t k = 0; k < values.size(); ++k) buffer.replace(k * width, values[k].size(), values[k]);
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, width);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  const hsize_t n = values.size();
  Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  write_attr_raw(obj, name, type, space, buffer.data());
}

void write_attr_object_ref(hid_t obj, const std::string& name, hid_t file,
                           const std::string& target) {
  hobj_ref_t ref;
  if (H5Rcreate(&ref, file, target.c_str(), H5R_OBJECT, -1) < 0)
    throw Error(object_path(obj) + ": cannot reference " + target);
  write_attr_raw(obj, name, H5T_STD_REF_OBJ, scalar_space(), &ref);
}

// ---- reading -----------------------------------------------------------------------------

std::vector<hsize_t> shape(hid_t dataset) {
  Id space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

Id open_dataset(hid_t loc, const std::string& path, hid_t mem_type) {
  if (!exists(loc, path)) throw Error(path + " is missing");
  Id ds(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw Error(path + " is not a dataset");
  Id type(H5Dget_type(ds), H5Tclose);
  if (!same_type(type, mem_type))
    throw Error(path + " has dtype " + type_name(type) + ", expected " + type_name(mem_type));
  return ds;
}

hsize_t open_rows(hid_t loc, const std::string& path, hid_t mem_type,
                  const std::vector<hsize_t>& trailing, Id& dataset) {
  dataset = open_dataset(loc, path, mem_type);
  const std::vector<hsize_t> dims = shape(dataset);
  std::vector<hsize_t> want = trailing;
  want.insert(want.begin(), dims.empty() ? 0 : dims[0]);
  if (dims != want) {
    std::string expected = "[rows";
    for (hsize_t d : trailing) {
      expected += ',';  // (not "," + ...: GCC 12 warns falsely about that with -Wrestrict)
      expected += std::to_string(d);
    }
    throw Error(path + " has shape " + dims_text(dims) + ", expected " + expected + "]");
  }
  double bytes = static_cast<double>(H5Tget_size(mem_type));
  for (hsize_t d : dims) bytes *= static_cast<double>(d);
  check_fits(dataset, path, bytes);
  return dims[0];
}

void read_fixed(hid_t loc, const std::string& path, hid_t mem_type,
                const std::vector<hsize_t>& dims, void* out) {
  Id ds = open_dataset(loc, path, mem_type);
  const std::vector<hsize_t> got = shape(ds);
  if (got != dims)
    throw Error(path + " has shape " + dims_text(got) + ", expected " + dims_text(dims));
  read_all(ds, mem_type, out);
}

void read_all(hid_t dataset, hid_t mem_type, void* out) {
  Id space(H5Dget_space(dataset), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n <= 0) return;
  // A damaged layout message can promise fewer stored bytes than the shape needs, and HDF5
  // 1.10 then reads past its own buffer; refuse such a dataset before reading it.
  const hsize_t needed = static_cast<hsize_t>(n) * H5Tget_size(mem_type);
  const hsize_t stored = H5Dget_storage_size(dataset);
  if (stored < needed)
    throw Error(object_path(dataset) + " stores " + std::to_string(stored) + " bytes, its shape needs " +
                std::to_string(needed) + " (file damaged or truncated?)");
  if (H5Dread(dataset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    throw Error(object_path(dataset) + " cannot be read (file damaged or truncated?)");
}

std::string read_string_dataset(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) throw Error(path + " is missing");
  Id ds(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw Error(path + " is not a dataset");
  Id type(H5Dget_type(ds), H5Tclose);
  Id space(H5Dget_space(ds), H5Sclose);
  return read_string(ds, path, type, space, [&](hid_t mem, void* buf) {
    return H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
  });
}

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

std::string read_attr_string(hid_t obj, const std::string& name) {
  Id a = open_attr(obj, name);
  Id type(H5Aget_type(a), H5Tclose);
  Id space(H5Aget_space(a), H5Sclose);
  return read_string(obj, object_path(obj) + " attribute " + name, type, space,
                     [&](hid_t mem, void* buf) { return H5Aread(a, mem, buf); });
}

double read_attr_double(hid_t obj, const std::string& name) {
  Id a = open_attr(obj, name);
  Id type(H5Aget_type(a), H5Tclose);
  if (!same_type(type, H5T_NATIVE_DOUBLE))
    throw Error(object_path(obj) + " attribute " + name + " has dtype " + type_name(type) +
                ", expected float64");
  check_single(obj, name, a);
  double v = 0;
  if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0)
    throw Error(object_path(obj) + " attribute " + name + " cannot be read");
  return v;
}

std::int64_t read_attr_int64(hid_t obj, const std::string& name) {
  Id a = open_attr(obj, name);
  Id type(H5Aget_type(a), H5Tclose);
  if (H5Tget_class(type) != H5T_INTEGER)
    throw Error(object_path(obj) + " attribute " + name + " has dtype " + type_name(type) +
                ", expected an integer");
  check_single(obj, name, a);
  std::int64_t v = 0;  // any integer width converts exactly into int64 (HDF5 clips uint64 > max)
  if (H5Aread(a, H5T_NATIVE_INT64, &v) < 0)
    throw Error(object_path(obj) + " attribute " + name + " cannot be read");
  return v;
}

std::vector<int> read_attr_ints(hid_t obj, const std::string& name) {
  Id a = open_attr(obj, name);
  Id type(H5Aget_type(a), H5Tclose);
  if (H5Tget_class(type) != H5T_INTEGER)
    throw Error(object_path(obj) + " attribute " + name + " has dtype " + type_name(type) +
                ", expected an integer array");
  Id space(H5Aget_space(a), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<int> v(n > 0 ? static_cast<std::size_t>(n) : 0);
  if (!v.empty() && H5Aread(a, H5T_NATIVE_INT, v.data()) < 0)
    throw Error(object_path(obj) + " attribute " + name + " cannot be read");
  return v;
}

// ---- the shared layout -------------------------------------------------------------------

void write_h5md_header(hid_t file) {
  Id h5md = create_group(file, "h5md");
  write_attr(h5md, "version", std::vector<int>{1, 1});
  {
    Id author = create_group(h5md, "author");
    const char* user = std::getenv("USER");
    write_attr(author, "name", std::string(user && *user ? user : "unknown"));
  }
  {
    Id creator = create_group(h5md, "creator");
    write_attr(creator, "name", std::string("granstiff"));
    write_attr(creator, "version", std::string(GRANSTIFF_VERSION));
  }
  Id modules = create_group(h5md, "modules");
  Id units = create_group(modules, "units");
  write_attr(units, "version", std::vector<int>{1, 0});
  write_attr(units, "system", std::string("SI"));
}

std::vector<double> row_major(const Mat3& m) {
  std::vector<double> a(9);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[3 * i + j] = m(i, j);
  return a;
}

Mat3 from_row_major(const double* a) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = a[3 * i + j];
  return m;
}

void write_clock(hid_t file, const std::string& path, const std::vector<std::int64_t>& steps,
                 const std::vector<double>& times) {
  Id g = open_or_create_group(file, path);
  write_dataset(g, "step", H5T_NATIVE_INT64, steps.data(), {steps.size()}, "1", true);
  write_dataset(g, "time", H5T_NATIVE_DOUBLE, times.data(), {times.size()}, "s", true);
}

void write_element(hid_t file, const std::string& path, hid_t mem_type, const void* data,
                   hsize_t rows, const std::vector<hsize_t>& trailing, const std::string& unit,
                   const std::string& clock) {
  Id g = open_or_create_group(file, path);
  std::vector<hsize_t> dims = trailing;
  dims.insert(dims.begin(), rows);
  write_dataset(g, "value", mem_type, data, dims, unit, true);
  if (path != clock) {
    hard_link(file, clock + "/step", path + "/step");
    hard_link(file, clock + "/time", path + "/time");
  }
}

namespace {

struct TensorField { const char* name; const char* unit; Mat3 Observables::*member; };
struct ScalarField { const char* name; const char* unit; double Observables::*member; };
struct CountField { const char* name; std::int64_t Observables::*member; };

// The observables of dem::Observables, in file order; "stress" owns the time axis
// (observables_clock).
constexpr TensorField tensor_fields[] = {
    {"stress", "Pa", &Observables::stress},
    {"stress_normal", "Pa", &Observables::stress_normal},
    {"stress_tangential", "Pa", &Observables::stress_tangential},
    {"strain", "1", &Observables::strain},
    {"fabric", "1", &Observables::fabric},
};
constexpr ScalarField scalar_fields[] = {
    {"pressure", "Pa", &Observables::pressure},
    {"q", "Pa", &Observables::q},
    {"q_normal", "Pa", &Observables::q_normal},
    {"q_tangential", "Pa", &Observables::q_tangential},
    {"volume_strain", "1", &Observables::volume_strain},
    {"shear_strain", "1", &Observables::shear_strain},
    {"solid_fraction", "1", &Observables::solid_fraction},
    {"coordination", "1", &Observables::coordination},
    {"coordination_no_rattlers", "1", &Observables::coordination_no_rattlers},
    {"sliding_fraction", "1", &Observables::sliding_fraction},
    {"unbalanced_force_ratio", "1", &Observables::unbalanced_force_ratio},
    {"kinetic_energy", "J", &Observables::kinetic_energy},
    {"elastic_energy", "J", &Observables::elastic_energy},
    {"inertial_number", "1", &Observables::inertial_number},
};
constexpr CountField count_fields[] = {
    {"n_contacts", &Observables::n_contacts},
    {"n_rattlers", &Observables::n_rattlers},
};
}  // namespace

void write_observables(hid_t file, const std::vector<Observables>& rows) {
  if (!exists(file, "/observables")) create_group(file, "/observables");
  const hsize_t n = rows.size();
  std::vector<std::int64_t> steps;
  std::vector<double> times;
  for (const Observables& o : rows) {
    steps.push_back(o.step);
    times.push_back(o.time);
  }
  write_clock(file, observables_clock, steps, times);
  for (const auto& f : tensor_fields) {
    std::vector<double> v;
    v.reserve(9 * n);
    for (const Observables& o : rows) {
      const std::vector<double> a = row_major(o.*f.member);
      v.insert(v.end(), a.begin(), a.end());
    }
    write_element(file, std::string("/observables/") + f.name, H5T_NATIVE_DOUBLE, v.data(), n,
                  {3, 3}, f.unit, observables_clock);
  }
  for (const auto& f : scalar_fields) {
    std::vector<double> v;
    for (const Observables& o : rows) v.push_back(o.*f.member);
    write_element(file, std::string("/observables/") + f.name, H5T_NATIVE_DOUBLE, v.data(), n, {},
                  f.unit, observables_clock);
  }
  for (const auto& f : count_fields) {
    std::vector<std::int64_t> v;
    for (const Observables& o : rows) v.push_back(o.*f.member);
    write_element(file, std::string("/observables/") + f.name, H5T_NATIVE_INT64, v.data(), n, {},
                  "1", observables_clock);
  }
}

std::vector<Observables> read_observables(hid_t file) {
  const std::string clock = observables_clock;
  const auto steps = read_rows<std::int64_t>(file, clock + "/step", H5T_NATIVE_INT64);
  const auto times = read_rows<double>(file, clock + "/time", H5T_NATIVE_DOUBLE);
  const std::size_t n = steps.size();
  auto check_rows = [&](const std::string& path, std::size_t rows) {
    if (rows != n)
      throw Error(path + " has " + std::to_string(rows) + " rows, expected " + std::to_string(n) +
                  " (" + clock + "/step)");
  };
  check_rows(clock + "/time", times.size());
  std::vector<Observables> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    out[k].step = steps[k];
    out[k].time = times[k];
  }
  for (const auto& f : tensor_fields) {
    const std::string path = std::string("/observables/") + f.name + "/value";
    const auto v = read_rows<std::array<double, 9>>(file, path, H5T_NATIVE_DOUBLE, {3, 3});
    check_rows(path, v.size());
    for (std::size_t k = 0; k < n; ++k) out[k].*f.member = from_row_major(v[k].data());
  }
  for (const auto& f : scalar_fields) {
    const std::string path = std::string("/observables/") + f.name + "/value";
    const auto v = read_rows<double>(file, path, H5T_NATIVE_DOUBLE);
    check_rows(path, v.size());
    for (std::size_t k = 0; k < n; ++k) out[k].*f.member = v[k];
  }
  for (const auto& f : count_fields) {
    const std::string path = std::string("/observables/") + f.name + "/value";
    const auto v = read_rows<std::int64_t>(file, path, H5T_NATIVE_INT64);
    check_rows(path, v.size());
    for (std::size_t k = 0; k < n; ++k) out[k].*f.member = v[k];
  }
  return out;
}

// ---- integrity ------------------------------------------------------------------------------

namespace {

constexpr const char* checksum_attr = "crc32";
constexpr const char* checksums_marker = "checksums";

herr_t collect_dataset(hid_t group, const char* name, const H5L_info_t* info, void* out) {
  if (info->type != H5L_TYPE_HARD) return 0;
  H5O_info_t o;
  if (H5Oget_info_by_name2(group, name, &o, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return -1;
  if (o.type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

// The datasets below `group`, by name (relative paths), in name order.
std::vector<std::string> datasets_below(hid_t group) {
  std::vector<std::string> names;
  if (H5Lvisit(group, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &names) < 0)
    throw Error(object_path(group) + ": cannot list its datasets (file damaged?)");
  return names;
}

// CRC-32 of a dataset's bytes as stored (read with its own type: no conversion).
std::uint32_t dataset_crc(hid_t ds, const std::string& where) {
  Id type(H5Dget_type(ds), H5Tclose);
  Id space(H5Dget_space(ds), H5Sclose);
  if (type < 0 || space < 0) throw Error(where + " cannot be read (file damaged?)");
  if (H5Tis_variable_str(type) > 0)
    throw Error(where + " is a variable-length string, expected fixed-length (as granstiff writes)");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) throw Error(where + " has a damaged dataspace");
  const double bytes = static_cast<double>(n) * static_cast<double>(H5Tget_size(type));
  check_fits(ds, where, bytes);
  std::vector<unsigned char> buffer(static_cast<std::size_t>(bytes));
  if (!buffer.empty()) {
    if (H5Dget_storage_size(ds) < buffer.size())
      throw Error(where + " stores " + std::to_string(H5Dget_storage_size(ds)) + " bytes, its shape needs " +
                  std::to_string(buffer.size()) + " (file damaged or truncated?)");
    if (H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0)
      throw Error(where + " cannot be read (file damaged or truncated?)");
  }
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes at most UINT_MAX bytes at a time.
  for (std::size_t at = 0; at < buffer.size();) {
    const std::size_t len = std::min<std::size_t>(buffer.size() - at, 1u << 30);
    crc = crc32(crc, buffer.data() + at, static_cast<uInt>(len));
    at += len;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace

void seal_datasets(hid_t group) {
  for (const std::string& name : datasets_below(group)) {
    const std::string where = join(object_path(group), name);
    Id ds(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (ds < 0) throw Error(where + ": cannot open to seal it");
    const std::uint32_t crc = dataset_crc(ds, where);
    if (has_attr(ds, checksum_attr)) H5Adelete(ds, checksum_attr);  // sealed again after an edit
    write_attr_int64(ds, checksum_attr, crc);
  }
  if (has_attr(group, checksums_marker)) H5Adelete(group, checksums_marker);
  write_attr(group, checksums_marker, std::string(checksum_attr));
}

void verify_datasets(hid_t group) {
  if (!has_attr(group, checksums_marker)) return;  // written before checksums existed
  const std::string kind = read_attr_string(group, checksums_marker);
  if (kind != checksum_attr)
    throw Error(object_path(group) + " attribute " + checksums_marker + " is \"" + kind + "\", expected \"" +
                checksum_attr + "\"");
  for (const std::string& name : datasets_below(group)) {
    const std::string where = join(object_path(group), name);
    Id ds(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (ds < 0) throw Error(where + " is not a dataset (file damaged?)");
    if (!has_attr(ds, checksum_attr))
      throw Error(where + " has no attribute " + checksum_attr + " although " + object_path(group) +
                  " is sealed (file damaged?)");
    const std::int64_t stored = read_attr_int64(ds, checksum_attr);
    const std::uint32_t computed = dataset_crc(ds, where);
    if (stored != static_cast<std::int64_t>(computed))
      throw Error(where + " fails its checksum (attribute " + checksum_attr + " " + std::to_string(stored) +
                  ", its bytes give " + std::to_string(computed) + "): the file was damaged after it was written");
  }
}

}  // namespace dem::h5
