// libFuzzer target: the checkpoint reader on arbitrary bytes. HDF5 reads files, so each input is
// written to one temporary file per process and read back (and removed at exit); every outcome but an exception of the
// reader's own (a clean one-line error) or a valid checkpoint is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "libdem/io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // In memory (/dev/shm) where there is one: the file system is most of the cost of an input.
  static const std::string path = std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") +
                                  "/granstiff-fuzz-checkpoint-" + std::to_string(::getpid()) + ".h5";
  static const bool cleanup = std::atexit([] {
    std::remove(path.c_str());
    std::remove((path + ".again.h5").c_str());
  }) == 0;
  (void)cleanup;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  const bool written = std::fwrite(data, 1, size, f) == size;
  if (std::fclose(f) != 0 || !written) return 0;
  dem::Checkpoint c;
  try {
    c = dem::read_checkpoint(path);
  } catch (const std::exception&) {
    return 0;
  }
  // What the reader accepts, the writer (which validates as the reader does) must write, and the
  // reader take back.
  static const std::string again = path + ".again.h5";
  try {
    dem::write_checkpoint(again, c.state, c.observables, c.meta);
    (void)dem::read_checkpoint(again);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "accepted, but not written and read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
