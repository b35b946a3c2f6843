#include "libstiff/theory/estimate_set.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "libstiff/solve/accuracy.hpp"
#include "libstiff/solve/report.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/theory/mean_field.hpp"
#include "libstiff/theory/moment_closure.hpp"
#include "libstiff/theory/pair_relaxation.hpp"

namespace stiff {

namespace {

constexpr EstimateKind all_kinds[] = {EstimateKind::affine, EstimateKind::pair, EstimateKind::statistical,
                                      EstimateKind::closed_form};

TheoryEstimate estimate_of(EstimateKind kind, const PairSystem& S, const SolveOptions& opt) {
  switch (kind) {
    case EstimateKind::affine: return affine_estimate(S, opt);
    case EstimateKind::pair: return pair_relaxation(S, opt);
    case EstimateKind::statistical: return statistical_estimate(S, opt);
    case EstimateKind::closed_form: return closed_form_estimate(S).estimate;
  }
  throw std::logic_error("theory_estimates: unknown estimate kind");
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

std::string to_string(EstimateKind kind) {
  switch (kind) {
    case EstimateKind::affine: return "affine";
    case EstimateKind::pair: return "pair";
    case EstimateKind::statistical: return "statistical";
    case EstimateKind::closed_form: return "closed_form";
  }
  throw std::logic_error("to_string: unknown estimate kind");
}

std::vector<EstimateKind> parse_estimate_list(const std::string& list) {
  if (list == "all") return {std::begin(all_kinds), std::end(all_kinds)};
  std::vector<EstimateKind> out;
  if (list == "none") return out;
  std::istringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    bool found = false;
    for (EstimateKind k : all_kinds)
      if (item == to_string(k)) {
        found = true;
        bool repeated = false;
        for (EstimateKind o : out) repeated = repeated || o == k;
        if (!repeated) out.push_back(k);
      }
    if (!found)
      throw std::invalid_argument("--estimates: '" + item +
                                  "' is not an estimate (affine, pair, statistical, closed_form; or all, none)");
  }
  if (out.empty()) throw std::invalid_argument("--estimates: empty list (give none for no estimate)");
  return out;
}

std::vector<TheoryEstimate> theory_estimates(const ContactNetwork& net, const SolveOptions& opt,
                                             const std::vector<EstimateKind>& kinds) {
  std::vector<TheoryEstimate> out;
  if (kinds.empty()) return out;
  const auto t0 = Clock::now();
  const PairSystem S = build_pair_system(net, opt);
  const double build = seconds_since(t0);
  for (EstimateKind k : kinds) {
    out.push_back(estimate_of(k, S, opt));
    out.back().seconds += build;
  }
  // The floors: the same estimators with every contact sticking.
  const bool needs_sticking = S.n_sliding > 0 && [&] {
    for (EstimateKind k : kinds)
      if (k != EstimateKind::closed_form) return true;
    return false;
  }();
  if (!needs_sticking) {
    for (auto& e : out) e.symmetry.floor = e.symmetry.defect;
    return out;
  }
  SolveOptions sticking = opt;
  sticking.contacts = ContactMode::frozen;
  const PairSystem S0 = build_pair_system(net, sticking);
  for (std::size_t i = 0; i < kinds.size(); ++i)
    out[i].symmetry.floor = kinds[i] == EstimateKind::closed_form ? out[i].symmetry.defect
                                                                  : estimate_of(kinds[i], S0, sticking).symmetry.defect;
  return out;
}

nlohmann::json estimate_json(const TheoryEstimate& e, const Matrix6& A_full, bool sliding_loading) {
  nlohmann::json j = tensor_report_json(e.A);
  j["name"] = e.name;
  j["seconds"] = e.seconds;
  j["error"] = number(tensor_error(e.A, A_full));
  const SymmetryDiagnostics& s = e.symmetry;
  j["symmetry"] = {{"defect", number(s.defect)},
                   {"affine_defect", number(s.affine_defect)},
                   {"fluctuation_defect", number(s.fluctuation_defect)},
                   {"floor", number(s.floor)}};
  j["A_affine_part"] = tensor_report_json(e.A_affine)["A"];
  j["n_pairs"] = e.n_pairs;
  j["n_pseudo_inverse"] = e.n_pseudo_inverse;
  if (sliding_loading && e.name != "closed_form")
    j["admissibility"] = {{"n_sliding", e.admissibility.n_sliding},
                          {"n_stop_sliding", e.admissibility.n_stop_sliding},
                          {"inadmissible_fraction", e.admissibility.inadmissible_fraction}};
  return j;
}

}  // namespace stiff
