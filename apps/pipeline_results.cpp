// results.csv and results.h5 of `granstiff pipeline`: one row per seed x star point x case, the
// same columns in both (docs/cli.md "pipeline"), and in the HDF5 file every tensor and report.
#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "apps/pipeline.hpp"
#include "libstiff/tensor/voigt.hpp"

namespace granstiff::pipeline {

namespace {

struct Column {
  std::string name;
  std::function<double(const CaseResult&)> number;       // numeric column
  std::function<std::string(const CaseResult&)> text;    // or text column
};

double ti(const CaseResult& r, const char* key) { return r.tensor["ti_constants"][key].get<double>(); }

std::vector<Column> columns() {
  std::vector<Column> c;
  auto num = [&c](std::string name, std::function<double(const CaseResult&)> f) { c.push_back({std::move(name), std::move(f), {}}); };
  auto txt = [&c](std::string name, std::function<std::string(const CaseResult&)> f) { c.push_back({std::move(name), {}, std::move(f)}); };
  num("seed", [](const CaseResult& r) { return static_cast<double>(r.seed); });
  num("star_index", [](const CaseResult& r) { return r.star_index; });
  num("gamma_over_phi0", [](const CaseResult& r) { return r.gamma_over_phi0; });
  num("gamma", [](const CaseResult& r) { return r.gamma; });
  num("pressure", [](const CaseResult& r) { return r.pressure; });
  num("q", [](const CaseResult& r) { return r.q; });
  txt("case", [](const CaseResult& r) { return r.spec.name; });
  txt("method", [](const CaseResult& r) { return r.spec.method; });
  txt("contacts", [](const CaseResult& r) { return r.spec.contacts; });
  txt("direction", [](const CaseResult& r) { return r.spec.direction; });
  num("geometric", [](const CaseResult& r) { return r.spec.method == "static" ? double(r.spec.geometric) : 1.0; });
  num("consistent", [](const CaseResult& r) { return r.spec.consistent; });
  num("cap_tolerance", [](const CaseResult& r) { return r.spec.cap_tolerance; });
  for (const char* k : {"A1111", "A3333", "A1122", "A1133", "A3311", "A2323", "A1212"})
    num(k, [k](const CaseResult& r) { return ti(r, k); });
  // The components themselves (not the closest TI tensor's), averaged over the isotropic plane.
  num("A1133_raw", [](const CaseResult& r) { return 0.5 * (r.A(0, 2) + r.A(1, 2)); });
  num("A3311_raw", [](const CaseResult& r) { return 0.5 * (r.A(2, 0) + r.A(2, 1)); });
  num("ti_n_constants", [](const CaseResult& r) { return r.tensor["ti_n_constants"].get<double>(); });
  num("major_symmetry_defect", [](const CaseResult& r) { return r.tensor["major_symmetry_defect"].get<double>(); });
  num("ti_distance", [](const CaseResult& r) { return r.tensor["ti_distance"].get<double>(); });
  num("bulk_modulus", [](const CaseResult& r) { return r.tensor["isotropic"]["bulk_modulus"].get<double>(); });
  num("shear_modulus", [](const CaseResult& r) { return r.tensor["isotropic"]["shear_modulus"].get<double>(); });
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
  num("wall_time", [](const CaseResult& r) { return r.seconds; });
  num("t_assembly", [](const CaseResult& r) { return r.t_assembly; });
  num("t_factorisation", [](const CaseResult& r) { return r.t_factorisation; });
  num("t_solves", [](const CaseResult& r) { return r.t_solves; });
  return c;
}

// Writes `text` next to `path` and renames it into place (a reader never sees half a file).
void replace_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

struct H5 {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5() {
    if (id >= 0) close(id);
  }
};

void check(herr_t st, const std::string& path, const std::string& what) {
  if (st < 0) throw std::runtime_error(path + ": cannot write " + what);
}

void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& v, const std::vector<hsize_t>& dims,
                   const std::string& path) {
  H5 space{H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose};
  H5 set{H5Dcreate2(loc, name.c_str(), H5T_NATIVE_DOUBLE, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw std::runtime_error(path + ": cannot create dataset " + name);
  check(v.empty() ? 0 : H5Dwrite(set.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), path, name);
}

void write_strings(hid_t loc, const std::string& name, const std::vector<std::string>& v, const std::string& path) {
  std::size_t width = 1;
  for (const auto& s : v) width = std::max(width, s.size() + 1);
  std::vector<char> buf(width * v.size(), '\0');
  for (std::size_t i = 0; i < v.size(); ++i) std::copy(v[i].begin(), v[i].end(), buf.begin() + i * width);
  H5 type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, width);
  const hsize_t n = v.size();
  H5 space{H5Screate_simple(1, &n, nullptr), H5Sclose};
  H5 set{H5Dcreate2(loc, name.c_str(), type.id, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw std::runtime_error(path + ": cannot create dataset " + name);
  check(v.empty() ? 0 : H5Dwrite(set.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), path, name);
}

void write_text_attr(hid_t loc, const std::string& name, const std::string& text, const std::string& path) {
  H5 type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, text.size() + 1);
  H5 space{H5Screate(H5S_SCALAR), H5Sclose};
  H5 attr{H5Acreate2(loc, name.c_str(), type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attr.id < 0) throw std::runtime_error(path + ": cannot create attribute " + name);
  check(H5Awrite(attr.id, type.id, text.c_str()), path, "attribute " + name);
}

hid_t open_or_create_group(hid_t loc, const std::string& name) {
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0) return H5Gopen2(loc, name.c_str(), H5P_DEFAULT);
  return H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
}

}  // namespace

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
  replace_file(path, out.str());
}

void write_results_h5(const std::string& path, const std::vector<CaseResult>& rows, const nlohmann::json& run) {
  const std::string tmp = path + ".tmp";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  {
    H5 file{H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw std::runtime_error(path + ": cannot create the file");
    try {
      write_text_attr(file.id, "run", run.dump(), path);
      // The table: one dataset per column, one entry per row (as results.csv).
      H5 table{H5Gcreate2(file.id, "table", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
      for (const auto& c : columns()) {
        if (c.number) {
          std::vector<double> v;
          for (const auto& r : rows) v.push_back(c.number(r));
          write_doubles(table.id, c.name, v, {v.size()}, path);
        } else {
          std::vector<std::string> v;
          for (const auto& r : rows) v.push_back(c.text(r));
          write_strings(table.id, c.name, v, path);
        }
      }
      // Every tensor: /seed-<s>/star-<k>/<case>/{A (3,3,3,3), A_mandel (6,6)} and the report.
      for (const auto& r : rows) {
        H5 g_seed{open_or_create_group(file.id, "seed-" + std::to_string(r.seed)), H5Gclose};
        H5 g_star{open_or_create_group(g_seed.id, "star-" + std::to_string(r.star_index)), H5Gclose};
        H5 g{H5Gcreate2(g_star.id, r.spec.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
        if (g.id < 0) throw std::runtime_error(path + ": cannot create group for case " + r.spec.name);
        const stiff::Tensor4 t = stiff::to_tensor(r.A);
        write_doubles(g.id, "A", std::vector<double>(t.data(), t.data() + 81), {3, 3, 3, 3}, path);
        const stiff::Matrix6 m = stiff::to_mandel(r.A);
        std::vector<double> mv;
        for (int i = 0; i < 6; ++i)
          for (int k = 0; k < 6; ++k) mv.push_back(m(i, k));
        write_doubles(g.id, "A_mandel", mv, {6, 6}, path);
        write_text_attr(g.id, "report", r.report.dump(), path);
      }
    } catch (...) {
      std::remove(tmp.c_str());
      throw;
    }
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace granstiff::pipeline
