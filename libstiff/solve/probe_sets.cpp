#include "libstiff/solve/probe_sets.hpp"

#include <algorithm>

namespace stiff {

ContactNetwork with_sliding_pairs(const ContactNetwork& net, const std::vector<std::uint64_t>& sorted_keys) {
  ContactNetwork out = net;
  for (std::size_t c = 0; c < out.n_contacts(); ++c)
    out.sliding[c] = std::binary_search(sorted_keys.begin(), sorted_keys.end(), dem::pair_key(out.first[c], out.second[c]));
  return out;
}

ProbeSetSolve solve_on_probe_sliding_sets(const ContactNetwork& net, const dem::ProbeResult& probes, SolveOptions options) {
  options.contacts = ContactMode::sliding;
  options.direction = Direction::loading;
  options.consistent = false;  // the probe's states, as they are
  ProbeSetSolve out;
  for (const dem::ProbeColumn& col : probes.columns) {
    if (!col.done) continue;
    const ContactNetwork n = with_sliding_pairs(net, col.run.slid_pairs);
    const StaticSolveResult r = static_solve(n, options);
    out.A.col(col.column) = r.A.col(col.column);
    out.n_sliding[col.column] = static_cast<std::size_t>(std::count(n.sliding.begin(), n.sliding.end(), 1));
    out.defined[col.column] = r.defined;
  }
  return out;
}

}  // namespace stiff
