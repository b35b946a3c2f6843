// The pair theories beside the static solve (libstiff/theory): where they must be exact (lattices
// in affine equilibrium, a network whose only free particles are one pair, the isotropic closed
// form against its own numerical mean-field problem), that they are built from the very Jacobians
// the assembly sums, and the diagnostics they report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <omp.h>

#include <random>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/voigt.hpp"
#include "libstiff/solve/accuracy.hpp"
#include "libstiff/theory/estimate_set.hpp"
#include "libstiff/theory/mean_field.hpp"
#include "libstiff/theory/moment_closure.hpp"
#include "libstiff/theory/pair_relaxation.hpp"
#include "libstiff/theory/pair_system.hpp"
#include "tests/stiff/fd_harness.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;
using stiff::ContactState;
using stiff::Matrix6;

const double R = 1e-4;

double rel(const Matrix6& a, const Matrix6& b) { return (a - b).norm() / b.norm(); }

stiff::SolveOptions options(bool geometric, stiff::ContactMode mode = stiff::ContactMode::frozen) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  o.contacts = mode;
  return o;
}

// Contact k of the pair list at the Coulomb cap, slip direction `dir` (projected on the tangent plane).
void put_at_cap(dem::State& s, std::size_t k, const Vec3& dir) {
  const Vec3 n = s.pair_forces.normal[k];
  const Vec3 t = (dir - n * n.dot(dir)).normalized();
  s.history.tangential_force[k] = s.friction * s.pair_forces.normal_force[k] * t;
  s.history.normal[k] = n;
  s.history.sliding[k] = 1;
}

// A disordered FCC carrying tangential forces, every third contact marked at the cap.
stiff::ContactNetwork disordered_with_sliding(double friction, unsigned seed) {
  const auto law = glass(friction);
  std::mt19937_64 rng(seed);
  const dem::State lattice = disordered_fcc(3, 2 * R * (1 - 4e-3), R, 4e-4, 2e-3, law, rng);
  stiff::ContactNetwork net = stiff::network_from_state(with_tangential_history(lattice, law, 4e-4 * R, rng), law);
  for (std::size_t c = 0; c < net.n_contacts(); c += 3) {
    const double ft = net.tangential_force[c].norm();
    if (ft == 0) continue;
    net.tangential_force[c] *= net.friction * net.normal_force[c] / ft;
    net.sliding[c] = 1;
  }
  return net;
}

// --- Version (i): network pair relaxation ---------------------------------------------------

// Lattices in which every particle balances under the affine field: nothing relaxes, in the pair
// problems or in the full solve.
void expect_affine_equals_pair_equals_full(const stiff::ContactNetwork& net) {
  const auto opt = options(false);
  const stiff::StaticSolveResult full = stiff::static_solve(net, opt);
  const stiff::PairSystem S = stiff::build_pair_system(net, opt);
  const auto affine = stiff::affine_estimate(S, opt);
  const auto pair = stiff::pair_relaxation(S, opt);
  std::printf("  |pair - full| %.2e  |affine - full| %.2e  (relative)\n", rel(pair.A, full.A), rel(affine.A, full.A));
  EXPECT_LT(rel(pair.A, full.A), 1e-10);
  EXPECT_LT(rel(affine.A, full.A), 1e-10);
  EXPECT_LT(rel(affine.A, full.A_affine), 1e-12);
  EXPECT_EQ(pair.n_pairs, net.n_contacts());
}

const double lattice_spacing = 2 * R * (1 - 1e-3);

TEST(Theory, FccAffineEqualsPairEqualsFull) {
  for (double mu : {0.0, 1.0}) {
    const auto law = glass(mu);
    expect_affine_equals_pair_equals_full(stiff::network_from_state(fcc_lattice(3, lattice_spacing, R, law), law));
  }
}

