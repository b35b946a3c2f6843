// Tensor bookkeeping: Mandel norms, rotation, the transversely isotropic projection.
#include <gtest/gtest.h>

#include "libstiff/solve/accuracy.hpp"

#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/transverse_isotropy.hpp"

namespace {

using stiff::Matrix6;

Matrix6 ti(double a1111, double a3333, double a1122, double a1133, double a3311, double a2323) {
  Matrix6 a = Matrix6::Zero();
  a(0, 0) = a(1, 1) = a1111;
  a(2, 2) = a3333;
  a(0, 1) = a(1, 0) = a1122;
  a(0, 2) = a(1, 2) = a1133;
  a(2, 0) = a(2, 1) = a3311;
  a(3, 3) = a(4, 4) = a2323;
  a(5, 5) = 0.5 * (a1111 - a1122);
  return a;
}

TEST(Tensor, TransverselyIsotropicIsRecoveredExactly) {
  const Matrix6 a = ti(10, 7, 3, 2.5, 1.5, 2);
  const auto six = stiff::closest_transversely_isotropic(a, false);
  EXPECT_NEAR(six.distance, 0, 1e-14);
  EXPECT_DOUBLE_EQ(six.A3311, 1.5);
  EXPECT_NEAR(six.A1133, 2.5, 1e-14);
  const auto five = stiff::closest_transversely_isotropic(a, true);
  EXPECT_NEAR(five.A1133, 2.0, 1e-14);  // the mean of the pair, by the projection
  EXPECT_GT(five.distance, 0.01);
  EXPECT_GT(stiff::major_symmetry_defect(a), 0.01);
}

TEST(Tensor, RotationAboutAxis3LeavesTiUnchangedAndOthersChangeIt) {
  const Matrix6 a = ti(10, 7, 3, 2, 2, 2);
  const stiff::Mat3 Q3 = Eigen::AngleAxisd(0.4, stiff::Vec3::UnitZ()).toRotationMatrix();
  EXPECT_LT((stiff::rotate(a, Q3) - a).norm(), 1e-12);
  const stiff::Mat3 Q1 = Eigen::AngleAxisd(0.4, stiff::Vec3::UnitX()).toRotationMatrix();
  EXPECT_GT((stiff::rotate(a, Q1) - a).norm(), 0.1);
  EXPECT_NEAR(stiff::frobenius_norm(stiff::rotate(a, Q1)), stiff::frobenius_norm(a), 1e-12);
  EXPECT_GT(stiff::closest_transversely_isotropic(stiff::rotate(a, Q1), true).distance, 0.01);
}

TEST(Tensor, IsotropicModuliAndEngineeringConstants) {
  const double K = 5, G = 3, lambda = K - 2 * G / 3;
  const Matrix6 a = ti(lambda + 2 * G, lambda + 2 * G, lambda, lambda, lambda, G);
  EXPECT_NEAR(stiff::bulk_modulus(a), K, 1e-12);
  EXPECT_NEAR(stiff::shear_modulus(a), G, 1e-12);
  const auto e = stiff::engineering_constants(a);
  const double E = 9 * K * G / (3 * K + G), nu = (3 * K - 2 * G) / (2 * (3 * K + G));
  EXPECT_NEAR(e.E_h, E, 1e-12);
  EXPECT_NEAR(e.E_v, E, 1e-12);
  EXPECT_NEAR(e.nu_hh, nu, 1e-12);
  EXPECT_NEAR(e.nu_vh, nu, 1e-12);
  EXPECT_NEAR(e.G_vh, G, 1e-12);
  EXPECT_NEAR(e.G_hh, G, 1e-12);
}

// The accuracy table (libstiff/solve/accuracy.hpp): errors in the 81-component norm, rows appended in
// order, text quoted in the CSV.
TEST(Tensor, AccuracyRowsAndTables) {
  const Matrix6 ref = ti(10, 8, 3, 2, 2, 4);
  Matrix6 a = ref;
  a(3, 3) += 0.01;  // A_2323 = A_2332 = A_3223 = A_3232: 4 of the 81 components, norm 2 x 0.01
  const auto row = stiff::accuracy_row("cg", "block-jacobi, tol 1e-06", 1.5, a, ref, "12 iterations, \"x\"");
  EXPECT_NEAR(row.error, stiff::frobenius_norm(a - ref) / stiff::frobenius_norm(ref), 1e-15);
  EXPECT_NEAR(stiff::frobenius_norm(a - ref), 0.02, 1e-15);
  EXPECT_EQ(row.symmetry_defect, 0.0);
  Matrix6 b = ref;
  b(0, 2) += 0.1;  // A_1133 != A_3311
  const auto row_b = stiff::accuracy_row("probe", "strain 1e-6", 2.0, b, ref);
  EXPECT_NEAR(row_b.symmetry_error, stiff::major_symmetry_defect(b), 1e-15);
  const std::vector<stiff::AccuracyRow> rows{row, row_b};
  const std::string md = stiff::accuracy_markdown(rows);
  EXPECT_NE(md.find("| cg | block-jacobi, tol 1e-06 | 1.500 |"), std::string::npos);
  EXPECT_LT(md.find("| cg |"), md.find("| probe |"));
  const std::string csv = stiff::accuracy_csv(rows);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "method,setting,seconds,error,symmetry_defect,symmetry_error,note");
  EXPECT_NE(csv.find("\"12 iterations, \"\"x\"\"\""), std::string::npos);
  EXPECT_THROW(stiff::write_accuracy_csv("/nonexistent/dir/a.csv", rows), std::runtime_error);
}

}  // namespace
