#pragma once
// A run folder is owned and locked. Owned: `simulate` writes a marker naming the scene it runs
// (a fingerprint of the scene text), and refuses a folder that holds another scene's run or
// files that are not a run, unless forced. Locked: one process at a time, through a lock file
// that names the owner's pid; the lock is the kernel's (flock), so it goes with its process,
// and a lock file left by a killed run is taken over.
#include <stdexcept>
#include <string>

namespace dem {

struct RunFolderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr const char* run_marker_name = ".granstiff-run";
inline constexpr const char* run_lock_name = ".granstiff-lock";

// "crc32:<8 hex digits>:<bytes>" of the scene text: what the marker names.
std::string scene_fingerprint(const std::string& scene_text);

class RunFolderLock {
 public:
  // Takes the lock of `dir` (which must exist); throws RunFolderError naming the owning process
  // when another one holds it.
  explicit RunFolderLock(const std::string& dir);
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;
  ~RunFolderLock();

 private:
  std::string path_;
  int fd_ = -1;
};

// Checks that `dir` may hold the run of the scene (text, path for messages) and writes the
// marker. A folder is the scene's when its marker names the scene (or, written before markers,
// its scene.toml is the scene); empty (granstiff's own hidden files aside) it is free. Anything
// else is refused, unless `force` (a fresh run only: a resume never continues another scene).
// `option` is how the user named the folder ("--out", "--resume"), for messages.
void claim_run_folder(const std::string& dir, const std::string& scene_text, const std::string& scene_path,
                      bool resume, bool force, const std::string& option);

}  // namespace dem