TEST(Theory, SimpleCubicAffineEqualsPairEqualsFull) {
  for (double mu : {0.0, 1.0}) {
    const auto law = glass(mu);
    expect_affine_equals_pair_equals_full(stiff::network_from_state(simple_cubic(4, lattice_spacing, R, law), law));
  }
}

// The pair problem of every contact is the principal sub-matrix of the assembled K on its two
// particles, and its load their rows of L: one law, one assembly (sliding contacts and prestress
// terms included).
TEST(Theory, PairProblemIsThePrincipalSubmatrixOfK) {
  const stiff::ContactNetwork net = disordered_with_sliding(0.4, 3);
  const auto opt = options(true, stiff::ContactMode::sliding);
  const stiff::PairSystem S = stiff::build_pair_system(net, opt);
  ASSERT_GT(S.n_sliding, net.n_contacts() / 4);
  ASSERT_EQ(S.backbone.n_rattlers, 0u);
  stiff::AssemblyOptions aopt;
  aopt.geometric = true;
  aopt.contact_state = S.state;
  const stiff::DofMap dofs = stiff::make_dofs(S.backbone.active_particle, true, -1);
  const stiff::Assembly as = stiff::assemble(net, dofs, aopt);
  const Eigen::MatrixXd K(as.K);
  double worst = 0, worst_load = 0;
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    const stiff::PairProblem P = stiff::network_pair_problem(S, c);
    const std::int32_t p[2] = {net.first[c], net.second[c]};
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b)
        worst = std::max(worst, (P.K.block<6, 6>(6 * a, 6 * b) - K.block(dofs.translation[p[a]], dofs.translation[p[b]], 6, 6))
                                    .cwiseAbs().maxCoeff());
      worst_load = std::max(worst_load,
                            (P.load.block<6, 6>(6 * a, 0) - as.load.block(dofs.translation[p[a]], 0, 6, 6)).cwiseAbs().maxCoeff());
    }
  }
  std::printf("  max |K_cc - K sub| / max|K| %.2e, load %.2e\n", worst / K.cwiseAbs().maxCoeff(),
              worst_load / as.load.cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-14 * K.cwiseAbs().maxCoeff());
  EXPECT_LT(worst_load, 1e-14 * as.load.cwiseAbs().maxCoeff());
  // And the affine tensor is the assembly's.
  EXPECT_LT(rel(S.affine, as.stress_strain), 1e-14);
}

// The full relaxation of a small network by the SVD pseudo-inverse of its assembled K (nothing
// pinned): the minimum-norm q, which leaves every zero mode of K (the common translation, and with
// friction the two spheres rolling on each other, theta_B = -theta_A) unexcited.
Matrix6 minimum_norm_relaxation(const stiff::ContactNetwork& net, bool geometric) {
  stiff::AssemblyOptions ao;
  ao.geometric = geometric;
  const std::vector<std::uint8_t> all(net.n_particles(), 1);
  const stiff::Assembly as = stiff::assemble(net, stiff::make_dofs(all, net.rotations(), -1), ao);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(as.K), Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.setThreshold(1e-12);
  return as.stress_strain - as.stress_dofs * svd.solve(as.load);
}

