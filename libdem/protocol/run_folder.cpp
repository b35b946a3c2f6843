#include "libdem/protocol/run_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <zlib.h>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/text_file.hpp"

namespace dem {

namespace fs = std::filesystem;

std::string scene_fingerprint(const std::string& text) {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t len = std::min<std::size_t>(text.size() - at, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(text.data() + at), static_cast<uInt>(len));
    at += len;
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08lx", static_cast<unsigned long>(crc));
  return std::string("crc32:") + hex + ":" + std::to_string(text.size());
}

namespace {

std::string read_owner(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "unknown" : s;
}

bool process_alive(const std::string& pid_text) {
  char* end = nullptr;
  const long pid = std::strtol(pid_text.c_str(), &end, 10);
  if (end == pid_text.c_str() || *end != '\0' || pid <= 0 || pid == ::getpid()) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

}  // namespace

RunFolderLock::RunFolderLock(const std::string& dir) : path_((fs::path(dir) / run_lock_name).string()) {
  for (int attempt = 0; attempt < 5; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw RunFolderError("cannot create the lock file " + path_ + ": " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string owner = read_owner(fd);
      // Without flock (some network filesystems) the pid decides: a live one holds the folder.
      if (err == EWOULDBLOCK || ((err == ENOLCK || err == EOPNOTSUPP) && process_alive(owner))) {
        ::close(fd);
        throw RunFolderError("run folder " + dir + " is in use by process " + owner + " (lock " + path_ +
                             "): wait for it to end, or choose another folder");
      }
      if (err != ENOLCK && err != EOPNOTSUPP) {
        ::close(fd);
        throw RunFolderError("cannot lock " + path_ + ": " + std::strerror(err));
      }
    }
    // The last owner removes the file as it lets go: holding a lock on a file no longer there
    // would lock nothing, so lock the one at the path.
    struct stat held {}, there {};
    if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &there) == 0 && held.st_ino == there.st_ino &&
        held.st_dev == there.st_dev) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        const int err = errno;
        ::close(fd);
        throw RunFolderError("cannot write the lock file " + path_ + ": " + std::strerror(err));
      }
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw RunFolderError("cannot take the lock " + path_ + ": it keeps being replaced");
}

RunFolderLock::~RunFolderLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

namespace {

// The marker's scene line: "scene_fingerprint = crc32:...:N".
std::string marker_fingerprint(const fs::path& marker) {
  std::istringstream in(read_text(marker.string()));
  std::string line;
  const std::string key = "scene_fingerprint = ";
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return line.substr(key.size());
  return "";
}

bool granstiff_own(const std::string& name) {
  return name == run_lock_name || is_atomic_temporary(name);
}

}  // namespace

void claim_run_folder(const std::string& dir, const std::string& scene_text, const std::string& scene_path,
                      bool resume, bool force, const std::string& option) {
  const fs::path marker = fs::path(dir) / run_marker_name, copy = fs::path(dir) / "scene.toml";
  const std::string mine = scene_fingerprint(scene_text);
  const std::string how = resume ? "" : ", or pass --force to run into it anyway";
  bool owned = false;
  if (fs::exists(marker)) {
    const std::string theirs = marker_fingerprint(marker);
    owned = theirs == mine;
    if (!owned && (resume || !force))
      throw RunFolderError(option + " " + dir + ": the folder holds the run of another scene than " + scene_path +
                           " (" + marker.string() + " names scene " + (theirs.empty() ? "?" : theirs) + ", this one is " +
                           mine + "; the scene differs): choose another folder" + how);
  } else if (fs::exists(copy)) {  // a run written before markers existed
    owned = read_text(copy.string()) == scene_text;
    if (!owned && (resume || !force))
      throw RunFolderError(option + " " + dir + ": the scene " + scene_path + " differs from " + copy.string() +
                           ", the one the run in it was started with: choose another folder" + how);
  } else {
    std::string other;
    for (const auto& e : fs::directory_iterator(dir))
      if (!granstiff_own(e.path().filename().string())) {
        other = e.path().filename().string();
        break;
      }
    if (!other.empty() && (resume || !force))
      throw RunFolderError(option + " " + dir + ": the folder is not a granstiff run (no " + run_marker_name +
                           ", and it holds " + other + "): choose another folder" + how);
  }
  if (!owned || !fs::exists(marker))
    write_text_atomically(marker.string(), "granstiff run folder: the scene it holds (simulate refuses another)\n"
                                           "scene_fingerprint = " + mine + "\nscene_path = " + scene_path + "\n");
}

}  // namespace dem
