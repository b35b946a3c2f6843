#pragma once
// The contact network libstiff solves: a read-only snapshot of the particles, the cell and, per
// touching contact, everything the tangent of libdem's contact law needs (the law itself is
// libdem's, so the stiffness is the tangent of the forces the DEM computes). Built from a
// dem::State, from a checkpoint, or in code (lattices, importers).
#include <cstdint>
#include <string>
#include <vector>

#include "libdem/contact/contact_law.hpp"
#include "libdem/core/state.hpp"
#include "libdem/core/vec.hpp"
#include "libdem/io/checkpoint.hpp"

namespace stiff {

using dem::Int3;
using dem::Mat3;
using dem::Vec3;

struct ContactNetwork {
  // Particles.
  std::vector<Vec3> position;  // Cartesian, x = H s (informational: branches are stored per contact)
  std::vector<double> radius;
  std::vector<std::int64_t> id;
  Mat3 cell = Mat3::Identity();  // H, columns = cell vectors, m
  double friction = 0;           // mu of the Coulomb cap (sliding contacts and consistency checks)

  // Contacts: touching pairs only (overlap > 0), in the order they were added.
  std::vector<std::int32_t> first, second;  // F is exerted by `first` (i) on `second` (j)
  std::vector<Int3> shift;                  // l = x_j + H shift - x_i
  std::vector<Vec3> branch;                 // l
  std::vector<double> distance;             // |l|
  std::vector<Vec3> normal;                 // n = l/|l|
  std::vector<double> overlap;              // delta = R_i + R_j - |l|
  std::vector<double> normal_force;         // f_N > 0 in compression
  std::vector<Vec3> tangential_force;       // f_T, perpendicular to n
  std::vector<double> normal_stiffness;     // K_N = d f_N / d delta
  std::vector<double> tangential_stiffness; // K_T (0 in a frictionless network)
  std::vector<std::uint8_t> sliding;        // 1: |f_T| at the Coulomb cap mu f_N

  std::size_t n_particles() const { return radius.size(); }
  std::size_t n_contacts() const { return first.size(); }
  double volume() const { return std::abs(cell.determinant()); }
  // Rotational unknowns exist only when some contact carries tangential stiffness.
  bool rotations() const;
  // Lever arm of particle p in contact c: R - delta/2 (as libdem's torque and slip use it).
  double arm(std::size_t c, std::int32_t p) const { return dem::lever_arm<dem::Real>(radius[p], overlap[c]); }
  Vec3 contact_force(std::size_t c) const { return normal_force[c] * normal[c] + tangential_force[c]; }
  // Love–Weber stress, tension positive: sigma = -(1/V) sum sym(F (x) l).
  Mat3 stress() const;
};

// What a contact carries besides its geometry, for networks built in code.
struct ContactSprings {
  double normal_force = 0;
  double normal_stiffness = 0;
  double tangential_stiffness = 0;
  Vec3 tangential_force = Vec3::Zero();
  bool sliding = false;
};

// Appends a contact between particles i and j (positions and radii already set); the branch,
// normal and overlap follow from the positions, the cell and the image shift. Throws if the
// spheres do not overlap or the tangential force is not perpendicular to the normal.
void add_contact(ContactNetwork& network, std::int32_t i, std::int32_t j, const Int3& shift,
                 const ContactSprings& springs);

// From a DEM state whose pair forces and tangential history are current (evaluate_forces has
// run on it): every pair with positive overlap becomes a contact; K_N and K_T come from `law`,
// the forces from the state, sliding flags from the history.
ContactNetwork network_from_state(const dem::State& state, const dem::HertzMindlin& law);

// Which contacts count as sliding (at the Coulomb cap) in a network: by default the checkpoint's
// per-contact flag, as the DEM left it. After a relaxation that flag is noisy: a contact that slid
// on the path and relaxed to just below the cap is flagged sticking, and the flagged fraction
// varies widely between equivalent runs. With
// `cap_tolerance` > 0 every contact with |f_T| >= (1 - cap_tolerance) mu f_N (and K_T > 0, f_T != 0)
// is marked sliding as well (flags are only added, never removed). Returns how many contacts are
// marked sliding afterwards. docs/stiffness.md "Which contacts are at the cap".
struct CapCount {
  std::size_t flagged = 0;  // sliding flag set before
  std::size_t marked = 0;   // sliding flag set after
};
CapCount mark_sliding_at_cap(ContactNetwork& network, double cap_tolerance);

// A libdem checkpoint and the contact network of its state. The law (and so the network's
// friction) is Hertz–Mindlin of the checkpoint's material at friction `mu` (0: the state's own);
// forces and sliding flags are the state's as stored. Errors name the file.
struct CheckpointNetwork {
  dem::Checkpoint checkpoint;  // state and metadata (material, star point, scene)
  dem::HertzMindlin law;
  ContactNetwork network;
};
CheckpointNetwork read_checkpoint_network(const std::string& checkpoint_path, double mu = 0);

// Only the network, at the state's friction.
ContactNetwork read_network(const std::string& checkpoint_path);

}  // namespace stiff
