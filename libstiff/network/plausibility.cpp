#include "libstiff/network/plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "libdem/contact/contact_law.hpp"

namespace stiff {

namespace {

// A stored force may exceed mu f_N by the round-off of the cap and of the carry into the new frame.
constexpr double cap_slack = 1e-6;
// Overlaps at or beyond this fraction of the smaller radius are no Hertz contact.
constexpr double max_overlap_ratio = 0.5;

[[noreturn]] void refuse(const std::ostringstream& msg) { throw std::invalid_argument(msg.str()); }

}  // namespace

void check_plausible_state(const dem::State& state, const dem::HertzMindlin& law) {
  const dem::Particles& p = state.particles;
  const dem::Mat3& H = state.cell.H;
  double r_max = 0;
  std::size_t largest = 0;
  for (std::size_t a = 0; a < p.size(); ++a)
    if (p.radius[a] > r_max) r_max = p.radius[a], largest = a;
  // Face width along cell vector k: the volume over the area of the face the other two span.
  const double V = std::abs(H.determinant());
  for (int k = 0; k < 3; ++k) {
    // stableNorm: a tiny cell squares to zero (and the width to infinity) under norm().
    const double width = V / H.col((k + 1) % 3).cross(H.col((k + 2) % 3)).stableNorm();
    if (!(width > 2 * r_max)) {
      std::ostringstream msg;
      msg.precision(4);
      msg << "box/edges: the cell's face width along cell vector " << k + 1 << " is " << width
          << " m, not more than the diameter of particle " << largest << " (particles/radius " << r_max
          << " m): particles would touch their own periodic images";
      refuse(msg);
    }
  }
  const dem::PairList& pairs = state.pairs;
  const bool history = state.friction > 0.0 && state.history.tangential_force.size() == pairs.size();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::int32_t i = pairs.first[k], j = pairs.second[k];
    std::ostringstream msg;
    msg.precision(4);
    if (i == j) {
      msg << "pairs: pair " << k << " joins particle " << i << " with its own periodic image (shift "
          << pairs.shift[k].transpose() << "): a self-contact, which no DEM state has";
      refuse(msg);
    }
    const dem::Vec3 l = H * (p.position[j] + pairs.shift[k].cast<double>() - p.position[i]);
    const double overlap = dem::contact_overlap<dem::Real>(p.radius[i], p.radius[j], l.norm());
    if (!(overlap > 0.0)) continue;
    const double r_small = std::min(p.radius[i], p.radius[j]);
    if (!(overlap < max_overlap_ratio * r_small)) {
      msg << "pairs: pair " << k << " (particles " << i << ", " << j << ") overlaps by " << overlap
          << " m, at least half the smaller radius " << r_small << " m";
      refuse(msg);
    }
    if (!history) continue;
    const double f_T = state.history.tangential_force[k].norm();
    const double cap = state.friction * law.normal_force(overlap, dem::HertzMindlin::effective_radius(p.radius[i], p.radius[j]));
    if (!(f_T <= (1 + cap_slack) * cap)) {
      msg << "history/tangential_force: pair " << k << " (particles " << i << ", " << j << ") stores |f_T| = "
          << f_T << " N, above the Coulomb cap mu f_N = " << cap << " N of its overlap " << overlap << " m";
      refuse(msg);
    }
  }
}

void check_stored_forces(const dem::State& state) {
  std::ostringstream msg;
  msg.precision(4);
  if (!(std::isfinite(state.time_step) && state.time_step > 0)) {
    msg << "time_step: " << state.time_step << " s is not a positive time step";
    refuse(msg);
  }
  const dem::Particles& p = state.particles;
  const dem::PairList& pairs = state.pairs;
  const dem::PairForces& pf = state.pair_forces;
  if (pf.overlap.size() != pairs.size()) {
    msg << "contacts: the state stores pair forces for " << pf.overlap.size() << " of its " << pairs.size()
        << " pairs";
    refuse(msg);
  }
  std::size_t touching = 0, stored = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::int32_t i = pairs.first[k], j = pairs.second[k];
    const dem::Vec3 l = state.cell.H * (p.position[j] + pairs.shift[k].cast<double>() - p.position[i]);
    const double overlap = dem::contact_overlap<dem::Real>(p.radius[i], p.radius[j], l.norm());
    touching += overlap > 0;
    stored += pf.overlap[k] > 0;
    // The stored overlap is the positions' to round-off (both formed from the same reduced coordinates).
    if (std::abs(pf.overlap[k] - overlap) > 1e-6 * std::min(p.radius[i], p.radius[j]) || !std::isfinite(pf.overlap[k])) {
      msg << "contacts/overlap: pair " << k << " (particles " << i << ", " << j << ") stores " << pf.overlap[k]
          << " m, its positions give " << overlap << " m: the stored pair forces are not this state's";
      refuse(msg);
    }
  }
  if (touching > 0 && stored == 0) {
    msg << "contacts: " << touching << " pairs touch by their positions but no stored pair force does";
    refuse(msg);
  }
}

void check_finite(const ContactNetwork& net) {
  const auto refuse_value = [](const std::string& what, std::size_t index, const std::string& field, double value) {
    std::ostringstream msg;
    msg << "contact network: " << what << " " << index << " has " << field << " " << value;
    throw std::invalid_argument(msg.str());
  };
  if (!net.cell.allFinite()) refuse_value("cell", 0, "a non-finite entry, e.g.", net.cell.sum());
  for (std::size_t p = 0; p < net.n_particles(); ++p) {
    if (!(std::isfinite(net.radius[p]) && net.radius[p] > 0)) refuse_value("particle", p, "radius", net.radius[p]);
    if (!net.position[p].allFinite()) refuse_value("particle", p, "a non-finite position, e.g.", net.position[p].sum());
  }
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    for (const auto& [field, v] : {std::pair<const char*, double>{"normal_stiffness", net.normal_stiffness[c]},
                                   {"tangential_stiffness", net.tangential_stiffness[c]},
                                   {"normal_force", net.normal_force[c]}})
      if (!(std::isfinite(v) && v >= 0)) refuse_value("contact", c, field, v);
    if (!net.tangential_force[c].allFinite()) refuse_value("contact", c, "tangential_force |f_T|", net.tangential_force[c].norm());
    if (!net.branch[c].allFinite()) refuse_value("contact", c, "branch |l|", net.branch[c].norm());
  }
}

}  // namespace stiff
