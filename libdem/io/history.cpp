#include "libdem/io/history.hpp"

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/h5_util.hpp"

namespace dem {

namespace {

void check_schema(hid_t file) {
  if (!h5::has_attr(file, "granstiff_history_schema_version"))
    throw h5::Error("/ attribute granstiff_history_schema_version is missing: not a granstiff "
                    "history");
  const std::int64_t v = h5::read_attr_int64(file, "granstiff_history_schema_version");
  if (v != history_schema_version)
    throw h5::Error("/ attribute granstiff_history_schema_version is " + std::to_string(v) +
                    ", this build reads version " + std::to_string(history_schema_version));
}

}  // namespace

void write_history(const std::string& path, const History& history) {
  h5::silence_errors();
  try {
    write_file_atomically(path, [&](const std::string& tmp) {
      h5::Id file = h5::create_memory_file(tmp);
      h5::write_attr_int64(file, "granstiff_history_schema_version", history_schema_version);
      h5::write_h5md_header(file);
      h5::write_observables(file, history.rows);
      h5::save_memory_file(file, tmp);
    });
  } catch (const std::exception& e) {
    throw CheckpointError("history " + path + ": " + e.what());
  }
}

History read_history(const std::string& path) {
  h5::silence_errors();
  try {
    h5::Id file = h5::open_file(path);
    check_schema(file);
    History h;
    h.rows = h5::read_observables(file);
    return h;
  } catch (const std::exception& e) {
    throw CheckpointError("history " + path + ": " + e.what());
  }
}

}  // namespace dem
