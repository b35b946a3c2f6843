// Kept apart from network.cpp so that code using only in-memory networks does not pull in the
// HDF5 checkpoint reader.
#include <stdexcept>

#include "libstiff/network/network.hpp"
#include "libstiff/network/plausibility.hpp"

namespace stiff {

CheckpointNetwork read_checkpoint_network(const std::string& checkpoint_path, double mu) {
  CheckpointNetwork out;
  out.checkpoint = dem::read_checkpoint(checkpoint_path);
  const dem::Checkpoint& cp = out.checkpoint;
  out.law = dem::HertzMindlin::of(cp.meta.material, mu > 0 ? mu : cp.state.friction);
  try {
    check_plausible_state(cp.state, out.law);
    out.network = network_from_state(cp.state, out.law);
  } catch (const std::exception& e) {
    throw std::runtime_error(checkpoint_path + ": " + e.what());
  }
  return out;
}

ContactNetwork read_network(const std::string& checkpoint_path) {
  return read_checkpoint_network(checkpoint_path).network;
}

}  // namespace stiff
