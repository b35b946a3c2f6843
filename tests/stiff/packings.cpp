#include "tests/stiff/packings.hpp"

#include <cmath>

#include <chrono>
#include <cstdio>

#include "libdem/force/forces.hpp"
#include "libdem/protocol/stages.hpp"
#include "libdem/force/neighbours.hpp"
#include "tests/dem/small_scene.hpp"

namespace stiff_test {

std::string scene_text(int count, double pressure, double friction, double ufr_compress, double ufr_relax,
                       int seed) {
  std::string t = dem::small_scene_text(count, pressure, friction, "fire", ufr_relax);
  t.replace(t.find("seed = 11"), 9, "seed = " + std::to_string(seed));
  const std::string key = "unbalanced_force_ratio = " + std::to_string(ufr_relax);
  t.replace(t.find(key), key.size(), "unbalanced_force_ratio = " + std::to_string(ufr_compress));  // compress's
  return t;
}

dem::Engine run_scene_text(const std::string& text) {
  const auto t0 = std::chrono::steady_clock::now();
  const dem::Scene scene = dem::parse_scene(text, "x.toml");
  dem::Engine engine = dem::make_engine(scene, dem::generate_gas(scene));
  if (!dem::run_scene(scene, engine, {})) throw std::runtime_error("run_scene_text: the scene did not finish");
  std::printf("  packing: %zu spheres, %lld steps, %.1f s\n", engine.state().particles.size(),
              static_cast<long long>(engine.state().step),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return engine;
}


dem::HertzMindlin glass(double friction) { return dem::HertzMindlin::of(dem::Material{}, friction); }

dem::State make_state(const Mat3& H, const std::vector<Vec3>& positions,
                      const std::vector<double>& radii, const dem::HertzMindlin& law) {
  dem::State s;
  s.cell.H = H;
  s.reference_cell = H;
  s.friction = law.friction;
  const Mat3 Hinv = H.inverse();
  dem::Particles& p = s.particles;
  const std::size_t n = positions.size();
  p.position.resize(n);
  for (std::size_t a = 0; a < n; ++a) p.position[a] = Hinv * positions[a];
  p.image.assign(n, dem::Int3::Zero());
  p.velocity.assign(n, Vec3::Zero());
  if (law.friction > 0) p.angular_velocity.assign(n, Vec3::Zero());
  p.radius = radii;
  p.mass.assign(n, 1.0);
  p.inertia.assign(n, 1.0);
  p.id.resize(n);
  for (std::size_t a = 0; a < n; ++a) p.id[a] = static_cast<std::int64_t>(a);
  double r_max = 0;
  for (double r : radii) r_max = std::max(r_max, r);
  s.pairs = dem::build_pairs(p, s.cell, 0.05 * r_max);
  dem::evaluate_forces(law, Mat3::Zero(), 0.0, s);
  return s;
}

dem::State fcc_lattice(int cells, double d, double radius, const dem::HertzMindlin& law) {
  const double a = d * std::sqrt(2.0);
  std::vector<Vec3> x;
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const Vec3& b : basis) x.push_back(a * (Vec3(i, j, k) + b + Vec3(0.25, 0.25, 0.25)));
  return make_state(a * cells * Mat3::Identity(), x, std::vector<double>(x.size(), radius), law);
}

dem::State simple_cubic(int cells, double d, double radius, const dem::HertzMindlin& law) {
  std::vector<Vec3> x;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k) x.push_back(d * (Vec3(i, j, k) + Vec3(0.5, 0.5, 0.5)));
  return make_state(d * cells * Mat3::Identity(), x, std::vector<double>(x.size(), radius), law);
}

dem::State disordered_fcc(int cells, double d, double radius, double jitter, double spread,
                          const dem::HertzMindlin& law, std::mt19937_64& rng) {
  const dem::State lattice = fcc_lattice(cells, d, radius, law);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (std::size_t a = 0; a < lattice.particles.size(); ++a) {
    x.push_back(lattice.cell.H * lattice.particles.position[a] + jitter * d * Vec3(u(rng), u(rng), u(rng)));
    r.push_back(radius * (1.0 + spread * u(rng)));
  }
  return make_state(lattice.cell.H, x, r, law);
}

dem::State with_tangential_history(const dem::State& state, const dem::HertzMindlin& law,
                                   double amplitude, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> du(state.particles.size()), dtheta(state.particles.size());
  for (std::size_t a = 0; a < du.size(); ++a) {
    du[a] = amplitude * Vec3(u(rng), u(rng), u(rng));
    dtheta[a] = amplitude / state.particles.radius[a] * Vec3(u(rng), u(rng), u(rng));
  }
  return dem::apply_increment(state, law, du, dtheta, Mat3::Zero());
}

