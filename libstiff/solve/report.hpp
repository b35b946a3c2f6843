#pragma once
// The documented, stable output of a static solve (docs/stiffness.md "JSON"): one JSON object,
// and the same content in an HDF5 file for --out.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "libstiff/solve/static_solve.hpp"

namespace stiff {

// The part of a report that describes one tensor A, shared by `solve` and `probe`: "A"
// (3x3x3x3), "A_mandel", "mandel_convention", "major_symmetry_defect", "ti_constants",
// "ti_n_constants", "ti_distance", "engineering_constants", "isotropic" {bulk_modulus,
// shear_modulus}. Five TI constants when the defect is below 1e-10, else six.
nlohmann::json tensor_report_json(const Matrix6& A);

// A matrix as an array of its rows.
nlohmann::json matrix_json(const Eigen::MatrixXd& m);

// Writes each named tensor as a (3,3,3,3) dataset NAME and a (6,6) Mandel dataset NAME_mandel,
// and `report` as the string attribute "report" of the root group; temporary file, renamed.
void write_tensors_h5(const std::string& path, const std::vector<std::pair<std::string, Matrix6>>& tensors,
                      const nlohmann::json& report);

// `source` names the checkpoint; `read_seconds` is the time spent reading it.
nlohmann::json report_json(const StaticSolveResult& result, const std::string& source, double read_seconds);

// Writes A, A_mandel, A_affine (and their Mandel forms) as datasets and the JSON report as the
// string attribute "report" of the root group; written to a temporary file, then renamed.
void write_report_h5(const std::string& path, const StaticSolveResult& result, const nlohmann::json& report);

}  // namespace stiff
