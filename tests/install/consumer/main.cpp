// Reads a checkpoint's contact network, solves it with every contact sticking and prints the
// solve report (the JSON of `granstiff solve --json`).
#include <cstdio>
#include <exception>
#include <iostream>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/report.hpp"
#include "libstiff/solve/static_solve.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CHECKPOINT.h5\n", argv[0]);
    return 2;
  }
  try {
    const stiff::CheckpointNetwork read = stiff::read_checkpoint_network(argv[1]);
    stiff::SolveOptions options;
    options.contacts = stiff::ContactMode::frozen;
    const stiff::StaticSolveResult result = stiff::static_solve(read.network, options);
    std::cout << stiff::report_json(result, argv[1], 0.0).dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
