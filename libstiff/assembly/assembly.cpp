#include "libstiff/assembly/assembly.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "libstiff/tensor/voigt.hpp"

namespace stiff {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

// d sigma_c for a change of F by dF and of l by dl: -(1/V) sym(dF (x) l + F (x) dl).
Vec6 stress_increment(const Vec3& dF, const Vec3& l, const Vec3& F, const Vec3& dl, double V) {
  return -voigt_of_symmetric_part(dF * l.transpose() + F * dl.transpose()) / V;
}

// K's sparsity pattern, built directly in compressed columns: the unknowns of particle p couple
// to those of p itself and of every particle sharing an assembled contact with it. All columns
// of one particle have the same rows: its neighbours' unknowns in increasing order (the
// numbering is particle-major, translation before rotation: dofs.hpp).
struct Pattern {
  std::vector<std::vector<std::int32_t>> neighbours;  // per particle, sorted, itself included
  std::vector<std::vector<std::int32_t>> offset;      // row offset of each neighbour's first unknown in p's columns
  const int* outer = nullptr;                         // K's column starts (K is the matrix the pattern is set on)

  static int n_unknowns(const DofMap& dofs, std::int32_t p) {
    return (dofs.translation[p] >= 0 ? 3 : 0) + (dofs.rotation[p] >= 0 ? 3 : 0);
  }

  // Sets K to dofs.size x dofs.size with this pattern and every value zero.
  Pattern(const ContactNetwork& net, const DofMap& dofs, const std::vector<std::uint8_t>& active, SparseMatrix& K) {
    const std::size_t np = net.n_particles();
    neighbours.assign(np, {});
    offset.assign(np, {});
    for (std::size_t p = 0; p < np; ++p)
      if (n_unknowns(dofs, static_cast<std::int32_t>(p))) neighbours[p].push_back(static_cast<std::int32_t>(p));
    for (std::size_t c = 0; c < net.n_contacts(); ++c) {
      if (!active.empty() && !active[c]) continue;
      const std::int32_t i = net.first[c], j = net.second[c];
      if (i == j || !n_unknowns(dofs, i) || !n_unknowns(dofs, j)) continue;
      neighbours[i].push_back(j);
      neighbours[j].push_back(i);
    }
    std::vector<std::int32_t> owner(static_cast<std::size_t>(dofs.size), -1);
    std::vector<int> column_length(np, 0);
    for (std::size_t p = 0; p < np; ++p) {
      auto& nb = neighbours[p];
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      int at = 0;
      for (std::int32_t q : nb) offset[p].push_back(at), at += n_unknowns(dofs, q);
      column_length[p] = at;
      for (std::int32_t d : {dofs.translation[p], dofs.rotation[p]})
        if (d >= 0) std::fill(owner.begin() + d, owner.begin() + d + 3, static_cast<std::int32_t>(p));
    }
    K.resize(dofs.size, dofs.size);
    std::int64_t nnz = 0;
    for (std::int32_t d = 0; d < dofs.size; ++d) nnz += column_length[owner[d]];
    if (nnz > std::numeric_limits<int>::max())
      throw std::length_error("stiffness matrix: " + std::to_string(nnz) + " non-zeros exceed 32-bit indices");
    K.resizeNonZeros(static_cast<Eigen::Index>(nnz));
    int* out = K.outerIndexPtr();
    int* in = K.innerIndexPtr();
    out[0] = 0;
    for (std::int32_t d = 0; d < dofs.size; ++d) {
      int k = out[d];
      for (std::int32_t q : neighbours[owner[d]])
        for (std::int32_t first : {dofs.translation[q], dofs.rotation[q]})
          if (first >= 0)
            for (int a = 0; a < 3; ++a) in[k++] = first + a;
      out[d + 1] = k;
    }
    std::fill(K.valuePtr(), K.valuePtr() + nnz, 0.0);
    outer = out;
  }

