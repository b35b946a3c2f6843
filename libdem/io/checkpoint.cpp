// HDF5 checkpoint: the H5MD view (particles, box, observables, connectivity), the contact
// network (/contacts) and the engine's exact state (/parameters/restart). docs/checkpoint.md
// documents every object written here; keep the two in step.
#include "libdem/io/checkpoint.hpp"

#include "granstiff_git_hash.hpp"

#include <charconv>
#include <cmath>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/h5_util.hpp"

namespace dem {

namespace {

using h5::Error;
using h5::Id;

const std::string restart = "/parameters/restart";
const std::string grains = "/particles/grains";
const std::string particles_clock = grains + "/position";

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 rows are read and written in place");
static_assert(sizeof(Int3) == 3 * sizeof(int), "Int3 rows are read and written in place");

// ---- validation, shared by the writer (refuse to write) and the reader (refuse to load) ----
// Field names are the HDF5 paths under /parameters/restart, so a message reads the same
// whichever side finds the problem.

std::string r(const std::string& field) { return restart + "/" + field; }

// Shortest text that reads back to the same double: messages quote the exact offending value.
std::string text(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}
std::string text(const Vec3& v) {
  return "(" + text(v.x()) + ", " + text(v.y()) + ", " + text(v.z()) + ")";
}

void expect_rows(const std::string& field, std::size_t rows, std::size_t expected,
                 const std::string& reference) {
  if (rows != expected)
    throw Error(r(field) + " has " + std::to_string(rows) + " rows, expected " +
                std::to_string(expected) + " (" + reference + ")");
}
// Optional per-row arrays: empty, or one row per particle / pair.
void expect_rows_or_empty(const std::string& field, std::size_t rows, std::size_t expected,
                          const std::string& reference) {
  if (rows != 0) expect_rows(field, rows, expected, reference + ", or 0");
}

void expect_finite(const std::string& field, const std::vector<Vec3>& v) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!v[k].allFinite())
      throw Error(r(field) + " row " + std::to_string(k) + " is not finite: " + text(v[k]));
}
void expect_finite(const std::string& field, const std::vector<double>& v) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k]))
      throw Error(r(field) + " row " + std::to_string(k) + " is not finite: " + text(v[k]));
}
void expect_positive(const std::string& field, const std::vector<double>& v) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!(std::isfinite(v[k]) && v[k] > 0))
      throw Error(r(field) + " row " + std::to_string(k) + " is " + text(v[k]) +
                  ", expected a finite value > 0");
}
void expect_finite(const std::string& field, const Mat3& m) {
  if (!m.allFinite()) throw Error(r(field) + " is not finite");
}
void expect_finite_nonnegative(const std::string& field, double v) {
  if (!(std::isfinite(v) && v >= 0))
    throw Error(r(field) + " is " + text(v) + ", expected a finite value >= 0");
}
void expect_in_range(const std::string& field, const std::vector<std::int32_t>& v,
                     std::size_t end, const std::string& what) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= end)
      throw Error(r(field) + " row " + std::to_string(k) + " is " + std::to_string(v[k]) +
                  ", out of range [0, " + std::to_string(end) + ") (" + what + ")");
}

void validate_particles(const Particles& p) {
  const std::size_t n = p.size();
  const std::string ref = "particles/radius";
  expect_rows("particles/position", p.position.size(), n, ref);
  expect_rows("particles/image", p.image.size(), n, ref);
  expect_rows("particles/velocity", p.velocity.size(), n, ref);
  expect_rows_or_empty("particles/angular_velocity", p.angular_velocity.size(), n, ref);
  expect_rows("particles/mass", p.mass.size(), n, ref);
  expect_rows("particles/inertia", p.inertia.size(), n, ref);
  expect_rows("particles/id", p.id.size(), n, ref);
  expect_rows("particles/force", p.force.size(), n, ref);
  expect_rows_or_empty("particles/torque", p.torque.size(), n, ref);  // empty: no spins
  expect_finite("particles/position", p.position);
  expect_finite("particles/velocity", p.velocity);
  expect_finite("particles/angular_velocity", p.angular_velocity);
  expect_positive("particles/radius", p.radius);
  expect_positive("particles/mass", p.mass);
  expect_finite("particles/inertia", p.inertia);
  for (std::size_t k = 0; k < n; ++k)
    if (p.inertia[k] < 0)
      throw Error(r("particles/inertia") + " row " + std::to_string(k) + " is " +
                  text(p.inertia[k]) + ", expected >= 0");
  expect_finite("particles/force", p.force);
  expect_finite("particles/torque", p.torque);
}

