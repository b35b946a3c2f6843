#include "libstiff/solve/report.hpp"

#include <stdexcept>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/h5_util.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/transverse_isotropy.hpp"

namespace stiff {

namespace {

using nlohmann::json;

json tensor_json(const Matrix6& a) {
  const Tensor4 t = to_tensor(a);
  json out = json::array();
  for (int i = 0; i < 3; ++i) {
    json ji = json::array();
    for (int j = 0; j < 3; ++j) {
      json jj = json::array();
      for (int k = 0; k < 3; ++k) {
        json jk = json::array();
        for (int l = 0; l < 3; ++l) jk.push_back(t[tensor_index(i, j, k, l)]);
        jj.push_back(jk);
      }
      ji.push_back(jj);
    }
    out.push_back(ji);
  }
  return out;
}

// NaN and infinity are not JSON: null says "not available".
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json ti_json(const TransverseIsotropy& ti) {
  return {{"A1111", ti.A1111}, {"A3333", ti.A3333}, {"A1122", ti.A1122}, {"A1133", ti.A1133},
          {"A3311", ti.A3311}, {"A2323", ti.A2323}, {"A1212", ti.A1212}};
}

}  // namespace

json matrix_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (int j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    rows.push_back(r);
  }
  return rows;
}

json tensor_report_json(const Matrix6& A) {
  json j;
  j["A"] = tensor_json(A);
  j["A_mandel"] = matrix_json(to_mandel(A));
  j["mandel_convention"] =
      "rows/columns 11,22,33,23,13,12; sqrt(2) on each shear row and column (M_IJ = w_I w_J A_(I)(J), "
      "w = 1,1,1,sqrt2,sqrt2,sqrt2): Frobenius norms equal those of the 81 components";
  const double defect = major_symmetry_defect(A);
  j["major_symmetry_defect"] = defect;
  // Five constants when A has major symmetry (to round-off), six otherwise.
  const bool major = defect < 1e-10;
  const TransverseIsotropy ti = closest_transversely_isotropic(A, major);
  j["ti_constants"] = ti_json(ti);
  j["ti_n_constants"] = major ? 5 : 6;
  j["ti_distance"] = ti.distance;
  const EngineeringConstants e = engineering_constants(ti.closest);
  j["engineering_constants"] = {{"E_h", e.E_h},     {"E_v", e.E_v},     {"nu_hh", e.nu_hh}, {"nu_hv", e.nu_hv},
                                {"nu_vh", e.nu_vh}, {"G_vh", e.G_vh},   {"G_hh", e.G_hh},
                                {"of", "the closest transversely isotropic tensor"}};
  j["isotropic"] = {{"bulk_modulus", bulk_modulus(A)}, {"shear_modulus", shear_modulus(A)}};
  return j;
}

