#include "libdem/protocol/import_packing.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "libdem/engine/engine.hpp"
#include "libdem/engine/observables.hpp"
#include "libdem/protocol/scene.hpp"

namespace dem {

namespace {

[[noreturn]] void refuse(const ForeignPacking& p, const std::string& what) {
  throw std::invalid_argument(p.source + ": " + what);
}

std::string int_text(const Int3& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + ")";
}

std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s << std::setprecision(6) << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

void check_arrays(const ForeignPacking& p) {
  const std::size_t n = p.radius.size();
  if (n < 2) refuse(p, "holds " + std::to_string(n) + " particles (at least 2)");
  if (p.position.size() != n)
    refuse(p, "positions: " + std::to_string(p.position.size()) + " rows, radii: " + std::to_string(n));
  for (const auto* v : {&p.velocity, &p.angular_velocity})
    if (!v->empty() && v->size() != n)
      refuse(p, std::string(v == &p.velocity ? "velocities" : "angular velocities") + ": " +
                    std::to_string(v->size()) + " rows, expected " + std::to_string(n));
  if (!p.id.empty() && p.id.size() != n) refuse(p, "ids: " + std::to_string(p.id.size()) + " rows, expected " + std::to_string(n));
  if (!p.H.allFinite() || !(p.H.determinant() > 0))
    refuse(p, "the cell's vectors are not finite or not right-handed (det H = " + std::to_string(p.H.determinant()) + ")");
  for (std::size_t a = 0; a < n; ++a) {
    if (!(p.radius[a] > 0) || !std::isfinite(p.radius[a]))
      refuse(p, "particle " + std::to_string(a) + ": radius " + std::to_string(p.radius[a]) + " is not a positive number");
    if (!p.position[a].allFinite()) refuse(p, "particle " + std::to_string(a) + ": position " + vec_text(p.position[a]) + " is not finite");
    if (!p.velocity.empty() && !p.velocity[a].allFinite()) refuse(p, "particle " + std::to_string(a) + ": velocity is not finite");
    if (!p.angular_velocity.empty() && !p.angular_velocity[a].allFinite())
      refuse(p, "particle " + std::to_string(a) + ": angular velocity is not finite");
  }
}

// The scene the checkpoint carries: the material and the engine's settings; its generate stage is
// marked done in the state, so nothing is regenerated.
std::string scene_text(const ForeignPacking& p, const ImportSettings& s, double mean_diameter, double dispersity) {
  std::ostringstream t;
  t << std::setprecision(17);
  t << "# Made by granstiff import from " << p.source << ": the packing is the checkpoint's state and this\n"
       "# scene only carries its material and engine settings (the generate stage counts as done).\n"
       "[scene]\nname = \"" << s.label << "\"\nseed = 1\n\n"
       "[material]\nshear_modulus = " << s.material.shear_modulus << "\npoisson = " << s.material.poisson
    << "\ndensity = " << s.material.density << "\n\n"
       "[particles]\ncount = " << p.radius.size() << "\ndiameter = " << mean_diameter
    << "\ndispersity = " << dispersity << "\n\n"
       "[engine]\ntime_step_safety = 0.2\nskin = 0.1\nrelaxation = \"fire\"\n\n"
       "[[stage]]\nkind = \"generate\"\nsolid_fraction = 0.3\n";
  return t.str();
}

// Checks each listed contact against the pairs the neighbour search found (whatever the friction:
// a wrong shift is wrong input) and, with friction, stores its tangential force as the history.
template <class Branch>
void attach_contacts(const ForeignPacking& p, const ImportSettings& s, State& state,
                     const std::vector<std::int64_t>& touching_index, const Branch& branch, double r_min,
                     ImportReport& r) {
  const PairList& pairs = state.pairs;
  const std::size_t n = p.radius.size();
  // Pairs by particles (the cell is wider than twice the cut-off: one image each), checked by branch.
  std::vector<std::pair<std::uint64_t, std::size_t>> keys;
  const auto key = [](std::int64_t i, std::int64_t j) {
    return (static_cast<std::uint64_t>(std::min(i, j)) << 32) | static_cast<std::uint64_t>(std::max(i, j));
  };
  for (std::size_t k = 0; k < pairs.size(); ++k) keys.emplace_back(key(pairs.first[k], pairs.second[k]), k);
  std::sort(keys.begin(), keys.end());
  std::vector<std::int64_t> listed_as(pairs.size(), -1);
  const double position_precision = 1e-6 * r_min;
  for (std::size_t m = 0; m < p.contacts.size(); ++m) {
    const ForeignContact& fc = p.contacts[m];
    const std::string which = "contact " + std::to_string(m) + " (particles " + std::to_string(fc.first) + ", " +
                              std::to_string(fc.second) + ")";
    if (fc.first < 0 || fc.second < 0 || fc.first >= static_cast<std::int64_t>(n) || fc.second >= static_cast<std::int64_t>(n))
      refuse(p, which + ": a particle index outside 0 .. " + std::to_string(n - 1));
    if (fc.first == fc.second)
      refuse(p, which + ": a particle touching its own periodic image (the cell is narrower than one particle)");
    if (!fc.tangential_force.allFinite()) refuse(p, which + ": tangential force " + vec_text(fc.tangential_force) + " is not finite");
    const Vec3 l_theirs = p.position[fc.second] + p.H * fc.shift.cast<double>() - p.position[fc.first];
    const double reach = p.radius[fc.first] + p.radius[fc.second];
    const auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(key(fc.first, fc.second), std::size_t{0}));
    const bool neighbours = it != keys.end() && it->first == key(fc.first, fc.second);
    const std::size_t k = neighbours ? it->second : 0;
    if (!neighbours || touching_index[k] < 0) {
      if (l_theirs.norm() - reach > position_precision) {
        std::ostringstream msg;
        msg << which << ": the particles do not touch (gap " << l_theirs.norm() - reach << " m with the given shift "
            << int_text(fc.shift) << ")";
        refuse(p, msg.str());
      }
      if (!neighbours)
        refuse(p, which + ": its periodic shift gives a branch of " + std::to_string(l_theirs.norm()) +
                      " m but the particles are not neighbours in the cell (a wrong shift?)");
      ++r.n_dropped_gaps;  // touching within the precision of the positions: no contact here
      continue;
    }
    if (listed_as[k] >= 0) refuse(p, which + ": listed before, as contact " + std::to_string(listed_as[k]));
    listed_as[k] = static_cast<std::int64_t>(m);
    const bool same_sense = pairs.first[k] == fc.first;
    const Vec3 l_ours = same_sense ? branch(k) : Vec3(-branch(k));
    if ((l_ours - l_theirs).norm() > 1e-6 * reach) {
      std::ostringstream msg;
      msg << which << ": the periodic shift " << int_text(fc.shift) << " gives the branch " << vec_text(l_theirs)
          << " m, but the touching image is at " << vec_text(l_ours) << " m (a wrong or missing shift?)";
      refuse(p, msg.str());
    }
    if (s.friction == 0) continue;
    // Stored as the force on our `second`, in the tangent plane of the contact as it is now.
    const Vec3 nrm = state.history.normal[k];
    Vec3 f = same_sense ? fc.tangential_force : Vec3(-fc.tangential_force);
    f -= f.dot(nrm) * nrm;
    state.history.tangential_force[k] = f;
    ++r.n_history;
  }
}

}  // namespace