void validate_cell(const State& s) {
  expect_finite("cell", s.cell.H);
  if (!(s.cell.volume() > 0))
    throw Error(r("cell") + " has determinant " + text(s.cell.volume()) + ", expected > 0");
  expect_finite("reference_cell", s.reference_cell);
  if (!(s.reference_cell.determinant() > 0))
    throw Error(r("reference_cell") + " has determinant " + text(s.reference_cell.determinant()) +
                ", expected > 0");
  expect_finite("strain", s.strain);
  expect_finite("servo/strain_rate", s.servo.strain_rate);
}

void validate_adjacency(const PairList& pl, std::size_t n) {
  if (pl.adjacency_offset.empty()) {
    expect_rows("pairs/adjacency", pl.adjacency.size(), 0, "pairs/adjacency_offset is empty");
    return;
  }
  expect_rows("pairs/adjacency_offset", pl.adjacency_offset.size(), n + 1,
              "particles/radius + 1, or 0");
  expect_rows("pairs/adjacency", pl.adjacency.size(), 2 * pl.size(), "2 x pairs/first");
  const auto& off = pl.adjacency_offset;
  for (std::size_t k = 0; k < off.size(); ++k) {
    const std::int32_t lo = k ? off[k - 1] : 0;
    if (off[k] < lo || static_cast<std::size_t>(off[k]) > pl.adjacency.size() ||
        (k == 0 && off[0] != 0) || (k + 1 == off.size() && off[k] != std::int32_t(pl.adjacency.size())))
      throw Error(r("pairs/adjacency_offset") + " row " + std::to_string(k) + " is " +
                  std::to_string(off[k]) +
                  ": offsets must rise from 0 to the length of pairs/adjacency");
  }
  expect_in_range("pairs/adjacency", pl.adjacency, 2 * pl.size(), "2 x pairs/first");
}

void validate_pairs(const State& s) {
  const PairList& pl = s.pairs;
  const std::size_t n = s.particles.size(), np = pl.size();
  expect_rows("pairs/second", pl.second.size(), np, "pairs/first");
  expect_rows("pairs/shift", pl.shift.size(), np, "pairs/first");
  expect_in_range("pairs/first", pl.first, n, "particles/radius rows");
  expect_in_range("pairs/second", pl.second, n, "particles/radius rows");
  expect_rows_or_empty("pairs/position_at_build", pl.position_at_build.size(), n,
                       "particles/radius");
  expect_finite("pairs/position_at_build", pl.position_at_build);
  expect_finite("pairs/cell_at_build", pl.cell_at_build);
  expect_finite_nonnegative("pairs/skin", pl.skin);
  expect_finite_nonnegative("pairs/max_radius", pl.max_radius);
  validate_adjacency(pl, n);

  const ContactHistory& h = s.history;
  expect_rows_or_empty("history/tangential_force", h.tangential_force.size(), np, "pairs/first");
  expect_rows("history/normal", h.normal.size(), h.tangential_force.size(),
              "history/tangential_force");
  expect_rows("history/sliding", h.sliding.size(), h.tangential_force.size(),
              "history/tangential_force");
  expect_finite("history/tangential_force", h.tangential_force);
  expect_finite("history/normal", h.normal);
  for (std::size_t k = 0; k < h.sliding.size(); ++k)
    if (h.sliding[k] > 1)
      throw Error(r("history/sliding") + " row " + std::to_string(k) + " is " +
                  std::to_string(h.sliding[k]) + ", expected 0 or 1");
  // A pair without a stored normal (not in contact at the last evaluation) carries nothing: the
  // force routine skips such pairs' history when they are still apart (pair_kernel.hpp).
  // A normal so small that its square is 0 counts as none (the force routine's test), and must
  // then be exactly zero too.
  for (std::size_t k = 0; k < h.normal.size(); ++k)
    if (!(h.normal[k].squaredNorm() > 0.0) &&
        (h.normal[k] != Vec3::Zero() || h.tangential_force[k] != Vec3::Zero() || h.sliding[k]))
      throw Error(r("history/tangential_force") + " row " + std::to_string(k) +
                  " is not zero (or history/sliding is set, or history/normal is not exactly zero) while "
                  "history/normal is zero: a pair out of contact carries no tangential history");

  const PairForces& f = s.pair_forces;
  expect_rows_or_empty("pair_forces/force", f.force.size(), np, "pairs/first");
  for (const auto& [field, rows] :
       {std::pair<const char*, std::size_t>{"pair_forces/normal", f.normal.size()},
        {"pair_forces/normal_force", f.normal_force.size()},
        {"pair_forces/overlap", f.overlap.size()},
        {"pair_forces/distance", f.distance.size()}})
    expect_rows(field, rows, f.force.size(), "pair_forces/force");
  expect_finite("pair_forces/force", f.force);
  expect_finite("pair_forces/normal", f.normal);
  expect_finite("pair_forces/normal_force", f.normal_force);
  expect_finite("pair_forces/overlap", f.overlap);
  expect_finite("pair_forces/distance", f.distance);
}