// Two spheres in a skewed periodic cell, B off the body centre of A's images: the eight contacts all
// join A and B, so the pair is the whole problem and the pair estimate must be the full solve (every
// contact's pair problem sums all eight, as contacts between the same two particles must).
TEST(Theory, PairIsTheWholeProblemWhenOnlyOnePairIsFree) {
  for (double K_T_ratio : {0.0, 0.8}) {
    // Built in code: the cell is too small for libdem's neighbour search.
    stiff::ContactNetwork net;
    const double a = 2 * R / 0.9;
    net.cell << 1.0, 0.03, -0.02, 0.01, 1.02, 0.04, 0.0, -0.03, 0.98;
    net.cell *= a;
    net.friction = 0.5;
    net.position = {Vec3::Zero(), net.cell * Vec3(0.5, 0.5, 0.5) + Vec3(0.004, -0.003, 0.002) * a};
    net.radius = {R, R};  // equal: rolling on each other is an exact zero mode, not a near one
    net.id = {0, 1};
    int k = 0;
    for (int s0 : {-1, 0})
      for (int s1 : {-1, 0})
        for (int s2 : {-1, 0}) {
          const stiff::Int3 shift(s0, s1, s2);
          const Vec3 n = (net.position[1] + net.cell * shift.cast<double>() - net.position[0]).normalized();
          stiff::ContactSprings sp;
          sp.normal_stiffness = 1e5 * (1 + 0.1 * k);
          sp.tangential_stiffness = K_T_ratio * sp.normal_stiffness;
          sp.normal_force = 1e-2 * (1 + 0.05 * k);
          if (K_T_ratio > 0) {
            const Vec3 t = Vec3(1.0, 0.3 * k, -0.5).cross(n).normalized();
            sp.tangential_force = 0.2 * sp.normal_force * t;
          }
          stiff::add_contact(net, 0, 1, shift, sp);
          ++k;
        }
    ASSERT_EQ(net.n_contacts(), 8u);
    for (bool geometric : {false, true}) {
      const auto opt = options(geometric);
      const auto pair = stiff::network_pair_relaxation(net, opt);
      const Matrix6 full = minimum_norm_relaxation(net, geometric);
      std::printf("  K_T/K_N %.1f geometric %d: |pair - full| %.2e, |affine - full| %.2e\n", K_T_ratio, geometric,
                  rel(pair.A, full), rel(pair.A_affine, full));
      EXPECT_GT(rel(pair.A_affine, full), 1e-3);  // the relaxation is not trivial
      EXPECT_LT(rel(pair.A, full), 1e-10);
      EXPECT_EQ(pair.n_pairs, 8u);
      EXPECT_EQ(pair.n_pseudo_inverse, 8u);  // the common translation is free
      // Without friction nothing but the common translation is free, and the static solve agrees.
      if (K_T_ratio == 0) EXPECT_LT(rel(pair.A, stiff::static_solve(net, opt).A), 1e-10);
    }
  }
}

// A sliding contact's element (K, strain load and stress rows) is the one-sided finite difference
// of libdem's force routine in the sense that keeps it sliding.
TEST(Theory, SlidingElementIsTheLoadingDifferenceOfTheLaw) {
  const auto law = glass(0.4);
  const Vec3 dir = Vec3(0.3, -0.2, 0.9).normalized();
  Mat3 H = 12 * R * Mat3::Identity();
  H(0, 1) = 1.2 * R;
  dem::State s = make_state(H, {Vec3(2e-5, 3e-5, 1e-5), Vec3(2e-5, 3e-5, 1e-5) + (2.3 * R - 0.01 * R) * dir},
                            {R, 1.3 * R}, law);
  put_at_cap(s, 0, Vec3(1, 1, 0));
  const stiff::ContactNetwork net = stiff::network_from_state(s, law);
  ASSERT_EQ(net.sliding[0], 1);
  FdOptions steps;
  steps.translation_step = 2e-7 * R;
  steps.rotation_step = 2e-7;
  steps.strain_step = 2e-7;
  steps.one_sided = true;
  const FdJacobian fd = finite_difference_jacobian(s, law, true, steps);
  const stiff::PairElement sliding = stiff::contact_element(net, 0, ContactState::sliding, true);
  const stiff::PairElement sticking = stiff::contact_element(net, 0, ContactState::sticking, true);
  auto err = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff(); };
  std::printf("  sliding element vs differences: K %.2e, load %.2e, stress %.2e; sticking K %.2e\n",
              err(sliding.K, fd.K), err(sliding.load, fd.load), err(sliding.stress_dofs, fd.stress_dofs),
              err(sticking.K, fd.K));
  EXPECT_LT(err(sliding.K, fd.K), 1e-6);
  EXPECT_LT(err(sliding.load, fd.load), 1e-6);
  EXPECT_LT(err(sliding.stress_dofs, fd.stress_dofs), 1e-6);
  // The differences see the whole cell's stress, with its volume term -sigma tr(eps).
  Matrix6 stress_strain = sliding.stress_strain;
  const Eigen::Matrix<double, 6, 1> sigma =
      stiff::voigt_of_symmetric_part(-net.contact_force(0) * net.branch[0].transpose() / net.volume());
  for (int m = 0; m < 3; ++m) stress_strain.col(m) -= sigma;
  EXPECT_LT(err(stress_strain, fd.stress_strain.leftCols(6)), 1e-6);
  EXPECT_GT(err(sticking.K, fd.K), 1e-2);  // the elastic tangent does not pass for it
}

