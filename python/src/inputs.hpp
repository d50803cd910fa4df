#pragma once
// What the Python functions take: networks (a Mesh, a file, or vertex and triangle arrays), the
// parameters of Eq. 1 as keywords, mesh units and the stopping rule.
#include <map>
#include <string>
#include <variant>

#include "base/error.hpp"
#include "convert.hpp"
#include "core/energy.hpp"
#include "mesh/surface.hpp"
#include "studies/mesh_units.hpp"
#include "studies/network.hpp"
#include "studies/parameter_settings.hpp"
#include "studies/relax.hpp"
#include "studies/scene.hpp"

namespace erythro::python {

// Scene key -> value, as the scene file's [parameters] table ("k_bend" -> 300.0, "link_law" ->
// "fene", "preset" -> "deflation"): the keywords, resolved by studies::resolve_parameters
// (studies/parameter_settings.hpp), the program's own table.
using studies::ParameterOverrides;
using studies::resolve_parameters;

// Python keywords as overrides: numbers (not bools), strings and paths; throws erythro::Error
// for any other type, naming the key.
ParameterOverrides to_overrides(const py::dict& keywords);

// The parameter table (studies::parameter_keys()), one dict per key.
py::list parameter_keys();

// erythro.Parameters: the overrides it was made from (what later keywords add to) and their
// resolution.
struct PyParameters {
  ParameterOverrides overrides;
  core::Parameters resolved;
};

// A `parameters=` argument (None, or an erythro.Parameters) with keyword overrides on top.
ParameterOverrides merge_overrides(const py::handle& parameters, const py::dict& keywords);

// The unit keywords of every function that reads a mesh file (studies/mesh_units.hpp).
studies::MeshUnits mesh_units(const py::dict& options);

// A network and where it came from: its surface, reference geometry and loads, as
// studies::read_network gives them for a file.
struct Input {
  studies::NetworkInput network;
  std::string source = "mesh", reference_source;  // file names, for messages
};
// `mesh`: an erythro.Mesh, a path, or a (vertices, triangles) pair; `reference`: None (the
// mesh itself), a Mesh, a path or an (N, 3) array. (Not `reference`: that is the parameter
// choosing the global or per-link reference.)
Input read_input(const py::handle& mesh, const py::handle& reference, double tweezers_force,
                 const studies::MeshUnits& units);
mesh::Surface to_surface(const py::handle& mesh, const studies::MeshUnits& units = {});

// An option that the Python wrapper always passes; a value of the wrong type throws
// erythro::Error naming the key.
template <class T>
T option(const py::dict& options, const char* key) {
  try {
    return options[key].cast<T>();
  } catch (const py::cast_error&) {
    throw Error(std::string(key) +
                ": a value of the wrong type: " + std::string(py::str(options[key])));
  }
}
// ... or None.
template <class T>
std::optional<T> optional_option(const py::dict& options, const char* key) {
  if (!options.contains(key) || options[key].is_none()) return std::nullopt;
  return option<T>(options, key);
}

}  // namespace erythro::python