json report_json(const StaticSolveResult& r, const std::string& source, double read_seconds) {
  json j;
  j["source"] = source;
  j["units"] = "SI (Pa for stresses and stiffnesses); tension positive";
  j["options"] = {{"contacts", to_string(r.options.contacts)},
                  {"direction", to_string(r.options.direction)},
                  {"geometric", r.options.geometric},
                  {"consistent", r.options.consistent},
                  {"solver", to_string(r.options.backend)}};
  if (is_iterative(r.options.backend))
    j["options"].update({{"tolerance", r.options.iterative.tolerance},
                         {"max_iterations", r.options.iterative.max_iterations},
                         {"preconditioner", to_string(r.options.iterative.preconditioner)}});
  j.update(tensor_report_json(r.A));
  j["A_affine"] = tensor_json(r.A_affine);
  j["A_affine_mandel"] = matrix_json(to_mandel(r.A_affine));
  j["major_symmetry_defect_affine"] = major_symmetry_defect(r.A_affine);
  const TransverseIsotropy ti_aff = closest_transversely_isotropic(r.A_affine, major_symmetry_defect(r.A_affine) < 1e-10);
  j["ti_constants_affine"] = ti_json(ti_aff);
  j["ti_distance_affine"] = ti_aff.distance;
  j["isotropic"]["bulk_modulus_affine"] = bulk_modulus(r.A_affine);
  j["isotropic"]["shear_modulus_affine"] = shear_modulus(r.A_affine);
  j["isotropic"]["bulk_modulus_reuss_bound"] = r.bulk_reuss;
  j["stress"] = matrix_json(r.stress);
  j["pressure"] = r.pressure;
  j["n_particles"] = r.n_particles;
  j["n_contacts"] = r.n_contacts;
  j["n_active_contacts"] = r.n_active_contacts;
  j["n_rattlers"] = r.n_rattlers;
  j["rattler_passes"] = r.rattler_passes;
  j["n_unknowns"] = r.n_unknowns;
  j["rotations"] = r.rotations;
  j["n_sliding"] = r.n_sliding;
  json modes = json::array();
  for (const auto& m : r.floppy_modes)
    modes.push_back({{"particle", m.particle},
                     {"axis", {m.axis.x(), m.axis.y(), m.axis.z()}},
                     {"translation", {m.translation.x(), m.translation.y(), m.translation.z()}},
                     {"load_projection", m.load_projection},
                     {"excited", m.excited}});
  j["floppy_modes"] = modes;
  j["singular"] = r.singular;
  j["global_tether"] = r.global_tether;
  j["defined"] = r.defined;
  json tether = json::array(), soft = json::array();
  for (int m = 0; m < 6; ++m) tether.push_back(number(r.tether_share[m])), soft.push_back(number(r.soft_mode_share[m]));
  j["tether_share"] = tether;
  j["soft_mode_share"] = soft;
  j["soft_mode_stiffness"] = r.soft_mode_stiffness;
  j["residual"] = r.residual;
  j["asymmetry"] = r.asymmetry;
  j["unbalanced_force_ratio"] = r.unbalanced_force_ratio;
  j["normal_stiffness_range"] = {number(r.min_normal_stiffness), number(r.max_normal_stiffness)};
  j["solver"] = {{"backend", r.solver.backend},
                 {"method", r.solver.method},
                 {"ordering", r.solver.ordering},
                 {"rcond", number(r.solver.rcond)},
                 {"backward_error", number(r.solver.residual)},
                 {"factor_nonzeros", r.solver.factor_nonzeros},
                 {"flops", r.solver.flops}};
  if (is_iterative(r.options.backend))
    j["solver"].update({{"preconditioner", r.solver.preconditioner},
                        {"tolerance", number(r.solver.tolerance)},
                        {"relative_residual", number(r.solver.relative_residual)},
                        {"iterations", r.solver.iterations},
                        {"column_iterations", r.solver.column_iterations},
                        {"max_iterations", r.solver.max_iterations},
                        {"converged", r.solver.converged}});
  json cons = json::array();
  for (int m = 0; m < 6; ++m) {
    const auto& c = r.consistency[m];
    cons.push_back({{"column", m},
                    {"n_sliding_assumed", c.n_sliding_assumed},
                    {"n_stop_sliding", c.n_stop_sliding},
                    {"n_start_sliding", c.n_start_sliding},
                    {"n_opening", c.n_opening},
                    {"iterations", c.iterations},
                    {"gmres_iterations", c.gmres_iterations},
                    {"factorisations", c.factorisations},
                    {"converged", c.converged}});
  }
  j["consistency"] = cons;
  j["probe_strain"] = r.options.probe_strain;
  j["timings"] = {{"read", read_seconds},         {"rattlers", r.timings.rattlers}, {"assembly", r.timings.assembly},
                  {"floppy", r.timings.floppy},   {"ordering", r.timings.analyse},  {"factorisation", r.timings.factorise},
                  {"solves", r.timings.solve},    {"checks", r.timings.checks}, {"tensor", r.timings.tensor},     {"total", r.timings.total + read_seconds}};
  j["warnings"] = r.warnings;
  return j;
}

namespace {
// Row-major copies of what Eigen stores column-major.
std::vector<double> row_major(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  for (int i = 0; i < m.rows(); ++i)
    for (int j = 0; j < m.cols(); ++j) v.push_back(m(i, j));
  return v;
}
}  // namespace

void write_report_h5(const std::string& path, const StaticSolveResult& r, const nlohmann::json& report) {
  write_tensors_h5(path, {{"A", r.A}, {"A_affine", r.A_affine}}, report);
}

void write_tensors_h5(const std::string& path, const std::vector<std::pair<std::string, Matrix6>>& tensors,
                      const nlohmann::json& report) {
  namespace h5 = dem::h5;
  h5::silence_errors();
  dem::write_file_atomically(path, [&](const std::string& tmp) {
    h5::Id file = h5::create_file(tmp);
    for (const auto& [name, a] : tensors) {
      const Tensor4 t = to_tensor(a);
      h5::write_dataset(file, name, H5T_NATIVE_DOUBLE, t.data(), {3, 3, 3, 3}, "Pa");
    }
    for (const auto& [name, a] : tensors) {
      const auto m = row_major(to_mandel(a));
      h5::write_dataset(file, name + "_mandel", H5T_NATIVE_DOUBLE, m.data(), {6, 6}, "Pa");
    }
    h5::write_attr(file, "report", report.dump());
    if (!file.close()) throw h5::Error("cannot close " + tmp);
  });
}

}  // namespace stiff