  // Row offset of particle q's unknowns in particle p's columns.
  int offset_of(std::int32_t q, std::int32_t p) const {
    const auto& nb = neighbours[p];
    return offset[p][std::lower_bound(nb.begin(), nb.end(), q) - nb.begin()];
  }
};

}  // namespace

Assembly assemble(const ContactNetwork& net, const DofMap& dofs, const AssemblyOptions& opt) {
  const double V = net.volume();
  const std::size_t nc = net.n_contacts();
  Assembly out;
  out.load = Eigen::MatrixXd::Zero(dofs.size, 6);
  out.stress_dofs = StressRows::Zero(6, dofs.size);
  out.stress_strain = Matrix6::Zero();
  const Pattern pattern(net, dofs, opt.contact_active, out.K);
  double* const values = out.K.valuePtr();
  std::array<Mat3, 6> E;
  for (int m = 0; m < 6; ++m) E[m] = unit_strain(m);

  for (std::size_t c = 0; c < nc; ++c) {
    if (!opt.contact_active.empty() && !opt.contact_active[c]) continue;
    const ContactState state = opt.contact_state.empty() ? ContactState::sticking : opt.contact_state[c];
    const ContactJacobian J = contact_jacobian(net, c, state, opt.geometric);
    const std::int32_t i = net.first[c], j = net.second[c];
    const Vec3& l = net.branch[c];
    const Vec3 F = net.contact_force(c);

    // Residual rows: R_ui = -F, R_thi = T_i, R_uj = F, R_thj = T_j; their derivatives by
    // (l, theta_i, theta_j).
    struct Row {
      std::int32_t dof, particle;
      Mat3 d_l, d_ti, d_tj;
    };
    const std::array<Row, 4> rows{{{dofs.translation[i], i, -J.F_l, -J.F_ti, -J.F_tj},
                                   {dofs.rotation[i], i, J.Ti_l, J.Ti_ti, J.Ti_tj},
                                   {dofs.translation[j], j, J.F_l, J.F_ti, J.F_tj},
                                   {dofs.rotation[j], j, J.Tj_l, J.Tj_ti, J.Tj_tj}}};
    // Where particle q's rows start in particle p's columns (q, p in {i, j}).
    const bool has_i = Pattern::n_unknowns(dofs, i) > 0, has_j = Pattern::n_unknowns(dofs, j) > 0;
    const bool coupled = has_i && has_j;  // i == j (a contact with its own periodic image) included
    const int off_ii = has_i ? pattern.offset_of(i, i) : 0;
    const int off_jj = has_j ? pattern.offset_of(j, j) : 0;
    const int off_ji = coupled ? pattern.offset_of(j, i) : 0, off_ij = coupled ? pattern.offset_of(i, j) : 0;
    // Unknowns: u_i enters as dl = -du_i, u_j as dl = +du_j.
    for (const Row& row : rows) {
      if (row.dof < 0) continue;
      // A rotation row sits 3 below the translation rows of the same particle, if it has them.
      const int row_shift = row.dof == dofs.rotation[row.particle] && dofs.translation[row.particle] >= 0 ? 3 : 0;
      const std::array<std::tuple<std::int32_t, int, Mat3>, 4> cols{
          {{dofs.translation[i], row.particle == i ? off_ii : off_ji, row.d_l},
           {dofs.rotation[i], row.particle == i ? off_ii : off_ji, -row.d_ti},
           {dofs.translation[j], row.particle == i ? off_ij : off_jj, -row.d_l},
           {dofs.rotation[j], row.particle == i ? off_ij : off_jj, -row.d_tj}}};
      // K = -dR/dq: for u_i, -dR/du_i = +d_l; for u_j, -d_l; for theta, -d_theta.
      for (const auto& [col, off, block] : cols) {
        if (col < 0) continue;
        for (int b = 0; b < 3; ++b) {
          double* v = values + pattern.outer[col + b] + off + row_shift;
          for (int a = 0; a < 3; ++a) v[a] += block(a, b);
        }
      }
      for (int m = 0; m < 6; ++m) out.load.block<3, 1>(row.dof, m) -= row.d_l * (E[m] * l);
    }

    // Stress sensitivities of this contact.
    const Vec3 F_geom = opt.geometric ? F : Vec3::Zero();
    for (int b = 0; b < 3; ++b) {
      const Vec3 e = Vec3::Unit(b);
      const Vec6 by_l = stress_increment(J.F_l * e, l, F_geom, e, V);
      if (dofs.translation[i] >= 0) out.stress_dofs.col(dofs.translation[i] + b) -= by_l;
      if (dofs.translation[j] >= 0) out.stress_dofs.col(dofs.translation[j] + b) += by_l;
      if (dofs.rotation[i] >= 0)
        out.stress_dofs.col(dofs.rotation[i] + b) += stress_increment(J.F_ti * e, l, F_geom, Vec3::Zero(), V);
      if (dofs.rotation[j] >= 0)
        out.stress_dofs.col(dofs.rotation[j] + b) += stress_increment(J.F_tj * e, l, F_geom, Vec3::Zero(), V);
    }
    for (int m = 0; m < 6; ++m) {
      const Vec3 dl = E[m] * l;
      out.stress_strain.col(m) += stress_increment(J.F_l * dl, l, F_geom, dl, V);
    }
  }
  if (opt.geometric) {
    // sigma = -(1/V) sum sym(F (x) l) and dV/V = tr(epsilon): d sigma gains -sigma tr(epsilon).
    Mat3 sigma = Mat3::Zero();
    for (std::size_t c = 0; c < nc; ++c)
      if (opt.contact_active.empty() || opt.contact_active[c])
        sigma -= net.contact_force(c) * net.branch[c].transpose() / V;
    const Vec6 s = voigt_of_symmetric_part(sigma);
    for (int m = 0; m < 3; ++m) out.stress_strain.col(m) -= s;
  }
  // Entries that are exactly zero (e.g. the diagonal of the skew translation-rotation blocks)
  // are not stored, as if assembled entry by entry.
  out.K.prune([](int, int, double v) { return v != 0.0; });
  out.K.makeCompressed();
  out.asymmetry = asymmetry(out.K);
  out.symmetric = out.asymmetry <= 1e-13;
  return out;
}

