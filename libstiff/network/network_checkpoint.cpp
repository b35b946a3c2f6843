// Kept apart from network.cpp so that code using only in-memory networks does not pull in the
// HDF5 checkpoint reader.
#include <stdexcept>

#include "libdem/io/checkpoint.hpp"
#include "libstiff/network/network.hpp"

namespace stiff {

ContactNetwork read_network(const std::string& checkpoint_path) {
  const dem::Checkpoint cp = dem::read_checkpoint(checkpoint_path);
  const dem::HertzMindlin law = dem::HertzMindlin::of(cp.meta.material, cp.state.friction);
  try {
    return network_from_state(cp.state, law);
  } catch (const std::exception& e) {
    throw std::runtime_error(checkpoint_path + ": " + e.what());
  }
}

}  // namespace stiff