// (S2): the affine tensor's major-symmetry defect is carried by the mu-term of the sliding
// tangent alone: (mu/V) sum_sliding K_N l^2 sym(s n n n - n n s n).
TEST(Theory, AffineDefectIsTheSlidingMuTerm) {
  const stiff::ContactNetwork net = disordered_with_sliding(0.4, 9);
  const auto opt = options(false, stiff::ContactMode::sliding);
  const stiff::PairSystem S = stiff::build_pair_system(net, opt);
  ASSERT_GT(S.n_sliding, 0u);
  stiff::Tensor4 d{};
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    if (S.state[c] != ContactState::sliding) continue;
    const Vec3 n = net.normal[c], s = net.tangential_force[c].normalized();
    const double w = net.friction * net.normal_stiffness[c] * net.branch[c].squaredNorm() / net.volume();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l)
            d[stiff::tensor_index(i, j, k, l)] += w * (s[i] * n[j] * n[k] * n[l] - n[i] * n[j] * s[k] * n[l]);
  }
  // Components of the (ij),(kl)-symmetrised difference, as A - A^T in Voigt form.
  Matrix6 s2;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) {
      const auto [i, j] = stiff::voigt_pairs[a];
      const auto [k, l] = stiff::voigt_pairs[b];
      s2(a, b) = 0.25 * (d[stiff::tensor_index(i, j, k, l)] + d[stiff::tensor_index(j, i, k, l)] +
                         d[stiff::tensor_index(i, j, l, k)] + d[stiff::tensor_index(j, i, l, k)]);
    }
  const Matrix6 defect = S.affine - S.affine.transpose();
  std::printf("  |(A^V - A^V^T) - (S2)| / |(S2)| = %.2e, |(S2)| / |A^V| = %.2e\n", (defect - s2).norm() / s2.norm(),
              s2.norm() / S.affine.norm());
  EXPECT_GT(s2.norm(), 1e-3 * S.affine.norm());
  EXPECT_LT((defect - s2).norm(), 1e-12 * s2.norm());
}

// The sums over contacts run in contact order: the same bits on 1 and 2 threads.
TEST(Theory, PairEstimateBitwiseTheSameForAnyThreadCount) {
  const stiff::ContactNetwork net = disordered_with_sliding(0.4, 4);
  const auto opt = options(true, stiff::ContactMode::sliding);
  omp_set_num_threads(1);
  const auto one = stiff::network_pair_relaxation(net, opt);
  omp_set_num_threads(2);
  const auto two = stiff::network_pair_relaxation(net, opt);
  EXPECT_EQ(one.A, two.A);
  EXPECT_EQ(one.admissibility.n_stop_sliding, two.admissibility.n_stop_sliding);
}

