#pragma once
// The documented, stable output of a static solve (docs/stiffness.md "JSON"): one JSON object,
// and the same content in an HDF5 file for --out.
#include <nlohmann/json.hpp>
#include <string>

#include "libstiff/static_solve.hpp"

namespace stiff {

// `source` names the checkpoint; `read_seconds` is the time spent reading it.
nlohmann::json report_json(const StaticSolveResult& result, const std::string& source, double read_seconds);

// Writes A, A_mandel, A_affine (and their Mandel forms) as datasets and the JSON report as the
// string attribute "report" of the root group; written to a temporary file, then renamed.
void write_report_h5(const std::string& path, const StaticSolveResult& result, const nlohmann::json& report);

}  // namespace stiff
