// Writes the hand-built frictional sample state as a checkpoint, for h5py_read.py to inspect
// with an independent HDF5 reader.
#include <cstdio>
#include <exception>

#include "tests/checkpoint/sample_state.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.h5\n", argv[0]);
    return 2;
  }
  try {
    const granstiff_test::Sample s = granstiff_test::make_sample(true);
    dem::write_checkpoint(argv[1], s.state, s.observables, s.meta);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
