#pragma once
// The lines `solve` and `probe` both print about a tensor A: its Mandel 6x6 and the closest
// transversely isotropic constants (from libstiff::tensor_report_json's object).
#include <nlohmann/json.hpp>

#include "libstiff/tensor/tensor.hpp"

namespace granstiff {

void print_mandel(const stiff::Matrix6& A);
void print_ti_constants(const nlohmann::json& tensor_report);

}  // namespace granstiff
