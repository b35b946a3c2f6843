#include "libstiff/network/rattlers.hpp"

namespace stiff {

RattlerRemoval remove_rattlers(const ContactNetwork& net, int min_contacts) {
  RattlerRemoval out;
  out.min_contacts = min_contacts > 0 ? min_contacts : (net.rotations() ? 2 : 4);
  const std::size_t np = net.n_particles(), nc = net.n_contacts();
  out.active_particle.assign(np, 1);
  out.active_contact.assign(nc, 0);
  for (std::size_t c = 0; c < nc; ++c)
    out.active_contact[c] = net.normal_force[c] > 0.0 && net.normal_stiffness[c] > 0.0;
  std::vector<int> degree(np, 0);
  for (std::size_t c = 0; c < nc; ++c)
    if (out.active_contact[c]) ++degree[net.first[c]], ++degree[net.second[c]];
  bool changed = true;
  while (changed) {
    changed = false;
    ++out.passes;
    for (std::size_t p = 0; p < np; ++p)
      if (out.active_particle[p] && degree[p] < out.min_contacts) {
        out.active_particle[p] = 0;
        ++out.n_rattlers;
        changed = true;
      }
    if (!changed) break;
    for (std::size_t c = 0; c < nc; ++c) {
      if (!out.active_contact[c]) continue;
      if (!out.active_particle[net.first[c]] || !out.active_particle[net.second[c]]) {
        out.active_contact[c] = 0;
        --degree[net.first[c]];
        --degree[net.second[c]];
      }
    }
  }
  return out;
}

}  // namespace stiff
