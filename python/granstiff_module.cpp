// `import granstiff`: libstiff's contact networks and static solve from Python (pybind11).
// Arrays are copied in and out as NumPy arrays in SI units; errors keep libstiff's messages
// (CheckpointError, a RuntimeError, for bad files; ValueError for bad arguments).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/report.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/transverse_isotropy.hpp"
#include "libstiff/theory/mean_field.hpp"
#include "libstiff/theory/pair_relaxation.hpp"
#include "libstiff/theory/pair_system.hpp"

namespace py = pybind11;

namespace {

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

std::string number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string shape_of(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s << (k ? ", " : "") << a.shape(k);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

// Refuses an array whose shape is not (rows, cols) (cols 0: one-dimensional), naming it.
void expect_shape(const py::array& a, const char* name, py::ssize_t rows, py::ssize_t cols, const char* expected) {
  const bool ok = cols == 0 ? a.ndim() == 1 && a.shape(0) == rows
                            : a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols;
  if (!ok) throw py::value_error(std::string(name) + ": shape " + shape_of(a) + ", expected " + expected);
}

void expect_finite(const Doubles& a, const char* name) {
  const double* p = a.data();
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(p[k])) {
      std::ostringstream s;
      s << name << ": element " << k << " (flat) is " << p[k] << ", must be finite";
      throw py::value_error(s.str());
    }
}

template <int Rows>
py::array_t<double> rows_of(const std::vector<Eigen::Matrix<double, Rows, 1>>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(Rows)});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < v.size(); ++k)
    for (int c = 0; c < Rows; ++c) o(k, c) = v[k](c);
  return out;
}