// Diagnostics on packings made by libdem: A^V - sym(A^pair) is positive semidefinite, the pair
// estimate lies between affine and full in the bulk modulus, and the pair estimator's floor (its
// asymmetry with elastic contacts) is small.
TEST(Theory, AffineMinusSymmetricPairIsPositiveSemidefinite) {
  dem::Engine e = run_scene_text(scene_text(300, 976e3, 0.4, 1e-2, 1e-4));
  const stiff::ContactNetwork net = stiff::network_from_state(e.state(), e.law());
  for (bool geometric : {false, true}) {
    const auto opt = options(geometric);
    const auto pair = stiff::network_pair_relaxation(net, opt);
    const auto full = stiff::static_solve(net, opt);
    const Matrix6 sym = 0.5 * (stiff::to_mandel(pair.A) + stiff::to_mandel(pair.A).transpose());
    const Matrix6 gap = stiff::to_mandel(pair.A_affine) - sym;
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(0.5 * (gap + gap.transpose()));
    const double lowest = eig.eigenvalues().minCoeff() / stiff::to_mandel(pair.A_affine).norm();
    std::printf("  geometric %d: lowest eigenvalue of A^V - sym A^pair %.3e (of |A^V|); bulk affine %.4g pair %.4g "
                "full %.4g GPa; pair defect %.2e\n",
                geometric, lowest, stiff::bulk_modulus(pair.A_affine) * 1e-9, stiff::bulk_modulus(pair.A) * 1e-9,
                stiff::bulk_modulus(full.A) * 1e-9, pair.symmetry.defect);
    EXPECT_GT(lowest, -1e-12);
    EXPECT_LT(stiff::bulk_modulus(pair.A), stiff::bulk_modulus(pair.A_affine));
    EXPECT_GT(stiff::bulk_modulus(pair.A), stiff::bulk_modulus(full.A));
    EXPECT_LT(pair.symmetry.floor, 2e-2);
  }
}

// --- Version (ii): the statistical theory and its closed form ------------------------------

// The numerical mean-field pair problem between environments with the moments of a closure,
// averaged over orientations (the isotropic projection, since the problem is axisymmetric about n),
// against the closed form; contacts per volume rho, C0 = rho (2R)^2.
struct Moduli {
  double bulk, shear;
};
Moduli mean_field_moduli(const stiff::FabricMoments& f, double K_N, double K_T, const Vec3& n, double rho) {
  const Mat3 K = dem::contact_tangent(n, K_N, K_T);
  const stiff::PairElement partner = stiff::material_element(K, 2 * R * n, R, R, 1.0);
  const auto pair = stiff::solve_mean_field_pair(stiff::environment_of_moments(f, n, K_N, K_T, R),
                                                 stiff::environment_of_moments(f, -n, K_N, K_T, R), partner, K_T > 0);
  return {rho * stiff::bulk_modulus(pair.A), rho * stiff::shear_modulus(pair.A)};
}

