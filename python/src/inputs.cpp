#include "inputs.hpp"

#include <pybind11/stl.h>

#include <cstdio>

#include "base/error.hpp"
#include "mesh/io.hpp"

namespace erythro::python {

ParameterOverrides to_overrides(const py::dict& keywords) {
  ParameterOverrides o;
  for (const auto& [k, v] : keywords) {
    const std::string key = py::str(k);
    if (py::isinstance<py::bool_>(v) || v.is_none())
      throw Error("parameter " + key + ": expected a number or a string, got " +
                  std::string(py::str(v)));
    if (py::isinstance<py::str>(v))
      o[key] = v.cast<std::string>();
    else if (const auto path = as_path(v))
      o[key] = *path;
    else {
      try {
        o[key] = v.cast<double>();
      } catch (const py::cast_error&) {
        throw Error("parameter " + key + ": expected a number or a string, got " +
                    std::string(py::str(v)));
      }
    }
  }
  return o;
}

py::list parameter_keys() {
  using Kind = studies::ParameterKey::Kind;
  py::list keys;
  for (const studies::ParameterKey& k : studies::parameter_keys()) {
    py::dict d;
    d["key"] = k.key;
    d["symbol"] = k.symbol;
    d["meaning"] = k.meaning;
    d["unit"] = k.unit;
    d["kind"] = k.kind == Kind::number    ? "number"
                : k.kind == Kind::integer ? "integer"
                : k.kind == Kind::name    ? "name"
                                          : "file";
    d["network_only"] = k.network_only;
    d["choices"] = k.choices;
    d["help"] = k.help();
    keys.append(d);
  }
  return keys;
}

ParameterOverrides merge_overrides(const py::handle& parameters, const py::dict& keywords) {
  ParameterOverrides o;
  if (!parameters.is_none()) o = parameters.cast<const PyParameters&>().overrides;
  for (auto& [k, v] : to_overrides(keywords)) o[k] = v;
  return o;
}

studies::MeshUnits mesh_units(const py::dict& options) {
  studies::MeshUnits u;
  u.unit = optional_option<std::string>(options, "mesh_units");
  u.scale_to_area_um2 = optional_option<double>(options, "scale_to_area_um2");
  u.skip_scale_check = optional_option<bool>(options, "skip_scale_check").value_or(false);
  u.validate("mesh units");
  return u;
}

mesh::Surface to_surface(const py::handle& mesh, const studies::MeshUnits& units) {
  if (py::isinstance<mesh::Surface>(mesh)) return mesh.cast<mesh::Surface>();
  if (const auto path = as_path(mesh)) return studies::read_scaled(*path, units);
  if (py::isinstance<py::tuple>(mesh) || py::isinstance<py::list>(mesh)) {
    const py::sequence pair = py::reinterpret_borrow<py::sequence>(mesh);
    if (pair.size() == 2)
      return mesh::make_surface(to_points(pair[0], "vertices"), to_triangles(pair[1], "triangles"),
                                "mesh");
  }
  throw Error("expected an erythro.Mesh, a mesh file's path or a (vertices, triangles) pair, got " +
              std::string(py::str(py::type::of(mesh))));
}

Input read_input(const py::handle& mesh, const py::handle& reference, double tweezers_force,
                 const studies::MeshUnits& units) {
  Input in;
  const std::optional<std::string> path = as_path(mesh);
  const std::optional<std::string> reference_path = as_path(reference);
  if (path && (reference.is_none() || reference_path)) {
    // Files: exactly what the program reads (both scaled by the mesh's factor).
    in.network = studies::read_network(*path, reference_path.value_or(""), tweezers_force, units);
    in.source = *path;
    in.reference_source = reference_path.value_or("");
    return in;
  }
  in.network.surface = to_surface(mesh, units);
  if (path) in.source = *path;
  const mesh::Surface& s = in.network.surface;
  in.network.reference = s.x;
  if (reference_path) {
    const mesh::Surface r = studies::read_scaled(*reference_path, units);
    if (r.topology.triangles() != s.topology.triangles())
      throw Error(*reference_path + ": the reference mesh must have the same triangles as " +
                  in.source);
    in.network.reference = r.x;
    in.reference_source = *reference_path;
  } else if (py::isinstance<mesh::Surface>(reference)) {
    const auto& r = reference.cast<const mesh::Surface&>();
    if (r.topology.triangles() != s.topology.triangles())
      throw Error("reference: the reference mesh must have the same triangles as the mesh");
    in.network.reference = r.x;
  } else if (!reference.is_none()) {
    in.network.reference = to_points(reference, "reference", s.topology.num_vertices());
  }
  if (tweezers_force != 0) in.network.loads = core::tweezers_loads(s.x, tweezers_force);
  return in;
}

}  // namespace erythro::python
