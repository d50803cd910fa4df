#pragma once
// The volume-deflation study (paper Fig. 5 and Eqs. 16-17): a spherical network, its in-plane
// energy referenced to the sphere, deflated quasi-statically at fixed area to 0.65 of the
// sphere's volume; for each bending constant (and in-plane scale) the end state is classified,
// the other branch is started from the analytic biconcave shape (and, where that is not a
// minimum, from it perturbed along its unstable mode), and the stability of the biconcave
// branch is measured by the lowest eigenvalues of the Hessian.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "mesh/surface.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// Geometric classification of a closed shape, from shape_metrics:
//   other       - no dimple: the centre line crosses the surface fewer than twice, or the
//                 dimple depth (thickness - centre thickness) is under 0.1 of the thickness
//                 (sphere, ellipsoid);
//   discocyte   - dimpled on both sides alike: dimple asymmetry < 0.5;
//   stomatocyte - dimpled on one side (a cup): dimple asymmetry >= 0.5.
const char* classify_shape(const ShapeMetrics& m);

struct DeflationCase {
  double k_bend_kBT = 69;
  double inplane_scale = 1;  // scale of the WLC and plaquette terms (paper: 1, and 0.01)
};

struct DeflationSettings {
  double final_volume_fraction = 0.65;  // Omega(t_final) / Omega_sphere (Eq. 16)
  int steps = 10;                       // quasi-static steps of Eq. 16's linear schedule
  double start_perturbation_nm = 1.0;   // seeded random displacement of the sphere (symmetry)
  double mode_perturbation_nm = 50.0;   // largest displacement along an unstable mode
  int eigenvalues = 4;                  // lowest non-rigid eigenvalues of each end state
  bool stability = true;                // compute them
  // Eq. 17: the continuation of the discocyte and stomatocyte branches in k_bend
  // (studies/continuation.hpp): most points per branch (0: none), first step in ln k_bend.
  int continuation_points = 40;
  double continuation_step = 0.15;
  uint64_t seed = 1;
  RelaxSettings relax;  // each deflation step
  // End states are relaxed further, to this RMS residual, before they are measured: near-zero
  // eigenvalues are resolved only close to the minimum (an error dx in the state moves an
  // eigenvalue by about |third derivative| dx, and dx ~ residual / lowest eigenvalue).
  double final_residual_pN = 1e-7;
  bool progress = true;
};

// Runs every case on the sphere network `sphere` (its own geometry is the in-plane reference),
// writing dir/deflation.json (atomically, after every case), dir/sections.csv and the end-state
// meshes dir/<case>_<branch>.vtp. `params` is the deflation set (k_bend and the in-plane scales
// are set per case). Returns the JSON written.
nlohmann::json run_deflation(const mesh::Surface& sphere, const core::Parameters& params,
                             const std::vector<DeflationCase>& cases,
                             const DeflationSettings& settings, const std::string& dir,
                             const nlohmann::json& header);

// The [deflate] table of a scene (docs/cli.md, `erythro deflate`): the cases, the paper's
// sphere, and DeflationSettings' numbers.
struct DeflateSettings {
  std::vector<double> k_bend_kBT = {69, 200, 1000, 4000};  // cases at full in-plane energy
  std::vector<double> inplane_scaled_k_bend_kBT = {69};    // cases at inplane_scale
  double inplane_scale = 0.01;  // the paper's bending-only check keeps 1% of F_in-plane
  double area_um2 = 134.1;      // the paper's sphere (pi D0^2); the network is scaled to it
  double final_volume_fraction = 0.65;
  int steps = 10;
  double start_perturbation_nm = 1.0;
  double mode_perturbation_nm = 50.0;
  int eigenvalues = 4;
  bool stability = true;
  int continuation_points = 40;
  double continuation_step = 0.15;
  std::string solver = "newton";
  double final_residual_pN = 1e-7;
  bool plot = true;  // the figure (drawn by the program)
};
const std::vector<Setting<DeflateSettings>>& deflate_settings();

// Everything a deflation run is: the sphere network, the parameters (the deflation set), the
// [deflate] settings and how each relaxation stops.
struct DeflateStudy {
  NetworkSpec network;  // must be a sphere
  core::Parameters parameters = core::Parameters::deflation();
  DeflateSettings settings;
  Stopping stopping;
  std::string scene;  // the scene file, if any (recorded in deflation.json)

  std::vector<DeflationCase> cases() const;
  nlohmann::json to_json() const;  // the resolved settings, for --dry-run
};

// Builds the network (or takes `given`, a sphere in memory), scales it to the sphere's area,
// coarse-grains where the rule says, and runs run_deflation into `dir`; returns
// deflation.json's content. Throws erythro::Error for bad settings or inputs (before any
// computation). studies::interrupted() is polled between Newton iterations: when it turns true,
// RelaxStopped is thrown (deflation.json then holds the cases done). `sphere`, if set, gets the
// scaled sphere the cases start from.
nlohmann::json run_deflate(const DeflateStudy& study, const std::string& dir, bool quiet = false,
                           const GivenStart* given = nullptr, mesh::Surface* sphere = nullptr);

}  // namespace erythro::studies
