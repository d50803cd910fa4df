#pragma once
// Command-line flags for the parameters of Eq. 1, named after the paper's symbols, shared by
// every subcommand. A preset (the paper's tweezers or deflation set) is applied first; each
// flag given explicitly then overrides it.
#include <CLI/CLI.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/parameters.hpp"

namespace erythro::studies {

class ParameterFlags {
 public:
  // Registers --preset, --L0, --lmax-ratio, --p, --q, --k-bend, --theta0, --k-surface,
  // --k-volume, --area, --volume, --bending, --reference, --scale-<term> and --scale-inplane.
  void add_to(CLI::App& app);
  // The preset with every explicitly given flag applied; validated (throws erythro::Error).
  core::Parameters resolve() const;

 private:
  std::string preset_ = "tweezers", bending_, reference_;
  std::map<std::string, double> values_;
  std::map<std::string, CLI::Option*> options_;
};

nlohmann::json to_json(const core::Parameters& p);

}  // namespace erythro::studies
