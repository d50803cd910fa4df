// The `_erythro` extension: errors, meshes, networks and parameters here; the energy and the
// studies in energy.cpp and studies.cpp. python/erythro/__init__.py wraps it (docs/python.md).
#include <pybind11/stl.h>

#include <csignal>
#include <mutex>

#include "base/error.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "inputs.hpp"
#include "mesh/io.hpp"
#include "studies/interrupt.hpp"
#include "studies/network.hpp"

namespace erythro::python {

namespace {
// Calls from several Python threads at once share the handlers: the first installs them, the
// last puts Python's back.
std::mutex g_interrupt_mutex;
int g_interrupt_depth = 0;
struct sigaction g_python_int {
}, g_python_term{};
}  // namespace

InterruptScope::InterruptScope() {
  const std::lock_guard lock(g_interrupt_mutex);
  if (g_interrupt_depth++ > 0) return;
  sigaction(SIGINT, nullptr, &g_python_int);
  sigaction(SIGTERM, nullptr, &g_python_term);
  studies::clear_interrupts();
  studies::catch_interrupts();
}

InterruptScope::~InterruptScope() {
  const std::lock_guard lock(g_interrupt_mutex);
  if (--g_interrupt_depth > 0) return;
  sigaction(SIGINT, &g_python_int, nullptr);
  sigaction(SIGTERM, &g_python_term, nullptr);
  studies::clear_interrupts();
}

bool InterruptScope::stopped() const {
  return studies::interrupted();
}

void raise_keyboard_interrupt(const char* what) {
  PyErr_SetString(PyExc_KeyboardInterrupt, what);
  throw py::error_already_set();
}

namespace {

void bind_mesh(py::module_& m) {
  py::class_<mesh::Surface>(
      m, "Mesh", R"(A closed triangulated network: vertices (N, 3) in nm and triangles (M, 3),
counter-clockwise seen from outside. Mesh(vertices, triangles) validates both (closed, oriented,
connected manifold; no zero-area triangle; outward orientation) and raises erythro.Error
naming the offending face, edge or vertex.)")
      .def(py::init([](const py::handle& vertices, const py::handle& triangles) {
             return mesh::make_surface(to_points(vertices, "vertices"),
                                       to_triangles(triangles, "triangles"), "mesh");
           }),
           py::arg("vertices"), py::arg("triangles"))
      .def_property_readonly(
          "vertices", [](const mesh::Surface& s) { return from_points(s.x); },
          "(N, 3) float64 array of vertex positions (nm); a copy")
      .def_property_readonly(
          "triangles",
          [](const mesh::Surface& s) { return from_triangles(s.topology.triangles()); },
          "(M, 3) int32 array of vertex indices, counter-clockwise from outside (each rotated "
          "so its smallest index leads, sorted); a copy")
      .def_property_readonly(
          "links", [](const mesh::Surface& s) { return from_links(s.topology.links()); },
          "(L, 2) int32 array of the links (spectrin tetramers), a < b")
      .def_property_readonly("num_vertices",
                             [](const mesh::Surface& s) { return s.topology.num_vertices(); })
      .def_property_readonly("num_links",
                             [](const mesh::Surface& s) { return s.topology.num_links(); })
      .def_property_readonly("num_triangles",
                             [](const mesh::Surface& s) { return s.topology.num_triangles(); })
      .def_property_readonly(
          "area_nm2", [](const mesh::Surface& s) { return mesh::total_area(s.topology, s.x); },
          "total area (nm^2)")
      .def_property_readonly(
          "volume_nm3",
          [](const mesh::Surface& s) { return mesh::enclosed_volume(s.topology, s.x); },
          "enclosed volume (nm^3)")
      .def_property_readonly(
          "mean_link_nm", [](const mesh::Surface& s) { return studies::mean_link_length(s); },
          "mean link length (nm)")
      .def(
          "with_vertices",
          [](const mesh::Surface& s, const py::handle& vertices) {
            mesh::Surface out{s.topology,
                              to_points(vertices, "vertices", s.topology.num_vertices())};
            mesh::validate_geometry(out.topology, out.x, "mesh");
            return out;
          },
          py::arg("vertices"), "The same triangles at new (N, 3) positions (nm), validated.")
      .def(
          "write",
          [](const mesh::Surface& s, const std::string& path) { mesh::write_surface(path, s); },
          py::arg("path"),
          "Writes the mesh, in nm, in the format of the path's extension: .off, .ply, .obj, "
          ".stl, .vtk or .vtp (atomically).")
      .def("__repr__", [](const mesh::Surface& s) {
        return "<erythro.Mesh: " + std::to_string(s.topology.num_vertices()) + " vertices, " +
               std::to_string(s.topology.num_triangles()) + " triangles>";
      });

  m.def(
      "_read_mesh",
      [](const std::string& path, const py::dict& options) {
        return studies::read_scaled(path, mesh_units(options));
      },
      py::arg("path"), py::arg("options"));
  m.def("paper_network", &studies::paper_network, py::arg("seed") = 1,
        "The paper's starting network on the Eq. 14 sphere (R = 3.27 um): the level-6 "
        "icosahedron network with 12,289 vertices deleted at random (seeded) and the rest "
        "retriangulated: 28,673 vertices.");
  m.def("sphere_network", &studies::sphere_network, py::arg("level"), py::arg("vertices"),
        py::arg("seed") = 1,
        "The paper's construction at any size: the level-`level` icosahedron network on the "
        "Eq. 14 sphere decimated at random to `vertices` vertices.");
  m.def(
      "make_network",
      [](int level, int vertices, uint64_t seed, const std::string& shape) {
        studies::NetworkSpec spec;
        spec.level = level, spec.vertices = vertices, spec.seed = seed, spec.shape = shape;
        if (shape != "sphere" && shape != "biconcave")
          throw Error("shape must be \"sphere\" or \"biconcave\", not \"" + shape + "\"");
        if (level < 1 || level > 8) throw Error("level must be 1 to 8");
        return studies::make_network(spec).surface;
      },
      py::arg("level") = 6, py::arg("vertices") = 28673, py::arg("seed") = 1,
      py::arg("shape") = "biconcave",
      "A study's start network: sphere_network(level, vertices, seed), left on the sphere or "
      "mapped by equal areas onto the biconcave Eq. 14 surface.");
}

void bind_parameters(py::module_& m) {
  m.def("parameter_keys", &parameter_keys,
        "The keywords of Eq. 1's parameters (the scene's [parameters] keys): a list of dicts "
        "with the key and its meaning and unit.");
  py::class_<PyParameters>(m, "Parameters",
                           R"(The parameters of Eq. 1. Keywords are the keys of a scene file's
[parameters] table (erythro.parameter_keys() lists them with units): e.g.
Parameters(preset="tweezers", k_bend=300, link_law="fene"). The preset (the paper's
"tweezers" set of Fig. 6, or "deflation", Fig. 5) is applied first, then every keyword.
Validated: an unknown key or an out-of-range value raises erythro.Error.)")
      .def(py::init([](const py::kwargs& keywords) {
        PyParameters p;
        p.overrides = to_overrides(keywords);
        p.resolved = resolve_parameters(studies::Scene(), p.overrides);
        return p;
      }))
      .def(
          "to_dict", [](const PyParameters& p) { return to_python(studies::to_json(p.resolved)); },
          "The resolved parameters, as the program's JSON outputs record them (units in the "
          "key names).")
      .def_property_readonly(
          "keywords",
          [](const PyParameters& p) {
            py::dict d;
            for (const auto& [k, v] : p.overrides)
              std::visit([&](const auto& value) { d[py::str(k)] = value; }, v);
            return d;
          },
          "The keywords given (what later keywords are applied over).")
      .def("__repr__", [](const PyParameters& p) {
        return "erythro.Parameters(" + studies::to_json(p.resolved).dump() + ")";
      });
}

}  // namespace

}  // namespace erythro::python

PYBIND11_MODULE(_erythro, m) {
  using namespace erythro::python;
  m.doc() = "erythro: the red blood cell's spectrin network (Li, Dao, Lim & Suresh 2005)";
  // erythro::Error carries the program's messages (file, line, parameter); a ValueError, as
  // every one of them is about an input.
  py::register_exception<erythro::Error>(m, "Error", PyExc_ValueError);
  bind_mesh(m);
  bind_parameters(m);
  bind_energy(m);
  bind_studies(m);
}