void validate_scalars(const State& s) {
  expect_finite_nonnegative("friction", s.friction);
  expect_finite_nonnegative("time_step", s.time_step);
  if (!std::isfinite(s.time)) throw Error(r("time") + " is " + text(s.time) + ", expected finite");
  for (const auto& [field, v] : {std::pair<const char*, std::int64_t>{"step", s.step},
                                 {"stage_index", s.stage_index},
                                 {"stage_step", s.stage_step},
                                 {"star_index", s.star_index}})
    if (v < 0) throw Error(r(field) + " is " + std::to_string(v) + ", expected >= 0");
}

void validate_state(const State& s) {
  expect_pair_forces(s, "checkpoint");
  validate_particles(s.particles);
  validate_cell(s);
  validate_pairs(s);
  validate_scalars(s);
}

void validate_material(const Material& m) {
  const std::string where = "/parameters/material attribute ";
  if (!(std::isfinite(m.shear_modulus) && m.shear_modulus > 0))
    throw Error(where + "shear_modulus is " + text(m.shear_modulus) + ", expected > 0");
  if (!(std::isfinite(m.poisson) && m.poisson > -1 && m.poisson < 0.5))
    throw Error(where + "poisson is " + text(m.poisson) + ", expected in (-1, 0.5)");
  if (!(std::isfinite(m.density) && m.density > 0))
    throw Error(where + "density is " + text(m.density) + ", expected > 0");
}

// ---- writing ------------------------------------------------------------------------------

void write_vec3s(hid_t loc, const std::string& name, const std::vector<Vec3>& v,
                 const std::string& unit) {
  h5::write_dataset(loc, name, H5T_NATIVE_DOUBLE, v.data(), {v.size(), 3}, unit);
}
void write_int3s(hid_t loc, const std::string& name, const std::vector<Int3>& v) {
  h5::write_dataset(loc, name, H5T_NATIVE_INT, v.data(), {v.size(), 3}, "1");
}
void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& v,
                   const std::string& unit) {
  h5::write_dataset(loc, name, H5T_NATIVE_DOUBLE, v.data(), {v.size()}, unit);
}
void write_int32s(hid_t loc, const std::string& name, const std::vector<std::int32_t>& v) {
  h5::write_dataset(loc, name, H5T_NATIVE_INT32, v.data(), {v.size()}, "1");
}
void write_mat3(hid_t loc, const std::string& name, const Mat3& m, const std::string& unit) {
  const std::vector<double> a = h5::row_major(m);
  h5::write_dataset(loc, name, H5T_NATIVE_DOUBLE, a.data(), {3, 3}, unit);
}
void write_scalar(hid_t loc, const std::string& name, double v, const std::string& unit) {
  h5::write_dataset(loc, name, H5T_NATIVE_DOUBLE, &v, {}, unit);
}
void write_scalar(hid_t loc, const std::string& name, std::int64_t v) {
  h5::write_dataset(loc, name, H5T_NATIVE_INT64, &v, {}, "1");
}

