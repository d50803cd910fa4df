// erythro.Energy (Eq. 1 on a network: value, gradient, Hessian, terms) and erythro.energy(),
// the `erythro energy` report.
#include <pybind11/stl.h>

#include <memory>
#include <mutex>

#include "base/error.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "inputs.hpp"
#include "studies/report.hpp"

namespace erythro::python {

namespace {

// A network's energy, owning what core::Energy references (the topology) and the start.
class PyEnergy {
 public:
  PyEnergy(const py::handle& mesh, const py::dict& options, const py::dict& parameters) {
    const studies::MeshUnits units = mesh_units(options);
    in_ = std::make_unique<Input>(read_input(mesh, options["reference_mesh"],
                                             option<double>(options, "tweezers_force"), units));
    const studies::NetworkInput& n = in_->network;
    core::Parameters p =
        resolve_parameters(studies::Scene(), merge_overrides(options["parameters"], parameters));
    const bool coarse_grain = option<bool>(options, "coarse_grain");
    if (coarse_grain) p = p.coarse_grained(studies::mean_link_length(n.surface));
    studies::check_input_scale(n.surface.topology, n.surface.x, n.reference, in_->source,
                               in_->reference_source, p, coarse_grain, units);
    energy_ = std::make_unique<core::Energy>(n.surface.topology, p, n.reference, n.loads);
    units_ = units.to_json();
  }

  const core::Energy& energy() const { return *energy_; }
  const mesh::Surface& surface() const { return in_->network.surface; }
  const Input& input() const { return *in_; }
  const nlohmann::json& units_json() const { return units_; }
  int n() const { return surface().topology.num_vertices(); }

  // Positions from Python, or the mesh's own for None.
  mesh::Points positions(const py::handle& x) const {
    return x.is_none() ? surface().x : to_points(x, "x", n());
  }

  core::EnergyTerms evaluate(const mesh::Points& x, mesh::Points* gradient) const {
    py::gil_scoped_release release;
    const std::lock_guard lock(mutex_);  // core::Energy::evaluate is not reentrant
    return energy_->evaluate(x, gradient);
  }

  // Throws erythro::Error naming the offending element if x is outside the energy's domain.
  void require_feasible(const mesh::Points& x, const core::EnergyTerms& e) const {
    if (!e.feasible)
      throw Error("x is outside the energy's domain: " + core::describe_infeasibility(*energy_, x));
  }

  core::Hessian hessian(const mesh::Points& x, core::HessianKind kind) const {
    core::Hessian H;
    bool ok;
    {
      py::gil_scoped_release release;
      const std::lock_guard lock(mutex_);
      ok = energy_->hessian(x, H, kind);
    }
    if (!ok)
      throw Error("x is outside the energy's domain: " + core::describe_infeasibility(*energy_, x));
    return H;
  }

