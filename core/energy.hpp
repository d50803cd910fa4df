#pragma once
// The paper's free energy, Eq. 1, plus optical-tweezers dead loads:
//   F = sum_links V(L_i) + sum_plaquettes C_q/A^q              (in-plane, Eqs. 7, 9)
//     + F_bending (Eq. 4, or Eq. 15)                            (hinges)
//     + F_surface constraint (Eq. 3) + F_volume constraint (Eq. 2)
//     - sum_n f_n . x_n                                        (dead loads)
// Terms that are switched off (scale 0, or zero modulus, or no loads) are not built and cost
// nothing. Energies in pN nm, gradients dF/dx in pN. V is the link law of the parameters
// (core/link_laws.hpp: the paper's WLC of Eq. 9 by default); Term::wlc is the link term
// whatever its law.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/hessian.hpp"
#include "core/kernels.hpp"
#include "core/link_laws.hpp"
#include "core/parameters.hpp"
#include "mesh/surface.hpp"

namespace erythro::core {

enum class Term { wlc, plaquette, bending, surface, volume, load };
inline constexpr int kNumTerms = 6;
const char* to_string(Term t);

// A constant external force on one vertex (pN).
struct PointLoad {
  int vertex;
  Eigen::Vector3d force;
};

// Energy by term; `feasible` is false (and total() is +inf) outside the energy's domain: a
// link at or beyond its law's maximum length, a plaquette of zero area, or non-finite positions.
struct EnergyTerms {
  std::array<double, kNumTerms> value{};
  bool feasible = true;
  double operator[](Term t) const { return value[static_cast<int>(t)]; }
  double total() const;
};

// C_q of Eq. 7 for an equilateral network of link length L0 and the parameters' link law,
// fixed by requiring that the network is stress-free at L0 (docs/model.md):
//   C_q = 3 V'(L0) L0 A0^q / (4 q),   A0 = sqrt(3)/4 L0^2.
double stress_free_Cq(const Parameters& p);

class Energy {
 public:
  // `reference` supplies the desired area and volume when the parameters leave them unset and,
  // with Reference::per_link, every link's stress-free length L0_i and every plaquette's C_q
  // (the stress-free condition applied to that plaquette). Link i then follows the law with its
  // extension axis scaled by s_i = L0_i / L0, V_i(L) = s_i V(L / s_i), so that its tension at
  // L0_i is V'(L0) and its maximum length s_i Lmax (for the WLC: the same p, Lmax_i =
  // lmax_ratio L0_i). The topology is referenced, not copied: it must outlive the Energy.
  // Throws erythro::Error for invalid parameters or loads.
  Energy(const mesh::Topology& topology, const Parameters& params, const mesh::Points& reference,
         std::vector<PointLoad> loads = {});

  // Evaluates every active term at x; with `gradient`, also dF/dx (resized to 3xN). Results are
  // deterministic and independent of the thread count: elements are split into a fixed number
  // of chunks, each accumulated on its own, and the chunks are summed in a fixed order.
  // Not reentrant (uses internal scratch space).
  EnergyTerms evaluate(const mesh::Points& x, mesh::Points* gradient = nullptr) const;

  // The Hessian at x (core/hessian.hpp), from the same element kernels; false outside the
  // energy's domain. H keeps its sparsity pattern between calls (it depends on the topology
  // only), so a solver can reuse its symbolic factorization.
  bool hessian(const mesh::Points& x, Hessian& H, HessianKind kind = HessianKind::exact) const;

  bool active(Term t) const { return active_[static_cast<int>(t)]; }
  const Parameters& parameters() const { return params_; }
  const mesh::Topology& topology() const { return *topology_; }
  double area_desired() const { return surface_.desired; }
  double volume_desired() const { return volume_.desired; }
  const std::vector<PointLoad>& loads() const { return loads_; }
  // Largest feasible length of link i under its law (the WLC's contour length Lmax, or
  // s_i Lmax with Reference::per_link); the energy is +inf at and beyond it.
  double link_lmax(int i) const { return lmax_per_link_.empty() ? lmax_ : lmax_per_link_[i]; }
  // The link law for a link of reference length L0 (unscaled by scale_wlc).
  const kernels::AnyLinkLaw& link_law() const { return law_; }
  // C_q of plaquette t (Eq. 7): stress_free_Cq, or the plaquette's own with Reference::per_link.
  double plaquette_Cq(int t) const { return Cq_per_triangle_.empty() ? Cq_ : Cq_per_triangle_[t]; }
  // dV/dL and d2V/dL2 of link i at length L (0 < L < link_lmax(i)), scale_wlc applied.
  void link_derivatives(int i, double L, double& tension, double& stiffness) const;
  // Threads used by evaluate() (at most the number of chunks); default: OpenMP's maximum.
  void set_threads(int threads);

  static constexpr int kChunks = 4;

 private:
  const mesh::Topology* topology_;
  Parameters params_;
  std::vector<PointLoad> loads_;
  std::array<bool, kNumTerms> active_{};
  kernels::TotalConstraint surface_{}, volume_{};  // Eqs. 3 and 2, scales applied
  double kBT_over_p_ = 0, lmax_ = 0, Cq_ = 0, k_bend_ = 0, cos_t0_ = 1, sin_t0_ = 0;
  kernels::AnyLinkLaw law_;       // the law at reference length L0
  kernels::AnyLinkLaw law_term_;  // ... scaled by scale_wlc: what evaluate() sums
  std::vector<double> lmax_per_link_, inv_lmax_per_link_;  // Reference::per_link only
  std::vector<double> ext_scale_, inv_ext_scale_;  // per_link with a law other than the WLC: s_i
  std::vector<double> Cq_per_triangle_;
  int threads_ = 1;
  mutable std::shared_ptr<const HessianPattern> pattern_;  // built on first use

  // Element ranges of each chunk and the window of vertices [wlo, whi] they touch.
  struct Chunk {
    int l0 = 0, l1 = 0, t0 = 0, t1 = 0, wlo = 0, whi = 0;
  };
  std::array<Chunk, kChunks> chunks_;
  void build_chunks();

  // Scratch, reused across evaluations.
  struct Scratch {
    std::vector<Vec3> tri;           // per plaquette: area normal N (lanes 0-2) and 1/|N| (lane 3)
    std::vector<double> dplaq;       // per plaquette: scaled dE_plaquette/dA
    std::vector<double> hinge_bend;  // Eq. 15: unweighted hinge energy b_h
    std::vector<Vec3> x;             // positions, padded
    std::array<std::vector<Vec3>, kChunks> grad;  // per-chunk gradient windows
  };
  mutable Scratch s_;
};

}  // namespace erythro::core

namespace erythro::core {

// The paper's optical-tweezers load (Figs. 6-8) as point loads: the grip of
// kernels::tweezers_grip (the N+ = fraction*N vertices with the largest x and the N- with the
// smallest, in `x`, the start) carries +F/N+ and -F/N- along x; F is the total force in pN.
// Throws if fraction*N < 1 or F is not finite.
std::vector<PointLoad> tweezers_loads(const mesh::Points& x, double total_force_pN,
                                      double fraction = 0.05);

// Why `x` is outside the energy's domain, naming the first offending vertex, link or plaquette;
// empty if it is inside.
std::string describe_infeasibility(const Energy& energy, const mesh::Points& x);

}  // namespace erythro::core
