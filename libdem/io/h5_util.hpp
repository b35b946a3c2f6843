#pragma once
// Thin RAII and checked helpers over the HDF5 C API: the one HDF5 layer of granstiff (checkpoints,
// histories, the solve and probe reports, the pipeline's results).
// Every failure throws h5::Error whose message starts with the HDF5 path of the object concerned
// ("/parameters/restart/pairs/first has dtype float64, expected int32"); the callers prefix the
// file name. HDF5's own error printing is switched off: the messages here are the report.
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "libdem/engine/observables.hpp"

namespace dem::h5 {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An HDF5 identifier closed with the function that matches its kind.
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), close_(closer) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  ~Id() { reset(); }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }  // NOLINT: reads like the C API it wraps
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  // Closes now and reports failure (a file's close is where buffered data reaches the disk).
  bool close() {
    const bool ok = id_ < 0 || !close_ || close_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return ok;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

// Switches off HDF5's automatic error stack printing for this thread's default stack.
void silence_errors();

// "float64", "int32", "uint8", "string", "compound", ... for messages.
std::string type_name(hid_t type);

// ---- files and groups --------------------------------------------------------------------
Id create_file(const std::string& path);  // truncates; throws naming the path on failure
Id open_file(const std::string& path);    // read-only; checks it exists and is HDF5 first
// A file built in memory (HDF5's core driver, no backing store) and then written by
// save_memory_file with plain POSIX writes: HDF5 never writes to the disk, so a full disk is
// our error, reported and cleaned up, not a close that fails inside HDF5 and leaves the file
// half-open in its table (HDF5 then crashes at exit). `name` names it in messages (and must be
// unique among the open files).
Id create_memory_file(const std::string& name);
// Closes `file` (made by create_memory_file) and writes its bytes to `path` (created or
// truncated); throws naming `path` and the system's reason.
void save_memory_file(Id& file, const std::string& path);
Id create_group(hid_t loc, const std::string& name);
Id open_group(hid_t loc, const std::string& path);
Id open_or_create_group(hid_t loc, const std::string& name);
bool exists(hid_t loc, const std::string& path);  // every component of a relative/absolute path
std::string object_path(hid_t obj);                // the object's full HDF5 path
void hard_link(hid_t loc, const std::string& target, const std::string& link_name);

// ---- writing -----------------------------------------------------------------------------
// A dataset of `dims` elements of `mem_type` (file type = the same native type, so doubles stay
// bitwise IEEE). With `time_series` the first dimension is extensible (H5MD `value`, `step` and
// `time` datasets: shape [variable][...]), stored chunked. `unit` is written as the H5MD
// "unit" attribute unless empty.
void write_dataset(hid_t loc, const std::string& name, hid_t mem_type, const void* data,
                   const std::vector<hsize_t>& dims, const std::string& unit,
                   bool time_series = false);
void write_string_dataset(hid_t loc, const std::string& name, const std::string& text);
// A 1-D dataset of fixed-length strings, all as wide as the longest (a table's text column).
void write_strings_dataset(hid_t loc, const std::string& name, const std::vector<std::string>& values);
void write_attr(hid_t obj, const std::string& name, const std::string& value);
void write_attr(hid_t obj, const std::string& name, double value);
void write_attr(hid_t obj, const std::string& name, const std::vector<int>& value);
void write_attr_int64(hid_t obj, const std::string& name, std::int64_t value);
void write_attr_fixed_strings(hid_t obj, const std::string& name,
                              const std::vector<std::string>& values);
void write_attr_object_ref(hid_t obj, const std::string& name, hid_t file,
                           const std::string& target);

// ---- reading (every read checks dtype and shape before touching data) ---------------------
std::vector<hsize_t> shape(hid_t dataset);
// Opens `path` and checks its dtype is exactly `mem_type`'s (class, size, sign): we write native
// types, so anything else is a file we did not write, and a silent conversion (float32, a
// narrower integer) would break the bit-exact restart.
Id open_dataset(hid_t loc, const std::string& path, hid_t mem_type);
// Opens a dataset of shape [rows][trailing...] and returns rows (trailing dims must match).
hsize_t open_rows(hid_t loc, const std::string& path, hid_t mem_type,
                  const std::vector<hsize_t>& trailing, Id& dataset);
// Reads a dataset whose shape must be exactly `dims` ({} = scalar dataspace) into `out`.
void read_fixed(hid_t loc, const std::string& path, hid_t mem_type,
                const std::vector<hsize_t>& dims, void* out);
void read_all(hid_t dataset, hid_t mem_type, void* out);  // no-op for zero elements

// Rows of type T (double, std::int64_t, Vec3, Int3, ...), each made of `trailing` elements of
// `mem_type`: reads straight into the vector, no intermediate copy.
template <class T>
std::vector<T> read_rows(hid_t loc, const std::string& path, hid_t mem_type,
                         const std::vector<hsize_t>& trailing = {}) {
  hsize_t per_row = 1;
  for (hsize_t d : trailing) per_row *= d;
  if (sizeof(T) != per_row * H5Tget_size(mem_type))
    throw Error(path + ": internal error, row type does not match " + type_name(mem_type));
  Id ds;
  const hsize_t rows = open_rows(loc, path, mem_type, trailing, ds);
  std::vector<T> out(static_cast<std::size_t>(rows));
  read_all(ds, mem_type, out.data());
  return out;
}
template <class T>
T read_scalar(hid_t loc, const std::string& path, hid_t mem_type) {
  T value{};
  read_fixed(loc, path, mem_type, {}, &value);
  return value;
}

std::string read_string_dataset(hid_t loc, const std::string& path);
bool has_attr(hid_t obj, const std::string& name);
std::string read_attr_string(hid_t obj, const std::string& name);
double read_attr_double(hid_t obj, const std::string& name);
std::int64_t read_attr_int64(hid_t obj, const std::string& name);
std::vector<int> read_attr_ints(hid_t obj, const std::string& name);

// ---- integrity ------------------------------------------------------------------------------
// seal_datasets stores on every dataset below `group` an attribute `crc32` (zlib's CRC-32 of the
// dataset's stored bytes) and on the group the attribute `checksums = "crc32"`. verify_datasets,
// for a group that carries `checksums`, recomputes each and throws naming the first dataset whose
// bytes changed (or that lost its attribute); a group without it (an older file) passes.
void seal_datasets(hid_t group);
void verify_datasets(hid_t group);

// ---- the layout shared by checkpoints and histories ----------------------------------------
// /h5md: version [1,1], author, creator, modules/units.
void write_h5md_header(hid_t file);
// A matrix as its row-major 3x3 array: element [i][j] of the dataset is M(i, j).
std::vector<double> row_major(const Mat3& m);
Mat3 from_row_major(const double* a);
// H5MD time-dependent elements. write_clock creates the group `path` with its `step` and `time`
// datasets; write_element creates (if needed) the group `path` with `value` of shape
// [rows][trailing...] and, unless `path` is `clock` itself, hard links step and time to the
// clock's, so all elements sampled together share one time axis.
void write_clock(hid_t file, const std::string& path, const std::vector<std::int64_t>& steps,
                 const std::vector<double>& times);
void write_element(hid_t file, const std::string& path, hid_t mem_type, const void* data,
                   hsize_t rows, const std::vector<hsize_t>& trailing, const std::string& unit,
                   const std::string& clock);
// The element of /observables whose step and time every other observable links to.
inline constexpr const char* observables_clock = "/observables/stress";
// /observables as H5MD time-dependent elements, one row per entry of `rows`:
// /observables/<field>/{value [rows][...], step [rows], time [rows]}; step and time are written
// once (under the first field) and hard-linked into every other element.
void write_observables(hid_t file, const std::vector<Observables>& rows);
// Reads every field back; row counts, dtypes and shapes are checked.
std::vector<Observables> read_observables(hid_t file);

}  // namespace dem::h5
