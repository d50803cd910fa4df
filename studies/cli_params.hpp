#pragma once
// Command-line flags for the parameters of Eq. 1, named after the paper's symbols, shared by
// every subcommand. A preset (the paper's tweezers or deflation set) is applied first; each
// flag given explicitly then overrides it.
#include <CLI/CLI.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/parameters.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/scene.hpp"

namespace erythro::studies {

class ParameterFlags {
 public:
  // `default_preset`: the preset when neither --preset nor the scene names one.
  explicit ParameterFlags(std::string default_preset = "tweezers")
      : default_preset_(std::move(default_preset)) {}
  // Which flags a command takes: the moduli of the flat lattice depend only on the in-plane and
  // bending parameters; commands that evaluate a closed network take all of them.
  enum class Scope { lattice, network };
  // Registers --preset, --L0, --lmax-ratio, --p, --q, --k-bend, --theta0, --scale-wlc,
  // --scale-plaquette, --scale-bending, --scale-inplane, --link-law, --link-table, --fene-k and
  // --hardening-*; with Scope::network also
  // --k-surface, --k-volume, --area, --volume, --scale-surface, --scale-volume, --bending and
  // --reference.
  void add_to(CLI::App& app, Scope scope = Scope::network);
  // The preset with every explicitly given flag applied, and the scene's [parameters] keys
  // (named as the flags: --k-bend is parameters.k_bend) for the flags not given; validated
  // (throws erythro::Error).
  core::Parameters resolve(const Scene& scene = Scene()) const;
  // The scene key of a flag: "--k-bend" -> "parameters.k_bend".
  static std::string scene_key(const std::string& flag);
  // Whether the flag (e.g. "--reference") was given on the command line.
  bool given(const std::string& flag) const;

 private:
  std::string default_preset_, preset_, bending_, reference_, link_law_, link_table_;
  std::map<std::string, double> values_;
  std::map<std::string, CLI::Option*> options_;
};

nlohmann::json to_json(const core::Parameters& p);

// The length unit of the network files a command reads, and the scale check
// (studies/mesh_units.hpp): --mesh-units nm|um|m, --scale-to-area A_um2 and
// --skip-scale-check, for every command that reads a mesh. Given flags override the scene's keys.
class MeshUnitFlags {
 public:
  void add_to(CLI::App& app);
  // `from_scene` (MeshUnits::from_scene, or {} without a scene) with the given flags applied;
  // validated (throws erythro::Error, also for a unit or area when the run reads no file).
  MeshUnits apply(MeshUnits from_scene = {}, bool reads_file = true) const;

 private:
  std::string unit_;
  double area_um2_ = 0;
  bool skip_ = false;
  CLI::Option *unit_option_ = nullptr, *area_option_ = nullptr;
};

// The start network of a study, as flags: MESH (positional), --reference-mesh, the mesh unit
// flags, and for the default network --level, --vertices, --seed and --shape. Flags override
// the scene's [network].
class NetworkFlags {
 public:
  void add_to(CLI::App& app);
  NetworkSpec resolve(const Scene& scene, NetworkSpec defaults = {}) const;

 private:
  NetworkSpec values_;
  MeshUnitFlags units_;
  std::map<std::string, CLI::Option*> options_;
};

// --reference-mesh and --tweezers-force, for the commands that read a network (read_network).
void add_network_input_options(CLI::App& app, std::string& reference_mesh, double& tweezers_force);
// --reference-mesh alone (for commands that set the load themselves).
void add_reference_mesh_option(CLI::App& app, std::string& reference_mesh);

// How the relaxations stop (studies::Stopping): --accuracy, --residual, --decrement and
// --no-verify, over the scene's `<table>.accuracy`, `.residual_pN`, `.decrement_kBT` and
// `.verify`. A residual given (flag or scene) without an accuracy switches the accuracy rule off.
class StoppingFlags {
 public:
  void add_to(CLI::App& app);
  // `table`: the study's scene table ("stretch", "deflate", ...); empty: no scene keys.
  Stopping resolve(const Scene& scene, const std::string& table) const;

 private:
  Stopping values_;
  bool no_verify_ = false;
  std::map<std::string, CLI::Option*> options_;
};

// A CLI11 check that a number is finite and > 0, with a readable message ("out of range: must
// be positive (<what>)"); CLI11's own PositiveNumber prints the largest double.
CLI::Validator positive(const std::string& what);

}  // namespace erythro::studies
