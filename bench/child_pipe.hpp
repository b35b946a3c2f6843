#pragma once
// The benches run each measurement in a child process (so that its peak memory is its own) and
// read its results back through a pipe.
#include <unistd.h>

#include <cstddef>

namespace bench {

// Reads up to `size` bytes from `fd` into `out`, until the pipe is drained or closed; the count read.
inline std::size_t read_fully(int fd, void* out, std::size_t size) {
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = read(fd, static_cast<char*>(out) + got, size - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  return got;
}

}  // namespace bench