template <class T>
py::array_t<T> vector_of(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::object json_to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::array_t<double> tensor_array(const stiff::Matrix6& components) {
  const stiff::Tensor4 t = stiff::to_tensor(components);
  py::array_t<double> out({3, 3, 3, 3});
  std::copy(t.begin(), t.end(), out.mutable_data());
  return out;
}

// A 6x6 of components A_(ij)(kl) from a (6, 6) component array or a (3, 3, 3, 3) tensor.
stiff::Matrix6 components_of(const Doubles& a) {
  if (a.ndim() == 4 && a.shape(0) == 3 && a.shape(1) == 3 && a.shape(2) == 3 && a.shape(3) == 3) {
    stiff::Tensor4 t;
    std::copy(a.data(), a.data() + 81, t.begin());
    return stiff::to_components(t);
  }
  expect_shape(a, "A", 6, 6, "(6, 6) components or (3, 3, 3, 3)");
  stiff::Matrix6 m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = a.at(i, j);
  return m;
}

py::dict ti_dict(const stiff::TransverseIsotropy& ti) {
  py::dict d;
  d["A1111"] = ti.A1111;
  d["A3333"] = ti.A3333;
  d["A1122"] = ti.A1122;
  d["A1133"] = ti.A1133;
  d["A3311"] = ti.A3311;
  d["A2323"] = ti.A2323;
  d["A1212"] = ti.A1212;
  d["distance"] = ti.distance;
  d["major_symmetric"] = ti.major_symmetric;
  return d;
}

stiff::ContactNetwork network_from_arrays(const Doubles& positions, const Doubles& radii, const Doubles& cell,
                                          const Ints& pairs, const Ints& shifts, const dem::Material& material,
                                          double mu, const std::optional<Doubles>& tangential_force,
                                          const std::optional<py::array_t<bool>>& sliding) {
  if (positions.ndim() != 2 || positions.shape(1) != 3)
    throw py::value_error("positions: shape " + shape_of(positions) + ", expected (N, 3)");
  const py::ssize_t n = positions.shape(0);
  expect_shape(radii, "radii", n, 0, "(N,) with N = len(positions)");
  expect_shape(cell, "cell", 3, 3, "(3, 3), columns = cell vectors");
  if (pairs.ndim() != 2 || pairs.shape(1) != 2)
    throw py::value_error("pairs: shape " + shape_of(pairs) + ", expected (M, 2)");
  const py::ssize_t m = pairs.shape(0);
  expect_shape(shifts, "shifts", m, 3, "(M, 3) with M = len(pairs)");
  if (tangential_force) expect_shape(*tangential_force, "tangential_force", m, 3, "(M, 3) with M = len(pairs)");
  if (sliding) expect_shape(*sliding, "sliding", m, 0, "(M,) with M = len(pairs)");
  expect_finite(positions, "positions");
  expect_finite(radii, "radii");
  expect_finite(cell, "cell");
  if (tangential_force) expect_finite(*tangential_force, "tangential_force");
  if (!(material.shear_modulus > 0) || !(material.poisson > -1 && material.poisson < 0.5) || !(material.density > 0)) {
    std::ostringstream s;
    s << "material: shear_modulus " << material.shear_modulus << " Pa, poisson " << material.poisson << ", density "
      << material.density << " kg/m^3 (need G > 0, -1 < nu < 0.5, density > 0)";
    throw py::value_error(s.str());
  }
  if (!(mu >= 0) || !std::isfinite(mu)) throw py::value_error("mu: " + number(mu) + ", must be >= 0");

  stiff::ContactNetwork net;
  auto P = positions.unchecked<2>();
  auto R = radii.unchecked<1>();
  auto H = cell.unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) net.cell(i, j) = H(i, j);
  if (!(std::abs(net.cell.determinant()) > 0)) throw py::value_error("cell: singular (determinant 0)");
  net.friction = mu;
  for (py::ssize_t k = 0; k < n; ++k) {
    if (!(R(k) > 0)) {
      std::ostringstream s;
      s << "radii[" << k << "] = " << R(k) << ": must be > 0";
      throw py::value_error(s.str());
    }
    net.position.emplace_back(P(k, 0), P(k, 1), P(k, 2));
    net.radius.push_back(R(k));
    net.id.push_back(k);
  }
  const dem::HertzMindlin law = dem::HertzMindlin::of(material, mu);
  auto I = pairs.unchecked<2>();
  auto S = shifts.unchecked<2>();
  for (py::ssize_t c = 0; c < m; ++c) {
    for (int e = 0; e < 2; ++e)
      if (I(c, e) < 0 || I(c, e) >= n) {
        std::ostringstream s;
        s << "pairs[" << c << "] = (" << I(c, 0) << ", " << I(c, 1) << "): index out of range for " << n
          << " particles";
        throw py::value_error(s.str());
      }
    const auto i = static_cast<std::int32_t>(I(c, 0)), j = static_cast<std::int32_t>(I(c, 1));
    const dem::Int3 shift(static_cast<int>(S(c, 0)), static_cast<int>(S(c, 1)), static_cast<int>(S(c, 2)));
    const dem::Vec3 l = net.position[j] + net.cell * shift.cast<double>() - net.position[i];
    const double overlap = dem::contact_overlap<dem::Real>(net.radius[i], net.radius[j], l.norm());
    const double R_eff = dem::HertzMindlin::effective_radius(net.radius[i], net.radius[j]);
    stiff::ContactSprings springs;
    if (overlap > 0) {
      springs.normal_force = law.normal_force(overlap, R_eff);
      springs.normal_stiffness = law.normal_stiffness(overlap, R_eff);
      springs.tangential_stiffness = mu > 0 ? law.tangential_stiffness(overlap, R_eff) : 0.0;
    }
    if (tangential_force) {
      if (mu == 0)
        throw py::value_error("tangential_force: given with mu = 0 (a frictionless network carries none)");
      auto T = tangential_force->unchecked<2>();
      springs.tangential_force = dem::Vec3(T(c, 0), T(c, 1), T(c, 2));
    }
    if (sliding) springs.sliding = sliding->at(c);
    try {
      stiff::add_contact(net, i, j, shift, springs);
    } catch (const std::invalid_argument& e) {
      std::ostringstream s;
      s << "pairs[" << c << "] = (" << i << ", " << j << "), shift (" << shift.transpose() << "): " << e.what();
      throw py::value_error(s.str());
    }
  }
  return net;
}

