#pragma once
// Small packings for libstiff's tests, built with libdem's own pair list and force routine so
// that every test differentiates exactly what the DEM integrates.
#include <Eigen/Dense>
#include <random>
#include <vector>

#include <string>

#include "libdem/contact/contact_law.hpp"
#include "libdem/engine/engine.hpp"
#include "libdem/core/state.hpp"

namespace stiff_test {

using dem::Mat3;
using dem::Vec3;

// Glass (G = 29 GPa, nu = 0.2, the reference study's) with the given friction.
dem::HertzMindlin glass(double friction);

// A state of spheres at Cartesian `positions` in cell H, pair list with a small skin, forces and
// tangential history initialised by one evaluation with no motion.
dem::State make_state(const Mat3& H, const std::vector<Vec3>& positions,
                      const std::vector<double>& radii, const dem::HertzMindlin& law);

// Periodic FCC lattice: `cells`^3 cubic unit cells of 4 spheres, nearest-neighbour spacing d.
dem::State fcc_lattice(int cells, double d, double radius, const dem::HertzMindlin& law);
// Periodic simple cubic lattice, spacing d.
dem::State simple_cubic(int cells, double d, double radius, const dem::HertzMindlin& law);
// FCC with every sphere displaced by up to `jitter` d and radii varied by up to `spread`:
// disordered, so the relaxation is non-affine, but every site keeps its 12 contacts.
dem::State disordered_fcc(int cells, double d, double radius, double jitter, double spread,
                          const dem::HertzMindlin& law, std::mt19937_64& rng);

// One increment of random translations (up to `amplitude` m) and rotations: afterwards the
// contacts carry tangential forces and the history normals are current.
dem::State with_tangential_history(const dem::State& state, const dem::HertzMindlin& law,
                                   double amplitude, std::mt19937_64& rng);

// Net force and torque of every particle, particle-major [f(3), t(3)] (the residual R).
Eigen::VectorXd residual(const dem::State& state, bool rotations);

// apply_increment with the unknowns given as one vector in the same layout as residual().
dem::State increment(const dem::State& state, const dem::HertzMindlin& law, const Eigen::VectorXd& q,
                     bool rotations, const Mat3& E);

// Love–Weber stress (tension positive) of a state after evaluate_forces.
Mat3 love_weber_stress(const dem::State& state);

}  // namespace stiff_test

namespace stiff_test {
// Newton's method on libdem's residual with libstiff's exact Jacobian (translations and
// rotations, prestress terms on): returns the equilibrium state and the number of iterations.
// Quadratic convergence is itself a check of the Jacobian.
struct Relaxed {
  dem::State state;
  int iterations = 0;
  std::vector<double> unbalanced;  // max |R| / mean |F| after each iteration
};
Relaxed relax_newton(const dem::State& state, const dem::HertzMindlin& law, int max_iterations = 20,
                     double tolerance = 1e-11);
// The small scene of tests/dem/small_scene.hpp with its own equilibrium target for each stage:
// the frictionless compress stage only needs to be jammed near the target (1e-2, as in
// data/scenes/quick.toml), the relax stage settles the packing.
std::string scene_text(int count, double pressure, double friction, double ufr_compress, double ufr_relax,
                       int seed = 11);

// Runs a scene given as text from its gas to the end, and prints its size, steps and time.
dem::Engine run_scene_text(const std::string& text);

}  // namespace stiff_test
