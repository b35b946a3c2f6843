#pragma once
// Several theoretical estimates of one network at once, as `solve --estimates` and the pipeline
// ask for them: one pair system (backbone, contact states, elements, per-particle sums) shared by
// all, and, when contacts slide, one with every contact sticking for the estimators' floors. Their
// JSON form sits beside the full solve's (docs/cli.md, docs/theory.md).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "libstiff/solve/static_solve.hpp"
#include "libstiff/theory/estimate.hpp"

namespace stiff {

enum class EstimateKind { affine, pair, statistical, closed_form };

std::string to_string(EstimateKind kind);  // "affine", "pair", "statistical", "closed_form"
// A comma-separated list of those names, "all" (every one, in that order) or "none" (empty);
// std::invalid_argument naming the unknown entry otherwise.
std::vector<EstimateKind> parse_estimate_list(const std::string& list);

// The estimates in the order asked. Each one's seconds are the shared system build plus its own
// (what it would cost alone); the floor (every contact sticking, same network and prestress
// terms) is outside them, and equals the defect when nothing slides. The closed form is elastic
// and isotropic: its floor is its own defect.
std::vector<TheoryEstimate> theory_estimates(const ContactNetwork& network, const SolveOptions& options,
                                             const std::vector<EstimateKind>& kinds);

// One estimate as `solve --json` reports it: the tensor in the solve's form (tensor_report_json),
// the symmetry diagnostics, the admissibility (sliding loading only), seconds, and "error", the
// relative Frobenius distance ||A - A_full|| / ||A_full|| from the full solve's A.
nlohmann::json estimate_json(const TheoryEstimate& estimate, const Matrix6& A_full, bool sliding_loading);

}  // namespace stiff