stiff::ContactNetwork read_network(const std::string& path, std::optional<double> mu) {
  if (mu && (!(*mu >= 0) || !std::isfinite(*mu)))
    throw py::value_error("mu: " + number(*mu) + ", must be >= 0 (None: the state's own friction)");
  stiff::CheckpointNetwork read = stiff::read_checkpoint_network(path, mu ? *mu : 0.0);
  // read_checkpoint_network takes 0 for "the state's own": an explicit 0 asks for no friction.
  if (mu && *mu == 0.0 && read.checkpoint.state.friction > 0.0) {
    try {
      read.network = stiff::network_from_state(read.checkpoint.state, dem::HertzMindlin::of(read.checkpoint.meta.material, 0.0));
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
  }
  return std::move(read.network);
}

struct Solution {
  stiff::StaticSolveResult result;
  nlohmann::json report;
};

Solution solve(const stiff::ContactNetwork& net, const std::string& contacts, const std::string& direction,
               bool geometric, bool consistent, const std::string& solver, double tolerance, int max_iterations,
               const std::string& preconditioner) {
  stiff::SolveOptions o;
  o.contacts = stiff::parse_contact_mode(contacts);
  o.direction = stiff::parse_direction(direction);
  o.geometric = geometric;
  o.consistent = consistent;
  o.backend = stiff::parse_backend(solver);
  if (!(tolerance >= 1e-16 && tolerance <= 0.5))
    throw py::value_error("tolerance: " + number(tolerance) + ", must be in [1e-16, 0.5]");
  if (max_iterations < 0) throw py::value_error("max_iterations: " + std::to_string(max_iterations) + ", must be >= 0");
  o.iterative.tolerance = tolerance;
  o.iterative.max_iterations = max_iterations;
  o.iterative.preconditioner = stiff::parse_preconditioner(preconditioner);
  if (net.n_contacts() == 0) throw py::value_error("network: holds no touching contact");
  Solution s;
  {
    py::gil_scoped_release release;
    s.result = stiff::static_solve(net, o);
  }
  s.report = stiff::report_json(s.result, "python", 0.0);
  return s;
}

stiff::SolveOptions contact_options(const std::string& contacts, const std::string& direction, bool geometric) {
  stiff::SolveOptions o;
  o.contacts = stiff::parse_contact_mode(contacts);
  o.direction = stiff::parse_direction(direction);
  o.geometric = geometric;
  return o;
}

// The theory's estimates of A (docs/theory.md) on the contact states a solve with the same options
// would assume.
stiff::TheoryEstimate estimate(const stiff::ContactNetwork& net, const std::string& theory, const std::string& contacts,
                               const std::string& direction, bool geometric) {
  const stiff::SolveOptions o = contact_options(contacts, direction, geometric);
  if (theory != "affine" && theory != "pair" && theory != "statistical" && theory != "statistical_isotropic")
    throw py::value_error("theory: '" + theory + "', expected affine, pair, statistical or statistical_isotropic");
  if (net.n_contacts() == 0) throw py::value_error("network: holds no touching contact");
  py::gil_scoped_release release;
  if (theory == "pair") return stiff::network_pair_relaxation(net, o);
  const stiff::PairSystem system = stiff::build_pair_system(net, o);
  if (theory == "affine") return stiff::affine_estimate(system, o);
  stiff::StatisticalOptions statistical;
  statistical.isotropic = theory == "statistical_isotropic";
  return stiff::statistical_estimate(system, o, statistical);
}

}  // namespace