// /particles/grains: the H5MD view, one frame, Cartesian positions x = H s.
void write_particles(hid_t file, const State& s) {
  const Particles& p = s.particles;
  const hsize_t n = p.size();
  Id particles = h5::create_group(file, "/particles");
  Id g = h5::create_group(file, grains);
  {
    Id box = h5::create_group(g, "box");
    h5::write_attr_int64(box, "dimension", 3);
    h5::write_attr_fixed_strings(box, "boundary", {"periodic", "periodic", "periodic"});
  }
  h5::write_clock(file, particles_clock, {s.step}, {s.time});
  std::vector<Vec3> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = s.cell.to_cartesian(p.position[k]);
  auto element = [&](const std::string& name, hid_t type, const void* data,
                     std::vector<hsize_t> trailing, const std::string& unit) {
    h5::write_element(file, grains + "/" + name, type, data, 1, trailing, unit, particles_clock);
  };
  // H5MD's edges are the cell vectors as ROWS: edges = H^T.
  const std::vector<double> edges = h5::row_major(s.cell.H.transpose());
  element("box/edges", H5T_NATIVE_DOUBLE, edges.data(), {3, 3}, "m");
  element("position", H5T_NATIVE_DOUBLE, x.data(), {n, 3}, "m");
  element("image", H5T_NATIVE_INT, p.image.data(), {n, 3}, "1");
  element("velocity", H5T_NATIVE_DOUBLE, p.velocity.data(), {n, 3}, "m s-1");
  if (p.rotates())
    element("angular_velocity", H5T_NATIVE_DOUBLE, p.angular_velocity.data(), {n, 3}, "rad s-1");
  element("force", H5T_NATIVE_DOUBLE, p.force.data(), {n, 3}, "N");
  write_doubles(g, "radius", p.radius, "m");
  write_doubles(g, "mass", p.mass, "kg");
  h5::write_dataset(g, "id", H5T_NATIVE_INT64, p.id.data(), {n}, "1");
}

void write_observables_view(hid_t file, const State& s, const Observables& o,
                            const CheckpointMeta& meta) {
  h5::write_observables(file, {o});
  const std::string clock = h5::observables_clock;
  const std::vector<double> F = h5::row_major(s.cell.H * s.reference_cell.inverse());
  h5::write_element(file, "/observables/deformation_gradient", H5T_NATIVE_DOUBLE, F.data(), 1,
                    {3, 3}, "1", clock);
  if (!meta.star_point) return;
  const StarPoint& sp = *meta.star_point;
  h5::create_group(file, "/observables/star_point");
  auto scalar = [&](const std::string& name, double v, const std::string& unit) {
    h5::write_element(file, "/observables/star_point/" + name, H5T_NATIVE_DOUBLE, &v, 1, {}, unit,
                      clock);
  };
  h5::write_element(file, "/observables/star_point/index", H5T_NATIVE_INT64, &sp.index, 1, {},
                    "1", clock);
  scalar("gamma", sp.gamma, "1");
  scalar("gamma_over_phi0", sp.gamma_over_phi0, "1");
  scalar("pressure", sp.pressure, "Pa");
  scalar("q", sp.q, "Pa");
  scalar("volume_strain", sp.volume_strain, "1");
  scalar("phi0", sp.phi0, "1");
  scalar("phi0_overlaps", sp.phi0_overlaps, "1");
}

// /connectivity/contacts and /contacts: the touching pairs (overlap > 0), in pair-list order.
void write_contacts(hid_t file, const State& s) {
  const PairList& pl = s.pairs;
  const PairForces& pf = s.pair_forces;
  const ContactHistory& h = s.history;
  std::vector<std::int64_t> pairs, index;
  std::vector<Int3> shift;
  std::vector<Vec3> normal, ft, force, branch;
  std::vector<double> overlap, fn;
  std::vector<std::uint8_t> sliding;
  for (std::size_t k = 0; k < pf.overlap.size(); ++k) {
    if (!(pf.overlap[k] > 0)) continue;
    const std::int32_t i = pl.first[k], j = pl.second[k];
    pairs.insert(pairs.end(), {i, j});
    index.push_back(static_cast<std::int64_t>(k));
    shift.push_back(pl.shift[k]);
    normal.push_back(pf.normal[k]);
    overlap.push_back(pf.overlap[k]);
    fn.push_back(pf.normal_force[k]);
    force.push_back(pf.force[k]);
    ft.push_back(h.empty() ? Vec3::Zero() : h.tangential_force[k]);
    sliding.push_back(h.empty() ? 0 : h.sliding[k]);
    const Vec3& si = s.particles.position[i];
    const Vec3& sj = s.particles.position[j];
    branch.push_back(s.cell.H * (sj + pl.shift[k].cast<double>() - si));
  }
  const hsize_t nc = index.size();
  {
    Id conn = h5::create_group(file, "/connectivity");
    h5::write_dataset(conn, "contacts", H5T_NATIVE_INT64, pairs.data(), {nc, 2}, "1");
    Id ds(H5Dopen2(conn, "contacts", H5P_DEFAULT), H5Dclose);
    h5::write_attr_object_ref(ds, "particles_group", file, grains);
  }
  Id c = h5::create_group(file, "/contacts");
  h5::write_attr(c, "tangential_history", std::string("force"));
  h5::write_dataset(c, "pair_index", H5T_NATIVE_INT64, index.data(), {nc}, "1");
  write_int3s(c, "image_shift", shift);
  write_vec3s(c, "normal", normal, "1");
  write_doubles(c, "overlap", overlap, "m");
  write_doubles(c, "normal_force", fn, "N");
  write_vec3s(c, "tangential_force", ft, "N");
  write_vec3s(c, "force", force, "N");
  h5::write_dataset(c, "sliding", H5T_NATIVE_UINT8, sliding.data(), {nc}, "1");
  write_vec3s(c, "branch", branch, "m");
}

