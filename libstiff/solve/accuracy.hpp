#pragma once
// What accuracy costs in time (issue 5): rows of method x setting -> wall time, the error of A
// against a reference A (a direct solve), and the error in the major-symmetry defect. One row type
// for every series (affine estimate, direct, iterative at each tolerance, and DEM probes later),
// so that a series from elsewhere appends to the same table.
#include <string>
#include <vector>

#include "libstiff/assembly/assembly.hpp"

namespace stiff {

struct AccuracyRow {
  std::string method;        // e.g. "affine (Voigt)", "direct", "cg", "probe"
  std::string setting;       // e.g. "cholmod", "block-jacobi, tol 1e-06", "strain 1e-6"
  double seconds = 0;        // wall time of what produced A (median when repeated)
  double error = 0;          // ||A - A_ref|| / ||A_ref|| (Frobenius over the 81 components)
  double symmetry_defect = 0;  // major_symmetry_defect(A)
  double symmetry_error = 0;   // |defect(A) - defect(A_ref)|
  std::string note;          // iterations, residual, warnings: free text
};

double tensor_error(const Matrix6& A, const Matrix6& A_ref);

AccuracyRow accuracy_row(const std::string& method, const std::string& setting, double seconds, const Matrix6& A,
                         const Matrix6& A_ref, const std::string& note = "");

// A Markdown table (one row per AccuracyRow, in order) and the same as CSV (header line, then rows;
// text fields quoted). write_accuracy_csv throws std::runtime_error naming the file if it cannot write.
std::string accuracy_markdown(const std::vector<AccuracyRow>& rows);
std::string accuracy_csv(const std::vector<AccuracyRow>& rows);
void write_accuracy_csv(const std::string& path, const std::vector<AccuracyRow>& rows);

}  // namespace stiff
