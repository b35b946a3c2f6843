#include "libdem/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>

namespace dem {

namespace fs = std::filesystem;

namespace {

constexpr const char* temporary_tag = ".granstiff-tmp-";

std::string folder_of(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? "." : dir.string();
}

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw AtomicWriteError("cannot reopen " + path + " to sync it: " + std::strerror(errno));
  const int ok = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (ok != 0) throw AtomicWriteError("fsync failed on " + path + ": " + std::strerror(err));
}

// After the rename the new file is in place whatever happens here: a folder that cannot be
// synced (some filesystems refuse fsync on folders) only weakens durability, so it is not an error.
void sync_folder(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

std::string atomic_temporary_for(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  // Built by appending: GCC 12 warns falsely (-Wrestrict) about "." + std::string.
  std::string name = ".";
  name += p.filename().string();
  name += temporary_tag;
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(counter++);
  return (p.parent_path() / name).string();
}

bool is_atomic_temporary(const std::string& file_name) {
  static const std::regex pattern(R"(^\..+\.granstiff-tmp-[0-9]+-[0-9]+$)");
  return std::regex_match(file_name, pattern);
}

void write_file_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = atomic_temporary_for(path);
  try {
    write(tmp);
    sync_file(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw AtomicWriteError("cannot rename " + tmp + " into place: " + ec.message());
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw AtomicWriteError("cannot write " + path + " (folder " + folder_of(path) + "): " + e.what());
  }
  sync_folder(folder_of(path));
}

void write_text_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  write_file_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw AtomicWriteError("cannot create " + tmp + ": " + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw AtomicWriteError("cannot write " + tmp);
  });
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_text_atomically(path, [&](std::ostream& out) { out << text; });
}

int remove_stale_temporaries(const std::string& dir) {
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && is_atomic_temporary(entry.path().filename().string()) && fs::remove(entry.path()))
      ++removed;
  return removed;
}

}  // namespace dem