 private:
  std::unique_ptr<Input> in_;  // before energy_, which references its topology
  std::unique_ptr<core::Energy> energy_;
  nlohmann::json units_;
  mutable std::mutex mutex_;
};

core::HessianKind hessian_kind(const std::string& kind) {
  if (kind == "exact") return core::HessianKind::exact;
  if (kind == "convex") return core::HessianKind::convex;
  throw Error("hessian kind must be \"exact\" or \"convex\", not \"" + kind + "\"");
}

// The sparse part S of H with both triangles (core::Hessian keeps the upper one).
Eigen::SparseMatrix<double, Eigen::RowMajor> full_sparse(const core::Hessian& H) {
  Eigen::SparseMatrix<double, Eigen::RowMajor> S = H.sparse.selfadjointView<Eigen::Upper>();
  S.makeCompressed();
  return S;
}

// The full H = S + U C U^T as a CSR matrix. The low-rank part of the global terms (area and
// volume constraints, the Eq. 15 normalization) couples every coordinate with every other, so
// H is dense when they are on: refused beyond kMaxDenseEntries, where hessian_parts() serves.
constexpr double kMaxDenseEntries = 4e7;
py::object full_hessian(const core::Hessian& H) {
  Eigen::SparseMatrix<double, Eigen::RowMajor> S = full_sparse(H);
  if (H.U.cols() > 0) {
    const double n = static_cast<double>(S.rows());
    if (n * n > kMaxDenseEntries)
      throw Error("hessian: the global terms make the " + std::to_string(S.rows()) + " x " +
                  std::to_string(S.rows()) +
                  " Hessian dense, too large to form; use hessian_parts() (S, U, C with H = S + U "
                  "C U^T)");
    Eigen::MatrixXd D = Eigen::MatrixXd(S) + H.U * H.C * H.U.transpose();
    S = D.sparseView(1.0, 0.0);  // keeps every nonzero
    S.makeCompressed();
  }
  return to_scipy_csr(S);
}

py::array_t<double> to_numpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

}  // namespace

void bind_energy(py::module_& m) {
  py::class_<PyEnergy>(m, "_Energy")
      .def(py::init<const py::handle&, const py::dict&, const py::dict&>(), py::arg("mesh"),
           py::arg("options"), py::arg("parameters"))
      .def(
          "value",
          [](const PyEnergy& e, const py::handle& x) {
            return e.evaluate(e.positions(x), nullptr).total();
          },
          py::arg("x") = py::none())
      .def(
          "terms",
          [](const PyEnergy& e, const py::handle& x) {
            return to_python(studies::energy_json(e.evaluate(e.positions(x), nullptr)));
          },
          py::arg("x") = py::none())
      .def(
          "gradient",
          [](const PyEnergy& e, const py::handle& x) {
            const mesh::Points p = e.positions(x);
            mesh::Points g;
            e.require_feasible(p, e.evaluate(p, &g));
            return from_points(g);
          },
          py::arg("x") = py::none())
      .def(
          "hessian",
          [](const PyEnergy& e, const py::handle& x, const std::string& kind) {
            return full_hessian(e.hessian(e.positions(x), hessian_kind(kind)));
          },
          py::arg("x") = py::none(), py::arg("kind") = "exact")
      .def(
          "hessian_parts",
          [](const PyEnergy& e, const py::handle& x, const std::string& kind) {
            const core::Hessian H = e.hessian(e.positions(x), hessian_kind(kind));
            return py::make_tuple(to_scipy_csr(full_sparse(H)), to_numpy(H.U), to_numpy(H.C));
          },
          py::arg("x") = py::none(), py::arg("kind") = "exact")
      .def(
          "feasible",
          [](const PyEnergy& e, const py::handle& x) {
            return e.evaluate(e.positions(x), nullptr).feasible;
          },
          py::arg("x") = py::none())
      .def(
          "report",
          [](const PyEnergy& e, const py::handle& x) {
            const mesh::Points p = e.positions(x);
            nlohmann::json j;
            {
              py::gil_scoped_release release;
              j = studies::energy_report(e.energy(), p);
            }
            if (!e.input().source.empty() && e.input().source != "mesh")
              j["mesh"] = e.input().source;
            j.update(e.units_json());
            return to_python(j);
          },
          py::arg("x") = py::none())
      .def_property_readonly("mesh", [](const PyEnergy& e) { return e.surface(); })
      .def_property_readonly("vertices",
                             [](const PyEnergy& e) { return from_points(e.surface().x); })
      .def_property_readonly(
          "reference", [](const PyEnergy& e) { return from_points(e.input().network.reference); })
      .def_property_readonly("num_vertices", &PyEnergy::n)
      .def_property_readonly(
          "parameters",
          [](const PyEnergy& e) { return to_python(studies::to_json(e.energy().parameters())); })
      .def_property_readonly("area_desired_nm2",
                             [](const PyEnergy& e) { return e.energy().area_desired(); })
      .def_property_readonly("volume_desired_nm3",
                             [](const PyEnergy& e) { return e.energy().volume_desired(); })
      .def_property_readonly("active_terms",
                             [](const PyEnergy& e) {
                               std::vector<std::string> t;
                               for (int k = 0; k < core::kNumTerms; ++k)
                                 if (e.energy().active(static_cast<core::Term>(k)))
                                   t.emplace_back(core::to_string(static_cast<core::Term>(k)));
                               return t;
                             })
      .def_property_readonly("loads", [](const PyEnergy& e) {
        const auto& loads = e.energy().loads();
        py::array_t<int> vertex(static_cast<py::ssize_t>(loads.size()));
        mesh::Points f(3, loads.size());
        for (size_t i = 0; i < loads.size(); ++i) {
          vertex.mutable_at(i) = loads[i].vertex;
          f.col(i) = loads[i].force;
        }
        return py::make_tuple(vertex, from_points(f));
      });
}

}  // namespace erythro::python
