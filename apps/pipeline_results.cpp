// results.csv and results.h5 of `granstiff pipeline`: one row per seed x star point x case, the
// same columns in both (docs/cli.md "pipeline"), and in the HDF5 file every tensor and report.
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>

#include "apps/pipeline.hpp"
#include "libdem/io/atomic_file.hpp"
#include "libdem/io/h5_util.hpp"
#include "libstiff/tensor/voigt.hpp"

namespace granstiff::pipeline {

namespace {

struct Column {
  std::string name;
  std::function<double(const CaseResult&)> number;       // numeric column
  std::function<std::string(const CaseResult&)> text;    // or text column
  std::string unit;  // SI, the dataset's `unit` attribute in results.h5 ("": a count or a ratio)
};

double ti(const CaseResult& r, const char* key) { return r.tensor["ti_constants"][key].get<double>(); }

std::vector<Column> columns() {
  std::vector<Column> c;
  auto num = [&c](std::string name, std::function<double(const CaseResult&)> f, std::string unit = "") {
    c.push_back({std::move(name), std::move(f), {}, std::move(unit)});
  };
  auto txt = [&c](std::string name, std::function<std::string(const CaseResult&)> f) { c.push_back({std::move(name), {}, std::move(f), ""}); };
  num("seed", [](const CaseResult& r) { return static_cast<double>(r.seed); });
  num("star_index", [](const CaseResult& r) { return r.star_index; });
  num("gamma_over_phi0", [](const CaseResult& r) { return r.gamma_over_phi0; });
  num("gamma", [](const CaseResult& r) { return r.gamma; });
  num("pressure", [](const CaseResult& r) { return r.pressure; }, "Pa");
  num("q", [](const CaseResult& r) { return r.q; }, "Pa");
  txt("case", [](const CaseResult& r) { return r.spec.name; });
  txt("method", [](const CaseResult& r) { return method_text(r.spec); });
  txt("contacts", [](const CaseResult& r) { return contacts_text(r.spec); });
  txt("direction", [](const CaseResult& r) { return stiff::to_string(r.spec.direction); });
  num("geometric", [](const CaseResult& r) {
    return r.spec.method == CaseMethod::static_solve ? double(r.spec.geometric) : 1.0;
  });
  num("consistent", [](const CaseResult& r) { return r.spec.consistent; });
  num("cap_tolerance", [](const CaseResult& r) { return r.spec.cap_tolerance; });
  for (const char* k : {"A1111", "A3333", "A1122", "A1133", "A3311", "A2323", "A1212"})
    num(k, [k](const CaseResult& r) { return ti(r, k); }, "Pa");
  // The components themselves (not the closest TI tensor's), averaged over the isotropic plane.
  num("A1133_raw", [](const CaseResult& r) { return 0.5 * (r.A(0, 2) + r.A(1, 2)); }, "Pa");
  num("A3311_raw", [](const CaseResult& r) { return 0.5 * (r.A(2, 0) + r.A(2, 1)); }, "Pa");
  num("ti_n_constants", [](const CaseResult& r) { return r.tensor["ti_n_constants"].get<double>(); });
  num("major_symmetry_defect", [](const CaseResult& r) { return r.tensor["major_symmetry_defect"].get<double>(); });
  num("ti_distance", [](const CaseResult& r) { return r.tensor["ti_distance"].get<double>(); });
  num("bulk_modulus", [](const CaseResult& r) { return r.tensor["isotropic"]["bulk_modulus"].get<double>(); }, "Pa");
  num("shear_modulus", [](const CaseResult& r) { return r.tensor["isotropic"]["shear_modulus"].get<double>(); }, "Pa");
  num("n_particles", [](const CaseResult& r) { return static_cast<double>(r.n_particles); });
  num("n_contacts", [](const CaseResult& r) { return static_cast<double>(r.n_contacts); });
  num("n_active_contacts", [](const CaseResult& r) { return static_cast<double>(r.n_active_contacts); });
  num("n_rattlers", [](const CaseResult& r) { return static_cast<double>(r.n_rattlers); });
  num("n_flagged_sliding", [](const CaseResult& r) { return static_cast<double>(r.n_flagged); });
  num("n_sliding", [](const CaseResult& r) { return static_cast<double>(r.n_sliding); });
  num("n_sliding_final", [](const CaseResult& r) { return r.n_sliding_final; });
  num("converged", [](const CaseResult& r) { return r.converged; });
  num("solves", [](const CaseResult& r) { return r.solves; });
  num("residual", [](const CaseResult& r) { return r.residual; });
  num("wall_time", [](const CaseResult& r) { return r.seconds; }, "s");
  num("t_assembly", [](const CaseResult& r) { return r.t_assembly; }, "s");
  num("t_factorisation", [](const CaseResult& r) { return r.t_factorisation; }, "s");
  num("t_solves", [](const CaseResult& r) { return r.t_solves; }, "s");
  return c;
}

// The columns of estimates.csv, from one estimate's report (estimate_json) and its case's row.
struct EstimateColumn {
  std::string name;
  std::function<double(const CaseResult&, const nlohmann::json&)> number;
};

double value(const nlohmann::json& v) { return v.is_null() ? std::nan("") : v.get<double>(); }

std::vector<EstimateColumn> estimate_columns() {
  std::vector<EstimateColumn> c;
  auto num = [&c](std::string name, std::function<double(const CaseResult&, const nlohmann::json&)> f) {
    c.push_back({std::move(name), std::move(f)});
  };
  num("seed", [](const CaseResult& r, const nlohmann::json&) { return static_cast<double>(r.seed); });
  num("star_index", [](const CaseResult& r, const nlohmann::json&) { return r.star_index; });
  num("gamma_over_phi0", [](const CaseResult& r, const nlohmann::json&) { return r.gamma_over_phi0; });
  for (const char* k : {"A1111", "A3333", "A1122", "A1133", "A3311", "A2323", "A1212"})
    num(k, [k](const CaseResult&, const nlohmann::json& e) { return e["ti_constants"][k].get<double>(); });
  num("ti_n_constants", [](const CaseResult&, const nlohmann::json& e) { return e["ti_n_constants"].get<double>(); });
  num("major_symmetry_defect", [](const CaseResult&, const nlohmann::json& e) { return value(e["symmetry"]["defect"]); });
  num("affine_defect", [](const CaseResult&, const nlohmann::json& e) { return value(e["symmetry"]["affine_defect"]); });
  num("fluctuation_defect",
      [](const CaseResult&, const nlohmann::json& e) { return value(e["symmetry"]["fluctuation_defect"]); });
  num("floor", [](const CaseResult&, const nlohmann::json& e) { return value(e["symmetry"]["floor"]); });
  num("ti_distance", [](const CaseResult&, const nlohmann::json& e) { return e["ti_distance"].get<double>(); });
  num("bulk_modulus", [](const CaseResult&, const nlohmann::json& e) { return e["isotropic"]["bulk_modulus"].get<double>(); });
  num("shear_modulus", [](const CaseResult&, const nlohmann::json& e) { return e["isotropic"]["shear_modulus"].get<double>(); });
  num("error", [](const CaseResult&, const nlohmann::json& e) { return value(e["error"]); });
  num("seconds", [](const CaseResult&, const nlohmann::json& e) { return e["seconds"].get<double>(); });
  num("solve_seconds", [](const CaseResult& r, const nlohmann::json&) { return r.seconds; });
  num("n_sliding", [](const CaseResult& r, const nlohmann::json&) { return static_cast<double>(r.n_sliding); });
  num("inadmissible_fraction", [](const CaseResult&, const nlohmann::json& e) {
    return e.contains("admissibility") ? e["admissibility"]["inadmissible_fraction"].get<double>() : std::nan("");
  });
  return c;
}

}  // namespace

void write_estimates_csv(const std::string& path, const std::vector<CaseResult>& rows) {
  const auto cols = estimate_columns();
  std::ostringstream out;
  out << std::setprecision(10) << "case,estimate";
  for (const auto& c : cols) out << "," << c.name;
  out << "\n";
  for (const auto& r : rows)
    for (const auto& e : r.estimates) {
      out << r.spec.name << "," << e.estimate.name;
      for (const auto& c : cols) out << "," << c.number(r, e.report);
      out << "\n";
    }
  dem::write_text_atomically(path, out.str());
}

void write_results_csv(const std::string& path, const std::vector<CaseResult>& rows) {
  const auto cols = columns();
  std::ostringstream out;
  out << std::setprecision(10);
  for (std::size_t k = 0; k < cols.size(); ++k) out << (k ? "," : "") << cols[k].name;
  out << "\n";
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < cols.size(); ++k) {
      if (k) out << ",";
      if (cols[k].number) out << cols[k].number(r);
      else out << cols[k].text(r);
    }
    out << "\n";
  }
  dem::write_text_atomically(path, out.str());
}