Eigen::VectorXd residual(const dem::State& state, bool rotations) {
  const std::size_t n = state.particles.size();
  const int per = rotations ? 6 : 3;
  Eigen::VectorXd r(per * n);
  for (std::size_t a = 0; a < n; ++a) {
    r.segment<3>(per * a) = state.particles.force[a];
    if (rotations) r.segment<3>(per * a + 3) = state.particles.torque[a];
  }
  return r;
}

dem::State increment(const dem::State& state, const dem::HertzMindlin& law, const Eigen::VectorXd& q,
                     bool rotations, const Mat3& E) {
  const std::size_t n = state.particles.size();
  const int per = rotations ? 6 : 3;
  std::vector<Vec3> u(n), theta(n, Vec3::Zero());
  for (std::size_t a = 0; a < n; ++a) {
    u[a] = q.segment<3>(per * a);
    if (rotations) theta[a] = q.segment<3>(per * a + 3);
  }
  return dem::apply_increment(state, law, u, theta, E);
}

Mat3 love_weber_stress(const dem::State& state) {
  Mat3 s = Mat3::Zero();
  const dem::Particles& p = state.particles;
  for (std::size_t k = 0; k < state.pairs.size(); ++k) {
    if (state.pair_forces.overlap[k] <= 0.0) continue;
    const Vec3 l = state.cell.H * (p.position[state.pairs.second[k]] + state.pairs.shift[k].cast<double>() -
                                   p.position[state.pairs.first[k]]);
    s -= state.pair_forces.force[k] * l.transpose();
  }
  s /= std::abs(state.cell.H.determinant());
  return 0.5 * (s + s.transpose());
}

}  // namespace stiff_test

#include <Eigen/SparseLU>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/network.hpp"

namespace stiff_test {

Relaxed relax_newton(const dem::State& start, const dem::HertzMindlin& law, int max_iterations, double tolerance) {
  Relaxed out{start, 0, {}};
  const bool rot = law.friction > 0;
  const int per = rot ? 6 : 3;
  for (; out.iterations < max_iterations; ++out.iterations) {
    const stiff::ContactNetwork net = stiff::network_from_state(out.state, law);
    double mean_force = 0;
    for (std::size_t c = 0; c < net.n_contacts(); ++c) mean_force += net.contact_force(c).norm();
    mean_force /= static_cast<double>(net.n_contacts());
    const dem::State zero = increment(out.state, law, Eigen::VectorXd::Zero(per * net.n_particles()), rot, Mat3::Zero());
    const Eigen::VectorXd Rfull = residual(zero, rot);
    // Torques measured as forces at the mean radius, for one criterion.
    double mean_radius = 0;
    for (double r : net.radius) mean_radius += r / static_cast<double>(net.n_particles());
    double worst = 0;
    for (int k = 0; k < Rfull.size(); ++k)
      worst = std::max(worst, std::abs(Rfull[k]) / ((rot && k % per >= 3) ? mean_radius : 1.0));
    const double unbalanced = worst / mean_force;
    out.unbalanced.push_back(unbalanced);
    if (unbalanced < tolerance) break;
    const std::vector<std::uint8_t> active(net.n_particles(), 1);
    const stiff::DofMap dofs = stiff::make_dofs(active, rot, 0);
    stiff::AssemblyOptions opt;
    const stiff::Assembly as = stiff::assemble(net, dofs, opt);
    Eigen::VectorXd rhs(dofs.size);
    for (std::size_t p = 0; p < net.n_particles(); ++p) {
      if (dofs.translation[p] >= 0) rhs.segment<3>(dofs.translation[p]) = Rfull.segment<3>(per * p);
      if (rot) rhs.segment<3>(dofs.rotation[p]) = Rfull.segment<3>(per * p + 3);
    }
    Eigen::SparseLU<stiff::SparseMatrix> lu(as.K);
    const Eigen::VectorXd dq = lu.solve(rhs);  // R(q) = R0 - K q = 0
    Eigen::VectorXd q = Eigen::VectorXd::Zero(per * net.n_particles());
    for (std::size_t p = 0; p < net.n_particles(); ++p) {
      if (dofs.translation[p] >= 0) q.segment<3>(per * p) = dq.segment<3>(dofs.translation[p]);
      if (rot) q.segment<3>(per * p + 3) = dq.segment<3>(dofs.rotation[p]);
    }
    out.state = increment(out.state, law, q, rot, Mat3::Zero());
  }
  return out;
}

}  // namespace stiff_test
