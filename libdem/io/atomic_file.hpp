#pragma once
// Writing a file whole or not at all: the content goes to a temporary in the same folder, is
// synced to disk, renamed over the target, and the folder is synced. A reader (or a crash) sees
// the old file or the new one, never a part. The one place in granstiff that renames files.
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>

namespace dem {

struct AtomicWriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// `write` creates and fills the file at the temporary path it is given (an HDF5 writer, or any
// writer that opens a path itself). On any failure (of `write`, the sync or the rename) the
// temporary is removed, the target is left as it was, and AtomicWriteError names `path`.
void write_file_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

// Text: `write` fills the stream; a stream left in a failed state is a failure.
void write_text_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);
void write_text_atomically(const std::string& path, const std::string& text);

// The temporary name for `path`: ".<name>.granstiff-tmp-<pid>-<n>" in path's folder. Hidden,
// and a pattern no user file plausibly has, so that a sweep removes only our own.
std::string atomic_temporary_for(const std::string& path);
bool is_atomic_temporary(const std::string& file_name);

// Removes the temporaries a killed process left in `dir` (and nothing else); returns how many.
int remove_stale_temporaries(const std::string& dir);

}  // namespace dem