TEST(Theory, ClosedFormIsTheMeanFieldPairProblem) {
  const double K_N = 2e5, rho = 3e11;
  const double C0 = rho * 4 * R * R;
  const Vec3 directions[2] = {Vec3(0.3, -0.5, 0.81).normalized(), Vec3(-0.9, 0.1, 0.2).normalized()};
  int checked = 0;
  for (double kappa : {0.0, 0.888889})
    for (double k : {4.5, 6.0, 6.35})
      for (const auto& [name, f] : {std::pair{"M0", stiff::independent_closure(k)},
                                    std::pair{"M1", stiff::balanced_closure(k)},
                                    std::pair{"cap60", stiff::cap60_closure(k)}}) {
        const double K_T = kappa * K_N;
        const stiff::ClosedForm cf = stiff::closed_form(f, K_N, K_T, C0);
        for (const Vec3& n : directions) {
          const Moduli num = mean_field_moduli(f, K_N, K_T, n, rho);
          EXPECT_NEAR(num.bulk, cf.bulk, 1e-9 * cf.bulk) << name << " k " << k << " K_T/K_N " << kappa;
          EXPECT_NEAR(num.shear, cf.shear, 1e-9 * cf.shear) << name << " k " << k << " K_T/K_N " << kappa;
          ++checked;
        }
        if (f.a1 == 1) {  // balanced: Walton/Digby exactly
          EXPECT_NEAR(cf.bulk, C0 * K_N / 9, 1e-12 * cf.bulk);
          EXPECT_NEAR(cf.shear, C0 * (2 * K_N + 3 * K_T) / 30, 1e-12 * cf.shear);
        }
      }
  EXPECT_EQ(checked, 36);
  // The independent closure without friction: g_n = m0 / (m0 + 6), 5/11 at k = 6.
  EXPECT_NEAR(stiff::closed_form(stiff::independent_closure(6), K_N, 0, C0).g_n, 5.0 / 11, 1e-14);
  // Two values of the closure table at K_T/K_N = 0.888889 (nu = 0.2).
  const auto m0 = stiff::closed_form(stiff::independent_closure(6), K_N, 0.888889 * K_N, C0);
  EXPECT_NEAR(m0.g_n, 0.6983, 1e-4);
  EXPECT_NEAR(m0.f_t, 0.5040, 1e-4);
  const auto cap = stiff::closed_form(stiff::cap60_closure(4.5), K_N, 0.888889 * K_N, C0);
  EXPECT_NEAR(cap.g_n, 0.9310, 1e-4);
  EXPECT_NEAR(cap.g_v, 0.0070, 1e-4);
  EXPECT_NEAR(cap.f_t, 0.7497, 1e-4);
}

// FCC: every particle balances under the affine field, and its fabric is the balanced closure
// (k = 12): the statistical estimate (binned and isotropic) is the affine one, and the closed form
// with the measured moments is Walton/Digby, the isotropic part of A^V.
TEST(Theory, StatisticalEstimatesOnFccAreAffine) {
  const auto law = glass(1.0);
  const auto net = stiff::network_from_state(fcc_lattice(3, lattice_spacing, R, law), law);
  const auto opt = options(false);
  const stiff::PairSystem S = stiff::build_pair_system(net, opt);
  for (bool iso : {false, true}) {
    stiff::StatisticalOptions so;
    so.isotropic = iso;
    const auto st = stiff::statistical_estimate(S, opt, so);
    std::printf("  statistical (isotropic %d) vs affine %.2e\n", iso, rel(st.A, S.affine));
    EXPECT_LT(rel(st.A, S.affine), 1e-12);
  }
  const auto cf = stiff::closed_form_estimate(S);
  const stiff::FabricMoments& f = cf.fabric.moments;
  EXPECT_NEAR(cf.fabric.coordination, 12, 1e-12);
  EXPECT_NEAR(f.m0, 11, 1e-12);
  EXPECT_NEAR(f.a1, 1, 1e-12);
  EXPECT_NEAR(f.b0, 4, 1e-12);
  EXPECT_NEAR(f.b1, -1, 1e-12);
  EXPECT_NEAR(f.c0, -1, 1e-12);
  EXPECT_NEAR(f.c1, 0, 1e-12);
  EXPECT_NEAR(stiff::bulk_modulus(cf.estimate.A), stiff::bulk_modulus(S.affine), 1e-12 * stiff::bulk_modulus(S.affine));
  EXPECT_NEAR(stiff::shear_modulus(cf.estimate.A), stiff::shear_modulus(S.affine), 1e-12 * stiff::shear_modulus(S.affine));
}