void write_restart_particles(hid_t restart_group, const Particles& p) {
  Id g = h5::create_group(restart_group, "particles");
  write_vec3s(g, "position", p.position, "1");  // reduced coordinates s
  write_int3s(g, "image", p.image);
  write_vec3s(g, "velocity", p.velocity, "m s-1");
  write_vec3s(g, "angular_velocity", p.angular_velocity, "rad s-1");
  write_doubles(g, "radius", p.radius, "m");
  write_doubles(g, "mass", p.mass, "kg");
  write_doubles(g, "inertia", p.inertia, "kg m2");
  h5::write_dataset(g, "id", H5T_NATIVE_INT64, p.id.data(), {p.id.size()}, "1");
  write_vec3s(g, "force", p.force, "N");
  write_vec3s(g, "torque", p.torque, "N m");
}

void write_restart_pairs(hid_t restart_group, const State& s) {
  const PairList& pl = s.pairs;
  {
    Id g = h5::create_group(restart_group, "pairs");
    write_int32s(g, "first", pl.first);
    write_int32s(g, "second", pl.second);
    write_int3s(g, "shift", pl.shift);
    write_vec3s(g, "position_at_build", pl.position_at_build, "1");
    write_mat3(g, "cell_at_build", pl.cell_at_build, "m");
    write_scalar(g, "skin", pl.skin, "m");
    write_scalar(g, "max_radius", pl.max_radius, "m");
    write_int32s(g, "adjacency_offset", pl.adjacency_offset);
    write_int32s(g, "adjacency", pl.adjacency);
  }
  {
    Id g = h5::create_group(restart_group, "history");
    write_vec3s(g, "tangential_force", s.history.tangential_force, "N");
    write_vec3s(g, "normal", s.history.normal, "1");
    h5::write_dataset(g, "sliding", H5T_NATIVE_UINT8, s.history.sliding.data(),
                      {s.history.sliding.size()}, "1");
  }
  Id g = h5::create_group(restart_group, "pair_forces");
  write_vec3s(g, "force", s.pair_forces.force, "N");
  write_vec3s(g, "normal", s.pair_forces.normal, "1");
  write_doubles(g, "normal_force", s.pair_forces.normal_force, "N");
  write_doubles(g, "overlap", s.pair_forces.overlap, "m");
  write_doubles(g, "distance", s.pair_forces.distance, "m");
}

void write_restart(hid_t file, const State& s) {
  Id g = h5::create_group(file, restart);
  write_restart_particles(g, s.particles);
  write_mat3(g, "cell", s.cell.H, "m");
  write_mat3(g, "reference_cell", s.reference_cell, "m");
  write_mat3(g, "strain", s.strain, "1");
  write_restart_pairs(g, s);
  {
    Id servo = h5::create_group(g, "servo");
    write_mat3(servo, "strain_rate", s.servo.strain_rate, "s-1");
    write_scalar(servo, "mode", s.servo.mode);
  }
  {
    Id fire = h5::create_group(g, "fire");
    write_scalar(fire, "alpha", s.fire.alpha, "1");
    write_scalar(fire, "step_factor", s.fire.step_factor, "1");
    write_scalar(fire, "downhill_steps", s.fire.downhill_steps);
  }
  write_scalar(g, "friction", s.friction, "1");
  write_scalar(g, "time_step", s.time_step, "s");
  write_scalar(g, "time", s.time, "s");
  write_scalar(g, "step", s.step);
  write_scalar(g, "stage_index", s.stage_index);
  write_scalar(g, "stage_step", s.stage_step);
  write_scalar(g, "star_index", s.star_index);
  h5::write_string_dataset(g, "rng_state", s.rng_state);
  // A restart resumes from these bytes alone: a flipped bit must be an error, not another run.
  h5::seal_datasets(g);
}