void write_results_h5(const std::string& path, const std::vector<CaseResult>& rows, const nlohmann::json& run,
                      const nlohmann::json& verdicts) {
  namespace h5 = dem::h5;
  h5::silence_errors();
  dem::write_file_atomically(path, [&](const std::string& tmp) {
    h5::Id file = h5::create_file(tmp);
    h5::write_attr(file, "run", run.dump());
    h5::write_attr(file, "verdicts", verdicts.dump());
    // The table: one dataset per column, one entry per row (as results.csv).
    h5::Id table = h5::create_group(file, "table");
    for (const auto& c : columns()) {
      if (c.number) {
        std::vector<double> v;
        for (const auto& r : rows) v.push_back(c.number(r));
        h5::write_dataset(table, c.name, H5T_NATIVE_DOUBLE, v.data(), {v.size()}, c.unit);
      } else {
        std::vector<std::string> v;
        for (const auto& r : rows) v.push_back(c.text(r));
        h5::write_strings_dataset(table, c.name, v);
      }
    }
    // Every tensor: /seed-<s>/star-<k>/<case>/{A (3,3,3,3), A_mandel (6,6)} and the report.
    for (const auto& r : rows) {
      h5::Id g_seed = h5::open_or_create_group(file, "seed-" + std::to_string(r.seed));
      h5::Id g_star = h5::open_or_create_group(g_seed, "star-" + std::to_string(r.star_index));
      h5::Id g = h5::create_group(g_star, r.spec.name);
      const stiff::Tensor4 t = stiff::to_tensor(r.A);
      h5::write_dataset(g, "A", H5T_NATIVE_DOUBLE, t.data(), {3, 3, 3, 3}, "Pa");
      const stiff::Matrix6 m = stiff::to_mandel(r.A);
      std::vector<double> mv;
      for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k) mv.push_back(m(i, k));
      h5::write_dataset(g, "A_mandel", H5T_NATIVE_DOUBLE, mv.data(), {6, 6}, "Pa");
      h5::write_attr(g, "report", r.report.dump());
      // The theory's estimates beside it: <case>/estimates/<name>/{A, A_mandel}, attribute report.
      if (!r.estimates.empty()) {
        h5::Id g_est = h5::create_group(g, "estimates");
        for (const auto& e : r.estimates) {
          h5::Id ge = h5::create_group(g_est, e.estimate.name);
          const stiff::Tensor4 te = stiff::to_tensor(e.estimate.A);
          h5::write_dataset(ge, "A", H5T_NATIVE_DOUBLE, te.data(), {3, 3, 3, 3}, "Pa");
          const stiff::Matrix6 me = stiff::to_mandel(e.estimate.A);
          std::vector<double> v;
          for (int i = 0; i < 6; ++i)
            for (int k = 0; k < 6; ++k) v.push_back(me(i, k));
          h5::write_dataset(ge, "A_mandel", H5T_NATIVE_DOUBLE, v.data(), {6, 6}, "Pa");
          h5::write_attr(ge, "report", e.report.dump());
        }
      }
    }
    if (!file.close()) throw h5::Error("cannot close " + tmp);
  });
}

}  // namespace granstiff::pipeline
