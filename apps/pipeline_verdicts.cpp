// The reference study's two claims, decided from the pipeline's rows: at mu = 1 A has major
// symmetry (five transversely isotropic constants), and in sliding loading A1133 != A3311 beyond
// the packing-to-packing scatter. Statistics over the K packings: mean and sample SD (ddof = 1),
// SE = SD/sqrt(n); the difference d = A1133 - A3311 is paired per packing (one solve gives both).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <cstdio>
#include <set>
#include <string>

#include "apps/pipeline.hpp"

namespace granstiff::pipeline {

namespace {

using nlohmann::json;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
// Major symmetry and a sixth constant equal to A1133 "within accuracy": relative defect and
// relative A1133 - A3311 below this.
constexpr double major_symmetry_threshold = 1e-2;

// Two-sided 95% quantile of Student's t for `dof` degrees of freedom (the normal's beyond 10).
double t95(int dof) {
  static const double q[] = {12.71, 4.30, 3.18, 2.78, 2.57, 2.45, 2.36, 2.31, 2.26, 2.23};
  return dof >= 1 && dof <= 10 ? q[dof - 1] : 1.96;
}

struct Stats {
  double mean = nan, sd = nan, se = nan;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
    s.se = s.sd / std::sqrt(static_cast<double>(v.size()));
  }
  return s;
}
double max_of(const std::vector<double>& v) { return v.empty() ? nan : *std::max_element(v.begin(), v.end()); }

double a1133(const CaseResult& r) { return r.tensor["ti_constants"]["A1133"].get<double>(); }
double a3311(const CaseResult& r) { return r.tensor["ti_constants"]["A3311"].get<double>(); }
double defect(const CaseResult& r) { return r.tensor["major_symmetry_defect"].get<double>(); }
double ti_distance(const CaseResult& r) { return r.tensor["ti_distance"].get<double>(); }

struct Rows {
  const std::vector<CaseResult>& all;
  std::vector<const CaseResult*> of(CaseKind kind, int star) const {
    std::vector<const CaseResult*> g;
    for (const auto& r : all)
      if (r.spec.kind == kind && r.star_index == star) g.push_back(&r);
    return g;
  }
  template <class F>
  static std::vector<double> map(const std::vector<const CaseResult*>& g, F f) {
    std::vector<double> v;
    for (const auto* r : g) v.push_back(f(*r));
    return v;
  }
};

json major_symmetry(const Rows& rows, const std::vector<int>& stars, const std::map<int, double>& gphi) {
  json table = json::array();
  std::vector<double> on_all, off_all, rel_all;
  for (int s : stars) {
    const auto on_rows = rows.of(CaseKind::frozen, s);
    if (on_rows.empty()) continue;
    const auto on = Rows::map(on_rows, defect);
    const auto off = Rows::map(rows.of(CaseKind::frozen_geometric_off, s), defect);
    const auto rel = Rows::map(on_rows, [](const CaseResult& r) { return (a1133(r) - a3311(r)) / a1133(r); });
    on_all.insert(on_all.end(), on.begin(), on.end());
    off_all.insert(off_all.end(), off.begin(), off.end());
    rel_all.insert(rel_all.end(), rel.begin(), rel.end());
    const Stats rs = stats(rel);
    table.push_back({{"star", s},
                     {"gamma_over_phi0", gphi.at(s)},
                     {"defect_on_mean", stats(on).mean},
                     {"defect_on_max", max_of(on)},
                     {"defect_off_mean", stats(off).mean},
                     {"defect_off_max", max_of(off)},
                     {"relative_difference_mean", rs.mean},
                     {"relative_difference_sd", rs.sd},
                     {"ti_distance_mean", stats(Rows::map(on_rows, ti_distance)).mean}});
  }
  json out = {{"case", case_name(CaseKind::frozen, 0)},
              {"geometric_off_case", case_name(CaseKind::frozen_geometric_off, 0)},
              {"threshold", major_symmetry_threshold},
              {"stars", table}};
  if (on_all.empty()) return out;
  std::vector<double> abs_rel;
  for (double x : rel_all) abs_rel.push_back(std::abs(x));
  out["defect_on_max"] = max_of(on_all);
  out["defect_on_mean"] = stats(on_all).mean;
  out["defect_off_max"] = max_of(off_all);
  out["relative_difference_max"] = max_of(abs_rel);
  out["supported"] = max_of(on_all) < major_symmetry_threshold && max_of(abs_rel) < major_symmetry_threshold;
  return out;
}

json loading_claim(const Rows& rows, CaseKind kind, int seeds, const std::vector<int>& stars,
                   const std::map<int, double>& gphi) {
  json table = json::array();
  struct Sheared {
    int star;
    double relative;
  };
  std::vector<Sheared> sheared;
  int significant = 0, beyond = 0;
  for (int s : stars) {
    const auto g = rows.of(kind, s);
    if (g.empty()) continue;
    const Stats a13 = stats(Rows::map(g, a1133));
    const Stats a31 = stats(Rows::map(g, a3311));
    const Stats d = stats(Rows::map(g, [](const CaseResult& r) { return a1133(r) - a3311(r); }));
    const double n_sliding = stats(Rows::map(g, [](const CaseResult& r) { return double(r.n_sliding); })).mean;
    double t = nan;
    std::string verdict = "no_scatter_estimate", text = "no scatter estimate (one packing)";
    const double q = t95(seeds - 1);
    if (seeds > 1 && d.se > 0) {
      t = d.mean / d.se;
      if (std::abs(t) > q && std::abs(d.mean) > a13.sd) {
        verdict = "beyond_scatter";
        text = "differ, beyond the scatter of one packing";
      } else if (std::abs(t) > q) {
        verdict = "significant";
        text = "differ on average (significant), within one packing's scatter";
      } else {
        verdict = "not_distinguishable";
        text = "not distinguishable";
      }
    }
    if (gphi.at(s) > 0) {
      sheared.push_back({s, d.mean / a13.mean});
      significant += verdict == "beyond_scatter" || verdict == "significant";
      beyond += verdict == "beyond_scatter";
    }
    table.push_back({{"star", s},
                     {"gamma_over_phi0", gphi.at(s)},
                     {"A1133_mean", a13.mean},
                     {"A1133_sd", a13.sd},
                     {"A3311_mean", a31.mean},
                     {"A3311_sd", a31.sd},
                     {"d_mean", d.mean},
                     {"d_sd", d.sd},
                     {"d_se", d.se},
                     {"d_over_A1133", d.mean / a13.mean},
                     {"t", t},
                     {"t95", q},
                     {"n_sliding_mean", n_sliding},
                     {"verdict", verdict},
                     {"verdict_text", text}});
  }
  std::stable_sort(sheared.begin(), sheared.end(),
                   [](const Sheared& a, const Sheared& b) { return std::abs(a.relative) > std::abs(b.relative); });
  json largest = json::array();
  for (std::size_t k = 0; k < sheared.size() && k < 3; ++k)
    largest.push_back({{"star", sheared[k].star}, {"gamma_over_phi0", gphi.at(sheared[k].star)},
                       {"d_over_A1133", sheared[k].relative}});
  return {{"case", case_name(kind, 0)},
          {"stars", table},
          {"n_sheared", sheared.size()},
          {"n_significant", significant},
          {"n_beyond_scatter", beyond},
          {"supported", seeds > 1 && !sheared.empty() && beyond == static_cast<int>(sheared.size())},
          {"largest", largest}};
}

// One source of A at one star point of one case (the solve, an estimate, the DEM probes), over the packings.
struct Source {
  std::string name;
  std::vector<double> d, rel, defect, affine, fluctuation, floor, seconds, error;
};

double mean(const std::vector<double>& v) { return stats(v).mean; }

// Six constants when A1133 and A3311 differ, or A lacks major symmetry, by the threshold of the
// mu = 1 claim; five otherwise.
int n_constants(const Source& s) {
  return mean(s.defect) < major_symmetry_threshold && std::abs(mean(s.rel)) < major_symmetry_threshold ? 5 : 6;
}
int sign_of(double x) { return x > 0 ? 1 : x < 0 ? -1 : 0; }

// Qualitative agreement, as the study claims it: the same number of constants and, with six, the
// same sign of A1133 - A3311.
bool agree(const Source& a, const Source& b) {
  const int n = n_constants(a);
  return n == n_constants(b) && (n == 5 || sign_of(mean(a.d)) == sign_of(mean(b.d)));
}

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

Source solve_source(const std::string& name, const std::vector<const CaseResult*>& g) {
  Source s;
  s.name = name;
  for (const auto* r : g) {
    s.d.push_back(a1133(*r) - a3311(*r));
    s.rel.push_back((a1133(*r) - a3311(*r)) / a1133(*r));
    s.defect.push_back(defect(*r));
    s.seconds.push_back(r->seconds);
  }
  return s;
}

// Whether the theory's estimates agree with the solve (and the DEM probes, where they ran) at each
// star point of `kind`: sign and size of A1133 - A3311, five or six constants, and which part of
// each estimate (affine or fluctuation) carries its major-symmetry defect, against its floor.
json theory_claim(const Rows& rows, CaseKind kind, CaseKind probes, const std::vector<int>& stars,
                  const std::map<int, double>& gphi) {
  json table = json::array();
  std::map<std::string, std::pair<int, int>> agreement;  // estimate -> (agreeing stars, stars)
  for (int s : stars) {
    const auto g = rows.of(kind, s);
    if (g.empty() || g.front()->estimates.empty()) continue;
    const Source full = solve_source("full", g);
    std::vector<Source> est;
    for (std::size_t k = 0; k < g.front()->estimates.size(); ++k) {
      Source e;
      e.name = g.front()->estimates[k].estimate.name;
      for (const auto* r : g) {
        if (k >= r->estimates.size()) continue;
        const json& j = r->estimates[k].report;
        const double A13 = j["ti_constants"]["A1133"].get<double>(), A31 = j["ti_constants"]["A3311"].get<double>();
        const auto& sym = r->estimates[k].estimate.symmetry;
        e.d.push_back(A13 - A31);
        e.rel.push_back((A13 - A31) / A13);
        e.defect.push_back(sym.defect);
        e.affine.push_back(sym.affine_defect);
        e.fluctuation.push_back(sym.fluctuation_defect);
        e.floor.push_back(sym.floor);
        e.seconds.push_back(r->estimates[k].estimate.seconds);
        e.error.push_back(j["error"].is_null() ? nan : j["error"].get<double>());
      }
      est.push_back(std::move(e));
    }
    const auto probe_rows = rows.of(probes, s);
    const bool with_probes = !probe_rows.empty();
    const Source dem = with_probes ? solve_source("probes", probe_rows) : Source{};

    auto source_json = [&](const Source& x) {
      json j = {{"source", x.name},
                {"d_mean", mean(x.d)},
                {"d_over_A1133", mean(x.rel)},
                {"defect_mean", mean(x.defect)},
                {"n_constants", n_constants(x)},
                {"sign", sign_of(mean(x.d))}};
      if (!x.affine.empty())
        j.update({{"affine_defect_mean", mean(x.affine)},
                  {"fluctuation_defect_mean", mean(x.fluctuation)},
                  {"floor_mean", mean(x.floor)},
                  {"carrier", mean(x.affine) >= mean(x.fluctuation) ? "affine" : "fluctuation"},
                  {"d_over_full", mean(full.d) != 0 ? mean(x.d) / mean(full.d) : nan},
                  {"error_mean", mean(x.error)},
                  {"seconds_mean", mean(x.seconds)},
                  {"agrees_with_solve", agree(x, full)},
                  {"agrees_with_probes", with_probes ? json(agree(x, dem)) : json(nullptr)}});
      return j;
    };
    json sources = json::array({source_json(full)});
    if (with_probes) sources.push_back(source_json(dem));
    std::string text = "solve " + format("%+.1f %%", 100 * mean(full.rel)) + ", " +
                       std::to_string(n_constants(full)) + " constants";
    if (with_probes)
      text += "; DEM probes " + format("%+.1f %%", 100 * mean(dem.rel)) + ", " + std::to_string(n_constants(dem)) +
              " constants";
    for (const Source& e : est) {
      sources.push_back(source_json(e));
      const bool ok = agree(e, full);
      auto& [n_ok, n] = agreement[e.name];
      n_ok += ok, ++n;
      text += "; " + e.name + " " + format("%+.1f %%", 100 * mean(e.rel)) + ", " + std::to_string(n_constants(e)) +
              " constants, " + (ok ? "agrees" : "does NOT agree") + (with_probes ? (agree(e, dem) ? " (and with the probes)" : " (not with the probes)") : "");
      if (e.name == "closed_form")
        text += " (isotropic by construction)";
      else
        text += format(" (defect %.1e over a floor of %.1e; affine part %.1e, fluctuation part %.1e: carried by the ",
                       mean(e.defect), mean(e.floor), mean(e.affine), mean(e.fluctuation)) +
                (mean(e.affine) >= mean(e.fluctuation) ? "affine part)" : "fluctuation part)");
    }
    table.push_back({{"star", s}, {"gamma_over_phi0", gphi.at(s)}, {"sources", sources}, {"text", text}});
  }
  json agree_json = json::object();
  for (const auto& [name, c] : agreement) agree_json[name] = {{"n_agree", c.first}, {"n_stars", c.second}};
  return {{"case", case_name(kind, 0)},
          {"probes_case", case_name(probes, 0)},
          {"rule", "(A1133 - A3311)/A1133 per packing, mean over the packings (TI constants of each tensor); six "
                   "constants when it or the major-symmetry defect reaches the mu = 1 threshold, else five; an "
                   "estimate agrees qualitatively when it has as many constants and, with six, the same sign"},
          {"stars", table},
          {"agreement", agree_json}};
}

}  // namespace