std::string hdf5_version() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

void write_parameters(hid_t file, const State& s, const CheckpointMeta& meta) {
  Id params = h5::create_group(file, "/parameters");
  h5::write_attr(params, "label", meta.label);
  {
    h5::write_string_dataset(params, "scene", meta.scene_text);
    Id scene(H5Dopen2(params, "scene", H5P_DEFAULT), H5Dclose);
    h5::write_attr(scene, "path", meta.scene_path);
  }
  {
    Id m = h5::create_group(params, "material");
    h5::write_attr(m, "shear_modulus", meta.material.shear_modulus);
    h5::write_attr(m, "poisson", meta.material.poisson);
    h5::write_attr(m, "density", meta.material.density);
    h5::write_attr(m, "friction", s.friction);
  }
  {
    Id p = h5::create_group(params, "provenance");
    h5::write_attr(p, "version", std::string(GRANSTIFF_VERSION));
    h5::write_attr(p, "git_hash", std::string(GRANSTIFF_GIT_HASH));
    h5::write_attr(p, "build_flags", std::string(GRANSTIFF_BUILD_FLAGS));
    h5::write_attr(p, "hdf5_version", hdf5_version());
    h5::write_attr(p, "eigen_version", std::to_string(EIGEN_WORLD_VERSION) + "." +
                                           std::to_string(EIGEN_MAJOR_VERSION) + "." +
                                           std::to_string(EIGEN_MINOR_VERSION));
    h5::write_attr(p, "compiler", std::string(__VERSION__));
    h5::write_attr_int64(p, "schema_version", checkpoint_schema_version);
  }
  write_restart(file, s);
}

void write_file(const std::string& path, const State& s, const Observables& o,
                const CheckpointMeta& meta) {
  Id file = h5::create_memory_file(path);
  h5::write_attr_int64(file, "granstiff_schema_version", checkpoint_schema_version);
  h5::write_h5md_header(file);
  write_particles(file, s);
  write_observables_view(file, s, o, meta);
  write_contacts(file, s);
  write_parameters(file, s, meta);
  h5::save_memory_file(file, path);
}

// ---- reading ------------------------------------------------------------------------------

std::vector<Vec3> read_vec3s(hid_t f, const std::string& path) {
  return h5::read_rows<Vec3>(f, path, H5T_NATIVE_DOUBLE, {3});
}
std::vector<Int3> read_int3s(hid_t f, const std::string& path) {
  return h5::read_rows<Int3>(f, path, H5T_NATIVE_INT, {3});
}
std::vector<double> read_doubles(hid_t f, const std::string& path) {
  return h5::read_rows<double>(f, path, H5T_NATIVE_DOUBLE);
}
std::vector<std::int32_t> read_int32s(hid_t f, const std::string& path) {
  return h5::read_rows<std::int32_t>(f, path, H5T_NATIVE_INT32);
}
Mat3 read_mat3(hid_t f, const std::string& path) {
  double a[9];
  h5::read_fixed(f, path, H5T_NATIVE_DOUBLE, {3, 3}, a);
  return h5::from_row_major(a);
}
double read_double(hid_t f, const std::string& path) {
  return h5::read_scalar<double>(f, path, H5T_NATIVE_DOUBLE);
}
std::int64_t read_int64(hid_t f, const std::string& path) {
  return h5::read_scalar<std::int64_t>(f, path, H5T_NATIVE_INT64);
}

void check_schema(hid_t file) {
  if (!h5::has_attr(file, "granstiff_schema_version"))
    throw Error("/ attribute granstiff_schema_version is missing: not a granstiff checkpoint");
  const std::int64_t v = h5::read_attr_int64(file, "granstiff_schema_version");
  if (v > checkpoint_schema_version)
    throw Error("/ attribute granstiff_schema_version is " + std::to_string(v) +
                ", newer than the version " + std::to_string(checkpoint_schema_version) +
                " this build reads: read it with a newer granstiff");
  if (v < checkpoint_schema_version)
    throw Error("/ attribute granstiff_schema_version is " + std::to_string(v) +
                ", older than the version " + std::to_string(checkpoint_schema_version) +
                " this build reads, and no conversion exists");
}