Checkpoint import_packing(const ForeignPacking& p, const ImportSettings& s, ImportReport* report) {
  check_arrays(p);
  if (!(s.friction >= 0) || !std::isfinite(s.friction)) refuse(p, "friction " + std::to_string(s.friction) + " is not >= 0");
  const std::size_t n = p.radius.size();
  double d_mean = 0, r_min = p.radius[0], r_max = p.radius[0];
  for (double r : p.radius) d_mean += 2 * r, r_min = std::min(r_min, r), r_max = std::max(r_max, r);
  d_mean /= static_cast<double>(n);
  const double dispersity = std::min(0.5, (r_max - r_min) / d_mean);

  Checkpoint c;
  c.meta.label = s.label;
  c.meta.material = s.material;
  c.meta.scene_path = p.source;
  c.meta.scene_text = scene_text(p, s, d_mean, dispersity);
  const Scene scene = parse_scene(c.meta.scene_text, p.source + " (the import's scene)");

  State st;
  Particles& q = st.particles;
  st.cell.H = p.H;
  st.reference_cell = p.H;
  const Mat3 H_inv = p.H.inverse();
  q.position.resize(n);
  for (std::size_t a = 0; a < n; ++a) q.position[a] = H_inv * p.position[a];
  q.image.assign(n, Int3::Zero());
  q.radius = p.radius;
  q.velocity = p.velocity.empty() ? std::vector<Vec3>(n, Vec3::Zero()) : p.velocity;
  q.force.assign(n, Vec3::Zero());
  set_solid_sphere_masses(q, s.material.density);
  q.id.resize(n);
  for (std::size_t a = 0; a < n; ++a) q.id[a] = p.id.empty() ? static_cast<std::int64_t>(a) : p.id[a];
  if (s.friction > 0) {
    q.angular_velocity = p.angular_velocity.empty() ? std::vector<Vec3>(n, Vec3::Zero()) : p.angular_velocity;
    q.torque.assign(n, Vec3::Zero());
  }
  st.friction = s.friction;
  st.stage_index = 1;  // after the generate stage
  {
    std::ostringstream rng;
    rng << std::mt19937_64(1);
    st.rng_state = rng.str();
  }

  Engine engine = [&] {
    try {
      return Engine(scene.engine, std::move(st));  // builds the pair list (and refuses a cell too thin for it)
    } catch (const std::exception& e) {
      refuse(p, e.what());
    }
  }();
  State& state = engine.mutable_state();
  const PairList& pairs = state.pairs;
  const Mat3& H = state.cell.H;
  auto branch = [&](std::size_t k) {
    const Particles& pp = state.particles;
    const Vec3 ds = pp.position[pairs.second[k]] + pairs.shift[k].cast<double>() - pp.position[pairs.first[k]];
    return Vec3(H * ds);
  };

  // Touching pairs and their overlaps: a packing overlapping more than a sane bound is refused.
  ImportReport r;
  std::vector<std::int64_t> touching_index(pairs.size(), -1);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double ri = state.particles.radius[pairs.first[k]], rj = state.particles.radius[pairs.second[k]];
    const double overlap = ri + rj - branch(k).norm();
    if (overlap <= 0) continue;
    touching_index[k] = static_cast<std::int64_t>(r.n_touching++);
    const double fraction = overlap / std::min(ri, rj);
    r.max_overlap_fraction = std::max(r.max_overlap_fraction, fraction);
    if (fraction > s.max_overlap) {
      std::ostringstream m;
      m << "particles " << pairs.first[k] << " and " << pairs.second[k] << " overlap by " << overlap << " m, "
        << fraction << " of the smaller radius (the bound is " << s.max_overlap
        << "): not a packing of these radii (diameters given as radii, or another unit?)";
      refuse(p, m.str());
    }
  }

  if (s.friction > 0) {
    ContactHistory& h = state.history;
    h.tangential_force.assign(pairs.size(), Vec3::Zero());
    h.normal.assign(pairs.size(), Vec3::Zero());
    h.sliding.assign(pairs.size(), 0);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (touching_index[k] >= 0) h.normal[k] = branch(k).normalized();  // no carry: the history is of now
  }
  if (p.has_contacts) attach_contacts(p, s, state, touching_index, branch, r_min, r);
  engine.initialise_forces();  // the pair forces by our law, |f_T| capped at mu f_N (then sliding)
  const State& done = engine.state();
  if (s.friction > 0)
    for (std::size_t k = 0; k < done.pairs.size(); ++k) r.n_capped += done.history.sliding[k];
  c.state = done;
  c.observables = measure(done);
  if (report) *report = r;
  return c;
}

}  // namespace dem
