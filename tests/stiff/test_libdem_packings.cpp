// Packings made by libdem's own engine (issue 3): an isotropic random packing, a near-isostatic
// one at low pressure, and one with contacts at the Coulomb cap after axial compression.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "libdem/stages.hpp"
#include "libstiff/network.hpp"
#include "libstiff/static_solve.hpp"
#include "libstiff/tensor.hpp"
#include "tests/dem/small_scene.hpp"

namespace {

using stiff::Matrix6;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// small_scene_text with its own equilibrium target for each stage: the frictionless compress
// stage only needs to be jammed near the target, the relax stage settles the packing.
std::string scene_text(int count, double pressure, double friction, double ufr_compress, double ufr_relax) {
  std::string t = dem::small_scene_text(count, pressure, friction, "fire", ufr_relax);
  const std::string key = "unbalanced_force_ratio = " + std::to_string(ufr_relax);
  const auto at = t.find(key);  // the first is the compress stage's
  t.replace(at, key.size(), "unbalanced_force_ratio = " + std::to_string(ufr_compress));
  return t;
}

struct Packing {
  dem::Engine engine;
  double seconds = 0;
};

dem::Engine run(const std::string& text) {
  const dem::Scene scene = dem::parse_scene(text, "x.toml");
  dem::Engine engine = dem::make_engine(scene, dem::generate_gas(scene));
  dem::run_scene(scene, engine, {});
  return engine;
}

// Distance of A from its isotropic projection 3B J + 2G K, relative, in the norm of the 81 components.
double isotropy_distance(const Matrix6& A) {
  const double B = stiff::bulk_modulus(A), G = stiff::shear_modulus(A), lambda = B - 2.0 * G / 3.0;
  Matrix6 iso = Matrix6::Zero();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) iso(a, b) = lambda;
    iso(a, a) += 2 * G;
    iso(a + 3, a + 3) = G;
  }
  return stiff::frobenius_norm(A - iso) / stiff::frobenius_norm(A);
}

double rel(const Matrix6& a, const Matrix6& b) { return stiff::frobenius_norm(a - b) / stiff::frobenius_norm(b); }

stiff::StaticSolveResult solve(const stiff::ContactNetwork& net, bool geometric, stiff::Backend b,
                               stiff::ContactMode mode = stiff::ContactMode::frozen, bool consistent = false) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  o.backend = b;
  o.contacts = mode;
  o.consistent = consistent;
  return stiff::static_solve(net, o);
}

void print(const char* what, const stiff::StaticSolveResult& r) {
  std::printf("  %s: %s %s, %zu particles, %zu rattlers, %zu active contacts, %zu unknowns, %zu floppy, "
              "singular %d, defined %d, rcond %.2e, residual %.2e, ufr %.2e, p %.4g Pa\n",
              what, r.solver.backend.c_str(), r.solver.method.c_str(), r.n_particles, r.n_rattlers, r.n_active_contacts,
              r.n_unknowns, r.floppy_modes.size(), r.singular, r.defined, r.solver.rcond, r.residual,
              r.unbalanced_force_ratio, r.pressure);
  std::printf("     B %.4e (Reuss %.4e, Voigt %.4e), G %.4e (Voigt %.4e), iso distance %.2e, major defect %.2e\n",
              stiff::bulk_modulus(r.A), r.bulk_reuss, stiff::bulk_modulus(r.A_affine), stiff::shear_modulus(r.A),
              stiff::shear_modulus(r.A_affine), isotropy_distance(r.A), stiff::major_symmetry_defect(r.A));
  for (const auto& w : r.warnings) std::printf("     warning: %s\n", w.c_str());
}

TEST(LibdemPackings, Explore) {
  auto t0 = Clock::now();
  dem::Engine e = run(scene_text(1000, 976e3, 0.4, 1e-2, 1e-4));
  std::printf("  packing: %.1f s, %ld steps\n", since(t0), static_cast<long>(e.state().step));
  const auto net = stiff::network_from_state(e.state(), e.law());
  t0 = Clock::now();
  print("frozen, geometric off, cholmod", solve(net, false, stiff::Backend::cholmod));
  print("frozen, geometric off, umfpack", solve(net, false, stiff::Backend::umfpack));
  print("frozen, geometric off, eigen", solve(net, false, stiff::Backend::eigen));
  print("frozen, geometric on", solve(net, true, stiff::Backend::automatic));
  print("sliding loading consistent", solve(net, true, stiff::Backend::automatic, stiff::ContactMode::sliding, true));
  std::printf("  solves %.1f s\n", since(t0));
}

}  // namespace