Particles read_restart_particles(hid_t f) {
  const std::string g = r("particles/");
  Particles p;
  p.position = read_vec3s(f, g + "position");
  p.image = read_int3s(f, g + "image");
  p.velocity = read_vec3s(f, g + "velocity");
  p.angular_velocity = read_vec3s(f, g + "angular_velocity");
  p.radius = read_doubles(f, g + "radius");
  p.mass = read_doubles(f, g + "mass");
  p.inertia = read_doubles(f, g + "inertia");
  p.id = h5::read_rows<std::int64_t>(f, g + "id", H5T_NATIVE_INT64);
  p.force = read_vec3s(f, g + "force");
  p.torque = read_vec3s(f, g + "torque");
  return p;
}

void read_restart_pairs(hid_t f, State& s) {
  const std::string g = r("pairs/");
  PairList& pl = s.pairs;
  pl.first = read_int32s(f, g + "first");
  pl.second = read_int32s(f, g + "second");
  pl.shift = read_int3s(f, g + "shift");
  pl.position_at_build = read_vec3s(f, g + "position_at_build");
  pl.cell_at_build = read_mat3(f, g + "cell_at_build");
  pl.skin = read_double(f, g + "skin");
  pl.max_radius = read_double(f, g + "max_radius");
  pl.adjacency_offset = read_int32s(f, g + "adjacency_offset");
  pl.adjacency = read_int32s(f, g + "adjacency");

  const std::string hg = r("history/");
  s.history.tangential_force = read_vec3s(f, hg + "tangential_force");
  s.history.normal = read_vec3s(f, hg + "normal");
  s.history.sliding = h5::read_rows<std::uint8_t>(f, hg + "sliding", H5T_NATIVE_UINT8);

  const std::string fg = r("pair_forces/");
  s.pair_forces.force = read_vec3s(f, fg + "force");
  s.pair_forces.normal = read_vec3s(f, fg + "normal");
  s.pair_forces.normal_force = read_doubles(f, fg + "normal_force");
  s.pair_forces.overlap = read_doubles(f, fg + "overlap");
  s.pair_forces.distance = read_doubles(f, fg + "distance");
}

// The adjacency follows from the pair list alone, so it is derived, not trusted: a stored one
// (optional: 0 rows) must be exactly the derived one, or the gather would sum in another order.
void rederive_adjacency(State& s) {
  PairList& pl = s.pairs;
  if (pl.adjacency_offset.empty() && pl.size() == 0) return;  // before the first build: nothing to derive
  const std::vector<std::int32_t> offset = std::move(pl.adjacency_offset), adjacency = std::move(pl.adjacency);
  build_adjacency(pl, s.particles.size());
  if (offset.empty()) return;
  for (std::size_t k = 0; k < offset.size(); ++k)
    if (offset[k] != pl.adjacency_offset[k])
      throw Error(r("pairs/adjacency_offset") + " row " + std::to_string(k) + " is " + std::to_string(offset[k]) +
                  ", expected " + std::to_string(pl.adjacency_offset[k]) + " (derived from pairs/first, pairs/second)");
  for (std::size_t k = 0; k < adjacency.size(); ++k)
    if (adjacency[k] != pl.adjacency[k])
      throw Error(r("pairs/adjacency") + " row " + std::to_string(k) + " is " + std::to_string(adjacency[k]) +
                  ", expected " + std::to_string(pl.adjacency[k]) + " (derived from pairs/first, pairs/second)");
}

State read_restart(hid_t f) {
  State s;
  s.particles = read_restart_particles(f);
  s.cell.H = read_mat3(f, r("cell"));
  s.reference_cell = read_mat3(f, r("reference_cell"));
  s.strain = read_mat3(f, r("strain"));
  read_restart_pairs(f, s);
  s.servo.strain_rate = read_mat3(f, r("servo/strain_rate"));
  s.servo.mode = read_int64(f, r("servo/mode"));
  s.fire.alpha = read_double(f, r("fire/alpha"));
  s.fire.step_factor = read_double(f, r("fire/step_factor"));
  s.fire.downhill_steps = read_int64(f, r("fire/downhill_steps"));
  s.friction = read_double(f, r("friction"));
  s.time_step = read_double(f, r("time_step"));
  s.time = read_double(f, r("time"));
  s.step = read_int64(f, r("step"));
  s.stage_index = read_int64(f, r("stage_index"));
  s.stage_step = read_int64(f, r("stage_step"));
  s.star_index = read_int64(f, r("star_index"));
  s.rng_state = h5::read_string_dataset(f, r("rng_state"));
  validate_state(s);
  rederive_adjacency(s);
  return s;
}