nlohmann::json verdicts(const std::vector<CaseResult>& all, const std::vector<CaseSpec>& cases, int seeds) {
  const Rows rows{all};
  std::set<int> star_set;
  for (const auto& r : all) star_set.insert(r.star_index);
  const std::vector<int> stars(star_set.begin(), star_set.end());
  std::map<int, double> gphi;  // star -> mean gamma/Phi0 over its rows
  for (int s : stars) {
    std::vector<double> v;
    for (const auto& r : all)
      if (r.star_index == s) v.push_back(r.gamma_over_phi0);
    gphi[s] = stats(v).mean;
  }
  json loading = json::array();
  for (const auto& c : cases)
    if (c.kind == CaseKind::sliding_loading || c.kind == CaseKind::sliding_loading_consistent)
      loading.push_back(loading_claim(rows, c.kind, seeds, stars, gphi));
  return {{"seeds", seeds},
          {"statistics", "mean and sample SD (ddof = 1) over the packings; SE = SD/sqrt(K); t = mean(d)/SE(d) "
                         "against Student's two-sided 95% quantile for K - 1 degrees of freedom"},
          {"major_symmetry", major_symmetry(rows, stars, gphi)},
          {"loading", loading},
          {"theory", json::array({theory_claim(rows, CaseKind::frozen, CaseKind::probe_mu1_loading, stars, gphi),
                                  theory_claim(rows, CaseKind::sliding_loading, CaseKind::probe_loading, stars, gphi)})}};
}

}  // namespace granstiff::pipeline