// On a libdem packing the statistical estimates fall between affine and full in the bulk modulus,
// and the binned and the single isotropic class agree on an isotropic state.
TEST(Theory, StatisticalEstimatesOnARandomPacking) {
  dem::Engine e = run_scene_text(scene_text(300, 976e3, 0.4, 1e-2, 1e-4));
  const stiff::ContactNetwork net = stiff::network_from_state(e.state(), e.law());
  const auto opt = options(false);
  const stiff::PairSystem S = stiff::build_pair_system(net, opt);
  const auto full = stiff::static_solve(net, opt);
  stiff::StatisticalOptions iso;
  iso.isotropic = true;
  const auto binned = stiff::statistical_estimate(S, opt);
  const auto single = stiff::statistical_estimate(S, opt, iso);
  const auto cf = stiff::closed_form_estimate(S);
  const double B_V = stiff::bulk_modulus(S.affine), B_full = stiff::bulk_modulus(full.A);
  std::printf("  bulk GPa: affine %.4g binned %.4g single %.4g closed %.4g full %.4g; binned vs single %.2e\n",
              B_V * 1e-9, stiff::bulk_modulus(binned.A) * 1e-9, stiff::bulk_modulus(single.A) * 1e-9,
              cf.closed.bulk * 1e-9, B_full * 1e-9, rel(binned.A, single.A));
  for (double B : {stiff::bulk_modulus(binned.A), stiff::bulk_modulus(single.A)}) {
    EXPECT_LT(B, B_V);
    EXPECT_GT(B, B_full);
  }
  EXPECT_LT(rel(binned.A, single.A), 5e-2);
  EXPECT_EQ(binned.n_pairs, S.backbone.active_contact.size() - std::count(S.backbone.active_contact.begin(),
                                                                           S.backbone.active_contact.end(), 0));
}

// --- Several estimates at once (solve --estimates, the pipeline) ------------------------------

TEST(Theory, EstimateListParsing) {
  using K = stiff::EstimateKind;
  EXPECT_EQ(stiff::parse_estimate_list("all"), (std::vector<K>{K::affine, K::pair, K::statistical, K::closed_form}));
  EXPECT_TRUE(stiff::parse_estimate_list("none").empty());
  EXPECT_EQ(stiff::parse_estimate_list("statistical,pair,pair"), (std::vector<K>{K::statistical, K::pair}));
  try {
    stiff::parse_estimate_list("pair,voigt");
    ADD_FAILURE() << "an unknown estimate was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'voigt'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(stiff::parse_estimate_list(""), std::invalid_argument);
}

// On FCC the estimates of one shared system are the full solve (nothing relaxes), and their
// JSON errors say so; nothing slides, so each floor is the estimate's own defect.
TEST(Theory, EstimateSetOnFccIsTheSolve) {
  const auto law = glass(1.0);
  const auto net = stiff::network_from_state(fcc_lattice(3, lattice_spacing, R, law), law);
  const auto opt = options(true);
  const stiff::StaticSolveResult full = stiff::static_solve(net, opt);
  const auto est = stiff::theory_estimates(net, opt, stiff::parse_estimate_list("all"));
  ASSERT_EQ(est.size(), 4u);
  for (const auto& e : est) {
    const nlohmann::json j = stiff::estimate_json(e, full.A, false);
    EXPECT_EQ(j["name"], e.name);
    EXPECT_EQ(j["symmetry"]["floor"].get<double>(), e.symmetry.defect) << e.name;
    EXPECT_FALSE(j.contains("admissibility")) << e.name;
    if (e.name == "closed_form") continue;  // isotropic: FCC is cubic
    EXPECT_LT(j["error"].get<double>(), 1e-10) << e.name;
  }
}

// With sliding contacts the set gives what each estimator gives alone on its own system, the
// floors are the estimators' defects with every contact sticking, and "error" is tensor_error.
TEST(Theory, EstimateSetWithSlidingMatchesEachEstimator) {
  const auto net = disordered_with_sliding(0.4, 7);
  const auto opt = options(true, stiff::ContactMode::sliding);
  auto sticking = opt;
  sticking.contacts = stiff::ContactMode::frozen;
  const stiff::PairSystem S = stiff::build_pair_system(net, opt), S0 = stiff::build_pair_system(net, sticking);
  ASSERT_GT(S.n_sliding, 0u);
  const auto set = stiff::theory_estimates(net, opt, stiff::parse_estimate_list("pair,statistical,affine"));
  ASSERT_EQ(set.size(), 3u);
  const stiff::TheoryEstimate alone[] = {stiff::pair_relaxation(S, opt), stiff::statistical_estimate(S, opt),
                                         stiff::affine_estimate(S, opt)};
  const stiff::TheoryEstimate floor[] = {stiff::pair_relaxation(S0, sticking), stiff::statistical_estimate(S0, sticking),
                                         stiff::affine_estimate(S0, sticking)};
  const stiff::StaticSolveResult full = stiff::static_solve(net, opt);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(set[k].name, alone[k].name);
    EXPECT_EQ(set[k].A, alone[k].A) << set[k].name;
    EXPECT_EQ(set[k].symmetry.floor, floor[k].symmetry.defect) << set[k].name;
    EXPECT_NE(set[k].symmetry.floor, set[k].symmetry.defect) << set[k].name;
    EXPECT_EQ(set[k].admissibility.n_sliding, S.n_sliding);
    const nlohmann::json j = stiff::estimate_json(set[k], full.A, true);
    EXPECT_DOUBLE_EQ(j["error"].get<double>(), stiff::tensor_error(set[k].A, full.A));
    EXPECT_DOUBLE_EQ(j["admissibility"]["inadmissible_fraction"].get<double>(),
                     set[k].admissibility.inadmissible_fraction);
    EXPECT_EQ(j["ti_n_constants"].get<int>(), 6) << set[k].name;
  }
}

