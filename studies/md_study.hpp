#pragma once
// The thermal CGMD study as one call (the paper's path, Eq. 13): a network, optionally relaxed
// by Newton first, run by CGMD (studies/md.hpp) under the optical-tweezers load, if any. The
// program's `md` command and the Python module call run_md_study.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "studies/md.hpp"
#include "studies/network.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// The [md] table of a scene (docs/cli.md, `erythro md`).
struct MdSettings : CgmdKeys {
  int64_t steps = 10000;  // total; a resumed run counts the steps done
  double tweezers_force_pN = 0;
  // The start: "none" (the network as given), "unloaded" (Newton at F = 0; the load then acts
  // in MD, the paper's way) or "loaded" (Newton at F: MD samples about the quasi-static minimum).
  std::string relax = "unloaded";
  double residual_pN = 1e-4;  // RMS force residual of that Newton relaxation
  double initial_temperature_K = unset_value<double>();  // unset: T0
  int64_t checkpoint_every = 10000;
  int64_t equilibration_steps = unset_value<int64_t>();  // unset: the second half of the run
  bool plot = true;  // the figure (the program draws it; the study only writes data)

  MdSettings resolved() const;  // the unset ones given their values where they are known
};
const std::vector<Setting<MdSettings>>& md_settings();

// Everything an md run is: the network, the parameters (before coarse-graining to the network),
// the [md] settings.
struct MdStudy {
  NetworkSpec network;
  core::Parameters parameters;
  // Whether the parameters' reference was chosen (flag or scene): a generated network is
  // stress-free where it starts (Reference::per_link) unless it was.
  bool reference_chosen = false;
  MdSettings settings;
  std::string scene;  // the scene file, if any (recorded in md.json)

  nlohmann::json to_json() const;  // the resolved settings, for --dry-run
};

struct MdStudyResult {
  MdResult md;          // samples, positions; md.summary is md.json's content
  mesh::Surface start;  // where CGMD started (after the Newton relaxation, if any)
  bool loaded = false;  // under the tweezers load (md.summary has the diameters)
};

// Builds the network (or takes `given`), coarse-grains the parameters where the rule says,
// relaxes the start by Newton (settings.relax; also on a resume: it is deterministic), runs
// CGMD into `dir` (md.csv, md.json, final.ply, mean.ply, md.checkpoint; run_md) and completes
// md.json with the network and the relaxation. `resume` continues DIR/md.checkpoint. Progress on
// stderr unless `quiet`. Throws erythro::Error for bad settings or inputs, or a relaxation that
// does not converge; an interrupted or unstable run returns (md.interrupted, md.failure).
MdStudyResult run_md_study(const MdStudy& study, const std::string& dir, bool resume = false,
                           bool quiet = false, const GivenStart* given = nullptr);

}  // namespace erythro::studies