PYBIND11_MODULE(granstiff, m) {
  m.doc() = "granstiff: contact networks of granular packings and their incremental stiffness A_ijkl (SI units)";
  m.attr("__version__") = GRANSTIFF_VERSION;
  py::register_exception<dem::CheckpointError>(m, "CheckpointError", PyExc_RuntimeError);

  py::class_<dem::Material>(m, "Material", "Elastic material of the spheres (SI units)")
      .def(py::init([](double G, double nu, double rho) { return dem::Material{G, nu, rho}; }),
           py::arg("shear_modulus") = 29e9, py::arg("poisson") = 0.2, py::arg("density") = 2500.0)
      .def_readwrite("shear_modulus", &dem::Material::shear_modulus, "G, Pa")
      .def_readwrite("poisson", &dem::Material::poisson, "nu")
      .def_readwrite("density", &dem::Material::density, "kg/m^3")
      .def("__repr__", [](const dem::Material& mat) {
        std::ostringstream s;
        s << "Material(shear_modulus=" << mat.shear_modulus << ", poisson=" << mat.poisson
          << ", density=" << mat.density << ")";
        return s.str();
      });

  py::class_<stiff::ContactNetwork>(m, "Network",
                                    "A contact network: particles, periodic cell and touching contacts (copies)")
      .def_property_readonly("n_particles", &stiff::ContactNetwork::n_particles)
      .def_property_readonly("n_contacts", &stiff::ContactNetwork::n_contacts)
      .def_property_readonly("volume", &stiff::ContactNetwork::volume, "cell volume, m^3")
      .def_readonly("friction", &stiff::ContactNetwork::friction, "mu of the Coulomb cap")
      .def_readonly("cell", &stiff::ContactNetwork::cell, "H, columns = cell vectors, m")
      .def_property_readonly("positions", [](const stiff::ContactNetwork& n) { return rows_of(n.position); },
                             "(N, 3) Cartesian positions, m")
      .def_property_readonly("radii", [](const stiff::ContactNetwork& n) { return vector_of(n.radius); }, "m")
      .def_property_readonly("ids", [](const stiff::ContactNetwork& n) { return vector_of(n.id); })
      .def_property_readonly("pairs",
                             [](const stiff::ContactNetwork& n) {
                               py::array_t<std::int32_t> out({static_cast<py::ssize_t>(n.n_contacts()), py::ssize_t{2}});
                               auto o = out.mutable_unchecked<2>();
                               for (std::size_t c = 0; c < n.n_contacts(); ++c) o(c, 0) = n.first[c], o(c, 1) = n.second[c];
                               return out;
                             },
                             "(M, 2): F is exerted by particle [c, 0] on particle [c, 1]")
      .def_property_readonly("shifts",
                             [](const stiff::ContactNetwork& n) {
                               py::array_t<std::int32_t> out({static_cast<py::ssize_t>(n.n_contacts()), py::ssize_t{3}});
                               auto o = out.mutable_unchecked<2>();
                               for (std::size_t c = 0; c < n.n_contacts(); ++c)
                                 for (int e = 0; e < 3; ++e) o(c, e) = n.shift[c](e);
                               return out;
                             },
                             "(M, 3) periodic image of the second particle: l = x_j + H shift - x_i")
      .def_property_readonly("branch", [](const stiff::ContactNetwork& n) { return rows_of(n.branch); }, "(M, 3), m")
      .def_property_readonly("normal", [](const stiff::ContactNetwork& n) { return rows_of(n.normal); })
      .def_property_readonly("overlap", [](const stiff::ContactNetwork& n) { return vector_of(n.overlap); }, "m")
      .def_property_readonly("normal_force", [](const stiff::ContactNetwork& n) { return vector_of(n.normal_force); },
                             "f_N > 0 in compression, N")
      .def_property_readonly("tangential_force",
                             [](const stiff::ContactNetwork& n) { return rows_of(n.tangential_force); }, "(M, 3), N")
      .def_property_readonly("normal_stiffness",
                             [](const stiff::ContactNetwork& n) { return vector_of(n.normal_stiffness); }, "K_N, N/m")
      .def_property_readonly("tangential_stiffness",
                             [](const stiff::ContactNetwork& n) { return vector_of(n.tangential_stiffness); }, "K_T, N/m")
      .def_property_readonly("sliding",
                             [](const stiff::ContactNetwork& n) {
                               py::array_t<bool> out(static_cast<py::ssize_t>(n.n_contacts()));
                               for (std::size_t c = 0; c < n.n_contacts(); ++c) out.mutable_at(c) = n.sliding[c] != 0;
                               return out;
                             },
                             "at the Coulomb cap")
      .def("stress", &stiff::ContactNetwork::stress, "Love-Weber stress, tension positive, Pa")
      .def(
          "mark_sliding_at_cap",
          [](stiff::ContactNetwork& n, double tol) {
            const stiff::CapCount c = stiff::mark_sliding_at_cap(n, tol);
            return py::make_tuple(c.flagged, c.marked);
          },
          py::arg("cap_tolerance"),
          "Marks every contact with |f_T| >= (1 - cap_tolerance) mu f_N sliding; returns (flagged before, marked after)")
      .def("__repr__", [](const stiff::ContactNetwork& n) {
        return "<granstiff.Network: " + std::to_string(n.n_particles()) + " particles, " +
               std::to_string(n.n_contacts()) + " contacts>";
      });

  py::class_<Solution>(m, "Solution", "The result of a static solve")
      .def_property_readonly("A", [](const Solution& s) { return tensor_array(s.result.A); },
                             "(3, 3, 3, 3): d sigma_ij = A_ijkl d eps_kl, Pa")
      .def_property_readonly("A_mandel", [](const Solution& s) { return stiff::to_mandel(s.result.A); },
                             "(6, 6) Mandel form (order 11 22 33 23 13 12, sqrt(2) on shear rows and columns), Pa")
      .def_property_readonly("A_components", [](const Solution& s) { return s.result.A; },
                             "(6, 6) components A_(ij)(kl) without weights, Pa")
      .def_property_readonly("A_affine", [](const Solution& s) { return tensor_array(s.result.A_affine); },
                             "(3, 3, 3, 3): every particle following the strain, Pa")
      .def_property_readonly("major_symmetry_defect",
                             [](const Solution& s) { return stiff::major_symmetry_defect(s.result.A); },
                             "||A_ijkl - A_klij|| / ||A||")
      .def_property_readonly(
          "ti",
          [](const Solution& s) {
            return ti_dict(stiff::closest_transversely_isotropic(
                s.result.A, stiff::major_symmetry_defect(s.result.A) < 1e-10));
          },
          "closest transversely isotropic constants about axis 3, Pa (five with major symmetry, else six)")
      .def_property_readonly("stress", [](const Solution& s) { return s.result.stress; }, "Pa")
      .def_property_readonly("pressure", [](const Solution& s) { return s.result.pressure; }, "Pa")
      .def_property_readonly("n_sliding", [](const Solution& s) { return s.result.n_sliding; })
      .def_property_readonly("n_rattlers", [](const Solution& s) { return s.result.n_rattlers; })
      .def_property_readonly("defined", [](const Solution& s) { return s.result.defined; },
                             "False: the load excites a floppy mode and A is not determined")
      .def_property_readonly("warnings", [](const Solution& s) { return s.result.warnings; })
      .def_property_readonly("report", [](const Solution& s) { return json_to_python(s.report); },
                             "the report `granstiff solve --json` prints, as a dict");

  py::class_<stiff::TheoryEstimate>(m, "Estimate", "A theoretical estimate of A (docs/theory.md)")
      .def_readonly("name", &stiff::TheoryEstimate::name)
      .def_property_readonly("A", [](const stiff::TheoryEstimate& e) { return tensor_array(e.A); }, "(3, 3, 3, 3), Pa")
      .def_property_readonly("A_mandel", [](const stiff::TheoryEstimate& e) { return stiff::to_mandel(e.A); },
                             "(6, 6) Mandel form, Pa")
      .def_property_readonly("A_affine", [](const stiff::TheoryEstimate& e) { return tensor_array(e.A_affine); },
                             "its affine part, (3, 3, 3, 3), Pa")
      .def_property_readonly("major_symmetry_defect", [](const stiff::TheoryEstimate& e) { return e.symmetry.defect; })
      .def_property_readonly("affine_defect", [](const stiff::TheoryEstimate& e) { return e.symmetry.affine_defect; })
      .def_property_readonly("fluctuation_defect",
                             [](const stiff::TheoryEstimate& e) { return e.symmetry.fluctuation_defect; })
      .def_property_readonly("floor", [](const stiff::TheoryEstimate& e) { return e.symmetry.floor; },
                             "the estimator's defect with every contact sticking (NaN: not computed)")
      .def_property_readonly("ti", [](const stiff::TheoryEstimate& e) { return ti_dict(e.symmetry.ti); },
                             "closest transversely isotropic constants (six), Pa")
      .def_property_readonly("inadmissible_fraction",
                             [](const stiff::TheoryEstimate& e) { return e.admissibility.inadmissible_fraction; },
                             "of the contacts assumed sliding and the six columns, those that would stick")
      .def_readonly("seconds", &stiff::TheoryEstimate::seconds);

  m.def("read_network", &read_network, py::arg("path"), py::arg("mu") = py::none(),
        "The contact network of a checkpoint; Hertz-Mindlin of its material at friction mu (None: the state's own). "
        "`granstiff solve --contacts frozen` reads a frictionless state at mu = 1.");
  m.def("network_from_arrays", &network_from_arrays, py::arg("positions"), py::arg("radii"), py::arg("cell"),
        py::arg("pairs"), py::arg("shifts"), py::arg("material") = dem::Material{}, py::arg("mu") = 0.0,
        py::arg("tangential_force") = py::none(), py::arg("sliding") = py::none(),
        "A network from arrays: positions (N, 3) Cartesian, radii (N,), cell H (3, 3) with the cell vectors as "
        "columns, pairs (M, 2), shifts (M, 3) (l = x_j + H shift - x_i), optional tangential_force (M, 3) (the force "
        "pair[c, 0] exerts on pair[c, 1], perpendicular to the normal) and sliding (M,). f_N, K_N and K_T follow "
        "from Hertz-Mindlin of the material at friction mu; every pair must overlap.");
  m.def("solve", &solve, py::arg("network"), py::arg("contacts") = "frozen", py::arg("direction") = "loading",
        py::arg("geometric") = true, py::arg("consistent") = false, py::arg("solver") = "auto",
        py::arg("tolerance") = 1e-8, py::arg("max_iterations") = 0, py::arg("preconditioner") = "auto",
        "The static solve (as `granstiff solve`): contacts frozen|sliding, direction loading|unloading, geometric: "
        "the prestress terms; solver auto|cholmod|mumps|umfpack|eigen (exact) or iterative|cg|bicgstab|gmres "
        "(to `tolerance`).");
  m.def("estimate", &estimate, py::arg("network"), py::arg("theory") = "pair", py::arg("contacts") = "frozen",
        py::arg("direction") = "loading", py::arg("geometric") = true,
        "A theoretical estimate of A: affine (nothing relaxes), pair (network pair relaxation), statistical or "
        "statistical_isotropic (the statistical pair theory), on the contact states `solve` would assume.");
  m.def("to_mandel", [](const Doubles& A) { return stiff::to_mandel(components_of(A)); }, py::arg("A"),
        "Mandel (6, 6) of a (3, 3, 3, 3) tensor or of (6, 6) components");
  m.def("major_symmetry_defect", [](const Doubles& A) { return stiff::major_symmetry_defect(components_of(A)); },
        py::arg("A"), "||A_ijkl - A_klij|| / ||A|| of a (3, 3, 3, 3) tensor or (6, 6) components");
  m.def(
      "transverse_isotropy",
      [](const Doubles& A, bool major_symmetric) {
        return ti_dict(stiff::closest_transversely_isotropic(components_of(A), major_symmetric));
      },
      py::arg("A"), py::arg("major_symmetric") = false,
      "closest transversely isotropic constants about axis 3 of a (3, 3, 3, 3) tensor or (6, 6) components");
}