std::optional<StarPoint> read_star_point(hid_t f) {
  const std::string g = "/observables/star_point/";
  if (!h5::exists(f, "/observables/star_point")) return std::nullopt;
  auto one = [&](const std::string& name, hid_t type, void* out) {
    h5::read_fixed(f, g + name + "/value", type, {1}, out);
  };
  StarPoint sp;
  one("index", H5T_NATIVE_INT64, &sp.index);
  one("gamma", H5T_NATIVE_DOUBLE, &sp.gamma);
  one("gamma_over_phi0", H5T_NATIVE_DOUBLE, &sp.gamma_over_phi0);
  one("pressure", H5T_NATIVE_DOUBLE, &sp.pressure);
  one("q", H5T_NATIVE_DOUBLE, &sp.q);
  one("volume_strain", H5T_NATIVE_DOUBLE, &sp.volume_strain);
  one("phi0", H5T_NATIVE_DOUBLE, &sp.phi0);
  one("phi0_overlaps", H5T_NATIVE_DOUBLE, &sp.phi0_overlaps);
  return sp;
}

CheckpointMeta read_meta(hid_t f) {
  CheckpointMeta m;
  Id params = h5::open_group(f, "/parameters");
  m.label = h5::read_attr_string(params, "label");
  m.scene_text = h5::read_string_dataset(f, "/parameters/scene");
  {
    Id scene(H5Dopen2(f, "/parameters/scene", H5P_DEFAULT), H5Dclose);
    m.scene_path = h5::read_attr_string(scene, "path");
  }
  Id mat = h5::open_group(f, "/parameters/material");
  m.material.shear_modulus = h5::read_attr_double(mat, "shear_modulus");
  m.material.poisson = h5::read_attr_double(mat, "poisson");
  m.material.density = h5::read_attr_double(mat, "density");
  validate_material(m.material);
  m.star_point = read_star_point(f);
  return m;
}

Checkpoint read_file(const std::string& path) {
  Id f = h5::open_file(path);
  Checkpoint c;
  check_schema(f);
  c.schema_version = checkpoint_schema_version;
  h5::verify_datasets(h5::open_group(f, restart));
  c.state = read_restart(f);
  const std::vector<Observables> rows = h5::read_observables(f);
  if (rows.size() != 1)
    throw Error(std::string(h5::observables_clock) + "/step has " + std::to_string(rows.size()) +
                " rows, expected 1 (a checkpoint holds one frame)");
  c.observables = rows[0];
  c.meta = read_meta(f);
  Id prov = h5::open_group(f, "/parameters/provenance");
  c.creator_version = h5::read_attr_string(prov, "version");
  c.git_hash = h5::read_attr_string(prov, "git_hash");
  c.build_flags = h5::read_attr_string(prov, "build_flags");
  return c;
}

}  // namespace

void write_checkpoint(const std::string& path, const State& state, const Observables& observables,
                      const CheckpointMeta& meta) {
  h5::silence_errors();
  try {
    validate_state(state);
    validate_material(meta.material);
  } catch (const std::exception& e) {
    throw CheckpointError("checkpoint " + path + ": refusing to write an invalid state: " +
                          e.what());
  }
  try {
    write_file_atomically(path, [&](const std::string& tmp) { write_file(tmp, state, observables, meta); });
  } catch (const std::exception& e) {
    throw CheckpointError("checkpoint " + path + ": " + e.what());
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  h5::silence_errors();
  try {
    return read_file(path);
  } catch (const std::exception& e) {  // h5::Error, bad_alloc from absurd shapes, filesystem
    throw CheckpointError("checkpoint " + path + ": " + e.what());
  }
}

std::string read_checkpoint_scene(const std::string& path) {
  h5::silence_errors();
  try {
    Id f = h5::open_file(path);
    check_schema(f);
    return h5::read_string_dataset(f, "/parameters/scene");
  } catch (const std::exception& e) {
    throw CheckpointError("checkpoint " + path + ": " + e.what());
  }
}

}  // namespace dem