double asymmetry(const SparseMatrix& K) {
  // Without a transposed copy when K is compressed with sorted rows: K(c, r) is looked up in
  // column r for every stored K(r, c).
  bool sorted = K.isCompressed();
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const double* value = K.valuePtr();
  for (int c = 0; sorted && c < K.outerSize(); ++c) sorted = std::is_sorted(inner + outer[c], inner + outer[c + 1]);
  if (sorted && K.rows() == K.cols()) {
    // Columns are visited in increasing c, so where c sits among column r's rows only moves
    // forward: one cursor per column finds every K(c, r) in O(nnz) in all.
    std::vector<int> cursor(outer, outer + K.outerSize());
    double dmax = 0, kmax = 0;
    for (int c = 0; c < K.outerSize(); ++c)
      for (int k = outer[c]; k < outer[c + 1]; ++k) {
        kmax = std::max(kmax, std::abs(value[k]));
        const int r = inner[k];
        if (r == c) continue;
        int& at = cursor[r];
        while (at < outer[r + 1] && inner[at] < c) ++at;
        const double transposed = at < outer[r + 1] && inner[at] == c ? value[at] : 0.0;
        dmax = std::max(dmax, std::abs(value[k] - transposed));
      }
    return kmax > 0 ? dmax / kmax : 0.0;
  }
  const SparseMatrix Kt = K.transpose();
  const SparseMatrix D = K - Kt;
  double dmax = 0, kmax = 0;
  for (int k = 0; k < D.nonZeros(); ++k) dmax = std::max(dmax, std::abs(D.valuePtr()[k]));
  for (int k = 0; k < K.nonZeros(); ++k) kmax = std::max(kmax, std::abs(K.valuePtr()[k]));
  return kmax > 0 ? dmax / kmax : 0.0;
}

}  // namespace stiff
