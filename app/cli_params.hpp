#pragma once
// The flags shared by the subcommands: the parameters of Eq. 1 (one per key of the table in
// studies/parameter_settings.hpp), the start network, the mesh units and the stopping rule.
// Each flag given overrides the scene's key of the same name, which overrides the default.
#include <CLI/CLI.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "app/settings_flags.hpp"
#include "core/parameters.hpp"
#include "studies/network.hpp"
#include "studies/parameter_settings.hpp"
#include "studies/relax.hpp"
#include "studies/scene.hpp"

namespace erythro::app {

using namespace erythro::studies;

class ParameterFlags {
 public:
  // `default_preset`: the preset when neither --preset nor the scene names one.
  explicit ParameterFlags(std::string default_preset = "tweezers")
      : default_preset_(std::move(default_preset)) {}
  // Which flags a command takes: the moduli of the flat lattice depend only on the in-plane and
  // bending parameters; commands that evaluate a closed network take all of them.
  enum class Scope { lattice, network };
  // Registers one flag per key of the parameter table (studies/parameter_settings.hpp):
  // --preset, --L0, --k-bend, ...; with Scope::lattice only the keys that enter the moduli.
  void add_to(CLI::App& app, Scope scope = Scope::network);
  // studies::resolve_parameters with the flags given as overrides of the scene's [parameters]
  // (named as the flags: --k-bend is parameters.k_bend); throws erythro::Error.
  core::Parameters resolve(const Scene& scene = Scene()) const;
  // Whether the flag (e.g. "--reference") was given on the command line.
  bool given(const std::string& flag) const;

 private:
  std::string default_preset_;
  bool network_ = true;
  std::map<std::string, double> numbers_;        // by key
  std::map<std::string, std::string> names_;     // by key
  std::map<std::string, CLI::Option*> options_;  // by key
};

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
  // The network file as MESH (positional), with --reference-mesh and --shape; or as --mesh, a
  // sphere to deflate, without them.
  enum class Input { positional, option };
  void add_to(CLI::App& app, Input input = Input::positional);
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

// How the relaxations stop (studies::Stopping, its table studies::stopping_settings()):
// --accuracy, --residual, --decrement and --no-verify, over the scene's `<table>.accuracy`,
// `.residual_pN`, `.decrement_kBT` and `.verify`. A residual given (flag or scene) without an
// accuracy switches the accuracy rule off.
class StoppingFlags {
 public:
  void add_to(CLI::App& app) { flags_.add_to(app); }
  // `table`: the study's scene table ("stretch", "deflate", ...); empty: no scene keys.
  Stopping resolve(const Scene& scene, const std::string& table) const;

 private:
  SettingFlags<Stopping> flags_{stopping_settings()};
};

// The options every scene-driven study command has: --out DIR (required), --scene FILE
// (`example`: a shipped scene, for the help), --dry-run and --quiet.
struct StudyFlags {
  std::string out, scene_file;
  bool dry_run = false, quiet = false;
  void add_to(CLI::App& app, const std::string& study, const std::string& example);
  // The scene (none without --scene), checked to be the study's.
  Scene scene() const;

 private:
  std::string study_;
};

// A CLI11 check that a number is finite and > 0, with a readable message ("out of range: must
// be positive (<what>)"); CLI11's own PositiveNumber prints the largest double.
CLI::Validator positive(const std::string& what);

}  // namespace erythro::app
