// Writes the seed corpus of the checkpoint reader's fuzz target: the checkpoint tests' hand-built
// sample states (with and without friction, two sizes), every field filled with distinct values.
#include <cstdio>
#include <exception>
#include <string>

#include "tests/checkpoint/sample_state.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  try {
    for (bool friction : {true, false})
      for (int n : {3, 7}) {
        const granstiff_test::Sample s = granstiff_test::make_sample(friction, n);
        dem::write_checkpoint(std::string(argv[1]) + "/sample-" + (friction ? "friction" : "frictionless") + "-" +
                                  std::to_string(n) + ".h5",
                              s.state, s.observables, s.meta);
      }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