// --- The published frictionless closed form -------------------------------------------------

// The transcription reproduces the values tabulated beside it (three decimals), its first-order
// term has the structure of the pair theory's, 1 - (6 / (128 k)) (138 - 13 k), and near k = 6 the
// independent closure's frictionless shear ratio, m0 / (m0 + 6), lies between its full and its
// first-order value: the same order of magnitude, as far as the formula is meaningful.
TEST(Theory, PublishedFrictionlessClosedForm) {
  struct Row {
    double k, shear, lame, bulk, shear1, lame1, bulk1;
  };
  const Row table[] = {{5.0, -0.035, 1.321, 0.779, 0.316, 1.206, 0.850},
                       {6.0, 0.298, 1.565, 1.058, 0.531, 1.313, 1.000},
                       {6.08, 0.320, 1.579, 1.076, 0.545, 1.320, 1.010},
                       {6.35, 0.387, 1.624, 1.129, 0.591, 1.342, 1.041}};
  for (const Row& t : table) {
    const auto full = stiff::jenkins2005_frictionless(t.k), first = stiff::jenkins2005_frictionless(t.k, true);
    const double tol = 6e-4;  // the table's rounding
    EXPECT_NEAR(full.shear, t.shear, tol) << t.k;
    EXPECT_NEAR(full.lame, t.lame, tol) << t.k;
    EXPECT_NEAR(full.bulk, t.bulk, tol) << t.k;
    EXPECT_NEAR(first.shear, t.shear1, tol) << t.k;
    EXPECT_NEAR(first.lame, t.lame1, tol) << t.k;
    EXPECT_NEAR(first.bulk, t.bulk1, tol) << t.k;
    EXPECT_NEAR(first.shear, 1 - 6 / (128 * t.k) * (138 - 13 * t.k), 1e-14) << t.k;
  }
  const double K_N = 1e6, C0 = 1e3;
  for (double k : {6.0, 6.35}) {
    const auto ours = stiff::closed_form(stiff::independent_closure(k), K_N, 0.0, C0);
    const auto affine = stiff::closed_form(stiff::balanced_closure(k), K_N, 0.0, C0);
    const double ratio = ours.shear / affine.shear;
    EXPECT_NEAR(ratio, (k - 1) / (k + 5), 1e-12);
    EXPECT_GT(ratio, stiff::jenkins2005_frictionless(k).shear) << k;
    EXPECT_LT(ratio, stiff::jenkins2005_frictionless(k, true).shear) << k;
  }
}

}  // namespace
